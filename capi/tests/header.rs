//! The committed header is the one cbindgen makes from the source now.
//! `ROPS_BLESS=1` writes it instead of comparing.

use std::path::Path;

#[test]
fn committed_header_is_current() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(dir.join("cbindgen.toml")).expect("cbindgen.toml");
    let mut made = Vec::new();
    cbindgen::Builder::new()
        .with_crate(dir)
        .with_config(config)
        .generate()
        .expect("cbindgen parses the crate")
        .write(&mut made);
    let path = dir.join("include/rasterops.h");
    if std::env::var_os("ROPS_BLESS").is_some() {
        std::fs::write(&path, &made).unwrap();
        return;
    }
    let committed = std::fs::read(&path).unwrap_or_default();
    assert!(
        committed == made,
        "include/rasterops.h is not what the source gives: run \
         `ROPS_BLESS=1 cargo test -p rasterops-capi --test header` and commit it"
    );
}

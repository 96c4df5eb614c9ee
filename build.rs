//! Two cfgs name the code each build compiles, so that the portable build
//! (the code an aarch64 or wasm32 target gets) can be compiled and tested
//! on x86-64 too, with `RUSTFLAGS="--cfg rasterops_portable"`:
//!
//! - `rasterops_sse2`: x86-64 SSE2 code, the baseline there;
//! - `rasterops_x86`: also the AVX2 and AVX-512 twins, chosen at run time
//!   (which needs `std` to ask the CPU).
fn main() {
    println!("cargo::rustc-check-cfg=cfg(rasterops_portable)");
    println!("cargo::rustc-check-cfg=cfg(rasterops_sse2)");
    println!("cargo::rustc-check-cfg=cfg(rasterops_x86)");
    println!("cargo::rustc-check-cfg=cfg(docsrs)");
    println!("cargo::rerun-if-changed=build.rs");
    let x86_64 = std::env::var("CARGO_CFG_TARGET_ARCH").is_ok_and(|a| a == "x86_64");
    let portable = std::env::var_os("CARGO_CFG_RASTEROPS_PORTABLE").is_some();
    let std = std::env::var_os("CARGO_FEATURE_STD").is_some();
    if x86_64 && !portable {
        println!("cargo::rustc-cfg=rasterops_sse2");
        if std {
            println!("cargo::rustc-cfg=rasterops_x86");
        }
    }
}

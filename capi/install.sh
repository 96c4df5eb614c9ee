#!/usr/bin/env bash
# Builds the C library and installs it under PREFIX (default /usr/local):
# the header, the static and shared libraries, and a pkg-config file.
set -euo pipefail
prefix=${1:-/usr/local}
cd "$(dirname "$0")/.."
cargo build --release -p rasterops-capi
version=$(sed -n 's/^version = "\(.*\)"/\1/p' capi/Cargo.toml | head -1)
install -d "$prefix/include" "$prefix/lib/pkgconfig"
install -m 644 capi/include/rasterops.h "$prefix/include/"
install -m 644 target/release/librasterops.a "$prefix/lib/"
install -m 755 target/release/librasterops.so "$prefix/lib/"
cat > "$prefix/lib/pkgconfig/rasterops.pc" <<PC
prefix=$prefix
libdir=\${prefix}/lib
includedir=\${prefix}/include

Name: rasterops
Description: Framebuffer-style raster operations (C interface)
Version: $version
Libs: -L\${libdir} -lrasterops
Libs.private: -lpthread -ldl -lm
Cflags: -I\${includedir}
PC
echo "installed rasterops $version under $prefix"

#!/usr/bin/env bash
# Builds the C ABI (rspm-c, in the release profile unless --profile names another: the
# tests install the `test` profile's build) and installs it under PREFIX:
#   include/rspm.h, include/rspm.hpp
#   lib/librspm.a, lib/librspm.so
#   lib/cmake/rspm/ (find_package(rspm)), lib/pkgconfig/rspm.pc (pkg-config rspm)
# docs/c-api.md says how to build against it. CARGO_TARGET_DIR is honoured; with
# RSPM_C_LIBRARY_DIR set, the libraries built there are installed instead (no build).
set -euo pipefail
cd "$(dirname "$0")/.."
usage() { echo "usage: scripts/install-c.sh PREFIX [--profile release|dev|test]" >&2; exit 2; }
[ $# -eq 1 ] || [ $# -eq 3 ] || usage
prefix=$1
profile=release
if [ $# -eq 3 ]; then
  [ "$2" = --profile ] || usage
  profile=$3
fi
case "$profile" in
  release) folder=release ;;
  dev | test) folder=debug ;;
  *) usage ;;
esac
if [ -n "${RSPM_C_LIBRARY_DIR:-}" ]; then
  target=$RSPM_C_LIBRARY_DIR
else
  cargo build --quiet -p rspm-c --lib --profile "$profile"
  target=${CARGO_TARGET_DIR:-$PWD/target}/$folder
fi
version=$(sed -n 's/^version = "\(.*\)"/\1/p' rspm-c/Cargo.toml | head -1)
mkdir -p "$prefix/include" "$prefix/lib/cmake/rspm" "$prefix/lib/pkgconfig"
prefix=$(cd "$prefix" && pwd)
install -m 644 rspm-c/include/rspm.h rspm-c/include/rspm.hpp "$prefix/include/"
install -m 644 "$target/librspm.a" "$prefix/lib/"
install -m 755 "$target/librspm.so" "$prefix/lib/"
install -m 644 rspm-c/cmake/rspmConfig.cmake "$prefix/lib/cmake/rspm/"
sed "s|@VERSION@|$version|" rspm-c/cmake/rspmConfigVersion.cmake.in >"$prefix/lib/cmake/rspm/rspmConfigVersion.cmake"
sed -e "s|@VERSION@|$version|" -e "s|@PREFIX@|$prefix|" rspm-c/cmake/rspm.pc.in >"$prefix/lib/pkgconfig/rspm.pc"
echo "installed rspm $version ($profile) under $prefix" >&2

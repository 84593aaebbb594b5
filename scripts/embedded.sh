#!/usr/bin/env bash
# The no_std runtime on a microcontroller (docs/embedded.md):
# 1. rsp-runtime without its std feature: builds, lints and passes its tests on the host
#    (tests/libm_agreement.rs: libm against the host's math library);
# 2. the same for thumbv7em-none-eabihf (Cortex-M4F/M7), which this script installs with
#    `rustup target add`; the firmware of embedded/ (the generated model, the STBC with the
#    RLPM) built for it in release, linted, and its code size printed as a table
#    (`embedded/size`, which reads the ELF files);
# 3. where that target cannot be installed (no rustup, or no network to its server): the
#    firmware's control loop, a no_std library that links the runtime without std, built
#    and linted for the host instead, and rsp-runtime's dependencies checked for std.
# `scripts/embedded.sh --size` prints only the size table (the builds it needs first).
set -euo pipefail
cd "$(dirname "$0")/.."
target=thumbv7em-none-eabihf
functions=ik,jacobians,dynamics,terms,terms_direct,forward_dynamics
target_dir="${CARGO_TARGET_DIR:-$PWD/target}"
embedded=(--manifest-path embedded/Cargo.toml)

size_table() {
  local images=() profile features label
  for profile in release release-size; do
    for features in "" every-function; do
      cargo build --quiet "${embedded[@]}" --profile "$profile" --target "$target" \
        -p rsp-firmware ${features:+--features "$features"}
      label="$([ -z "$features" ] && echo shipped || echo 'every function'), $([ "$profile" = release ] && echo 'opt 3' || echo 'opt s')"
      cp "$target_dir/$target/$profile/rsp-firmware" "$target_dir/$target/$profile/rsp-firmware${features:+-$features}.elf"
      images+=("$label=$target_dir/$target/$profile/rsp-firmware${features:+-$features}.elf")
    done
  done
  cargo run --quiet "${embedded[@]}" --release -p rsp-size -- --functions "$functions" "${images[@]}"
}

if [ "${1:-}" = "--size" ]; then
  size_table
  exit 0
fi

cargo fmt --manifest-path embedded/Cargo.toml --all -- --check
cargo build -p rsp-runtime --no-default-features
cargo clippy -p rsp-runtime --no-default-features --all-targets -- -D warnings
cargo test -p rsp-runtime --no-default-features

if command -v rustup >/dev/null && rustup target add "$target"; then
  cargo build -p rsp-runtime --no-default-features --target "$target"
  cargo clippy -p rsp-runtime --no-default-features --target "$target" -- -D warnings
  cargo clippy "${embedded[@]}" --target "$target" -p rsp-firmware --all-features -- -D warnings
  cargo clippy "${embedded[@]}" -p rsp-size --all-targets -- -D warnings
  echo "code size of the firmware for $target (embedded/, docs/embedded.md):"
  size_table
else
  echo "$target cannot be installed here: checking the no_std build on the host" >&2
  cargo build "${embedded[@]}" --release -p rsp-firmware --lib
  cargo clippy "${embedded[@]}" -p rsp-firmware --lib -- -D warnings
  # No dependency of the no_std runtime may have its std feature on.
  if cargo tree "${embedded[@]}" -p rsp-runtime -e features,normal --prefix none |
    grep -E 'feature "std"'; then
    echo "a dependency of the no_std firmware turns std on (above)" >&2
    exit 1
  fi
fi
echo "no_std check: rsp-runtime builds without std"

#!/usr/bin/env bash
# The no_std runtime on a microcontroller (docs/embedded.md):
# 1. rsp-runtime without its std feature: builds, lints and passes its tests on the host
#    (tests/libm_agreement.rs: libm against the host's math library);
# 2. the same for thumbv7em-none-eabihf (Cortex-M4F/M7), which this script installs with
#    `rustup target add`; the firmware of embedded/ (the generated model, the STBC with the
#    RLPM) built for it in release, linted, and its code size printed as a table
#    (`embedded/size`, which reads the ELF files); then the firmware's agreement ticks run
#    under QEMU (Debian's qemu-system-arm, installed with apt where missing) and compared
#    bit for bit with the host's;
# 3. where that target cannot be installed (no rustup, or no network to its server): the
#    firmware's control loop, a no_std library that links the runtime without std, built
#    and linted for the host instead, and rsp-runtime's dependencies checked for std.
# `scripts/embedded.sh --size` prints only the size table (the builds it needs first).
set -euo pipefail
cd "$(dirname "$0")/.."
target=thumbv7em-none-eabihf
functions=ik,jacobians,dynamics,terms,terms_direct,forward_dynamics,Supervisor::step,Supervisor::decide
# One target folder for both workspaces (embedded/'s would default to embedded/target).
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$PWD/target}"
target_dir="$CARGO_TARGET_DIR"
embedded=(--manifest-path embedded/Cargo.toml)

# Rustflags of every image build: v0 symbol names, which keep the generic arguments
# (`terms::<f32>`) that the size table tells apart; and the core, if not the baseline.
rustflags() {
  printf '%s' "-Csymbol-mangling-version=v0${1:+$'\x1f'-Ctarget-cpu=$1}"
}

# The firmware in release for two cores of the target: the target's own baseline (a
# Cortex-M4F: single-precision FPU, f64 in software) and `-C target-cpu=cortex-m7` (its
# FPv5-D16 has f64 in hardware; in its own target folder, since the flags differ); each as
# shipped with the model in f64 and in f32 (the `f32` feature), and with every generated
# function kept in both precisions (`every-function`). One table.
size_table() {
  local images=() cpu features dir label core elf
  for cpu in "" cortex-m7; do
    dir="$target_dir${cpu:+/$cpu}"
    core="$([ -z "$cpu" ] && echo 'M4F (soft f64)' || echo 'M7 (FPv5-D16)')"
    for features in "" f32 every-function; do
      CARGO_TARGET_DIR="$dir" CARGO_ENCODED_RUSTFLAGS="$(rustflags "$cpu")" \
        cargo build --quiet "${embedded[@]}" --release --target "$target" -p rsp-firmware \
        ${features:+--features "$features"}
      case "$features" in
        "") label="$core, model in f64" ;;
        f32) label="$core, model in f32" ;;
        *) label="$core, every function" ;;
      esac
      elf="$dir/$target/release/rsp-firmware-${features:-f64}.elf"
      cp "$dir/$target/release/rsp-firmware" "$elf"
      images+=("$label=$elf")
    done
  done
  cargo run --quiet "${embedded[@]}" --release -p rsp-size -- --functions "$functions" "${images[@]}"
}

# The agreement check on the target's instruction set: the `qemu` image (each build of
# size_table's two cores) on QEMU's mps2-an500 (a Cortex-M7), whose 300 ticks with the
# model in f64 and 300 with it in f32 must print
# the same bits as the host's run of the same ticks (the same libm, the same IEEE-754
# operations). Debian's qemu-system-arm, installed with apt where it is missing.
agreement_on_qemu() {
  local cpu dir
  if ! command -v qemu-system-arm >/dev/null; then
    apt-get update -qq && apt-get install -y -qq --no-install-recommends qemu-system-arm >/dev/null
  fi
  cargo run --quiet "${embedded[@]}" --release -p rsp-firmware --example agreement_ticks \
    >"$target_dir/agreement-host.txt"
  if grep -q error "$target_dir/agreement-host.txt"; then
    echo "the agreement ticks fail on the host:" >&2
    grep error "$target_dir/agreement-host.txt" | head -5 >&2
    exit 1
  fi
  for cpu in "" cortex-m7; do
    dir="$target_dir${cpu:+/$cpu}"
    CARGO_TARGET_DIR="$dir" CARGO_ENCODED_RUSTFLAGS="$(rustflags "$cpu")" \
      cargo build --quiet "${embedded[@]}" --release --target "$target" -p rsp-firmware \
      --features qemu
    timeout 600 qemu-system-arm -machine mps2-an500 -cpu cortex-m7 -nographic \
      -semihosting-config enable=on,target=native \
      -kernel "$dir/$target/release/rsp-firmware" >"$dir/agreement-qemu.txt"
    if ! diff -q "$target_dir/agreement-host.txt" "$dir/agreement-qemu.txt" >/dev/null ||
      [ "$(wc -l <"$dir/agreement-qemu.txt")" -ne 600 ]; then
      echo "the ${cpu:-baseline} image's ticks under QEMU differ from the host's:" >&2
      diff "$target_dir/agreement-host.txt" "$dir/agreement-qemu.txt" | head -20 >&2
      exit 1
    fi
    echo "${cpu:-thumbv7em baseline} image under QEMU (mps2-an500):" \
      "300 ticks in f64 and 300 in f32 bit for bit the host's"
  done
}

if [ "${1:-}" = "--size" ]; then
  size_table
  exit 0
fi

cargo fmt --manifest-path embedded/Cargo.toml --all -- --check
cargo build -p rsp-runtime --no-default-features
cargo clippy -p rsp-runtime --no-default-features --all-targets -- -D warnings
cargo test -p rsp-runtime --no-default-features
# The firmware's control loop on the host: its libm math against the host's
# (embedded/firmware/src/std_agreement.rs).
cargo clippy "${embedded[@]}" -p rsp-firmware --lib --examples --tests -- -D warnings
cargo test "${embedded[@]}" -p rsp-firmware --lib

if command -v rustup >/dev/null && rustup target add "$target"; then
  cargo build -p rsp-runtime --no-default-features --target "$target"
  cargo clippy -p rsp-runtime --no-default-features --target "$target" -- -D warnings
  for features in "" f32 every-function qemu every-function,qemu; do
    cargo clippy "${embedded[@]}" --target "$target" -p rsp-firmware \
      ${features:+--features "$features"} -- -D warnings
  done
  cargo clippy "${embedded[@]}" -p rsp-size --all-targets -- -D warnings
  echo "code size of the firmware for $target (embedded/, docs/embedded.md):"
  size_table
  agreement_on_qemu
else
  echo "$target cannot be installed here: checking the no_std build on the host" >&2
  cargo build "${embedded[@]}" --release -p rsp-firmware --lib
  # No dependency of the no_std runtime may have its std feature on.
  if cargo tree "${embedded[@]}" -p rsp-runtime -e features,normal --prefix none |
    grep -E 'feature "std"'; then
    echo "a dependency of the no_std firmware turns std on (above)" >&2
    exit 1
  fi
fi
echo "no_std check: rsp-runtime builds without std"

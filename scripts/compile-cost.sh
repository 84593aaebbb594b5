#!/usr/bin/env bash
# Times the compile cost of the generated code (docs/benchmarks.md, "Compile cost"):
#   1. a clean release build of the default members (the model layer and the command),
#      all dependencies included;
#   2. a clean release build of a small crate that uses `model!` on the default graph;
#   3. a release rebuild of the root crate after a graph changed (its mtime).
# Each clean build gets its own empty target directory under a temporary directory, so
# nothing is reused from ./target. Takes a few minutes.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

seconds() { # command... -> wall seconds on stdout; the command's output only if it fails
  local start end
  start=$(date +%s%N)
  if ! "$@" >"$work/log" 2>&1; then
    cat "$work/log" >&2
    exit 1
  fi
  end=$(date +%s%N)
  local ms=$(((end - start) / 1000000))
  echo "$((ms / 1000)).$((ms % 1000 / 100))"
}

root_clean=$(seconds cargo build --release --quiet --target-dir "$work/root")

mkdir -p "$work/user/src"
cat > "$work/user/Cargo.toml" <<TOML
[package]
name = "model-user"
version = "0.1.0"
edition = "2024"
publish = false

[dependencies]
rsp-gen-macros = { path = "$root/rsp-gen-macros" }
rsp-runtime = { path = "$root/rsp-runtime" }

[workspace]
TOML
cp generated/ankle-3rcc.json "$work/user/"
cat > "$work/user/src/main.rs" <<RS
mod ankle {
    rsp_gen_macros::model!("ankle-3rcc.json");
}

fn main() {
    let out = ankle::terms(&[0.1, -0.2, 0.05], &[0.3, 0.1, -0.2]);
    println!("{:?}", out.h);
}
RS
user_clean=$(cd "$work/user" && seconds cargo build --release --quiet --target-dir "$work/user-target")

touch generated/ankle-3rcc.json
root_rebuild=$(seconds cargo build --release --quiet --target-dir "$work/root")

printf 'clean release build of the root crate:                  %6.1f s\n' "$root_clean"
printf 'clean release build of a crate using model!:            %6.1f s\n' "$user_clean"
printf 'release rebuild of the root crate after a graph change: %6.1f s\n' "$root_rebuild"

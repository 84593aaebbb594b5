#!/usr/bin/env bash
# Sets up what the C ABI's tests need (docs/c-api.md): Debian's cmake (the CMake example
# builds against an installed librspm) and valgrind (memcheck runs the C example), each
# installed with apt-get if missing. gcc and g++ come with the machine. Idempotent.
set -euo pipefail
missing=()
command -v cmake >/dev/null || missing+=(cmake)
command -v valgrind >/dev/null || missing+=(valgrind)
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing Debian's ${missing[*]}" >&2
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}" >/dev/null
fi

#!/usr/bin/env bash
# Builds the shipped quadruped's controller as a static library with its C ABI, compiles
# update_loop.cpp against its header with the system C++ compiler ($CXX, default c++) and
# runs it (CRATE_DIR: another copy of the crate). Run from anywhere; .ci/run runs it.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
crate="${CRATE_DIR:-$here/../../generated/quadruped}"
target="${CARGO_TARGET_DIR:-$here/target}"
cargo rustc --quiet --release --lib --features capi,panic-handler --crate-type staticlib \
  --manifest-path "$crate/Cargo.toml" --target-dir "$target"
"${CXX:-c++}" -std=c++17 -Wall -Wextra -Werror -pedantic -I "$crate/include" \
  "$here/update_loop.cpp" "$target/release/libquadruped_controller.a" -o "$target/update_loop"
"$target/update_loop"

#!/usr/bin/env bash
# CI of the C ABI (called by .ci/run): the release static library and its size, the CMake
# example and C tests built with the system C compiler, Case 1 through the C ABI compared
# with `verify simulate verify/scenarios/case1.toml` (30 s, RK4 at 1e-4 s) to 1e-9
# relative, and the committed gains header against `verify export-gains`.
set -euo pipefail
cd "$(dirname "$0")/.."
target="${CARGO_TARGET_DIR:-$PWD/target}"
# As in .ci/run: where /dev/null is a regular file, empty it before each cargo command.
cargo() { if [ ! -c /dev/null ]; then : >/dev/null; fi; command cargo "$@"; }

install_missing() { # command package
  if ! command -v "$1" >/dev/null 2>&1; then
    echo "$1 not found: apt-get install $2"
    if ! { apt-get install -y -q "$2" || { apt-get update -q && apt-get install -y -q "$2"; }; } >/tmp/fxt-ffi-apt.log 2>&1; then
      echo "could not install $2 (see /tmp/fxt-ffi-apt.log)"
      exit 1
    fi
  fi
}
install_missing cmake cmake
install_missing cc gcc

echo "== C ABI: cargo build --release -p fxt-ffi"
cargo build --release -q -p fxt-ffi
lib="$target/release/libfxt_ffi.a"
stripped="$(mktemp)"
cp "$lib" "$stripped"
strip --strip-unneeded "$stripped" 2>/dev/null || true
echo "libfxt_ffi.a: $(stat -c %s "$lib") bytes, $(stat -c %s "$stripped") bytes stripped (strip --strip-unneeded)"
rm -f "$stripped"

echo "== C ABI: gains header = verify export-gains"
cargo build --release -q --bin verify
"$target/release/verify" export-gains verify/gains/paper_table2.toml --model paper_robot --c \
  | diff -u ffi/examples/case1_gains.h - \
  || { echo "ffi/examples/case1_gains.h is stale: regenerate it with verify export-gains"; exit 1; }

echo "== C ABI: cmake example and C tests"
build="$(mktemp -d)"
cmake -S ffi/examples -B "$build" -DFXT_CARGO_BUILD=OFF -DFXT_FFI_LIBRARY="$lib" >/dev/null
cmake --build "$build" -- -s
"$build/bad_input"

echo "== C ABI: Case 1 through the C ABI vs verify simulate"
"$build/case1" | tee "$build/case1.txt"
"$target/release/verify" simulate verify/scenarios/case1.toml --json --no-plots --no-csv \
  --out "$build/out" >"$build/verify.json"
python3 - "$build/verify.json" "$build/case1.txt" <<'PY'
import json, sys
rust = json.load(open(sys.argv[1]))["metrics"]["mean_abs_error"]
c = [float(x) for x in open(sys.argv[2]).read().split()[1:]]
assert len(c) == len(rust), (c, rust)
worst = max(abs(a - b) / abs(b) for a, b in zip(c, rust))
print("verify simulate mean_abs_error", " ".join("%.17g" % v for v in rust))
print("largest relative difference: %.3g" % worst)
sys.exit(0 if worst <= 1e-9 else 1)
PY
rm -rf "$build"

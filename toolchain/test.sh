#!/usr/bin/env bash
# Sets up the machine, then builds and runs every test: the optimised build, the sanitizer build
# (ASan + UBSan) and the aarch64 cross build of control/ under qemu. Warnings are errors here.
# Ends with a short run of the benchmarks, which print figures and never fail on them.
set -euo pipefail
cd "$(dirname "$0")/.."

bash toolchain/setup.sh

for preset in default sanitize aarch64; do
  echo "=== ${preset}: configure, build, test"
  cmake --preset "${preset}" -DTELELOCO_WERROR=ON > "build-${preset}.log" 2>&1 ||
    { cat "build-${preset}.log"; exit 1; }
  cmake --build --preset "${preset}"
  ctest --preset "${preset}" --timeout 600
done
rm -f build-*.log

echo "=== benchmarks (figures only)"
for b in build/default/tests/bench/bench_*; do
  [ -x "$b" ] && "$b" --benchmark_min_time=0.5 2>/dev/null
done

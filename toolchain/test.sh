#!/usr/bin/env bash
# Sets up the machine, then builds and runs every test: the optimised build, the sanitizer build
# (ASan + UBSan), the ThreadSanitizer build of the threaded parts' tests, the aarch64 cross
# build under qemu and the libFuzzer harnesses (30 s each), then the hardware-in-the-loop tests
# of the optimised build (and the ThreadSanitizer build's) in a qemu guest. Warnings are errors.
# Ends with a short run of the benchmarks, which print figures and never fail on them.
set -euo pipefail
cd "$(dirname "$0")/.."

bash toolchain/setup.sh

for preset in default sanitize tsan aarch64 fuzz; do
  echo "=== ${preset}: configure, build, test"
  cmake --preset "${preset}" -DTELELOCO_WERROR=ON > "build-${preset}.log" 2>&1 ||
    { cat "build-${preset}.log"; exit 1; }
  cmake --build --preset "${preset}"
  ctest --preset "${preset}" --timeout 600
done
rm -f build-*.log

# The tests labelled 'hil' (excluded above) need CAN, uinput and netem in the kernel: they run
# on build/default in a qemu guest with Debian's own kernel (docs/hil.md).
echo "=== hil: the default build's hil tests in the qemu guest"
bash toolchain/hil/run_hil_tests.sh

# Each program is bounded (a benchmark that waits on a socket must not hold the run): one that
# does not finish in 5 min is reported, and the run goes on.
echo "=== benchmarks (figures only)"
for b in build/default/tests/bench/bench_*; do
  [ -x "$b" ] || continue
  timeout --kill-after=10 300 "$b" --benchmark_min_time=0.5 2>/dev/null ||
    echo "test.sh: ${b##*/} ended with status $? (124: it ran past 5 min)"
done

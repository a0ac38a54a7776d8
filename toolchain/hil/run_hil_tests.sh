#!/usr/bin/env bash
# Runs the tests labelled 'hil' (SocketCAN on vcan0, uinput, netem, veth) in the qemu guest of
# toolchain/hil/guest.sh, then (if built) those of build/tsan, then those labelled 'hil-rt' in the
# same guest booted on Debian's PREEMPT_RT kernel, on the host's own build/default (build it on the host first: the guest runs
# the host's binaries through 9p and chroot). Exits non-zero if either ctest failed.
set -euo pipefail
cd "$(dirname "$0")/../.."

if [ ! -f build/default/CTestTestfile.cmake ]; then
  echo "run_hil_tests.sh: build/default is not built" \
    "(cmake --preset default && cmake --build --preset default)" >&2
  exit 1
fi
# '^hil$': ctest's -L is a regular expression, and only this label is meant; no test is an error.
# A -L of the caller's replaces it (and then only that runs, on the generic kernel). The end-to-end
# runs (HilRun.*, about 10 minutes in all) are in it; HilRtRun.* (3 minutes) is hil-rt.
label=(-L '^hil$')
custom=0
for argument in "$@"; do
  if [ "$argument" = -L ]; then
    label=()
    custom=1
  fi
done
export HIL_TIMEOUT=${HIL_TIMEOUT:-3000}
status=0
bash toolchain/hil/guest.sh \
  ctest --test-dir build/default "${label[@]}" --no-tests=error --output-on-failure --timeout 300 "$@" || status=$?
# The ThreadSanitizer build's hil tests (the evdev reader's and the base driver's threads against
# the kernel's uinput and vcan0), when the preset tsan is built.
if [ "$custom" = 0 ] && [ -f build/tsan/CTestTestfile.cmake ]; then
  echo "run_hil_tests.sh: the ThreadSanitizer build's hil tests in the guest"
  bash toolchain/hil/guest.sh env TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1 \
    ctest --test-dir build/tsan -L '^hil$' --no-tests=error --output-on-failure --timeout 300 "$@" || status=$?
fi
# The label hil-rt: the same guest on Debian's PREEMPT_RT kernel, where the programs must get
# SCHED_FIFO and locked memory without best-effort (docs/deployment.md).
if [ "$custom" = 0 ]; then
  echo "run_hil_tests.sh: the hil-rt tests in the guest on Debian's PREEMPT_RT kernel"
  HIL_KERNEL=linux-image-rt-amd64 bash toolchain/hil/guest.sh \
    ctest --test-dir build/default -L '^hil-rt$' --no-tests=error --output-on-failure --timeout 600 "$@" ||
    status=$?
fi
exit "$status"

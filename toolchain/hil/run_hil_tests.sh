#!/usr/bin/env bash
# Runs the tests labelled 'hil' (SocketCAN on vcan0, uinput, netem, veth) in the qemu guest of
# toolchain/hil/guest.sh, on the host's own build/default (build it on the host first: the
# guest runs the host's binaries through 9p and chroot). Exits with ctest's status.
set -euo pipefail
cd "$(dirname "$0")/../.."

if [ ! -f build/default/CTestTestfile.cmake ]; then
  echo "run_hil_tests.sh: build/default is not built" \
    "(cmake --preset default && cmake --build --preset default)" >&2
  exit 1
fi
# '^hil$': ctest's -L is a regular expression, and only this label is meant; no test is an error.
# A -L of the caller's replaces it. The end-to-end runs (HilRun.*, about 12 minutes in all) are in it.
label=(-L '^hil$')
for argument in "$@"; do [ "$argument" = -L ] && label=(); done
export HIL_TIMEOUT=${HIL_TIMEOUT:-3000}
exec bash toolchain/hil/guest.sh \
  ctest --test-dir build/default "${label[@]}" --no-tests=error --output-on-failure --timeout 300 "$@"

#!/usr/bin/env bash
# The fault table of the README: each fault injected into a hardware-in-the-loop run
# (toolchain/hil-run.sh with HIL_FAULT), then the time each side took to its safe state, measured
# on its own clock (toolchain/hil/fault_table.py). Needs vcan0, uinput and tc with netem, as root:
# run it in the qemu guest (docs/hil.md) or on a machine that has them.
#
#   toolchain/hil-faults.sh OUTDIR        e.g. toolchain/hil/guest.sh bash toolchain/hil-faults.sh build/hil-faults
#
# Every run is path tracking with the arm interface (the base drives towards the table when the
# fault comes), at HIL_TIME_SCALE (default 0.1); HIL_FAULT_AT and HIL_FAULT_FOR as hil-run.sh.
set -euo pipefail
if [ $# -ne 1 ]; then
  sed -n '2,/^set -euo/{/^#/s/^# \{0,1\}//p}' "${BASH_SOURCE[0]}" >&2
  exit 2
fi
out=$1
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd -P)
export HIL_TIME_SCALE=${HIL_TIME_SCALE:-0.1}
export HIL_FAULT_AT=${HIL_FAULT_AT:-25} HIL_FAULT_FOR=${HIL_FAULT_FOR:-10}
export HIL_WORLD_ARGS=${HIL_WORLD_ARGS:---path-turns 0.5}
status=0
for fault in kill-station kill-robot kill-world emcy loss30 delay100 stall-world; do
  HIL_FAULT=$fault bash "$repo/toolchain/hil-run.sh" path-tracking arm "$out/$fault" || status=1
done
python3 "$repo/toolchain/hil/fault_table.py" "$out" | tee "$out/fault_table.md"
exit $status

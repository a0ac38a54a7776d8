#!/usr/bin/env bash
# The aarch64 build against the host's (issue #11 §3), in two parts:
#  1. The controller's numerics on fixed inputs, to 1e-9 (relative to max(1, |value|)):
#     `teleloco model --batch` on 200 seeded random states (pose, J, J̇q̇, g, c, H, m, ∇m, m_d) and
#     `teleloco hqp` on 200 seeded random hierarchies (two or three levels, bounds, damping).
#  2. The lockstep simulation with the same seed: its metrics printed side by side, each within
#     2 % of the host's. Not 1e-9: the two machines round differently below the 16th digit
#     (Eigen's NEON products and Debian's arm64 ODE and libm fuse multiply-adds, x86-64's do not),
#     and the closed loop amplifies a 1e-12 difference of the first tick into a tick's difference
#     of when a phase ends. The computer's timing and the wall time are left out: they measure the
#     machine, not the run.
# Usage: same_numbers.sh HOST_TELELOCO AARCH64_TELELOCO EMULATOR...
set -euo pipefail
host=$1 arm=$2
shift 2
emulator=("$@")
[ -x "$host" ] || { echo "same_numbers.sh: no host build at $host (build the default preset first)"; exit 1; }
work=$(mktemp -d /tmp/teleloco-same-numbers.XXXXXX)
trap 'rm -rf "$work"' EXIT
compare=$(dirname "$0")/compare_numbers.py

python3 - "$work" <<'PY'
import json, random, sys
work = sys.argv[1]
rng = random.Random(11)
with open(f"{work}/states.txt", "w") as f:
    for _ in range(200):
        f.write(" ".join(repr(rng.uniform(-2.5, 2.5)) for _ in range(14)) + "\n")
with open(f"{work}/problems.jsonl", "w") as f:
    for _ in range(200):
        n = 7
        levels = []
        for _level in range(rng.choice([2, 3])):
            rows = rng.randint(1, 6)
            levels.append({"tasks": [{"A": [[rng.gauss(0, 1) for _ in range(n)] for _ in range(rows)],
                                      "b": [rng.gauss(0, 2) for _ in range(rows)]}],
                           "damping": rng.choice([0.0, 1e-3])})
        bound = rng.uniform(0.2, 2.0)
        f.write(json.dumps({"lower": [-bound] * n, "upper": [bound] * n, "levels": levels}) + "\n")
PY

status=0
"$host" model --batch < "$work/states.txt" > "$work/host-model.jsonl"
"${emulator[@]}" "$arm" model --batch < "$work/states.txt" > "$work/arm-model.jsonl"
python3 "$compare" model 1e-9 "$work/host-model.jsonl" "$work/arm-model.jsonl" || status=1
"$host" hqp < "$work/problems.jsonl" > "$work/host-hqp.jsonl"
"${emulator[@]}" "$arm" hqp < "$work/problems.jsonl" > "$work/arm-hqp.jsonl"
python3 "$compare" hqp 1e-9 "$work/host-hqp.jsonl" "$work/arm-hqp.jsonl" || status=1

for run in "path-tracking arm --path-turns 0.25 --approach-scale 0.05" "target-selection mouse --target-seconds 4"; do
  read -r experiment interface extra <<< "$run"
  arguments=(sim --experiment "$experiment" --interface "$interface" --seed 3 --time-limit 12 --no-plots $extra)
  "$host" "${arguments[@]}" --out "$work/host-$experiment" > "$work/host.log" || { cat "$work/host.log"; exit 1; }
  "${emulator[@]}" "$arm" "${arguments[@]}" --out "$work/arm-$experiment" > "$work/arm.log" || { cat "$work/arm.log"; exit 1; }
  python3 "$compare" "$experiment" 0.02 "$work/host-$experiment/metrics.json" "$work/arm-$experiment/metrics.json" \
    --print || status=1
done
exit $status

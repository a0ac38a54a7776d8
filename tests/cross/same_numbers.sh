#!/usr/bin/env bash
# The aarch64 build against the host's (issue #11 §3), to 1e-9 (relative to max(1, |value|)):
#  1. the controller's numerics on fixed inputs: `teleloco model --batch` on 200 seeded random
#     states (pose, J, J̇q̇, g, c, H, m, ∇m, m_d) and `teleloco hqp` on 200 seeded random
#     hierarchies (two or three levels, bounds, damping);
#  2. the lockstep simulation with the same seed: its metrics, printed side by side, and its log
#     compared byte for byte (reported, the metrics decide). The computer's timing and the wall
#     time are left out: they measure the machine, not the run.
# Both machines round alike only because nothing fuses a multiply-add: our code is compiled with
# -ffp-contract=off, Eigen without its NEON FMA and its GEMM kernel (toolchain/cmake/
# compiler_flags.cmake), ODE from source without contraction (toolchain/arm64-sysroot.sh), and no
# libm function that differs between the two glibcs (std::hypot did). A closed loop amplifies a
# difference of the last bit into a tick's difference of when a phase ends.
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
  python3 "$compare" "$experiment" 1e-9 "$work/host-$experiment/metrics.json" "$work/arm-$experiment/metrics.json" \
    --print || status=1
  if cmp -s "$work/host-$experiment/log.csv" "$work/arm-$experiment/log.csv"; then
    echo "same_numbers.sh: $experiment: the two logs are byte-identical"
  else
    echo "same_numbers.sh: $experiment: the logs differ: $(cmp "$work/host-$experiment/log.csv" "$work/arm-$experiment/log.csv" | cut -d: -f2-)"
  fi
done
exit $status

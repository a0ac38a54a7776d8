#!/usr/bin/env bash
# The same seed gives the same metrics on the aarch64 build as on the host's (issue #11 §3):
# one short run of each experiment by each teleloco (the aarch64 one under qemu), their
# metrics.json compared number by number to 1e-9 (the computer's timing and wall time excepted:
# they measure the machine, not the run). Usage: same_metrics.sh HOST_TELELOCO AARCH64_TELELOCO EMULATOR...
set -euo pipefail
host=$1 arm=$2
shift 2
emulator=("$@")
[ -x "$host" ] || { echo "same_metrics.sh: no host build at $host (build the default preset first)"; exit 1; }
work=$(mktemp -d /tmp/teleloco-same-metrics.XXXXXX)
trap 'rm -rf "$work"' EXIT
status=0
for run in "path-tracking arm --path-turns 0.25 --approach-scale 0.05" "target-selection mouse --target-seconds 4"; do
  read -r experiment interface extra <<< "$run"
  arguments=(sim --experiment "$experiment" --interface "$interface" --seed 3 --time-limit 12 --no-plots $extra)
  "$host" "${arguments[@]}" --out "$work/host-$experiment" > "$work/host.log" || { cat "$work/host.log"; exit 1; }
  "${emulator[@]}" "$arm" "${arguments[@]}" --out "$work/arm-$experiment" > "$work/arm.log" || { cat "$work/arm.log"; exit 1; }
  python3 - "$work/host-$experiment/metrics.json" "$work/arm-$experiment/metrics.json" "$experiment" <<'PY' || status=1
import json, sys
host, arm, name = json.load(open(sys.argv[1])), json.load(open(sys.argv[2])), sys.argv[3]
def numbers(node, path=""):
    if isinstance(node, dict):
        for k, v in node.items():
            if k not in ("timing", "wall_seconds", "real_time_factor"):
                yield from numbers(v, path + "." + k)
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from numbers(v, f"{path}[{i}]")
    elif isinstance(node, (int, float)) and not isinstance(node, bool):
        yield path, float(node)
h, a = dict(numbers(host)), dict(numbers(arm))
worst, where = 0.0, ""
for key in sorted(set(h) | set(a)):
    if key not in h or key not in a:
        print(f"same_metrics: {name}: {key} only in one of the two"); sys.exit(1)
    d = abs(h[key] - a[key]) / max(1.0, abs(h[key]))
    if d > worst:
        worst, where = d, key
print(f"same_metrics: {name}: {len(h)} numbers, largest difference {worst:.3g} ({where or 'none'})")
sys.exit(0 if worst <= 1e-9 else 1)
PY
done
exit $status

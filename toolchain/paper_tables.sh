#!/usr/bin/env bash
# Re-measures the README's tables against the paper (Tables I and II): teleloco sim over five
# seeds for each configuration, mean ± standard deviation. Usage: toolchain/paper_tables.sh [OUTDIR]
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd -P)
teleloco=${TELELOCO:-$repo/build/default/firmware/teleloco}
out=${1:-$repo/build/paper-tables}
mkdir -p "$out"
for seed in 1 2 3 4 5; do
  "$teleloco" sim --experiment path-tracking --interface arm --manipulability off --seed $seed --no-plots --out "$out/pt-arm-off-$seed" > /dev/null
  "$teleloco" sim --experiment path-tracking --interface arm --seed $seed --no-plots --out "$out/pt-arm-on-$seed" > /dev/null
  "$teleloco" sim --experiment path-tracking --interface mouse --seed $seed --no-plots --out "$out/pt-mouse-on-$seed" > /dev/null
  "$teleloco" sim --experiment target-selection --interface mouse --seed $seed --no-plots --out "$out/ts-mouse-$seed" > /dev/null
  "$teleloco" sim --experiment target-selection --interface arm --seed $seed --no-plots --out "$out/ts-arm-$seed" > /dev/null
done
python3 - "$out" << 'PY'
import json, statistics as st, sys
out = sys.argv[1]
def m(name):
    return [json.load(open(f"{out}/{name}-{s}/metrics.json"))["metrics"] for s in range(1, 6)]
def f(values, digits):
    return f"{st.mean(values):.{digits}f} ± {st.stdev(values):.{digits}f}"
pt = {k: m(k) for k in ["pt-arm-off", "pt-arm-on", "pt-mouse-on"]}
print("| Table II (path tracking) | arm without m | arm with m | 3D mouse with m |")
print("| --- | --- | --- | --- |")
for key, label, d in [("e_rms", "e_RMS [m]", 4), ("e_mean", "μ_e [m]", 4), ("e_std", "σ_e [m]", 4), ("mu_m", "μ_m", 3), ("t_task", "T_task [s]", 1)]:
    print(f"| {label} | " + " | ".join(f([x[key] for x in pt[c]], d) for c in pt) + " |")
print()
print("| Table I (target selection) | red | yellow | green | wrong | score |")
print("| --- | --- | --- | --- | --- | --- |")
for name, label in [("ts-mouse", "teleloco, 3D mouse"), ("ts-arm", "teleloco, arm")]:
    r = m(name)
    cells = [f([x["hits"][c] for x in r], 1) for c in ["red", "yellow", "green"]] + [f([x["wrong"] for x in r], 1), f([x["score"] for x in r], 1)]
    print(f"| {label} | " + " | ".join(cells) + " |")
PY

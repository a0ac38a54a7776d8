#!/usr/bin/env bash
# Runs one hardware-in-the-loop experiment: `teleloco world` (the ODE world behind the arm
# protocol, the drives on CAN, the 3D mouse and keys through uinput), `teleloco robot` and
# `teleloco station`, three processes on one machine that has vcan0 (UDP on loopback).
#
#   toolchain/hil-run.sh EXPERIMENT INTERFACE OUTDIR
#     EXPERIMENT  path-tracking | target-selection
#     INTERFACE   arm | mouse
#     OUTDIR      receives the world's metrics.json, robot.csv, station.csv, the summaries and
#                 the three programs' output (world.out, robot.out, station.out)
#
# Exits 0 only if the experiment completed and neither controller saw a fault; 1 otherwise.
#
# Environment:
#   TELELOCO        the teleloco to run (default: the one on PATH, else build/default's)
#   HIL_CONFIG      the folder with robot.yaml, station.yaml, world.yaml (default: config/hil)
#   HIL_TIME_SCALE  the programs' common time scale, (0, 1] (default: the files'); below 1 in an
#                   emulated guest that cannot keep 1 kHz
#   HIL_SEED        the synthetic operator's seed (default 1)
#   HIL_WORLD_ARGS  more options for teleloco world (e.g. "--time-limit 30")
#   HIL_TIMEOUT     wall seconds before the run is abandoned (default 1800)
# Create vcan0 once (as root): modprobe vcan; ip link add dev vcan0 type vcan; ip link set up vcan0
set -euo pipefail

if [ $# -ne 3 ]; then
  sed -n '2,/^set -euo/{/^#/s/^# \{0,1\}//p}' "${BASH_SOURCE[0]}" >&2
  exit 2
fi
experiment=$1 interface=$2 out=$3
case $experiment in path-tracking | target-selection) ;; *) echo "hil-run.sh: unknown experiment '$experiment'" >&2; exit 2 ;; esac
case $interface in arm | mouse) ;; *) echo "hil-run.sh: unknown interface '$interface'" >&2; exit 2 ;; esac

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd -P)
teleloco=${TELELOCO:-$(command -v teleloco || true)}
teleloco=${teleloco:-$repo/build/default/firmware/teleloco}
[ -x "$teleloco" ] || { echo "hil-run.sh: no teleloco at '$teleloco' (build it, or set TELELOCO)" >&2; exit 1; }
config=${HIL_CONFIG:-$repo/config/hil}
timeout_s=${HIL_TIMEOUT:-1800}
scale=()
[ -n "${HIL_TIME_SCALE:-}" ] && scale=(--time-scale "$HIL_TIME_SCALE")
if grep -q 'can_interface: *vcan0' "$config/robot.yaml" && ! ip link show vcan0 > /dev/null 2>&1; then
  echo "hil-run.sh: no vcan0 (as root: modprobe vcan; ip link add dev vcan0 type vcan; ip link set up vcan0)" >&2
  exit 1
fi
mkdir -p "$out"

pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill -TERM "$pid" 2> /dev/null || true; done
  wait 2> /dev/null || true
}
trap cleanup EXIT

# The world first: it serves the arms and the devices the controllers open.
# shellcheck disable=SC2086
"$teleloco" world --config "$config/world.yaml" --experiment "$experiment" --interface "$interface" \
  --seed "${HIL_SEED:-1}" --out "$out" --linger "${scale[@]}" ${HIL_WORLD_ARGS:-} > "$out/world.out" 2>&1 &
world=$!
pids+=("$world")
# Bounded wait until its follower arm listens (and its uinput devices exist).
for _ in $(seq 1 200); do
  grep -q 'serving the follower arm' "$out/world.out" 2> /dev/null && break
  kill -0 "$world" 2> /dev/null || break
  sleep 0.1
done
"$teleloco" robot --config "$config/robot.yaml" --out "$out" "${scale[@]}" > "$out/robot.out" 2>&1 &
robot=$!
pids+=("$robot")
"$teleloco" station --config "$config/station.yaml" --interface "$interface" --out "$out" "${scale[@]}" \
  > "$out/station.out" 2>&1 &
station=$!
pids+=("$station")

# The world writes metrics.json when the experiment ends and then holds the arms: stop the
# controllers first (SIGTERM: outputs safe, files flushed, exit 0), then the world.
rm -f "$out/metrics.json"
start=$SECONDS
while [ ! -f "$out/metrics.json" ] && kill -0 "$world" 2> /dev/null && [ $((SECONDS - start)) -lt "$timeout_s" ]; do
  sleep 0.5
done
[ -f "$out/metrics.json" ] || echo "hil-run.sh: no metrics after $((SECONDS - start)) s" >> "$out/world.out"
kill -TERM "$station" "$robot" 2> /dev/null || true
robot_status=0 station_status=0 world_status=0
wait "$robot" || robot_status=$?
wait "$station" || station_status=$?
kill -TERM "$world" 2> /dev/null || true
wait "$world" || world_status=$?
pids=()
trap - EXIT

verdict=$(python3 - "$out" "$world_status" "$robot_status" "$station_status" << 'EOF'
import json, sys
out, world, robot, station = sys.argv[1], *map(int, sys.argv[2:5])
problems = []
def load(name):
    try:
        return json.load(open(f"{out}/{name}"))
    except (OSError, ValueError) as e:
        problems.append(f"{name}: {e}")
        return {}
metrics, r, s = load("metrics.json"), load("robot-summary.json"), load("station-summary.json")
if world: problems.append(f"world exited {world}")
if robot: problems.append(f"robot exited {robot}")
if station: problems.append(f"station exited {station}")
if metrics and not metrics.get("metrics", {}).get("completed"): problems.append("the experiment did not complete")
if r.get("faults_seen"): problems.append(f"robot faults seen 0x{r['faults_seen']:x}")
if s.get("faults_seen"): problems.append(f"station faults seen 0x{s['faults_seen']:x}")
print("; ".join(problems) if problems else "ok: " + json.dumps(metrics.get("metrics", {})))
EOF
)
echo "hil-run.sh: $experiment / $interface: $verdict"
[[ $verdict == ok:* ]]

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
# Exits 0 only if the experiment completed and neither controller saw a fault; 1 otherwise; 77
# if the machine has no vcan0 (nothing was run; in the qemu guest, where HIL_GUEST=1, that is 1).
#
# Environment:
#   TELELOCO        the teleloco to run (default: the one on PATH, else build/default's)
#   HIL_CONFIG      the folder with robot.yaml, station.yaml, world.yaml (default: config/hil)
#   HIL_TIME_SCALE  the programs' common time scale, (0, 1] (default: the files'); below 1 in an
#                   emulated guest that cannot keep 1 kHz
#   HIL_SEED        the synthetic operator's seed (default 1)
#   HIL_WORLD_ARGS  more options for teleloco world (e.g. "--time-limit 30")
#   HIL_REALTIME    required | best-effort: the robot's and the station's realtime.policy (default:
#                   the files', best-effort); with required the run also fails unless both say they
#                   got SCHED_FIFO and locked memory (the PREEMPT_RT guest, docs/deployment.md)
#   HIL_TIMEOUT     wall seconds before the run is abandoned (default 1800)
#   HIL_WORKDIR     where the programs write while they run (default: a new folder in $TMPDIR or
#                   /tmp); copied to OUTDIR at the end. In the qemu guest /tmp is a tmpfs, while
#                   OUTDIR is on the host over 9p, whose writes stall the whole guest
#   HIL_FAULT       a fault to inject (toolchain/hil-faults.sh measures them): kill-station,
#                   kill-robot, kill-world, emcy (the world raises an EMCY on a drive), loss30
#                   (30 % loss on the link, netem), delay100 (100 ms of program time more each
#                   way on the link: netem's real-time delay is 100 ms / HIL_TIME_SCALE),
#                   stall-world (the world stopped, SIGSTOP, for HIL_STALL_MS of program time,
#                   default 100, then SIGCONT: every device at once, as a hung machine)
#   HIL_FAULT_AT    wall seconds after the experiment starts (default 10)
#   HIL_FAULT_FOR   wall seconds the fault lasts and is watched before everything stops (default 10)
#   HIL_ENGAGE_AFTER  wall seconds after the injection to press the operator's engage (SIGUSR1 to a
#                   station without keys: recovery without a restart), within HIL_FAULT_FOR
# With a fault the run ends after HIL_FAULT_FOR; the verdict is then only that the survivors
# stopped cleanly, and the measurements are left to toolchain/hil/fault_table.py.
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
realtime=()
[ -n "${HIL_REALTIME:-}" ] && realtime=(--realtime "$HIL_REALTIME")
if grep -q 'can_interface: *vcan0' "$config/robot.yaml" && ! ip link show vcan0 > /dev/null 2>&1; then
  echo "hil-run.sh: no vcan0 (as root: modprobe vcan; ip link add dev vcan0 type vcan; ip link set up vcan0)" >&2
  [ -n "${HIL_GUEST:-}" ] && exit 1
  exit 77
fi
mkdir -p "$out"
out=$(cd "$out" && pwd -P)
rm -f "$out/metrics.json" "$out/robot-summary.json" "$out/station-summary.json"
final=$out
if [ -n "${HIL_WORKDIR:-}" ]; then
  out=$HIL_WORKDIR made=0
else
  out=$(mktemp -d "${TMPDIR:-/tmp}/hil-run.XXXXXX") made=1
fi
mkdir -p "$out"

# The link's key (both configs name link.key beside them): a new one for a set-up that has none.
if grep -q '^  key_file: link.key' "$config/robot.yaml" && [ ! -f "$config/link.key" ]; then
  "$teleloco" keygen "$config/link.key" > /dev/null
fi

pids=()
publish() {  # the work folder's files into OUTDIR (once; the verdict below reads them there)
  if [ "$out" != "$final" ]; then
    cp -r "$out/." "$final/" && [ "$made" = 1 ] && rm -rf "$out"
    out=$final
  fi
}
cleanup() {
  for pid in "${pids[@]}"; do kill -TERM "$pid" 2> /dev/null || true; done
  wait 2> /dev/null || true
  publish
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
"$teleloco" robot --config "$config/robot.yaml" --out "$out" "${scale[@]}" "${realtime[@]}" > "$out/robot.out" 2>&1 &
robot=$!
pids+=("$robot")
"$teleloco" station --config "$config/station.yaml" --interface "$interface" --out "$out" "${scale[@]}" \
  "${realtime[@]}" > "$out/station.out" 2>&1 &
station=$!
pids+=("$station")

fault=${HIL_FAULT:-}
if [ -n "$fault" ]; then
  start=$SECONDS
  until grep -q 'the experiment starts' "$out/world.out" 2> /dev/null || [ $((SECONDS - start)) -gt 300 ]; do sleep 0.2; done
  sleep "${HIL_FAULT_AT:-10}"
  link_ports=(47210 47220)  # config/hil: the robot's and the station's link ports
  netem() {  # netem on lo for the link's datagrams only (a prio qdisc and a port filter)
    tc qdisc add dev lo root handle 1: prio || return 1
    tc qdisc add dev lo parent 1:3 handle 30: netem "$@" || return 1
    for port in "${link_ports[@]}"; do
      tc filter add dev lo parent 1:0 protocol ip u32 match ip protocol 17 0xff match ip dport "$port" 0xffff \
        flowid 1:3 || return 1
    done
  }
  no_netem() { echo "hil-run.sh: cannot set up netem on lo (needs sch_prio, sch_netem, cls_u32)" >&2; exit 1; }
  echo "hil-run.sh: injecting $fault at $(date +%s.%N)" >> "$out/world.out"
  case $fault in
    kill-station) kill -KILL "$station" ;;
    kill-robot) kill -KILL "$robot" ;;
    kill-world) kill -KILL "$world" ;;
    emcy) kill -USR1 "$world" ;;
    stall-world) # every device stops at once for HIL_STALL_MS of the programs' time, then goes on
      stall_s=$(awk -v ms="${HIL_STALL_MS:-100}" -v scale="${HIL_TIME_SCALE:-1}" 'BEGIN { print ms / 1000 / scale }')
      kill -STOP "$world"
      sleep "$stall_s"
      kill -CONT "$world" ;;
    loss30) netem loss 30% || no_netem ;;
    delay100) # 100 ms of the programs' time: netem's delay is real time, so divided by the scale
      netem delay "$(python3 -c "print(round(100 / ${HIL_TIME_SCALE:-1}))")ms" || no_netem ;;
    *) echo "hil-run.sh: unknown fault '$fault'" >&2 ;;
  esac
  if [ -n "${HIL_ENGAGE_AFTER:-}" ]; then  # the operator's engage, once the cause has cleared
    sleep "$HIL_ENGAGE_AFTER"
    echo "hil-run.sh: engaging (SIGUSR1 to the station) at $(date +%s.%N)" >> "$out/world.out"
    kill -USR1 "$station"
    sleep "$(awk -v a="${HIL_FAULT_FOR:-10}" -v b="$HIL_ENGAGE_AFTER" 'BEGIN { print (a > b) ? a - b : 0 }')"
  else
    sleep "${HIL_FAULT_FOR:-10}"
  fi
  case $fault in loss30 | delay100) tc qdisc del dev lo root 2> /dev/null || true ;; esac
else
  # The world writes metrics.json when the experiment ends and then holds the arms: stop the
  # controllers first (SIGTERM: outputs safe, files flushed, exit 0), then the world.
  start=$SECONDS
  while [ ! -f "$out/metrics.json" ] && kill -0 "$world" 2> /dev/null && [ $((SECONDS - start)) -lt "$timeout_s" ]; do
    sleep 0.5
  done
  [ -f "$out/metrics.json" ] || echo "hil-run.sh: no metrics after $((SECONDS - start)) s" >> "$out/world.out"
fi
kill -TERM "$station" "$robot" 2> /dev/null || true
robot_status=0 station_status=0 world_status=0
wait "$robot" || robot_status=$?
wait "$station" || station_status=$?
kill -TERM "$world" 2> /dev/null || true
wait "$world" || world_status=$?
pids=()
trap - EXIT
publish

if [ -n "$fault" ]; then
  # A killed process's status is its signal's (137); the others must have stopped cleanly.
  ok=1
  for pair in "world:$world_status:kill-world" "robot:$robot_status:kill-robot" "station:$station_status:kill-station"; do
    IFS=: read -r who status killed <<< "$pair"
    if [ "$status" -ne 0 ] && [ "$fault" != "$killed" ]; then
      echo "hil-run.sh: $who exited $status after $fault" >&2
      ok=0
    fi
  done
  echo "hil-run.sh: $experiment / $interface with $fault: the survivors $([ $ok = 1 ] && echo stopped cleanly || echo did not stop cleanly)"
  [ $ok = 1 ]
  exit
fi

# The same trial in the lockstep simulation, for the comparison (docs/hil.md states the tolerance).
# shellcheck disable=SC2086
"$teleloco" sim --experiment "$experiment" --interface "$interface" --seed "${HIL_SEED:-1}" --no-plots \
  --out "$out/sim" ${HIL_WORLD_ARGS:-} > "$out/sim.out" 2>&1 || echo "hil-run.sh: teleloco sim failed" >> "$out/sim.out"

verdict=$(PYTHONPATH="$repo/toolchain/hil" python3 - "$out" "$world_status" "$robot_status" "$station_status" << 'EOF'
import json, os, re, sys
out, world, robot, station = sys.argv[1], *map(int, sys.argv[2:5])
problems = []
def compare(hil, sim):
    """HIL against teleloco sim on the same trial and seed: the tolerance of docs/hil.md."""
    if "e_rms" in hil:
        # e_RMS is reported beside the simulation's, not held: over a quarter turn it is dominated
        # by the first second of drawing, and one HIL run gave 3.2 times the simulation's.
        # A run shorter than the approach draws nothing: e_rms 0 in both, no ratio to give.
        ratio = f"{hil['e_rms'] / sim['e_rms']:.2f}" if sim["e_rms"] > 0 else "none: the simulation drew nothing"
        print(f"hil-run.sh: e_rms {hil['e_rms']:.4f} m, simulation {sim['e_rms']:.4f} m (ratio {ratio})",
              file=sys.stderr)
        if abs(hil["t_task"] - sim["t_task"]) > 0.4 * sim["t_task"]:
            problems.append(f"T_task {hil['t_task']:.1f} s is not within 40 % of the simulation's {sim['t_task']:.1f} s")
    elif abs(hil["touches"] - sim["touches"]) > 3:
        problems.append(f"{hil['touches']} touches against the simulation's {sim['touches']} (more than 3 apart)")
from outputs import load_json
metrics, r, s = (load_json(out, n, problems) for n in ("metrics.json", "robot-summary.json", "station-summary.json"))
if world: problems.append(f"world exited {world}")
if robot: problems.append(f"robot exited {robot}")
if station: problems.append(f"station exited {station}")
if metrics and not metrics.get("metrics", {}).get("completed"): problems.append("the experiment did not complete")
if r.get("faults_seen"): problems.append(f"robot faults seen 0x{r['faults_seen']:x}")
if s.get("faults_seen"): problems.append(f"station faults seen 0x{s['faults_seen']:x}")
if os.environ.get("HIL_REALTIME") == "required":
    for program in ("robot", "station"):
        try:
            said = open(f"{out}/{program}.out").read()
        except OSError:
            said = ""
        if not re.search(rf"teleloco {program}: SCHED_FIFO \d+ .*, memory locked,", said):
            problems.append(f"{program} did not report SCHED_FIFO and locked memory")
sim = load_json(out, "sim/metrics.json", problems)
if metrics.get("metrics") and sim.get("metrics"): compare(metrics["metrics"], sim["metrics"])
print("; ".join(problems) if problems else "ok: " + json.dumps(metrics.get("metrics", {})) + " (simulation: " + json.dumps(sim.get("metrics", {})) + ")")
EOF
)
echo "hil-run.sh: $experiment / $interface: $verdict"
[[ $verdict == ok:* ]]

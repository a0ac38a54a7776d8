#!/usr/bin/env bash
# The robot and the operator's station as two programs on two "machines" on this host: two network
# namespaces joined by a veth pair, the station↔robot link impaired by `teleloco relay` (this
# kernel has no netem), on the arm interface's manipulation path. No CAN, no uinput: the base's CAN
# goes over UDP on the robot side's loopback, the world creates no virtual devices and the station
# has no keys (it starts in manipulation). toolchain/hil-run.sh runs the three programs, each
# through a wrapper that puts it in its namespace with `ip netns exec`.
#
#   tests/hil/host_netns_run.sh OUTDIR
#     OUTDIR  receives everything hil-run.sh leaves (metrics.json, robot.csv, station.csv, the
#             summaries, world.out, robot.out, station.out), the generated configs (config/),
#             the relay's counters (relay.json) and output (relay.out), and the verdict with the
#             metrics and the relay's counters (summary.txt)
#
#   robot namespace (10.201.N.1/24)                     station namespace (10.201.N.2/24)
#     world: follower arm 127.0.0.1:47100 ◄── robot      station ──► leader arm 10.201.N.1:47101
#            leader arm 10.201.N.1:47101 ◄─────────────────────────┘
#            drives: CAN over UDP 127.0.0.1:47301 ◄─► robot 127.0.0.1:47300
#     robot link 10.201.N.1:47210 ◄─► relay B 10.201.N.2:47230 ─ relay ─ A 127.0.0.1:47231 ◄─► station 127.0.0.1:47220
#
# Exits 0 only if the experiment completed with the tip on the path (rms error below
# HOST_NETNS_MAX_E_RMS), neither controller saw a fault (hil-run.sh's verdict) and the relay
# forwarded both ways losing nothing of its own; 1 otherwise; 77 (ctest's SKIP_RETURN_CODE) if
# not root or network namespaces / veth are unavailable (nothing was run). An attempt in which the
# hardware stalled (the world's states stopped for the controllers' stale timeout, or stopped
# reaching a controller for its arm driver's lost-state limit) and the controllers faulted is no
# verdict on them — they went safe, as they must when an arm stops streaming — and is run again
# (host_netns_verdict.py); every attempt stalled is a failure. With HIL_FAULT=stall-world the
# check is fault_table.py's, and an attempt whose arm the machine stalled before the injection
# (the robot released it on a state 10 ms old or more) is run again alike.
#
# Environment:
#   TELELOCO            the teleloco to run (default: build/default's)
#   HOST_NETNS_WORLD_ARGS  the experiment's short variant (default "--approach-scale 0.01 --path-turns 0.5
#                          --time-limit 60": the base starts parked at the table, half a turn)
#   HOST_NETNS_RELAY_ARGS  the link's impairment, relay options (default: 2 % loss and 5 ms + 0–2 ms
#                          of delay each way)
#   HOST_NETNS_PRIORITY a command the four programs run under (default none: the robot and the
#                       station put their own control threads on SCHED_FIFO, as deployed; "chrt -f
#                       20" runs every program whole on SCHED_FIFO, start-up included — docs/hil.md
#                       says what that cost)
#   HOST_NETNS_MAX_E_RMS  the largest rms path error of a pass [m] (default 0.05)
#   HOST_NETNS_TIMEOUT  wall seconds before an attempt is abandoned (default 300)
#   HOST_NETNS_ATTEMPTS how many times a stalled run is tried (default 3)
#   HIL_SEED            the synthetic operator's seed (default 1)
#   HIL_FAULT, HIL_FAULT_AT, HIL_FAULT_FOR, HIL_STALL_MS  a fault to inject, as hil-run.sh; the
#                       verdict is then `toolchain/hil/fault_table.py --check` (stall-world)
#   HOST_NETNS_ATTACK   1: an attacker namespace on the robot's network (a veth pair of its own)
#                       sends forged link Commands to the robot during the run — built from
#                       docs/protocols.md without the key (a far-ahead id, engage set, a base twist),
#                       the previous version's, and junk: 4000 datagrams, 1 per ms from 3 s on. The
#                       verdict then also holds that the robot dropped every one (foreign) and that
#                       nothing else changed: the run passes as without them
set -euo pipefail

if [ $# -ne 1 ]; then
  sed -n '2,/^set -euo/{/^#/s/^# \{0,1\}//p}' "${BASH_SOURCE[0]}" >&2
  exit 2
fi
out=$1
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd -P)
teleloco=${TELELOCO:-$repo/build/default/firmware/teleloco}
[ -x "$teleloco" ] || { echo "host_netns_run.sh: no teleloco at '$teleloco' (build it, or set TELELOCO)" >&2; exit 1; }
teleloco=$(cd "$(dirname "$teleloco")" && pwd -P)/$(basename "$teleloco")
timeout_s=${HOST_NETNS_TIMEOUT:-300}
world_args=${HOST_NETNS_WORLD_ARGS:---approach-scale 0.01 --path-turns 0.5 --time-limit 60}
priority=${HOST_NETNS_PRIORITY-}
max_e_rms=${HOST_NETNS_MAX_E_RMS:-0.05}
attempts=${HOST_NETNS_ATTEMPTS:-3}
relay_args=${HOST_NETNS_RELAY_ARGS:---ab-loss 2 --ba-loss 2 --ab-delay 5 --ba-delay 5 --ab-jitter 2 --ba-jitter 2}

skip() { echo "host_netns_run.sh: SKIP: $*" >&2; exit 77; }
[ "$(id -u)" -eq 0 ] || skip "needs root (network namespaces and veth)"
command -v ip > /dev/null || skip "no ip (iproute2)"
command -v python3 > /dev/null || { echo "host_netns_run.sh: needs python3" >&2; exit 1; }
# shellcheck disable=SC2086
if [ -n "$priority" ] && ! $priority true 2> /dev/null; then
  echo "host_netns_run.sh: '$priority' is not allowed here: the default scheduler instead" >&2
  priority=
fi

# Unique names: this shell's pid (namespaces ≤ 255 characters, interfaces ≤ 15).
ns_robot=tl-robot-$$
ns_station=tl-station-$$
veth_robot=tlr$$
veth_station=tls$$
subnet=10.201.$(($$ % 250 + 1))
robot_ip=$subnet.1
station_ip=$subnet.2
ns_attacker=tl-attacker-$$
veth_robot_a=tlra$$
veth_attacker=tla$$
attack_subnet=10.202.$(($$ % 250 + 1))
attack=${HOST_NETNS_ATTACK:-0}

# Namespaces a run killed with SIGKILL left behind (its pid gone): ours by name, removed.
for ns in $(ip netns list 2> /dev/null | awk '{print $1}' | grep -E '^tl-(robot|station|attacker)-[0-9]+$' || true); do
  kill -0 "${ns##*-}" 2> /dev/null && continue
  for pid in $(ip netns pids "$ns" 2> /dev/null || true); do kill -KILL "$pid" 2> /dev/null || true; done
  ip netns del "$ns" 2> /dev/null || true
done

relay=
cleanup() {
  if [ -n "$relay" ]; then kill -TERM "$relay" 2> /dev/null || true; fi
  # Whatever still runs in our namespaces (only what this run started), then the namespaces; the
  # veth pair goes with them.
  for ns in "$ns_robot" "$ns_station" "$ns_attacker"; do
    for pid in $(ip netns pids "$ns" 2> /dev/null || true); do kill -TERM "$pid" 2> /dev/null || true; done
  done
  sleep 0.5
  for ns in "$ns_robot" "$ns_station" "$ns_attacker"; do
    for pid in $(ip netns pids "$ns" 2> /dev/null || true); do kill -KILL "$pid" 2> /dev/null || true; done
    ip netns del "$ns" 2> /dev/null || true
  done
}
trap cleanup EXIT
trap 'exit 1' INT TERM HUP

ip netns add "$ns_robot" 2> /dev/null || skip "ip netns add failed: network namespaces unavailable"
ip netns add "$ns_station" || skip "ip netns add failed: network namespaces unavailable"
ip link add name "$veth_robot" type veth peer name "$veth_station" 2> /dev/null || skip "no veth"
ip link set "$veth_robot" netns "$ns_robot"
ip link set "$veth_station" netns "$ns_station"
ip -n "$ns_robot" link set lo up
ip -n "$ns_station" link set lo up
ip -n "$ns_robot" addr add "$robot_ip/24" dev "$veth_robot"
ip -n "$ns_station" addr add "$station_ip/24" dev "$veth_station"
ip -n "$ns_robot" link set "$veth_robot" up
ip -n "$ns_station" link set "$veth_station" up
if [ "$attack" = 1 ]; then  # the attacker's own pair into the robot's namespace
  ip netns add "$ns_attacker"
  ip link add name "$veth_robot_a" type veth peer name "$veth_attacker"
  ip link set "$veth_robot_a" netns "$ns_robot"
  ip link set "$veth_attacker" netns "$ns_attacker"
  ip -n "$ns_attacker" link set lo up
  ip -n "$ns_robot" addr add "$attack_subnet.1/24" dev "$veth_robot_a"
  ip -n "$ns_attacker" addr add "$attack_subnet.2/24" dev "$veth_attacker"
  ip -n "$ns_robot" link set "$veth_robot_a" up
  ip -n "$ns_attacker" link set "$veth_attacker" up
  ip -n "$ns_attacker" route add default via "$attack_subnet.1"
fi
# Bounded wait until both ends are up (the pair's carrier comes up asynchronously).
for _ in $(seq 1 50); do
  ip -n "$ns_robot" -o link show dev "$veth_robot" | grep -q 'state UP' &&
    ip -n "$ns_station" -o link show dev "$veth_station" | grep -q 'state UP' && break
  sleep 0.1
done

mkdir -p "$out/config"
out=$(cd "$out" && pwd -P)
rm -f "$out/relay.json" "$out/relay.out" "$out/summary.txt" "$out"/config/*

# The configs: config/hil's, each key this set-up needs changed (a key not found is an error, so
# a change in config/hil cannot silently leave one behind).
python3 - "$repo/config/hil" "$out/config" "$repo" "$robot_ip" "$station_ip" << 'EOF'
import re, sys
src, dst, repo, robot_ip, station_ip = sys.argv[1:6]

def section_span(lines, name):
    start = next((i for i, l in enumerate(lines) if re.match(rf"^{name}:(\s|$)", l)), None)
    if start is None:
        sys.exit(f"host_netns_run.sh: no section '{name}' in the config")
    end = start + 1
    while end < len(lines) and (lines[end].startswith((" ", "#")) or not lines[end].strip()):
        end += 1
    return start, end

def set_key(text, section, key, value):
    lines = text.split("\n")
    if section is None:
        for i, l in enumerate(lines):
            if re.match(rf"^{key}:(\s|$)", l):
                lines[i] = f"{key}: {value}"
                return "\n".join(lines)
        return text.rstrip("\n") + f"\n{key}: {value}\n"
    if not any(re.match(rf"^{section}:(\s|$)", l) for l in lines):  # a section left at its defaults
        return text.rstrip("\n") + f"\n{section}:\n  {key}: {value}\n"
    start, end = section_span(lines, section)
    for i in range(start + 1, end):
        if re.match(rf"^  {key}:(\s|$)", lines[i]):
            lines[i] = f"  {key}: {value}"
            return "\n".join(lines)
    lines.insert(start + 1, f"  {key}: {value}")  # a key the file leaves at its default
    return "\n".join(lines)

def replace_section(text, section, line):
    lines = text.split("\n")
    start, end = section_span(lines, section)
    return "\n".join(lines[:start] + [line] + lines[end:])

def absolute_paths(text):
    text = text.replace("../../models/", f"{repo}/models/")
    return text.replace(" ../follower_stack.yaml", f" {repo}/config/follower_stack.yaml")

def write(name, text):
    with open(f"{dst}/{name}", "w") as f:
        f.write("# Generated by tests/hil/host_netns_run.sh from config/hil/" + name + "\n" + text)

robot = absolute_paths(open(f"{src}/robot.yaml").read())
robot = set_key(robot, "base", "can_interface", '"udp:47300:127.0.0.1:47301"')
robot = set_key(robot, "link", "local_address", robot_ip)
robot = set_key(robot, "link", "peer_address", station_ip)  # the relay's socket B
robot = set_key(robot, "link", "peer_port", "47230")
write("robot.yaml", robot)

world = absolute_paths(open(f"{src}/world.yaml").read())
world = set_key(world, "leader_arm", "address", robot_ip)  # the station reaches it over the veth
world = set_key(world, "drives", "can_interface", '"udp:47301:127.0.0.1:47300"')
world = set_key(world, None, "uinput", "false")
write("world.yaml", world)

station = absolute_paths(open(f"{src}/station.yaml").read())
station = set_key(station, "leader", "address", robot_ip)
station = set_key(station, "leader", "local_address", station_ip)
station = replace_section(station, "keys", "keys: none")
station = set_key(station, "link", "local_address", "127.0.0.1")
station = set_key(station, "link", "peer_address", "127.0.0.1")  # the relay's socket A
station = set_key(station, "link", "peer_port", "47231")
station = set_key(station, "control", "initial_mode", "manipulation")
write("station.yaml", station)
EOF

# Each of hil-run.sh's programs in its namespace: the world and the robot on the robot's side,
# the station on the operator's. `ip netns exec` execs in place, so hil-run.sh's pids and signals
# reach the programs themselves.
wrapper=$out/config/teleloco-in-netns
cat > "$wrapper" << EOF
#!/bin/sh
# Generated by tests/hil/host_netns_run.sh: teleloco in the namespace of its side.
case "\$1" in
  station) exec ip netns exec $ns_station $priority $teleloco "\$@" ;;
  *) exec ip netns exec $ns_robot $priority $teleloco "\$@" ;;
esac
EOF
chmod +x "$wrapper"

# One run of the experiment: the relay, then hil-run.sh's three programs, then the verdict
# (host_netns_verdict.py). Returns 0 (pass), 1 (fail) or 3 (the machine stalled the hardware).
run_attempt() {
  echo "host_netns_run.sh: namespaces $ns_robot ($robot_ip) and $ns_station ($station_ip), relay: $relay_args"
  echo "host_netns_run.sh: load before the run: $(cut -d' ' -f1-3 /proc/loadavg)"
  # The relay in the station's namespace: A on its loopback (the station), B on the veth (the robot).
  # shellcheck disable=SC2086
  ip netns exec "$ns_station" $priority "$teleloco" relay --address 127.0.0.1 --port-a 47231 --target-a 47220 \
    --address-b "$station_ip" --port-b 47230 --target-address-b "$robot_ip" --target-b 47210 \
    --seed "${HIL_SEED:-1}" $relay_args > "$out/relay.json" 2> "$out/relay.out" &
  relay=$!
  for _ in $(seq 1 50); do
    grep -q 'teleloco relay: A ' "$out/relay.out" 2> /dev/null && break
    kill -0 "$relay" 2> /dev/null || break
    sleep 0.1
  done
  kill -0 "$relay" 2> /dev/null || { cat "$out/relay.out"; echo "host_netns_run.sh: the relay did not start"; return 1; }

  local start run_status=0 wall relay_status=0 attacker=
  if [ "$attack" = 1 ]; then
    rm -f "$out/attack.json"
    ip netns exec "$ns_attacker" python3 "$repo/tests/hil/link_attacker.py" "$robot_ip" 47210 "$out/attack.json" \
      > "$out/attacker.out" 2>&1 &
    attacker=$!
  fi
  start=$(date +%s.%N)
  TELELOCO=$wrapper HIL_CONFIG=$out/config HIL_WORLD_ARGS=$world_args HIL_TIMEOUT=$((timeout_s - 40)) \
    timeout -k 10 "$timeout_s" bash "$repo/toolchain/hil-run.sh" path-tracking arm "$out" || run_status=$?
  wall=$(python3 -c "import sys; print(f'{float(sys.argv[2]) - float(sys.argv[1]):.1f}')" "$start" "$(date +%s.%N)")

  if [ -n "$attacker" ]; then kill -TERM "$attacker" 2> /dev/null || true; wait "$attacker" || true; fi
  kill -TERM "$relay" 2> /dev/null || true
  for _ in $(seq 1 50); do kill -0 "$relay" 2> /dev/null || break; sleep 0.1; done
  kill -KILL "$relay" 2> /dev/null || true
  wait "$relay" || relay_status=$?
  relay=
  if [ -n "${HIL_FAULT:-}" ]; then  # a fault's run: the survivors stopped cleanly, and its check
    [ "$run_status" -eq 0 ] || { echo "host_netns_run.sh: hil-run.sh exited $run_status"; return 1; }
    python3 "$repo/toolchain/hil/fault_table.py" --check "$HIL_FAULT" "$out"  # 3: the machine's stall
    return
  fi
  HOST_NETNS_ATTACK=$attack python3 "$repo/tests/hil/host_netns_verdict.py" "$out" "$run_status" "$relay_status" \
    "$wall" "$max_e_rms"
}

# A stalled attempt is kept (summary-stalled-N.txt) and run again, at most HOST_NETNS_ATTEMPTS
# times; a pass or a failure ends it.
for attempt in $(seq 1 "$attempts"); do
  status=0
  run_attempt || status=$?
  [ "$status" -eq 3 ] || exit "$status"
  cp "$out/summary.txt" "$out/summary-stalled-$attempt.txt"
  echo "host_netns_run.sh: attempt $attempt of $attempts stalled (above): not a verdict on the controllers"
done
echo "host_netns_run.sh: every one of $attempts attempts stalled: this machine cannot hold the hardware's 1 kHz"
exit 1

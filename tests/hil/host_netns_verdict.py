"""The verdict on one attempt of tests/hil/host_netns_run.sh, from what its programs left in OUTDIR.

host_netns_verdict.py OUTDIR HIL_RUN_STATUS RELAY_STATUS WALL_S MAX_E_RMS
Prints the figures and the problems (also to OUTDIR/summary.txt); exits 0 (pass), 1 (fail) or 3:
the controllers faulted while the hardware stalled — the world's longest gap between two rounds of
arm states reached their stale timeout, an arm's states stopped reaching its controller for the
driver's lost-state limit, or an arm's commands stopped for its reflex while its controller's loop
was held by the machine for 10 ms or more — so the run says nothing about the controllers (they
went safe, as they must).
"""
import json, sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "toolchain" / "hil"))
from outputs import load_json  # noqa: E402

out, run_status, relay_status, wall = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
max_e_rms = float(sys.argv[5])
problems = []
metrics, robot, station, relay = (load_json(out, n, problems) for n in ("metrics.json", "robot-summary.json",
                                                                         "station-summary.json", "relay.json"))
if run_status == 124: problems.append("hil-run.sh timed out")
elif run_status: problems.append(f"hil-run.sh exited {run_status}")
if relay_status: problems.append(f"the relay exited {relay_status}")
m = metrics.get("metrics", {})
if metrics and not m.get("completed"): problems.append("the experiment did not complete")
# Completed is not enough: the tip must have drawn the circle (the lockstep simulation of this
# trial: e_rms ≈ 0.9 cm).
if m.get("completed") and not m.get("e_rms", 1.0) < max_e_rms:
    problems.append(f"the path's rms error {m.get('e_rms')} m is above {max_e_rms} m")
if metrics.get("connect_timed_out"): problems.append("the controllers did not connect")
if robot.get("faults_seen"): problems.append(f"robot faults seen 0x{robot['faults_seen']:x}")
if station.get("faults_seen"): problems.append(f"station faults seen 0x{station['faults_seen']:x}")
# The attacker (HOST_NETNS_ATTACK=1): every forged datagram dropped by the robot, none taken.
import os  # noqa: E402
if os.environ.get("HOST_NETNS_ATTACK") == "1":
    attack = load_json(out, "attack.json", problems)
    dropped = robot.get("link_dropped", {})
    if attack and attack.get("total", 0) < 3000:
        problems.append(f"the attacker sent only {attack.get('total')} datagrams")
    if attack and dropped.get("foreign", 0) < attack.get("total", 0):
        problems.append(f"the robot dropped {dropped.get('foreign', 0)} datagrams as foreign, "
                        f"the attacker sent {attack.get('total')}")
for d in ("a_to_b", "b_to_a"):
    c = relay.get(d, {})
    if relay and not c.get("forwarded"): problems.append(f"the relay forwarded nothing {d}")
    if c.get("overflow") or c.get("send_failed"): problems.append(f"the relay lost datagrams of its own {d}: {c}")

def unpaced(summary):  # ticks that ran on the clock, not on a fresh arm state (late ones before)
    return summary.get("unpaced_ticks", summary.get("late_ticks"))
lines = [f"metrics: {json.dumps(m)}",
         f"experiment {metrics.get('sim_seconds')} s; world ticks {metrics.get('ticks')}, late "
         f"{metrics.get('late_ticks')}; robot ticks {robot.get('ticks')}, unpaced {unpaced(robot)}, link round "
         f"trip {robot.get('link_round_trip_s')} s; station ticks {station.get('ticks')}, unpaced {unpaced(station)}"]
for arm in ("follower_arm", "leader_arm"):
    a = metrics.get(arm, {})
    if a.get("torque_cycles"):
        lines.append(f"world's {arm.replace('_', ' ')}: {a['torque_cycles']} cycles in torque control, "
                     f"{a['missed_commands']} without a fresh command "
                     f"({100.0 * (1 - a['missed_commands'] / a['torque_cycles']):.1f} % fresh), "
                     f"{a['reflexes']} reflexes")
for d, name in (("a_to_b", "station→robot (A→B)"), ("b_to_a", "robot→station (B→A)")):
    c = relay.get(d, {})
    lost = c.get("dropped_random", 0) + c.get("dropped_burst", 0)
    share = 100.0 * lost / c["received"] if c.get("received") else 0.0
    lines.append(f"relay {name}: received {c.get('received')}, forwarded {c.get('forwarded')}, lost {lost} "
                 f"({share:.2f} %), reordered {c.get('reordered')}, duplicated {c.get('duplicated')}")
lines.append(f"relay stalls {relay.get('stalls')}; wall {wall} s")
if robot.get("link_dropped"):
    lines.append("robot link drops: " + ", ".join(f"{k} {v}" for k, v in robot["link_dropped"].items() if v)
                 + f"; bindings {robot.get('link_bindings')}")
# The hardware's part: the world's longest gap between two rounds of arm states (its clock), and
# whether an arm's states stopped reaching its controller for the client's lost-state limit (the
# driver's link-lost fault; a controller that is late itself never trips it: it drains what
# waited on its wake).
gap = metrics.get("longest_gap_s", 0.0)
stale = min(s.get("stale_timeout_s", float("inf")) for s in (robot, station))
links_lost = robot.get("arm_link_lost", 0) + station.get("leader_link_lost", 0)
faulted = robot.get("faults_seen") or station.get("faults_seen")
# An arm's reflex (its commands stopped arriving for its lost-command limit) is the machine's when
# that arm's controller saw its own loop held for 10 ms or more (its tick's work is ~20 µs).
def held(summary):
    timing = summary.get("timing", {})
    return max(timing.get("wake_latency", {}).get("max_us", 0), timing.get("execution", {}).get("max_us", 0)) >= 1e4
reflexes_held = sum(metrics.get(arm, {}).get("reflexes", 0)
                    for arm, summary in (("follower_arm", robot), ("leader_arm", station)) if held(summary))
stalled = bool(problems) and bool(faulted) and (gap >= stale or links_lost > 0 or reflexes_held > 0)
lines.append(f"the world's longest gap between arm states {gap * 1e3:.1f} ms, its longest round of work "
             f"{metrics.get('longest_round_s', 0.0) * 1e3:.1f} ms (the controllers' stale timeout "
             f"{stale * 1e3:.0f} ms); the longest without a state at the robot "
             f"{robot.get('arm_longest_gap_s', 0.0) * 1e3:.1f} ms, at the station "
             f"{station.get('leader_longest_gap_s', 0.0) * 1e3:.1f} ms; arm links lost {links_lost}; reflexes "
             f"of an arm whose controller was held {reflexes_held}")
lines.append(("stalled: " if stalled else "") + ("; ".join(problems) if problems else "ok"))
text = "".join(f"host_netns_run.sh: {l}\n" for l in lines)
print(text, end="")
open(f"{out}/summary.txt", "w").write(text)
sys.exit(3 if stalled else 1 if problems else 0)

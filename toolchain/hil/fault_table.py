#!/usr/bin/env python3
"""The fault table of the README from toolchain/hil-faults.sh's runs.

Each program judges time on its own clock (docs/protocols.md §4), so each delay is measured on
the clock of the side that reacts, from the last thing it received from the side that failed:
the robot's telemetry carries the age of its newest command and of its newest arm state, the
station's log the age of its newest status, the world's metrics the times of the arms' last
commands, their reflexes and the drives' reactions. Usage: fault_table.py DIR (DIR/<fault>/...);
fault_table.py --check FAULT DIR judges one run (stall-world only) and writes DIR/summary.txt: exit 0,
1 on a problem, or 3 when the machine stalled the world before the injection (the run says nothing).
"""
import csv
import json
import os
import re
import sys
from pathlib import Path

LOST, HOLDING = 2, 1
FOLLOWER_RELEASED = 1 << 8  # RobotSystem's kFaultFollowerReleased
HOLD_WATCH_S = 2.0          # how long the released arm's tip is watched [s]
HOLD_WITHIN_M = 0.005       # how far a held tip may move meanwhile [m]
RELEASE_WITHIN_S = 0.05     # the release after the world goes on: its first state answered
MACHINE_STALL_S = 0.01      # a state this old at the robot means the machine held the world
RECOVER_WITHIN_S = 1.0      # from the engage reaching the robot to the robot live again
LIVE = 0


def rows(path):
    with open(path) as f:
        return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]


def ms(x):
    return "—" if x is None else f"{1e3 * x:.0f} ms"


def first(rs, cond):
    return next((r for r in rs if cond(r)), None)


def after_command_stopped(robot):
    """The robot's time of its last fresh command, seen from the rows where it has aged."""
    late = [r for r in robot if r["link_age"] > 0.05]
    return (late[0]["time"] - late[0]["link_age"]) if late else None


def kill_station(d):
    robot = rows(d / "robot.csv")
    t0 = after_command_stopped(robot)
    if t0 is None:
        return ["kill the station", "no gap seen", "", ""]
    after = [r for r in robot if r["time"] >= t0]
    hold = first(after, lambda r: r["holding"] == 1)
    lost = first(after, lambda r: r["link_state"] == LOST)
    moving = abs(after[0]["base_twist0"]) + abs(after[0]["base_twist1"]) + abs(after[0]["base_twist2"])
    stopped = first(after, lambda r: abs(r["base_twist0"]) + abs(r["base_twist1"]) + abs(r["base_twist2"]) < 1e-3)
    return ["kill the station (SIGKILL)",
            f"robot holds after {ms(hold and hold['time'] - t0)}, safe state (link lost, fault) after "
            f"{ms(lost and lost['time'] - t0)}",
            f"base at rest after {ms(stopped and stopped['time'] - t0)} (it was at {moving:.2f} m/s + rad/s)",
            "arm held under impedance (q_d frozen)" if hold else ""]


def kill_robot(d):
    station = rows(d / "station.csv")
    lost = first(station, lambda r: r["state"] == LOST and r["status_age"] > 0.1)
    world = json.load(open(d / "metrics.json"))["events"]
    t0 = world["last_follower_command"]
    reflex = world["follower_reflex"] - t0 if world["follower_reflex"] >= 0 else None
    released = world.get("follower_released", -1)
    released = released - t0 if released >= 0 else None
    stop = world["drive_heartbeat_timeout"] - t0 if world["drive_heartbeat_timeout"] >= 0 else None
    arm = (f"the arm's reflex after {ms(reflex)} without a command" if reflex is not None else
           f"the arm out of torque control (its own holding) after {ms(released)}: "
           "the dead controller's TCP connection closed before its 20 missed commands")
    return ["kill the robot (SIGKILL)",
            f"station: leader in gravity compensation after {ms(lost and lost['status_age'])} without a status",
            f"drives quick-stop themselves (heartbeat consumer) after {ms(stop)}",
            arm]


def kill_world(d):
    robot = rows(d / "robot.csv")
    fault = first(robot, lambda r: int(r["faults"]) & 1 and r["follower_state_age"] > 0.01)
    return ["kill the world (SIGKILL)",
            f"robot: safe state (follower state stale) after {ms(fault and fault['follower_state_age'])} "
            "without an arm state",
            "base: the drives' heartbeats and TPDOs stop: safe state with the arm's", ""]


def emcy(d):
    world = json.load(open(d / "metrics.json"))["events"]
    robot = rows(d / "robot.csv")
    seen = first(robot, lambda r: r["base_drive_error"] != 0)
    hold = first(robot, lambda r: seen and r["time"] >= seen["time"] and r["holding"] == 1)
    stop = world["wheels_stopped_after_emcy"] - world["emcy_raised"] if world["wheels_stopped_after_emcy"] >= 0 else None
    return ["drive EMCY 0x2310 (over-current)",
            f"the drive stops its wheel itself after {ms(stop)} (quick-stop ramp)",
            f"robot: safe state {ms(hold and seen and hold['time'] - seen['time'])} after the EMCY arrived "
            f"(code 0x{int(seen['base_drive_error']) if seen else 0:x} in the log)",
            ""]


def stall_world(d):
    """The world stopped (SIGSTOP) and went on: returns the row and what a check holds against."""
    metrics = json.load(open(d / "metrics.json"))
    gap, gap_end = metrics["longest_gap_s"], metrics["longest_gap_end_s"]
    released = metrics["events"]["follower_released"]
    after = released - gap_end if released >= 0 else None
    truth = rows(d / "world.csv")
    moved = None
    if released >= 0:
        start = first(truth, lambda r: r["time"] >= released)
        window = [r for r in truth if released <= r["time"] <= released + HOLD_WATCH_S]
        if start and window:
            moved = max(sum((r[f"truth_tip{i}"] - start[f"truth_tip{i}"]) ** 2 for i in range(3)) ** 0.5
                        for r in window)
    robot = json.load(open(d / "robot-summary.json"))
    row = [f"stall the world {ms(gap)} (SIGSTOP, SIGCONT)",
           f"robot: follower state lost; the arm released to its own holding {ms(after)} after the world went on",
           f"the tip moved {'—' if moved is None else f'{1e3 * moved:.1f} mm'} in the {HOLD_WATCH_S:g} s after",
           f"robot faults seen 0x{robot.get('faults_seen', 0):x}"]
    problems = []
    if after is None:
        problems.append("the follower arm was never released")
    elif after < -gap:
        # Released before the injection began: by an earlier loss of the arm's states, which the
        # run cannot tell from the injected one unless the robot saw the state that old itself.
        age = release_age(d)
        cause = "its newest state" + (f" {ms(age)} old" if age is not None else " of unknown age")
        problems.append(f"released {ms(-after - gap)} before the stall began, on {cause}")
        if age is not None and age >= MACHINE_STALL_S:
            return row, problems, True
    elif not 0 <= after <= RELEASE_WITHIN_S:
        problems.append(f"released {ms(after)} after the world went on, not within {ms(RELEASE_WITHIN_S)}")
    if moved is None or moved > HOLD_WITHIN_M:
        problems.append(f"the held tip moved more than {1e3 * HOLD_WITHIN_M:g} mm")
    if not robot.get("faults_seen", 0) & FOLLOWER_RELEASED:
        problems.append("the robot did not report the release")
    if os.environ.get("HIL_ENGAGE_AFTER"):  # recovery without a restart (issue 22 §4)
        cell, more = recovery(d)
        row[3] = cell + "; " + row[3]
        problems += more
    return row, problems, False


def recovery(d):
    """After the operator's engage (HIL_ENGAGE_AFTER): the robot's recovery and its return to live,
    on the robot's clock. Returns the row's cell and the problems."""
    text = (d / "robot.out").read_text()
    started = re.search(r"at ([0-9.]+) s recovering on the operator's engage", text)
    problems = []
    if not started:
        return "no recovery after the engage", ["the robot never recovered on the engage"]
    t = float(started.group(1))
    robot = rows(d / "robot.csv")
    back = first(robot, lambda r: r["time"] >= t and int(r["faults"]) == 0 and int(r["link_state"]) == LIVE)
    if "recovery refused" in text:
        problems.append("a device refused its recovery: " + text.split("recovery refused: ", 1)[1].split("\n")[0])
    if back is None:
        problems.append("the robot was never live again after its recovery")
    elif back["time"] - t > RECOVER_WITHIN_S:
        problems.append(f"live again {ms(back['time'] - t)} after the engage, not within {ms(RECOVER_WITHIN_S)}")
    cell = (f"after an engage: the arm re-taken, live again {ms(back and back['time'] - t)} after the engage "
            f"reached the robot") if back else "after an engage: never live again"
    return cell, problems


def release_age(d):
    """The age of the follower's newest state [s] on the robot's first released record, or None."""
    robot = rows(d / "robot.csv")
    r = first(robot, lambda r: int(r["faults"]) & FOLLOWER_RELEASED)
    return r["follower_state_age"] if r else None


def link_impairment(d, name):
    robot = rows(d / "robot.csv")
    scale = json.load(open(d / "metrics.json")).get("time_scale", 1.0)
    seconds = float(os.environ.get("HIL_FAULT_FOR", "10")) * scale
    name = name.replace("FOR", f"{seconds:g} s")
    worst = min(r["link_success_rate"] for r in robot[100:]) if len(robot) > 100 else None
    rtt = max(r["link_round_trip"] for r in robot)
    states = sorted({int(r["link_state"]) for r in robot[100:]})
    hold = sum(1 for r in robot[100:] if r["link_state"] == HOLDING)
    names = {0: "live", 1: "holding", 2: "lost", 3: "awaiting engage"}
    return [name,
            f"link states seen: {', '.join(names[s] for s in states)} ({hold} records holding)",
            f"lowest success rate {worst:.2f}" if worst is not None else "",
            f"largest round trip {ms(rtt)}"]


def check(fault, d):
    """--check FAULT DIR: the row of one run and its verdict (exit 1 on a problem)."""
    checks = {"stall-world": stall_world}
    if fault not in checks:
        sys.exit(f"fault_table.py: no check for '{fault}' (there is one for: {', '.join(checks)})")
    stalled = False
    try:
        row, problems, stalled = checks[fault](Path(d))
    except (OSError, KeyError, ValueError, TypeError) as e:
        row, problems = [fault, f"not measured: {e}"], ["not measured"]
    text = "fault_table.py: " + " | ".join(row) + "\n" + "fault_table.py: " + \
        ("stalled: " if stalled else "") + ("; ".join(problems) if problems else "ok") + "\n"
    print(text, end="")
    open(Path(d) / "summary.txt", "w").write(text)
    sys.exit(3 if stalled else 1 if problems else 0)


def main():
    if len(sys.argv) == 4 and sys.argv[1] == "--check":
        check(sys.argv[2], sys.argv[3])
    root = Path(sys.argv[1])
    table = []
    for fault, fn in [("kill-station", kill_station), ("kill-robot", kill_robot), ("kill-world", kill_world),
                      ("emcy", emcy), ("loss30", lambda d: link_impairment(d, "30 % loss on the link for FOR")),
                      ("delay100", lambda d: link_impairment(d, "100 ms more each way on the link for FOR")),
                      ("stall-world", lambda d: stall_world(d)[0])]:
        d = root / fault
        if not d.exists():
            continue
        try:
            table.append(fn(d))
        except (OSError, KeyError, ValueError, TypeError) as e:
            table.append([fault, f"not measured: {e}", "", ""])
    print("| fault | reaction | | |")
    print("| --- | --- | --- | --- |")
    for row in table:
        print("| " + " | ".join(row) + " |")


if __name__ == "__main__":
    main()

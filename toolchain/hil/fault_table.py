#!/usr/bin/env python3
"""The fault table of the README from toolchain/hil-faults.sh's runs.

Each program judges time on its own clock (docs/protocols.md §4), so each delay is measured on
the clock of the side that reacts, from the last thing it received from the side that failed:
the robot's telemetry carries the age of its newest command and of its newest arm state, the
station's log the age of its newest status, the world's metrics the times of the arms' last
commands, their reflexes and the drives' reactions. Usage: fault_table.py DIR (DIR/<fault>/...).
"""
import csv
import json
import os
import sys
from pathlib import Path

LOST, HOLDING = 2, 1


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
           f"the arm out of torque control (its own gravity holding and damping) after {ms(released)}: "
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


def main():
    root = Path(sys.argv[1])
    table = []
    for fault, fn in [("kill-station", kill_station), ("kill-robot", kill_robot), ("kill-world", kill_world),
                      ("emcy", emcy), ("loss30", lambda d: link_impairment(d, "30 % loss on the link for FOR")),
                      ("delay100", lambda d: link_impairment(d, "100 ms more each way on the link for FOR"))]:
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

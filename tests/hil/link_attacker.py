#!/usr/bin/env python3
"""A third party on the robot's network (tests/hil/host_netns_run.sh, HOST_NETNS_ATTACK=1): sends
the robot's link port what someone with docs/protocols.md and no key can make — a version 2
Command in a made-up session, a far-ahead id, engage set, the base driven at 0.3 m/s, with a
made-up tag; the previous version's Command (no tag, its CRC good); and junk — 4000 datagrams,
one per millisecond from 3 s on, then writes what it sent to a JSON file. Bounded in count and
time; it talks only to the address it is given (the test's own namespace).

link_attacker.py ROBOT_ADDRESS PORT OUT_JSON
"""
import json
import os
import socket
import struct
import sys
import time
import zlib

address, port, out = sys.argv[1], int(sys.argv[2]), sys.argv[3]
COUNT, START_S, PERIOD_S = 4000, 3.0, 0.001


def frame(kind, version, body, size):
    """The framing of §1.1: magic, version, kind, length, the body, CRC-32 (all little-endian)."""
    head = struct.pack("<HBBH", 0x4C54, version, kind, size)
    data = head + body
    return data + struct.pack("<I", zlib.crc32(data) & 0xFFFFFFFF)


def command_v2(i):
    """A Command of §4.2 (219 bytes) with everything right but the key."""
    stamps = struct.pack("<QQQqQqq", 0x0BAD_5E55_1011, 0, (1 << 40) + i, 0, 0, 0, 0)
    payload = struct.pack("<BBBBI", 0, 0, 1, 1, 7)  # locomotion, engage set, epoch 7
    payload += struct.pack("<3d", 0.0, 0.0, 0.0) + struct.pack("<4d", 1.0, 0.0, 0.0, 0.0)
    payload += struct.pack("<6d", *([0.0] * 6)) + struct.pack("<3d", 0.3, 0.0, 0.2) + bytes([0])
    tag = os.urandom(16)
    return frame(0x20, 2, stamps + payload + tag, 219)


def command_v1(i):
    """The previous version's Command (187 bytes, no session, no tag)."""
    stamps = struct.pack("<QqQqq", (1 << 40) + i, 0, 0, 0, 0)
    payload = struct.pack("<BBBBI", 0, 0, 1, 1, 7) + struct.pack("<3d4d6d3d", *([0.0] * 3), 1.0, 0.0, 0.0, 0.0,
                                                                   *([0.0] * 6), 0.3, 0.0, 0.2) + bytes([0])
    return frame(0x20, 1, stamps + payload, 187)


sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
sent = {"v2_no_key": 0, "v1": 0, "junk": 0, "errors": 0}
time.sleep(START_S)
start = time.monotonic()
for i in range(COUNT):
    kind = ("v2_no_key", "v1", "junk")[i % 3]
    data = command_v2(i) if kind == "v2_no_key" else command_v1(i) if kind == "v1" else os.urandom(219)
    try:
        sock.sendto(data, (address, port))
        sent[kind] += 1
    except OSError:
        sent["errors"] += 1
    next_at = start + (i + 1) * PERIOD_S
    time.sleep(max(0.0, next_at - time.monotonic()))
sent["total"] = sent["v2_no_key"] + sent["v1"] + sent["junk"]
json.dump(sent, open(out, "w"))
print(f"link_attacker.py: sent {sent}")

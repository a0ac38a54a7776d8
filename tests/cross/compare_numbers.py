"""Compares two JSON outputs (one document, or one per line) number by number: each relative
difference |host - arm| / max(1, |host|) within TOLERANCE. Keys named timing, wall_seconds and
real_time_factor are left out (they measure the machine). --print lists every number side by side.
Usage: compare_numbers.py NAME TOLERANCE HOST_FILE ARM_FILE [--print]"""
import json
import sys

IGNORED = ("timing", "wall_seconds", "real_time_factor")


def documents(path):
    text = open(path).read()
    try:
        return [json.loads(text)]
    except json.JSONDecodeError:
        return [json.loads(line) for line in text.splitlines() if line.strip()]


def numbers(node, path=""):
    if isinstance(node, dict):
        for key, value in node.items():
            if key not in IGNORED:
                yield from numbers(value, f"{path}.{key}")
    elif isinstance(node, list):
        for i, value in enumerate(node):
            yield from numbers(value, f"{path}[{i}]")
    elif isinstance(node, bool) or node is None:
        yield path, node
    elif isinstance(node, (int, float)):
        yield path, float(node)
    else:
        yield path, node  # strings (a status) must be equal


def main():
    name, tolerance, host_file, arm_file = sys.argv[1], float(sys.argv[2]), sys.argv[3], sys.argv[4]
    show = "--print" in sys.argv[5:]
    host, arm = {}, {}
    for i, doc in enumerate(documents(host_file)):
        host.update({f"[{i}]{k}": v for k, v in numbers(doc)})
    for i, doc in enumerate(documents(arm_file)):
        arm.update({f"[{i}]{k}": v for k, v in numbers(doc)})
    if set(host) != set(arm):
        print(f"compare_numbers: {name}: the two outputs have different fields: "
              f"{sorted(set(host) ^ set(arm))[:5]}")
        return 1
    worst, where, failed = 0.0, "none", 0
    for key in sorted(host):
        h, a = host[key], arm[key]
        if isinstance(h, float) and isinstance(a, float):
            d = abs(h - a) / max(1.0, abs(h))
            if show:
                print(f"  {name}{key}: host {h:.12g}  aarch64 {a:.12g}  ({d:.2g})")
            if d > worst:
                worst, where = d, key
            failed += d > tolerance
        elif h != a:
            print(f"compare_numbers: {name}{key}: host {h!r}, aarch64 {a!r}")
            failed += 1
    print(f"compare_numbers: {name}: {len(host)} values, largest relative difference {worst:.3g} "
          f"({where}), tolerance {tolerance:g}: {'ok' if failed == 0 else f'{failed} outside'}")
    return 0 if failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main())

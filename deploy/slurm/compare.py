#!/usr/bin/env python3
"""Compares two certificates (JSON) field by field: exit 0 when equal, 1 when not.

    compare.py single.json merged.json

Every field is compared, at every depth, floats exactly. WALL_TIME_FIELDS names the
fields left out because they hold wall-clock times; a certificate has none today (it
records only simulated times, which are deterministic per (seed, sample)), so nothing is
left out. Any key whose name suggests a clock or a host is reported, so that a field
added later is noticed rather than silently compared or skipped.
"""
import json
import re
import sys

WALL_TIME_FIELDS: set = set()
SUSPECT = re.compile(r"wall|elapsed|timestamp|date|clock|host|created", re.I)


def keys(v, path=""):
    if isinstance(v, dict):
        for k, x in v.items():
            yield f"{path}.{k}" if path else k, k
            yield from keys(x, f"{path}.{k}" if path else k)
    elif isinstance(v, list):
        for i, x in enumerate(v):
            yield from keys(x, f"{path}[{i}]")


def strip(v):
    if isinstance(v, dict):
        return {k: strip(x) for k, x in v.items() if k not in WALL_TIME_FIELDS}
    if isinstance(v, list):
        return [strip(x) for x in v]
    return v


def diff(a, b, path, out):
    if len(out) >= 10:
        return
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            p = f"{path}.{k}" if path else k
            if k not in a or k not in b:
                out.append(f"{p}: only in {'the first' if k in a else 'the second'}")
            else:
                diff(a[k], b[k], p, out)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out.append(f"{path}: {len(a)} vs {len(b)} entries")
        for i, (x, y) in enumerate(zip(a, b)):
            diff(x, y, f"{path}[{i}]", out)
    elif type(a) is not type(b) or a != b:
        out.append(f"{path}: {json.dumps(a)[:80]} vs {json.dumps(b)[:80]}")


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    with open(sys.argv[1]) as f:
        a = json.load(f)
    with open(sys.argv[2]) as f:
        b = json.load(f)
    suspects = sorted({k for _, k in keys(a)} | {k for _, k in keys(b)})
    suspects = [k for k in suspects if SUSPECT.search(k) and k not in WALL_TIME_FIELDS]
    print(f"fields excluded as wall times: {', '.join(sorted(WALL_TIME_FIELDS)) or 'none (the certificates have none)'}")
    if suspects:
        print(f"note: fields that look like clocks or hosts, compared as they are: {', '.join(suspects)}")
    out = []
    diff(strip(a), strip(b), "", out)
    n = sum(1 for _ in keys(a))
    if out:
        print(f"certificates differ ({len(out)}{'+' if len(out) >= 10 else ''} fields):")
        for line in out:
            print(f"  {line}")
        sys.exit(1)
    print(f"certificates equal: all {n} fields, {len(a.get('runs', []))} runs; verdict ok = {json.dumps(a.get('ok'))}")


if __name__ == "__main__":
    main()

"""Normalises a JSON document for the before/after comparison (tests/compare/outputs.sh):
drops wall-clock fields, replaces the checkout's absolute path ($1) by <ROOT>."""
import json
import sys

WALL = {"wall_time", "wall_time_s", "wall_seconds", "seconds", "elapsed", "elapsed_s"}


def clean(v, root):
    if isinstance(v, dict):
        return {k: clean(x, root) for k, x in v.items() if k not in WALL}
    if isinstance(v, list):
        return [clean(x, root) for x in v]
    if isinstance(v, str):
        return v.replace(root, "<ROOT>")
    return v


text = sys.stdin.read()
try:
    doc = json.loads(text)
except json.JSONDecodeError:
    sys.stdout.write(text.replace(sys.argv[1], "<ROOT>"))
    sys.exit(0)
json.dump(clean(doc, sys.argv[1]), sys.stdout, indent=1, sort_keys=True)
sys.stdout.write("\n")

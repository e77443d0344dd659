"""Normalises a JSON document for the before/after comparison (tests/compare/outputs.sh):
drops wall-clock fields, replaces the checkout's absolute path ($1) by <ROOT> and the
output folder ($2) by <OUT>."""
import json
import sys

WALL = {"wall_time", "wall_time_s", "wall_seconds", "seconds", "elapsed", "elapsed_s"}


def clean(v, root):
    if isinstance(v, dict):
        d = {k: clean(x, root) for k, x in v.items() if k not in WALL}
        # A gain file written into the output folder during the run (by `synthesize`)
        # records that folder in its header, so its hash differs between runs.
        if str(d.get("gains_file", "")).startswith("<OUT>") and "gains_sha256" in d:
            d["gains_sha256"] = "<hash of a file written in OUT>"
        return d
    if isinstance(v, list):
        return [clean(x, root) for x in v]
    if isinstance(v, str):
        return v.replace(OUT, "<OUT>").replace(root, "<ROOT>")
    return v


OUT = sys.argv[2] if len(sys.argv) > 2 else "\0"
text = sys.stdin.read()
try:
    doc = json.loads(text)
except json.JSONDecodeError:
    sys.stdout.write(text.replace(OUT, "<OUT>").replace(sys.argv[1], "<ROOT>"))
    sys.exit(0)
json.dump(clean(doc, sys.argv[1]), sys.stdout, indent=1, sort_keys=True)
sys.stdout.write("\n")

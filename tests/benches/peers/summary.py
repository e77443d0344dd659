"""Prints the peers bench's criterion estimates as a Markdown table of ns per call.

Usage: python summary.py TARGET/criterion [SINCE]

SINCE (seconds since the epoch) skips estimates older than it: those of a peer that an
earlier run timed and this one skipped.
"""

import glob
import json
import os
import sys

MODELS = ("iiwa_gravity", "floating_7dof", "paper_robot")
QUANTITIES = ("M", "bias", "M+bias")


def estimates(root: str, since: float) -> dict:
    found = {}
    for path in glob.glob(os.path.join(root, "*", "*", "new", "benchmark.json")):
        if os.path.getmtime(path) < since:
            continue
        with open(path, encoding="utf-8") as f:
            bench = json.load(f)
        model, _, quantity = bench["group_id"].partition("/")
        if model not in MODELS or quantity not in QUANTITIES:
            continue
        with open(os.path.join(os.path.dirname(path), "estimates.json"), encoding="utf-8") as f:
            est = json.load(f)
        lo = est["mean"]["confidence_interval"]["lower_bound"]
        hi = est["mean"]["confidence_interval"]["upper_bound"]
        found[(model, quantity, bench["function_id"])] = (est["median"]["point_estimate"], lo, hi)
    return found


def main() -> None:
    since = float(sys.argv[2]) if len(sys.argv) > 2 else 0.0
    found = estimates(sys.argv[1], since)
    print("| model | quantity | implementation | median ns | mean 95% CI ns |")
    print("|---|---|---|---|---|")
    order = {m: i for i, m in enumerate(MODELS)}
    qorder = {q: i for i, q in enumerate(QUANTITIES)}
    for (model, quantity, fid), (med, lo, hi) in sorted(
        found.items(), key=lambda kv: (order[kv[0][0]], qorder[kv[0][1]], kv[0][2])
    ):
        print(f"| {model} | {quantity} | {fid} | {med:.0f} | {lo:.0f}–{hi:.0f} |")


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Cost of `Model.mass_matrix` from Python, against Pinocchio's `crba`, on the KUKA iiwa.

The paper robot is a reduced planar free-floating model that Pinocchio cannot express
directly, so the comparison uses a fixed-base model both can: SPART's KUKA LBR iiwa
(tests/models/spart/kuka_iiwa.urdf) with gravity. Build `fxt` with it first (docs/python.md):

    mkdir -p /tmp/bench-models && cp model/paper_robot.* /tmp/bench-models/
    printf 'urdf = "%s/tests/models/spart/kuka_iiwa.urdf"\\nbase = "fixed"\\ngravity = [0.0, 0.0, -9.81]\\n' \\
        "$PWD" > /tmp/bench-models/kuka_iiwa.toml
    FXT_MODEL_DIR=/tmp/bench-models pip install ./python pin
    python python/bench/mass_matrix_vs_pinocchio.py

It first checks that both give the same H (coordinate order, conventions), then times, in
one process: one call (`timeit`, best of several repeats, per call), and a batch of 10 000
states (FXT: one call on a (10000, 7) array; Pinocchio, which has no batched CRBA in
Python: a loop of `crba` calls). Pinocchio's `crba` fills the upper triangle of
`data.M` in place and returns it; FXT returns a new full symmetric array per call.
"""
import pathlib
import platform
import sys
import timeit

import numpy as np
import pinocchio as pin

import fxt

ROOT = pathlib.Path(__file__).resolve().parents[2]
URDF = ROOT / "tests" / "models" / "spart" / "kuka_iiwa.urdf"
BATCH = 10_000


def best(stmt, number, repeat=7):
    """Seconds per execution of `stmt`: the best of `repeat` timings of `number` runs."""
    return min(timeit.repeat(stmt, number=number, repeat=repeat)) / number


def main():
    if "kuka_iiwa" not in fxt.models():
        sys.exit("fxt was built without kuka_iiwa: see this script's docstring (FXT_MODEL_DIR)")
    m = fxt.Model("kuka_iiwa")
    model = pin.buildModelFromUrdf(str(URDF))
    model.gravity.linear = np.array([0.0, 0.0, -9.81])
    data = model.createData()

    # Same coordinates in the same order (Pinocchio's joint 0 is the universe).
    names = [model.names[i] for i in range(1, model.njoints)]
    assert names == m.coordinates, (names, m.coordinates)
    assert model.nq == model.nv == m.dof

    rng = np.random.default_rng(2024)
    q = rng.uniform(-3, 3, (BATCH, m.dof))
    worst = 0.0
    for k in range(100):
        hp = pin.crba(model, data, q[k]).copy()
        hp = np.triu(hp) + np.triu(hp, 1).T
        hf = m.mass_matrix(q[k])
        worst = max(worst, np.max(np.abs(hf - hp)) / np.max(np.abs(hp)))
        # and the bias terms, which fix the remaining conventions (gravity sign, C q̇)
        qd = rng.uniform(-1, 1, m.dof)
        bias = m.coriolis_matrix(q[k], qd) @ qd + m.gravity_torque(q[k])
        bp = pin.rnea(model, data, q[k], qd, np.zeros(m.dof))
        worst = max(worst, np.max(np.abs(bias - bp)) / np.max(np.abs(bp)))
    print(f"agreement over 100 random states: max relative difference {worst:.1e} (H and C q̇ + g)")
    assert worst < 1e-10

    q1 = q[0].copy()
    one_fxt = best(lambda: m.mass_matrix(q1), number=20_000)
    one_pin = best(lambda: pin.crba(model, data, q1), number=20_000)
    batch_fxt = best(lambda: m.mass_matrix(q), number=20)
    batch_fxt_loop = best(lambda: [m.mass_matrix(x) for x in q], number=2, repeat=5)
    batch_pin = best(lambda: [pin.crba(model, data, x) for x in q], number=2, repeat=5)

    p = fxt.Model("paper_robot")
    qp = rng.uniform(-3, 3, (BATCH, p.dof))
    qp1 = qp[0].copy()
    one_paper = best(lambda: p.mass_matrix(qp1), number=20_000)
    batch_paper = best(lambda: p.mass_matrix(qp), number=20)

    us = 1e6
    print()
    print(f"Python {platform.python_version()}, NumPy {np.__version__}, Pinocchio {pin.__version__}, fxt {fxt.__version__}")
    print()
    print("| model | call | FXT `Model.mass_matrix` | Pinocchio `crba` |")
    print("|---|---|---|---|")
    print(f"| kuka_iiwa (7 DOF) | one state | {one_fxt * us:.2f} µs | {one_pin * us:.2f} µs |")
    print(
        f"| kuka_iiwa (7 DOF) | {BATCH} states | {batch_fxt * 1e3:.2f} ms in one call ({batch_fxt / BATCH * 1e9:.0f} ns/state); "
        f"{batch_fxt_loop * 1e3:.1f} ms as a loop of single calls | {batch_pin * 1e3:.1f} ms as a loop ({batch_pin / BATCH * 1e6:.2f} µs/state) |"
    )
    print(f"| paper_robot (3 DOF) | one state | {one_paper * us:.2f} µs | — |")
    print(f"| paper_robot (3 DOF) | {BATCH} states | {batch_paper * 1e3:.2f} ms in one call ({batch_paper / BATCH * 1e9:.0f} ns/state) | — |")


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Optional cross-check of FXT's generated dynamics against Pinocchio (pip install pin).

For the KUKA iiwa (fixed base) it compares H (CRBA) and the bias C(q, q̇) q̇ + g (RNEA)
with `codegen eval` (which evaluates FXT's symbolic form); for the paper's robot it builds
the floating planar model in Pinocchio (root joint JointModelPlanar), forms the full
inertia and eliminates the base translation by the Schur complement, and compares it
with FXT's reduced H. For SPART's 7-DOF arm on a free-floating spatial base (root joint
JointModelFreeFlyer, attitude free) it eliminates all six base velocities from Pinocchio's
CRBA and RNEA, H* = H_jj − H_jb H_bb⁻¹ H_bj and b* = c_j − H_jb H_bb⁻¹ c_b, and compares them
with FXT's H and C q̇ (which FXT derives rooted at the arm's middle link). Exits non-zero
on a mismatch above 1e-9 relative.

Usage: python3 tests/pinocchio/cross_check.py <path to codegen binary>
(the SPART models are read from tests/models/spart/ of the repository)
"""
import json
import os
import subprocess
import sys
import tempfile

import numpy as np
import pinocchio as pin

codegen = os.path.abspath(sys.argv[1])
root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
spart = os.path.join(root, "tests", "models", "spart")
rng = np.random.default_rng(7)
worst = 0.0


def fxt_eval(manifest, q, qd):
    out = subprocess.run(
        [codegen, "eval", manifest, "--q", ",".join(repr(float(x)) for x in q), "--qd", ",".join(repr(float(x)) for x in qd), "--json"],
        check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


def rel(a, b):
    return np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300)


with tempfile.TemporaryDirectory() as tmp:
    # --- iiwa, fixed base, gravity ---------------------------------------------------
    urdf = os.path.join(spart, "kuka_iiwa.urdf")
    manifest = os.path.join(tmp, "iiwa.toml")
    with open(manifest, "w") as f:
        f.write(f'urdf = "{urdf}"\nbase = "fixed"\ngravity = [0.0, 0.0, -9.81]\n')
    model = pin.buildModelFromUrdf(urdf)
    model.gravity.linear = np.array([0.0, 0.0, -9.81])
    data = model.createData()
    for _ in range(10):
        q = rng.uniform(-3, 3, model.nq)
        qd = rng.uniform(-1, 1, model.nv)
        ours = fxt_eval(manifest, q, qd)
        H = np.array(ours["H"])
        C = np.array(ours["C"])
        g = np.array(ours["g"])
        Hp = pin.crba(model, data, q)
        Hp = np.triu(Hp) + np.triu(Hp, 1).T
        bias_p = pin.rnea(model, data, q, qd, np.zeros(model.nv))
        e1 = rel(H, Hp)
        e2 = rel(C @ qd + g, bias_p)
        worst = max(worst, e1, e2)
        print(f"iiwa: H rel err {e1:.2e}, C q̇ + g rel err {e2:.2e}")

    # --- paper robot, planar free-floating, translation eliminated ---------------------
    urdf = os.path.join(root, "model", "paper_robot.urdf")
    manifest = os.path.join(root, "model", "paper_robot.toml")
    model = pin.buildModelFromUrdf(urdf, pin.JointModelPlanar())
    data = model.createData()
    for _ in range(10):
        th = rng.uniform(-3, 3, 3)  # theta0, joint1, joint2
        qd = rng.uniform(-1, 1, 3)
        qp = np.concatenate([[0.3, -0.2, np.cos(th[0]), np.sin(th[0])], th[1:]])
        M = pin.crba(model, data, qp)
        M = np.triu(M) + np.triu(M, 1).T
        # velocity order: vx, vy, omega (base frame), joints
        x, r = [0, 1], [2, 3, 4]
        Hred = M[np.ix_(r, r)] - M[np.ix_(r, x)] @ np.linalg.solve(M[np.ix_(x, x)], M[np.ix_(x, r)])
        ours = np.array(fxt_eval(manifest, th, qd)["H"])
        e = rel(ours, Hred)
        worst = max(worst, e)
        print(f"paper robot: reduced H rel err {e:.2e}")

    # --- 7-DOF arm, spatial free-floating base, all six base velocities eliminated -----
    urdf = os.path.join(spart, "floating_7dof_manipulator.urdf")
    manifest = os.path.join(tmp, "floating_7dof.toml")
    with open(manifest, "w") as f:
        f.write(f'urdf = "{urdf}"\nbase = "free-floating"\nattitude = "free"\n')
    model = pin.buildModelFromUrdf(urdf, pin.JointModelFreeFlyer())
    model.gravity.linear = np.zeros(3)
    data = model.createData()
    assert model.nv == 13, model.nv
    names = [model.names[i] for i in range(2, model.njoints)]
    for _ in range(10):
        qj = rng.uniform(-3, 3, 7)
        qdj = rng.uniform(-1, 1, 7)
        ours = fxt_eval(manifest, qj, qdj)
        assert [c.split(":")[0] for c in ours["coordinates"]] == names, (ours["coordinates"], names)
        # Base pose is irrelevant to H* and C*; take a non-trivial one anyway.
        quat = np.array([0.1, -0.2, 0.3, 0.9])
        qp = np.zeros(model.nq)
        qp[:7] = np.concatenate([[0.4, -0.1, 0.2], quat / np.linalg.norm(quat)])
        for k in range(7):
            jm = model.joints[k + 2]
            if jm.nq == 2:  # continuous joint: (cos, sin)
                qp[jm.idx_q:jm.idx_q + 2] = [np.cos(qj[k]), np.sin(qj[k])]
            else:
                qp[jm.idx_q] = qj[k]
        M = pin.crba(model, data, qp)
        M = np.triu(M) + np.triu(M, 1).T
        b, j = list(range(6)), list(range(6, 13))
        X = np.linalg.solve(M[np.ix_(b, b)], M[np.ix_(b, j)])
        Hred = M[np.ix_(j, j)] - M[np.ix_(j, b)] @ X
        # Zero momentum: base velocities -X q̇; the bias at that state, reduced.
        v = np.concatenate([-X @ qdj, qdj])
        c = pin.rnea(model, data, qp, v, np.zeros(13))
        bred = c[j] - X.T @ c[b]
        e1 = rel(np.array(ours["H"]), Hred)
        e2 = rel(np.array(ours["C"]) @ qdj, bred)
        worst = max(worst, e1, e2)
        print(f"floating_7dof: H* rel err {e1:.2e}, C* q̇ rel err {e2:.2e}")

print(f"worst relative error {worst:.2e}")
sys.exit(0 if worst < 1e-9 else 1)

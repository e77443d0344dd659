"""Generates C for the iiwa's M(q) and bias C(q, q̇) q̇ + g(q) with adam's CasADi backend.

Usage: python gen_casadi.py IN.urdf OUT_DIR

adam (adam-robotics) builds the floating-base CRBA and RNEA as CasADi SX expressions. A
fixed base is the floating one held at the identity with zero twist: the joint block
M[6:, 6:] and the joint rows h[6:] of the bias are then the fixed-base M and C q̇ + g
(the base's rows hold the reaction). The base pose and twist enter as numeric
constants, so SX folds them before code generation. CasADi's CodeGenerator writes
OUT_DIR/casadi_iiwa.c and .h with three functions (iiwa_M, iiwa_bias, iiwa_M_bias) that
casadi_wrap.c wraps; run.sh compiles both with `cc -O3 -march=native`.
"""

import os
import sys

from importlib.metadata import version
import casadi as cs
import numpy as np
from adam.casadi import KinDynComputations

JOINTS = [f"lbr_iiwa_joint_{i}" for i in range(1, 8)]
# FXT's iiwa_gravity manifest (tests/build.rs): g = 9.81 m/s^2 along -z.
GRAVITY = np.array([0.0, 0.0, -9.81, 0.0, 0.0, 0.0])


def functions(urdf: str) -> list:
    kd = KinDynComputations(urdf, JOINTS, gravity=GRAVITY)
    n = len(JOINTS)
    q = cs.SX.sym("q", n)
    qd = cs.SX.sym("qd", n)
    base = cs.SX.eye(4)
    mass = kd.mass_matrix(base, q)[6:, 6:]
    bias = kd.bias_force(base, q, cs.SX.zeros(6), qd)[6:]
    opts = {"cse": True}
    return [
        cs.Function("iiwa_M", [q], [mass], ["q"], ["M"], opts),
        cs.Function("iiwa_bias", [q, qd], [bias], ["q", "qd"], ["bias"], opts),
        cs.Function("iiwa_M_bias", [q, qd], [mass, bias], ["q", "qd"], ["M", "bias"], opts),
    ]


def main() -> None:
    urdf, out = sys.argv[1], sys.argv[2]
    os.makedirs(out, exist_ok=True)
    gen = cs.CodeGenerator("casadi_iiwa.c", {"with_header": True})
    for f in functions(urdf):
        print(f"{f.name()}: {f.n_instructions()} instructions, {f.n_nodes()} nodes")
        gen.add(f)
    cwd = os.getcwd()
    os.chdir(out)
    try:
        gen.generate()
    finally:
        os.chdir(cwd)
    print(f"casadi {cs.__version__}, adam-robotics {version('adam-robotics')}: wrote {out}/casadi_iiwa.c")


if __name__ == "__main__":
    main()

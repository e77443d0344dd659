#!/usr/bin/env bash
# FXT against MuJoCo and CasADi-generated C, from a clone: makes a venv, installs the
# peers from PyPI, writes what they need, compiles it and runs the `peers` bench.
#
#   tests/benches/peers/run.sh [criterion args...]
#
# PEERS_DIR (default $CARGO_TARGET_DIR/peers, or target/peers) holds the venv, the peers'
# URDF, the generated C and the two shared objects. CC (default cc) compiles them with
# -O3 -march=native. PEERS_PIP_ARGS pins versions if wanted, e.g. "mujoco==4.2.0".
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../../.." && pwd)"
target="${CARGO_TARGET_DIR:-$root/target}"
out="${PEERS_DIR:-$target/peers}"
cc="${CC:-cc}"
urdf="$root/tests/models/spart/kuka_iiwa.urdf"
mkdir -p "$out"

if [ ! -x "$out/venv/bin/python" ]; then
  python3 -m venv "$out/venv"
fi
py="$out/venv/bin/python"
# shellcheck disable=SC2086
"$py" -m pip install -q ${PEERS_PIP_ARGS:-mujoco casadi adam-robotics liecasadi}
"$py" -m pip list 2>/dev/null | grep -iE '^(mujoco|casadi|adam-robotics|liecasadi) ' || true

# The copy of the URDF both peers read: no meshes, no damping, pi/2 as FXT reads it.
"$py" "$here/peer_urdf.py" "$urdf" "$out/iiwa_peers.urdf"

# MuJoCo: the wheel ships libmujoco.so.<version> and its headers.
mj="$("$py" -c 'import mujoco, os; print(os.path.dirname(mujoco.__file__))')"
lib="$(ls "$mj"/libmujoco.so.* | head -n 1)"
"$cc" -O3 -march=native -shared -fPIC "$here/mujoco_shim.c" -I"$mj/include" "$lib" \
  -Wl,-rpath,"$mj" -o "$out/libfxt_mujoco.so"

# CasADi: adam's SX functions, generated as C and compiled like the MuJoCo shim.
"$py" "$here/gen_casadi.py" "$out/iiwa_peers.urdf" "$out"
"$cc" -O3 -march=native -shared -fPIC "$here/casadi_wrap.c" -I"$out" \
  -o "$out/libfxt_casadi.so"
"$cc" --version | head -n 1

cd "$root"
start="$(date +%s)"
FXT_PEERS_DIR="$out" cargo bench -p fxt-tests --bench peers -- "$@"
"$py" "$here/summary.py" "$target/criterion" "$start"

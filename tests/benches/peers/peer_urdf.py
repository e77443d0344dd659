"""Writes the copy of a URDF that the peers (MuJoCo and adam) read for the peers bench.

Usage: python peer_urdf.py IN.urdf OUT.urdf

- Drops every <visual> and <collision> (MuJoCo's importer would need their mesh files; no
  dynamics uses them) and every <dynamics> (joint damping and friction), so the model is
  the bare rigid-body one that FXT generates; adds MuJoCo's <compiler> element
  (fusestatic off keeps every body as in the file).
- Snaps each rpy angle within 1e-9 rad of a multiple of pi/2 to that multiple written to
  full precision, as FXT's generator does by default (fxt_codegen::linalg::snap_angle):
  URDFs write pi/2 as 1.57079632679. Without it the peers model a robot turned by 5e-12
  rad and differ from FXT by about 1e-10 instead of rounding error.

The vendored model in tests/models/ is never modified.
"""

import math
import sys
import xml.etree.ElementTree as ET

TOLERANCE = 1e-9


def snap(angle: float) -> float:
    k = round(angle / (math.pi / 2))
    return k * (math.pi / 2) if abs(angle - k * (math.pi / 2)) <= TOLERANCE else angle


def convert(text: str) -> str:
    root = ET.fromstring(text)
    for parent in list(root.iter()):
        for child in list(parent):
            if child.tag in ("visual", "collision", "dynamics", "material", "transmission"):
                parent.remove(child)
    for origin in root.iter("origin"):
        rpy = origin.get("rpy")
        if rpy is not None:
            origin.set("rpy", " ".join(repr(snap(float(a))) for a in rpy.split()))
    mujoco = ET.SubElement(root, "mujoco")
    ET.SubElement(mujoco, "compiler", discardvisual="true", fusestatic="false")
    return ET.tostring(root, encoding="unicode")


def main() -> None:
    src, dst = sys.argv[1], sys.argv[2]
    with open(src, encoding="utf-8") as f:
        out = convert(f.read())
    with open(dst, "w", encoding="utf-8") as f:
        f.write(out)


if __name__ == "__main__":
    main()

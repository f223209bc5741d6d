"""Write panda_mjcf_perturbed.xml: the panda URDF compiled to MJCF by MuJoCo, then altered.

What a vendor's identified model differs by, for the MuJoCo plant's tests: every body's mass
and rotational inertia multiplied by its own factor in [0.8, 1.2] (seeded, so the file is
reproducible), and a rotor inertia (armature) of 0.1 kg m^2 on each arm joint. The finger
joints, their mimic equality and the URDF's damping stay as MuJoCo wrote them.

    python tests/data/make_panda_mjcf.py
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np

from supertwist import _urdf

OUT = Path(__file__).with_name("panda_mjcf_perturbed.xml")
SEED = 20
ARMATURE = 0.1  # [kg m^2], as an identified panda model has


def compiled_mjcf() -> str:
    """The panda URDF (visuals and collisions removed) as MuJoCo compiles and writes it."""
    root = ET.fromstring(_urdf.resolve_source("panda").xml)
    for link in root.findall("link"):
        for tag in ("visual", "collision"):
            for el in link.findall(tag):
                link.remove(el)
    spec = mujoco.MjSpec.from_string(ET.tostring(root, encoding="unicode"))
    spec.compile()
    return spec.to_xml()


def main() -> None:
    root = ET.fromstring(compiled_mjcf())
    rng = np.random.default_rng(SEED)
    for body in root.iter("body"):
        inertial = body.find("inertial")
        if inertial is None:
            continue
        fm, fi = rng.uniform(0.8, 1.2, size=2)
        inertial.set("mass", f"{float(inertial.get('mass', '0')) * fm:.9g}")
        diag = np.array([float(x) for x in inertial.get("diaginertia", "0 0 0").split()])
        inertial.set("diaginertia", " ".join(f"{x:.9g}" for x in diag * fi))
    for body in root.iter("body"):
        for joint in body.findall("joint"):
            if "finger" not in joint.get("name", ""):
                joint.set("armature", f"{ARMATURE:g}")
    header = ET.Comment(
        " The panda URDF compiled by MuJoCo; every body's mass and rotational inertia scaled by "
        f"a factor in [0.8, 1.2] (seed {SEED}), armature {ARMATURE:g} kg m^2 on the arm joints. "
        "Written by tests/data/make_panda_mjcf.py "
    )
    root.insert(0, header)
    ET.indent(root)
    OUT.write_text(ET.tostring(root, encoding="unicode") + "\n")
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()

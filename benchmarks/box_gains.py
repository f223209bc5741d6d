"""The panda's derived gains for a declared box, with and without a nominal rotor inertia.

Usage: ``.venv/bin/python benchmarks/box_gains.py`` (docs/gains.md, "Measured"). The box:
masses +-30 %, payload 0-2 kg, rotor inertia 0-0.1 kg m^2, viscous 0-0.3 N m s/rad, Coulomb
0-0.5 N m (v_smooth 0.05 rad/s), a 0.05 rad start offset, the 16-bit encoder and the docs'
sweep disturbances (docs/robustness.md). Prints one JSON line per design: the nominal
armature [kg m^2], b_min, C per joint [rad/s^3], L and the largest usable period [s].
"""

from __future__ import annotations

import json
import warnings

import supertwist as st

DIST = (
    'disturbances=[{type="sinusoid", amplitude=[1.74, 1.74, 1.74, 1.74, 0.24, 0.24, 0.24], '
    'frequency=[2.0, 2.3, 2.6, 2.9, 3.2, 3.5, 3.8]}, {type="urdf-friction", source="panda", '
    "v_smooth=0.05}]"
)
BOX = [
    "uncertainty.mass=0.3", "uncertainty.payload=[0.0, 2.0]", "uncertainty.armature=[0.0, 0.1]",
    "uncertainty.viscous=0.3", "uncertainty.coulomb=0.5", "uncertainty.v_smooth=0.05",
    "uncertainty.q0_offset=0.05", "sensor.resolution=9.587379924285257e-05", DIST,
]  # fmt: skip
AUTO = ['robot.armature="auto"']
NO_BLEND = ["blend_time=0"]
DESIGNS = {
    "no nominal armature": ["robot.armature=0", *NO_BLEND, "gains.sampling_tolerance=1.0"],
    "armature auto": [*AUTO, *NO_BLEND],
    "armature auto, blend 1 s (the default blend)": AUTO,
    "armature auto, friction_rate": [*AUTO, *NO_BLEND, "gains.friction_rate=true",
                                     "gains.sampling_tolerance=0.2"],
}  # fmt: skip


def main() -> None:
    """Print the gains of each design."""
    for label, extra in DESIGNS.items():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            sc = st.load_scenario("panda", [*BOX, *extra])
        d = sc.config["gains"]["derived"]
        print(json.dumps({
            "design": label, "armature": [round(x, 4) for x in sc.robot.armature],
            "b_min": round(d["input_gain_min"], 3), "C": [round(x) for x in d["C"]],
            "L": round(d["L"]), "largest_period": d["largest_period"],
        }))  # fmt: skip


if __name__ == "__main__":
    main()

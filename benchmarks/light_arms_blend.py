"""so100-enc16 and kinova-enc16 at the default margin with the start blend (docs/gains.md).

Usage: ``.venv/bin/python benchmarks/light_arms_blend.py SCENARIO T [--set KEY=VALUE ...]``.
Builds the scenario with ``gains.margin=1.5`` and ``blend_time=T`` (the controller's reference
blend; the bounds follow it from the start offset's corners) and simulates noise seeds 0, 1, 2.
``--set gains.blend_time=0`` after it keeps the blend but bounds along the trajectory only.
Prints the worst-joint rms [rad] and the control total variation [N m] of each seed, as JSON.
"""

from __future__ import annotations

import json
import sys
import warnings

import supertwist as st


def main(argv: list[str]) -> None:
    """Run the three seeds."""
    name, T = argv[0], float(argv[1])
    extra = [x for x in argv[2:] if x != "--set"]
    rms, tv = [], []
    for seed in (0, 1, 2):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            sc = st.load_scenario(
                name, ["gains.margin=1.5", f"blend_time={T}", f"sensor.seed={seed}", *extra]
            )
            try:
                r = st.simulate(sc)
            except st.SimulationError as exc:  # (a run that lost control may end early)
                r = exc.result  # type: ignore[attr-defined]
        m = st.compute_metrics(r)
        rms.append(float(max(m.rms_error)))
        tv.append(float(sum(m.control_tv)))
    print(json.dumps({"scenario": name, "blend_time": T, "extra": extra, "rms": rms, "tv": tv}))


if __name__ == "__main__":
    main(sys.argv[1:])

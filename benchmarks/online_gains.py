"""Gains for goals that arrive online: panda-enc16 with a new goal every 0.5 s.

The trajectory of tests/test_online.py (10 goals within +-0.3 rad of the scenario's posture,
limits 0.6 rad/s, 1.5 rad/s^2, 5 rad/s^3), tracked with gains of four origins: derived from
the envelope of the limits (C, L; beta from the limits' speed scale max a_max / v_max), the
sinusoid's own (panda-enc16's), "auto" from the known goals (the scenario derivation, beta
included), and "auto" from the envelope (beta included). Prints one row each.

    .venv/bin/python benchmarks/online_gains.py
"""

from __future__ import annotations

import copy

import numpy as np

import supertwist as st
from supertwist.control.gains.derivation import surface_beta
from supertwist.scenarios import build_scenario
from supertwist.sim.online import MotionLimits, OnlineWaypoints, envelope_trajectory

LIM = MotionLimits.of(0.6, 1.5, 5.0, 7)


def main() -> None:
    base = st.load_scenario("panda-enc16").config
    off = np.array(base["trajectory"]["offset"])
    rng = np.random.default_rng(1)
    goals, arrivals = off + rng.uniform(-0.3, 0.3, (10, 7)), 0.5 * np.arange(10)
    env = envelope_trajectory(LIM, off - 0.3, off + 0.3, goals=40)

    def derived(beta_auto: bool) -> dict:
        cfg = copy.deepcopy(base)
        cfg["trajectory"], cfg["duration"] = env.to_config(), 20.0
        cfg["observer"]["L"] = cfg["controller"]["C"] = "auto"
        if beta_auto:
            cfg["surface"]["beta"] = "auto"
        cfg["gains"].pop("derived", None)
        return build_scenario(cfg, "envelope").config

    env_cfg, env_auto = derived(False), derived(True)
    beta = surface_beta(
        lambda ts: (np.zeros((len(ts), 7)), np.tile(LIM.velocity, (len(ts), 1)),
                    np.tile(LIM.acceleration, (len(ts), 1))),
        1.0, 5, 3, e_ref=0.05,
    )  # fmt: skip
    rows = [
        ("C, L from the envelope; beta from a_max / v_max", env_cfg, beta),
        ("the sinusoid's (panda-enc16's own)", base, None),
        ('"auto" from the known goals (beta included)', None, None),
        ('"auto" from the envelope (beta included)', env_auto, None),
    ]
    print("| gains | L [rad/s^3] | max C [rad/s^3] | beta | worst-joint rms [rad] "
          "| max error [rad] | health at the end |")  # fmt: skip
    print("|---|---|---|---|---|---|---|")
    for label, src, b in rows:
        cfg = copy.deepcopy(base)
        cfg["trajectory"] = OnlineWaypoints(off, goals, arrivals, 0.6, 1.5, 5.0).to_config()
        if src is None:
            cfg["observer"]["L"] = cfg["controller"]["C"] = cfg["surface"]["beta"] = "auto"
        else:
            cfg["observer"]["L"], cfg["controller"]["C"] = (
                src["observer"]["L"],
                src["controller"]["C"],
            )
            cfg["surface"]["beta"] = src["surface"]["beta"] if b is None else b
        cfg["gains"].pop("derived", None)
        sc = build_scenario(cfg, "online")
        r = st.simulate(sc)
        m = st.compute_metrics(r)
        c = sc.config
        cmax = max(np.atleast_1d(c["controller"]["C"]))
        print(
            f"| {label} | {c['observer']['L']:.0f} | {cmax:.0f} "
            f"| {c['surface']['beta']:.3g} | {max(m.rms_error):.3g} | {max(m.max_error):.3g} "
            f"| {sc.controller.health.status} |"
        )


if __name__ == "__main__":
    main()

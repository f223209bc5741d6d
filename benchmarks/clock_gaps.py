"""The cost of one ``update`` after a gap, per gap length: the catch-up is bounded.

For each scenario, the controller is reset, updated at t0, then updated once after a gap of G
periods (or at an absolute time); the minimum over ``--repeats`` of that one call is printed,
in microseconds. Up to ``max_catch_up`` periods (and ``max_gap``) the gap is integrated period
by period; beyond, the gap policy restarts the observer and the call costs an ordinary update.

    python benchmarks/clock_gaps.py [paper panda ...] [--repeats 20]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import supertwist as st

GAPS = [1, 2, 10, 50, 100, 101, 1000, 10**6]


def worst_update(name: str, repeats: int) -> list[tuple[str, float]]:
    """(gap, min time of the update after it [us]) for scenario ``name``."""
    sc = st.load_scenario(name, ["duration=0.1"])
    ctrl = sc.make_controller()
    y = np.array(sc.q0, dtype=float)
    z = np.zeros_like(y)
    out = []
    for gap in [*GAPS, "epoch"]:
        best = float("inf")
        for _ in range(repeats):
            ctrl.reset(0.0, y)
            ctrl.update(0.0, y, y, z, z)
            t = time.time() if gap == "epoch" else float(gap) * ctrl.dt
            t0 = time.perf_counter()
            ctrl.update(t, y, y, z, z)
            best = min(best, time.perf_counter() - t0)
        out.append((str(gap), best * 1e6))
    return out


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("scenarios", nargs="*", default=["paper", "panda"])
    p.add_argument("--repeats", type=int, default=20)
    args = p.parse_args()
    for name in args.scenarios:
        rows = worst_update(name, args.repeats)
        sc = st.load_scenario(name, ["duration=0.1"])
        print(f"{name} ({sc.robot.dof} joints, dt {sc.control_period:g} s):")
        for gap, us in rows:
            print(f"  gap {gap:>8s} periods: {us:8.1f} us")


if __name__ == "__main__":
    main()

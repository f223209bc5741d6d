"""The "Metrics of the n-DOF runs" tables of docs/scenarios.md, measured.

.venv/bin/python benchmarks/scenario_tables.py [--write]

``--write`` puts them between the ``<!-- scenario-tables:start/end -->`` markers of the page.
"""

from __future__ import annotations

import argparse
import time
import warnings
from pathlib import Path

import numpy as np

import supertwist as st

ROWS = ("rms_error", "max_error", "rms_velocity_estimation_error", "convergence_time",
        "control_tv", "max_torque")  # fmt: skip
UNITS = {"rms_error": "rad", "max_error": "rad", "rms_velocity_estimation_error": "rad/s",
         "convergence_time": "s", "control_tv": "N m", "max_torque": "N m"}  # fmt: skip


def table(name: str) -> str:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sc = st.load_scenario(name)
    t0 = time.perf_counter()
    r = st.simulate(sc)
    wall = time.perf_counter() - t0
    m = st.compute_metrics(r).to_dict()
    d = sc.config["gains"]["derived"]
    C = ", ".join(f"{c:.4g}" for c in d["C"])
    out = [
        f"### {name}",
        "",
        f"`supertwist run {name} --out runs/{name}`: {sc.robot.dof} joints, control period "
        f"{sc.control_period:g} s, {r.meta['steps']} steps, simulation {wall:.2f} s wall.",
        "",
        f"Derived: L = {d['L']:.4g} rad/s^3, beta = {d['beta']:.4g}, b_min = "
        f"{d['input_gain_min']:.3g}, C = [{C}] rad/s^3.",
        "",
        "| metric | " + " | ".join(f"`{j}`" for j in sc.robot.joint_names) + " |",
        "|---|" + "---|" * sc.robot.dof,
    ]
    for key in ROWS:
        vals = ["-" if v is None else f"{v:.2e}" for v in m[key]]
        out.append(f"| {key} [{UNITS[key]}] | " + " | ".join(vals) + " |")
    ratio = np.abs(r.tau).max(axis=0) / sc.robot.effort_limits
    out.append("| max abs(tau) / effort limit | " + " | ".join(f"{x:.2f}" for x in ratio) + " |")
    return "\n".join(out) + "\n"


DOC = Path(__file__).resolve().parents[1] / "docs" / "scenarios.md"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--write", action="store_true", help="rewrite the tables in docs/scenarios.md")
    args = ap.parse_args()
    tables = []
    for name in ("panda", "ur5", "kinova", "z1"):
        tables.append(table(name))
        print(tables[-1], flush=True)
    if args.write:
        from report import write_marked  # benchmarks/ (the script's folder)

        start, end = "<!-- scenario-tables:start -->", "<!-- scenario-tables:end -->"
        if start not in DOC.read_text():
            raise SystemExit(f"{DOC}: no marker {start}: add the markers around the tables")
        write_marked(DOC, start, end, "\n".join([start, *tables, end]) + "\n")


if __name__ == "__main__":
    main()

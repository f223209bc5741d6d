"""The measured tables of docs/robot_stack.md that compare options on the built-in scenarios.

Each table is a set of ``supertwist run SCENARIO --set ...`` runs (the scenario's own defaults
plus the option's overrides), done in one process; ``--write`` puts each table between its
``<!-- name:start -->`` / ``<!-- name:end -->`` markers in docs/robot_stack.md.

    .venv/bin/python benchmarks/doc_tables.py [--write] [TABLE ...]

TABLE: observer-discretization, law-discretization, period, period-check, enc16, enc16-study
(default: all; period-check prints a line to copy by hand). Metrics are
those of ``supertwist run``: the worst joint's rms error over the metrics window (the second
half) and the control total variation summed over joints.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

import supertwist as st

sys.path.insert(0, str(Path(__file__).resolve().parent))
from report import simulated, write_marked  # noqa: E402  (benchmarks/: the script's folder)

DOC = Path(__file__).resolve().parents[1] / "docs" / "robot_stack.md"
Q16 = "9.5874e-05"  # [rad], 2 pi / 2^16


def run(name: str, sets: list[str]) -> dict[str, Any]:
    """One run of ``name`` with ``sets``: worst rms [rad], summed TV [N m], status, peak ratio."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sc = st.load_scenario(name, sets)
        r, diverged = simulated(sc)
        status = "diverged" if diverged else "ok"
    m = st.compute_metrics(r)
    peak = float((np.abs(r.tau).max(axis=0) / sc.robot.effort_limits).max())
    return {"rms": max(m.rms_error), "tv": float(sum(m.control_tv)), "status": status,
            "health": sc.controller.health.status, "peak": peak, "sc": sc}  # fmt: skip


def _cell(x: dict[str, Any], full: bool = True) -> str:
    unit = " rad" if full else ""
    bad = "" if x["status"] == "ok" else f" ({x['status']})"
    if full:
        return f"{x['rms']:.1e}{unit}{bad}, TV {x['tv']:.0f}"
    return f"{x['rms']:.1e}{bad}, {x['tv']:.0f}"


def observer_discretization() -> list[str]:
    rows = {
        "paper (10 kHz, ideal sensor)": ("paper", []),
        "panda (1 kHz, ideal)": ("panda", []),
        "panda, 16-bit quantisation": ("panda", [f"sensor.resolution={Q16}"]),
        "panda, 16-bit + 3e-5 rad noise": (
            "panda",
            [f"sensor.resolution={Q16}", "sensor.noise_std=3e-5"],
        ),
    }
    out = ["| scenario | explicit | implicit |", "|---|---|---|"]
    for label, (name, sets) in rows.items():
        a = run(name, sets)
        b = run(name, [*sets, "observer.discretization='implicit'"])
        out.append(f"| {label} | {_cell(a)} | {_cell(b)} |")
    return out


#: the law/observer options' columns (label -> overrides)
LAW_COLUMNS = {
    "law implicit": ["controller.discretization='implicit'"],
    "observer implicit": ["observer.discretization='implicit'"],
    "both implicit": ["controller.discretization='implicit'", "observer.discretization='implicit'"],
    "filtering, nf = 1": ["observer.type='filtering'", "observer.L='auto'"],
    "filtering, nf = 2": ["observer.type='filtering'", "observer.L='auto'", "observer.filtering=2"],
}


def law_discretization() -> list[str]:
    rows = {
        "`paper` (10 kHz, ideal)": ("paper", []),
        "`panda` (1 kHz, ideal)": ("panda", []),
        "`panda-enc16` (16-bit encoder + noise)": ("panda-enc16", []),
        "`panda`, `sensor.noise_std=1e-4`": ("panda", ["sensor.noise_std=1e-4"]),
    }
    head = "| scenario | default (the scenario's own) | " + " | ".join(LAW_COLUMNS) + " |"
    out = [head, "|---" * (len(LAW_COLUMNS) + 2) + "|"]
    for label, (name, sets) in rows.items():
        cells = [_cell(run(name, sets), full=False)]
        for over in LAW_COLUMNS.values():
            if name == "paper" and "observer.L='auto'" in over:
                over = [o for o in over if o != "observer.L='auto'"] + ["observer.L=10"]
            cells.append(_cell(run(name, [*sets, *over]), full=False))
        out.append(f"| {label} | " + " | ".join(cells) + " |")
    return out


def period() -> list[str]:
    ideal = ["sensor.noise_std=0.0", "sensor.resolution=0.0"]
    both = ["controller.discretization='implicit'", "observer.discretization='implicit'"]
    out = [
        "| period | worst-joint rms | estimate | both implicit | health |",
        "|---|---|---|---|---|",
    ]
    for dt in ("1e-4", "2e-4", "5e-4", "1e-3"):
        x = run("panda-enc16", [*ideal, f"control_period={dt}"])
        y = run("panda-enc16", [*ideal, f"control_period={dt}", *both])
        est = max(x["sc"].config["gains"]["derived"]["sampling_error"])
        bad = "" if x["status"] == "ok" else f" ({x['status']})"
        out.append(f"| {dt} s | {x['rms']:.1e} rad{bad} | {est:.1e} rad | {y['rms']:.1e} rad | "
                   f"{x['health']} |")  # fmt: skip
    return out


def period_check() -> list[str]:
    """so100-enc16 with 2 % of its effort limits as the disturbance, no blend, forced."""
    eff = st.load_robot("so100").effort_limits
    dist = {"type": "sinusoid", "amplitude": (0.02 * eff).tolist(),
            "frequency": [2.0, 2.3, 2.6, 2.9, 3.2], "phase": [0.0] * 5}  # fmt: skip
    over: dict[str, Any] = {"disturbances": [dist], "blend_time": 0.0}
    try:
        st.load_scenario("so100-enc16", over)
        refused = "accepted"
    except st.ConfigError:
        refused = "refused"
    over["gains"] = {"sampling_tolerance": 10.0}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sc = st.load_scenario("so100-enc16", over)
        r, _ = simulated(sc)
    est = max(sc.config["gains"]["derived"]["sampling_error"])
    rms = max(st.compute_metrics(r).rms_error)
    return [
        f"so100-enc16, 2 % effort disturbance, no blend: {refused} at the default tolerance; "
        f"forced: estimate {est:.2g} rad, worst-joint rms {rms:.2g} rad (hand-copied)"
    ]


ENC16 = ("panda-enc16", "ur5-enc16", "ur3-enc16", "ur10-enc16", "kinova-enc16", "z1-enc16",
         "xarm7-enc16", "so100-enc16")  # fmt: skip


def enc16() -> list[str]:
    out = [
        "| scenario | margin | blend [s] | p/q | observer | worst-joint rms | sampling estimate "
        "| peak torque / limit | health |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for name in ENC16:
        x = run(name, [])
        c = x["sc"].config
        pq = f"{c['surface']['p']}/{c['surface']['q']}"
        est = max(c["gains"]["derived"]["sampling_error"])
        bad = "" if x["status"] == "ok" else f" ({x['status']})"
        out.append(f"| `{name}` | {c['gains']['margin']:g} | {c['blend_time']:g} | {pq} | "
                   f"{c['observer']['type']} | {x['rms']:.1e} rad{bad} | {est:.1e} rad | "
                   f"{x['peak']:.2f} | {x['health']} |")  # fmt: skip
    return out


#: the margins' and the blend's study (label -> scenario, overrides)
STUDY = {
    **{f"`{a}-enc16`, seed {k}": (f"{a}-enc16", [f"sensor.seed={k}"])
       for a in ("so100", "kinova", "ur3", "xarm7", "z1") for k in (1, 2)},
    "`so100-enc16`, no blend (`blend_time=0`)": ("so100-enc16", ["blend_time=0"]),
    "`so100-enc16`, the blend, bounds along the trajectory (`gains.blend_time=0`)": (
        "so100-enc16", ["gains.blend_time=0"]),
    "`so100-enc16`, no blend, started on the trajectory": (
        "so100-enc16", ["blend_time=0", "initial.q0_offset=[0, 0, 0, 0, 0]"]),
    "`so100-enc16`, no blend, nominal plant": (
        "so100-enc16", ["blend_time=0", "plant.mass_scale=1.0", "plant.payload=0"]),
    "`kinova-enc16`, no blend (`blend_time=0`)": ("kinova-enc16", ["blend_time=0"]),
    "`kinova-enc16`, the blend, bounds along the trajectory (`gains.blend_time=0`)": (
        "kinova-enc16", ["gains.blend_time=0"]),
    "`kinova-enc16`, a 0.5 s blend (`blend_time=0.5`)": ("kinova-enc16", ["blend_time=0.5"]),
    "`ur10-enc16` as shipped (margin 4)": ("ur10-enc16", []),
    "`ur10-enc16`, `gains.margin=1.5`": ("ur10-enc16", ["gains.margin=1.5"]),
    "`ur10-enc16`, `gains.margin=3`": ("ur10-enc16", ["gains.margin=3"]),
}  # fmt: skip


def enc16_study() -> list[str]:
    out = [
        "| run | worst-joint rms | sampling estimate | health |",
        "|---|---|---|---|",
    ]
    for label, (name, sets) in STUDY.items():
        try:
            x = run(name, sets)
        except st.ConfigError as exc:
            out.append(f"| {label} | refused: {str(exc).splitlines()[0][:80]} | - | - |")
            continue
        est = max(x["sc"].config["gains"]["derived"]["sampling_error"])
        bad = "" if x["status"] == "ok" else f" ({x['status']})"
        out.append(f"| {label} | {x['rms']:.1e} rad{bad} | {est:.1e} rad | {x['health']} |")
    return out


TABLES: dict[str, Callable[[], list[str]]] = {
    "observer-discretization": observer_discretization,
    "law-discretization": law_discretization,
    "period": period,
    "period-check": period_check,
    "enc16": enc16,
    "enc16-study": enc16_study,
}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("tables", nargs="*", help=f"any of {', '.join(TABLES)} (default: all)")
    ap.add_argument(
        "--write", action="store_true", help="rewrite the tables in docs/robot_stack.md"
    )
    args = ap.parse_args()

    unknown = sorted(set(args.tables) - set(TABLES))
    if unknown:
        ap.error(f"unknown table {', '.join(unknown)}: choose from {', '.join(TABLES)}")
    for name in args.tables or list(TABLES):
        lines = TABLES[name]()
        print(f"{name}:", *lines, "", sep="\n", flush=True)
        if args.write and name != "period-check":
            start, end = f"<!-- {name}:start -->", f"<!-- {name}:end -->"
            if start not in DOC.read_text():
                raise SystemExit(f"{DOC}: no marker {start}: add the markers around the table")
            write_marked(DOC, start, end, "\n".join([start, *lines, end]) + "\n")


if __name__ == "__main__":
    main()

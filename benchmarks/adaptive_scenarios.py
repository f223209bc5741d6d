"""Every built-in scenario with adaptive gains against its own fixed ones (docs/adaptive.md).

For each scenario: its controller with the fixed observer (``hosm``, its L kept; the panda
scenarios' own is the adaptive one), the adaptive observer (``hosm-adaptive``,
its L kept, the threshold from the scenario's sensor), the adaptive law (``ntstc-adaptive`` on
``|e|``, its C kept) and both; the worst joint's rms error over the second half, the control
total variation summed over the joints, the peak bound ratios and the run's status
(supertwist.analysis.status).

    nice -n 10 .venv/bin/python benchmarks/adaptive_scenarios.py [--scenarios a,b] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import sys
import warnings
from pathlib import Path
from typing import Any

import numpy as np

import supertwist as st
from supertwist.analysis.status import classify

sys.path.insert(0, str(Path(__file__).resolve().parent))
from adaptive_sweep import Peaks  # noqa: E402  (the controller recording its peak bounds)

SCENARIOS = ("paper", "paper-tuned", "panda", "ur5", "kinova", "z1", "panda-enc16", "ur3-enc16",
             "ur5-enc16", "ur10-enc16", "kinova-enc16", "z1-enc16", "xarm7-enc16",
             "so100-enc16")  # fmt: skip


def variants(sc: Any) -> dict[str, list[str]]:
    """label -> overrides of the scenario (its own L, C and compensation kept)."""
    cfg = sc.config
    obs = ['observer.type="hosm-adaptive"', f"observer.L={json.dumps(cfg['observer']['L'])}",
           'observer.threshold="auto"']  # fmt: skip
    comp = "true" if cfg["controller"].get("compensation", True) else "false"
    law = ['controller_type="ntstc-adaptive"', f"controller.C={json.dumps(cfg['controller']['C'])}",
           f"controller.compensation={comp}"]  # fmt: skip
    for k in ("exponent", "band", "discretization"):
        if k in cfg["controller"]:
            law.append(f"controller.{k}={json.dumps(cfg['controller'][k])}")
    fixed = ['observer.type="hosm"', f"observer.L={json.dumps(cfg['observer']['L'])}"]
    return {"fixed": fixed, "obs": obs, "law-e": fixed + law, "both": obs + law}


def run(name: str) -> list[dict[str, Any]]:
    """The four designs on one scenario."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        base = st.load_scenario(name)
        rows = []
        for label, over in variants(base).items():
            sc = st.load_scenario(name, over)
            peak = Peaks(sc.controller)
            r = st.simulate(sc, controller=peak)
            m = st.compute_metrics(r)
            status = classify(r, sc.robot.effort_limits, m, resolution=sc.sensor.resolution)
            rows.append({
                "scenario": name, "design": label, "rms_worst": float(max(m.rms_error)),
                "tv": float(np.sum(m.control_tv)), "status": status.status,
                "L_peak": float(peak.L.max()), "C_peak": float(peak.C.max()),
            })  # fmt: skip
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenarios", default=",".join(SCENARIOS))
    ap.add_argument("--json", type=Path)
    args = ap.parse_args()
    print("| scenario | design | worst-joint rms [rad] | TV [N m] | / fixed TV | status | "
          "peak L/L0, C/C0 |\n|---|---|---|---|---|---|---|", flush=True)  # fmt: skip
    out = []
    for name in args.scenarios.split(","):
        rows = run(name)
        tv0 = rows[0]["tv"]
        for r in rows:
            print(f"| {name} | {r['design']} | {r['rms_worst']:.3g} | {r['tv']:.4g} | "
                  f"{r['tv'] / tv0:.2f} | {r['status']} | {r['L_peak']:.3g}, {r['C_peak']:.3g} |",
                  flush=True)  # fmt: skip
        out += rows
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    main()

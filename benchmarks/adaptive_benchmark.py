"""(i) The cost of adaptive gains: ``update`` with them against the fixed gains', in one run.

For the ``paper`` and ``panda-enc16`` scenarios, four controllers replay a recorded closed-loop
run of their own scenario (the measurements a healthy loop sees; benchmarks/run_benchmarks.py
``_recorded``): fixed gains (``hosm`` + ``ntstc``, the scenario's L and C), the adaptive observer
(``hosm-adaptive``), the adaptive law (``ntstc-adaptive``) and both, and the two adaptations
with a zero threshold (``adapting``: the bounds rise every period until their cap, the branch
that multiplies). Interleaved blocks of updates, the median per controller, the ratio to the
fixed gains'. Goal: within 1.1x.

    .venv/bin/python benchmarks/adaptive_benchmark.py [--quick] [--json FILE] [--no-write]

rewrites its section of docs/benchmarks.md (between the markers).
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

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))
from run_benchmarks import interleaved_updates  # noqa: E402

START, END = "<!-- adaptive-benchmark:start -->", "<!-- adaptive-benchmark:end -->"

FIXED = ['observer.type="hosm"', 'observer.L="auto"']  # (panda-enc16's own is adaptive)
OBS = ['observer.type="hosm-adaptive"', 'observer.L="auto"', 'observer.threshold="auto"']
LAW = ['controller_type="ntstc-adaptive"', 'controller.C="auto"']
#: label -> overrides; the paper scenario's L and C are numbers (its own, set below)
VARIANTS: dict[str, list[str]] = {
    "fixed gains (hosm + ntstc)": FIXED,
    "adaptive observer": OBS,
    "adaptive law": LAW,
    "both": OBS + LAW,
    "both, thresholds 0 (bounds at their caps)": [
        *OBS,
        *LAW,
        "observer.threshold=0.0",
        "controller.threshold=1e-12",
    ],  # fmt: skip
}


def _overrides(name: str, over: list[str]) -> list[str]:
    """The variant's overrides for a scenario, keeping its own L, C and compensation.

    (A new ``type`` or ``controller_type`` replaces the table: its keys are given again.)
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        raw = st.load_scenario(name).config
    out = []
    for o in over:
        key, value = o.split("=", 1)
        if key in ("observer.L", "controller.C") and name == "paper":  # (numbers there)
            table, k = key.split(".")
            value = str(raw[table][k])
        out.append(f"{key}={value}")
    if any(o.startswith("controller_type") for o in over):
        comp = raw["controller"]["compensation"]
        out.append(f"controller.compensation={'true' if comp else 'false'}")
    return out


def measure(blocks: int, per_block: int) -> list[dict[str, Any]]:
    """``update`` of each variant, interleaved, the median [us] and the ratio to fixed gains."""
    rows = []
    for name in ("paper", "panda-enc16"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            scs = {k: st.load_scenario(name, _overrides(name, v)) for k, v in VARIANTS.items()}
            ctrls, times = interleaved_updates(scs, blocks, per_block)
        base = float(np.median(times["fixed gains (hosm + ntstc)"]))
        for k, t in times.items():
            us = float(np.median(t))
            c = ctrls[k]
            L = getattr(c.observer, "bound", None)
            C = getattr(c, "bound", None)
            rows.append({
                "scenario": name, "controller": k, "update_us": us * 1e6, "ratio": us / base,
                "L_over_L0": float(np.max(L() / np.asarray(c.observer.L))) if L else 1.0,
                "C_over_C0": float(np.max(C() / (c.stc.k2 / 1.1))) if C else 1.0,
            })  # fmt: skip
    return rows


def section(rows: list[dict[str, Any]]) -> str:
    """The docs/benchmarks.md section."""
    L = [
        START,
        "## (i) adaptive gains' cost",
        "",
        "`update` with the adaptive observer (`hosm-adaptive`), the adaptive law",
        "(`ntstc-adaptive`), both, and both with thresholds of zero (their bounds rise every",
        "period, the branch that multiplies), each replaying a recorded closed-loop run of its",
        "own scenario, interleaved with the fixed gains (hosm + ntstc); the median of the blocks",
        "(`.venv/bin/python benchmarks/adaptive_benchmark.py`). Goal: within 1.1x of the fixed",
        "gains. The last columns are the largest L / L0 and C / C0 at the end of the replay.",
        "",
        "| scenario | controller | update [us] | / fixed gains | met | L / L0 | C / C0 |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        met = "yes" if r["ratio"] <= 1.1 else "**no**"
        L.append(
            f"| {r['scenario']} | {r['controller']} | {r['update_us']:.2f} | {r['ratio']:.2f} | "
            f"{met} | {r['L_over_L0']:.3g} | {r['C_over_C0']:.3g} |"
        )
    return "\n".join([*L, END, ""])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repetitions (smoke test)")
    ap.add_argument("--json", type=Path, help="write the raw numbers here")
    ap.add_argument("--no-write", action="store_true", help="print, do not edit the docs")
    args = ap.parse_args()
    rows = measure(*((3, 1000) if args.quick else (9, 5000)))
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1) + "\n")
    text = section(rows)
    if args.no_write:
        print(text)
        return
    from report import write_marked

    print(f"wrote {write_marked(ROOT / 'docs' / 'benchmarks.md', START, END, text)}")


if __name__ == "__main__":
    main()

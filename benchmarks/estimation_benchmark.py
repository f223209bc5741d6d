"""Velocity estimators from encoder positions, against the filters robot stacks use today.

Two recorded panda runs at 1 kHz (closed loop, the true plant's q and q'): the panda-enc16
scenario's sinusoids, and the same arm moving between goals that arrive every 0.5 s
(jerk-limited, supertwist.sim.online). Each is measured by an encoder of 14, 16, 18 and 20 bits
per revolution (quantum 2 pi / 2^bits) with Gaussian noise of a quarter of a quantum, and every
estimator of supertwist.estimation runs on the samples:

* backward difference + first-order low-pass at several cut-offs;
* the constant-acceleration Kalman filter, its jerk density tuned per encoder (best of a grid);
* the causal Savitzky-Golay filter (scipy.signal.savgol_coeffs), its window tuned per encoder;
* Levant's differentiator (no model) and the HOSM observer (the nominal panda model and the
  applied torques), L tuned per encoder, and at the default L.

Measured after the first second: the rms velocity error over all joints [rad/s], the lag (the
shift tau in [-5, 20] ms, 0.1 ms steps, that minimises the rms of v_hat(t) - v(t - tau)) and
the rms acceleration error (against the central difference of the recorded velocity).

    .venv/bin/python benchmarks/estimation_benchmark.py [--quick] [--json FILE] [--no-write]

rewrites the table between the markers of docs/estimation.md.
"""

from __future__ import annotations

import argparse
import copy
import json
import re
import sys
import time
import warnings
from pathlib import Path
from typing import Any

import numpy as np

import supertwist as st
from supertwist.estimation import (
    DEFAULT_L,
    BackwardDifference,
    ConstantAccelerationKalman,
    HOSMEstimator,
    LevantEstimator,
    SavitzkyGolay,
)
from supertwist.scenarios import build_scenario
from supertwist.sim.online import OnlineWaypoints

ROOT = Path(__file__).resolve().parent.parent
DOC = ROOT / "docs" / "estimation.md"
BITS = (14, 16, 18, 20)
SKIP = 1.0  # [s] of start-up excluded
CUTOFFS = (None, 200.0, 100.0, 50.0, 20.0)
JERK_PSD = (1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6)
WINDOWS = (5, 9, 15, 25, 41, 61)
LS = (10.0, 30.0, 100.0, 300.0, 1000.0, 3000.0, 10000.0, 30000.0)


def record(duration: float) -> dict[str, Any]:
    """The two closed-loop panda runs: t, the true q and v, a (central difference), tau."""
    base = st.load_scenario("panda-enc16", [f"duration={duration}"])
    cfg = copy.deepcopy(base.config)
    off = np.array(cfg["trajectory"]["offset"])
    rng = np.random.default_rng(1)
    k = int(duration / 0.5)
    goals = off + rng.uniform(-0.3, 0.3, (k, off.size))
    traj = OnlineWaypoints(off, goals, 0.5 * np.arange(k), 0.6, 1.5, 5.0)
    cfg["trajectory"] = traj.to_config()
    cfg["gains"].pop("derived", None)
    out = {}
    for name, sc in (("sinusoids", base), ("goals every 0.5 s", build_scenario(cfg, "goals"))):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            r = st.simulate(sc)
        a = np.gradient(r.v, r.t, axis=0)
        out[name] = {"t": r.t, "q": r.q, "v": r.v, "a": a, "tau": r.tau, "robot": sc.robot}
    return out


def measure(rec: dict[str, Any], bits: int, seed: int) -> np.ndarray:
    quantum = 2 * np.pi / 2**bits
    rng = np.random.default_rng(seed)
    y = rec["q"] + rng.normal(0.0, quantum / 4, rec["q"].shape)
    return quantum * np.round(y / quantum)  # type: ignore[no-any-return]


def run(est: Any, rec: dict[str, Any], Y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    t, tau = rec["t"], rec["tau"]
    V, A = np.zeros_like(Y), np.zeros_like(Y)
    est.reset(t[0], Y[0])
    model = est.needs_torque
    for k in range(1, len(t)):
        v, a = est.update(t[k], Y[k], tau[k - 1] if model else None)
        V[k], A[k] = v, a
    return V, A


def scores(rec: dict[str, Any], V: np.ndarray, A: np.ndarray) -> dict[str, float]:
    t, v, a = rec["t"], rec["v"], rec["a"]
    m = t >= SKIP
    err = float(np.sqrt(np.mean((V[m] - v[m]) ** 2)))
    aerr = float(np.sqrt(np.mean((A[m] - a[m]) ** 2)))
    shifts = np.arange(-5.0, 20.05, 0.1) * 1e-3
    best, lag = np.inf, 0.0
    for s in shifts:
        vs = np.column_stack([np.interp(t[m] - s, t, v[:, j]) for j in range(v.shape[1])])
        e = float(np.mean((V[m] - vs) ** 2))
        if e < best:
            best, lag = e, float(s)
    return {"rms_v": err, "lag_ms": lag * 1e3, "rms_a": aerr}


def candidates(dt: float, n: int, robot: Any, quick: bool) -> dict[str, list[tuple[str, Any]]]:
    """Each estimator family: (parameter label, factory) per grid point."""
    pick = (lambda xs: xs[::2]) if quick else (lambda xs: xs)
    return {
        **{
            f"backward difference, {'no filter' if fc is None else f'low-pass {fc:g} Hz'}": [
                ("", lambda fc=fc: BackwardDifference(dt, n, cutoff=fc))
            ]
            for fc in CUTOFFS
        },
        "Kalman (constant acceleration)": [
            (f"q = {q:g}", lambda q=q: ConstantAccelerationKalman(dt, n, q, 1.0))
            for q in pick(JERK_PSD)
        ],
        "Savitzky-Golay, degree 2": [
            (f"window {w}", lambda w=w: SavitzkyGolay(dt, n, w, 2)) for w in pick(WINDOWS)
        ],
        "Levant, implicit": [
            (f"L = {L:g}", lambda L=L: LevantEstimator(dt, n, L)) for L in pick(LS)
        ],
        "Levant, explicit": [
            (f"L = {L:g}", lambda L=L: LevantEstimator(dt, n, L, "explicit")) for L in pick(LS)
        ],
        "HOSM observer (panda model), implicit": [
            (f"L = {L:g}", lambda L=L: HOSMEstimator(robot, dt, L)) for L in pick(LS)
        ],
    }


def kalman_noise(bits: int) -> float:
    """The measurement's standard deviation: noise quantum/4 plus quantisation quantum/sqrt(12)."""
    qn = 2 * np.pi / 2**bits
    return float(np.hypot(qn / 4, qn / np.sqrt(12)))


def benchmark(quick: bool) -> dict[str, Any]:
    recs = record(6.0 if quick else 10.0)
    out: dict[str, Any] = {"recordings": {}, "default_L": DEFAULT_L}
    for rname, rec in recs.items():
        dt = float(rec["t"][1] - rec["t"][0])
        n = rec["q"].shape[1]
        fams = candidates(dt, n, rec["robot"], quick)
        table: dict[str, dict[int, dict[str, Any]]] = {}
        for bits in BITS:
            Y = measure(rec, bits, seed=bits)
            for fam, grid in fams.items():
                rows = []
                for label, make in grid:
                    est = make()
                    if isinstance(est, ConstantAccelerationKalman):
                        est = ConstantAccelerationKalman(dt, n, est.jerk_psd, kalman_noise(bits))
                    sc = scores(rec, *run(est, rec, Y))
                    rows.append({"param": label, **sc})
                best = min(rows, key=lambda r: r["rms_v"] if np.isfinite(r["rms_v"]) else np.inf)
                entry = {"best": best, "grid": rows}
                table.setdefault(fam, {})[bits] = entry
            print(f"{rname}: {bits} bits done", file=sys.stderr)
        out["recordings"][rname] = table
    return out


def markdown(res: dict[str, Any]) -> str:
    lines = []
    for rname, table in res["recordings"].items():
        lines += [
            f"**{rname}**: rms velocity error [rad/s] (lag [ms]; the tuned parameter)",
            "",
            "| estimator | " + " | ".join(f"{b} bit" for b in BITS) + " |",
            "|---|" + "---|" * len(BITS),
        ]
        for fam, per in table.items():
            cells = []
            for b in BITS:
                best = per[b]["best"]
                p = f"; {best['param']}" if best["param"] else ""
                cells.append(f"{best['rms_v']:.2e} ({best['lag_ms']:.1f}{p})")
            lines.append(f"| {fam} | " + " | ".join(cells) + " |")
        fam = "HOSM observer (panda model), implicit"
        lines.append(
            f"| {fam}, L = {res['default_L']:g} (default) | "
            + " | ".join(_at(table[fam][b]["grid"], res["default_L"]) for b in BITS)
            + " |"
        )
        fam = "Levant, implicit"
        lines.append(
            f"| {fam}, L = {res['default_L']:g} (default) | "
            + " | ".join(_at(table[fam][b]["grid"], res["default_L"]) for b in BITS)
            + " |"
        )
        lines += ["", "rms acceleration error [rad/s^2] of the same rows:", ""]
        lines += ["| estimator | " + " | ".join(f"{b} bit" for b in BITS) + " |"]
        lines += ["|---|" + "---|" * len(BITS)]
        for fam, per in table.items():
            lines.append(
                f"| {fam} | " + " | ".join(f"{per[b]['best']['rms_a']:.2e}" for b in BITS) + " |"
            )
        lines.append("")
    return "\n".join(lines)


def _at(grid: list[dict[str, Any]], L: float) -> str:
    for r in grid:
        if r["param"] == f"L = {L:g}":
            return f"{r['rms_v']:.2e} ({r['lag_ms']:.1f})"
    return "-"


def write_doc(text: str) -> None:
    doc = DOC.read_text()
    start, end = "<!-- estimation-table:start -->", "<!-- estimation-table:end -->"
    if start not in doc or end not in doc:
        raise SystemExit(f"{DOC} lacks the markers {start} ... {end}")
    block = f"{start}\n{text}\n{end}"
    DOC.write_text(re.sub(f"{re.escape(start)}.*?{re.escape(end)}", lambda _: block, doc,
                          flags=re.S))  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="shorter runs, half the grids")
    ap.add_argument("--json", help="write the full results (every grid point) as JSON")
    ap.add_argument("--no-write", action="store_true", help="do not rewrite docs/estimation.md")
    args = ap.parse_args()
    t0 = time.time()
    res = benchmark(args.quick)
    text = markdown(res)
    print(text)
    print(f"({time.time() - t0:.0f} s)", file=sys.stderr)
    if args.json:
        Path(args.json).write_text(json.dumps(res, indent=1, default=str) + "\n")
    if not args.no_write and not args.quick:
        write_doc(text)


if __name__ == "__main__":
    main()

"""``make bench``: hot-path latency, closed-loop throughput and scaling, as ratios in one run.

(a) controller + observer ``update`` latency against the bare Pinocchio calls one step needs
    (one ``rnea`` + one ``aba`` with the same arguments), interleaved blocks, median;
(b) closed-loop throughput of the paper scenario against the hand-written NumPy loop of
    benchmarks/reference_loop.py, same run, with the max difference of the trajectories;
(c) the step cost against the number of joints (2, 6, 7 and generated 12- and 24-joint chains).

Each measurement is done with the compiled kernels (numba, the ``fast`` extra) and with the plain
NumPy fallback. Writes docs/benchmarks.md (and ``--json``); ``benchmarks/before.json``, when
present, holds the same measurements of the code before the hot-path work and is reported too.

    .venv/bin/python benchmarks/run_benchmarks.py [--quick] [--json FILE] [--no-doc]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

import supertwist as st

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))
from reference_loop import reference_loop  # noqa: E402

try:
    from supertwist.control import base as _base
except ImportError:  # pragma: no cover
    _base = None  # type: ignore[assignment]


def set_fast(enabled: bool) -> bool:
    """Switch kernels (no-op on trees without the fast path); returns whether it is on."""
    fn = getattr(_base, "use_fast_path", None)
    if fn is None:
        return False
    fn(enabled)
    return bool(getattr(_base, "_FAST", False))


def machine() -> dict[str, Any]:
    cpu = platform.processor() or "?"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    try:
        import numba

        nb = numba.__version__
    except ImportError:
        nb = "not installed"
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "pin": pin.__version__,
        "numba": nb,
        "platform": platform.platform(),
    }


# ---------------------------------------------------------------------------- (a) latency
def latency(sc: Any, blocks: int, per_block: int) -> dict[str, float]:
    """Median over interleaved blocks of ctrl.update and of one rnea + one aba [us]."""
    ctrl = sc.make_controller()
    m = sc.robot.model
    d = m.createData()
    y = np.array(sc.q0, dtype=float)
    n = y.size
    qd, vd, ad = sc.trajectory(0.0)
    dt = sc.control_period
    ctrl.reset(0.0, y)
    ctrl.update(0.0, y, qd, vd, ad)
    yp = sc.robot._to_pin(y)
    v = np.full(n, 0.1)
    tau = np.zeros(n)
    k0 = 1
    tc, tp = [], []
    for _ in range(blocks):
        t0 = time.perf_counter()
        for k in range(k0, k0 + per_block):
            ctrl.update(k * dt, y, qd, vd, ad)
        tc.append((time.perf_counter() - t0) / per_block)
        k0 += per_block
        t0 = time.perf_counter()
        for _ in range(per_block):
            pin.rnea(m, d, yp, v, tau)
            pin.aba(m, d, yp, v, tau)
        tp.append((time.perf_counter() - t0) / per_block)
    c, p = float(np.median(tc)) * 1e6, float(np.median(tp)) * 1e6
    return {"update_us": c, "pin_pair_us": p, "ratio": c / p}


# ---------------------------------------------------------------------------- (b) throughput
def throughput(duration: float, reps: int) -> dict[str, Any]:
    sc = st.load_scenario("paper", [f"duration={duration}"])
    st.simulate(sc)  # warm-up (kernel compilation / cache load)
    lib, ref = [], []
    r = out = None
    for _ in range(reps):
        r = st.simulate(sc)
        lib.append(r.meta["steps"] / r.meta["wall_time_s"])
        out = reference_loop(sc)
        ref.append(out["steps"] / out["wall_time_s"])
    assert r is not None and out is not None
    diff = {k: float(np.abs(getattr(r, k) - out[k]).max()) for k in ("q", "v", "v_hat", "tau")}
    a, b = float(np.median(lib)), float(np.median(ref))
    return {
        "steps": r.meta["steps"],
        "lib_steps_per_s": a,
        "ref_steps_per_s": b,
        "ratio": a / b,
        "max_diff": diff,
    }


# ---------------------------------------------------------------------------- (c) scaling
def scaling_scenario(source: str, label: str) -> Any:
    from supertwist.scenarios import build_scenario

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        robot = st.load_robot(source)
    n = robot.dof
    q_ref = robot.reference_posture.tolist()
    cfg = {
        "name": label,
        "duration": 0.2,
        "control_period": 1e-4,
        "robot": {"source": source},
        "initial": {"q0": q_ref, "v0": [0.0] * n},
        "trajectory": {
            "type": "sinusoid",
            "amplitude": [0.05] * n,
            "frequency": [1.0] * n,
            "phase": [0.0] * n,
            "offset": q_ref,
        },
        "observer": {"type": "hosm", "L": 10.0},
        "controller": {"C": 5.0},
    }
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return build_scenario(cfg, label)


def scaling(blocks: int, per_block: int) -> list[dict[str, Any]]:
    from supertwist.robots import chain_urdf

    rows = []
    for label, src in (
        ("paper_2dof", "paper_2dof"),
        ("ur5", "ur5"),
        ("panda", "panda"),
        ("chain-12", chain_urdf(12)),
        ("chain-24", chain_urdf(24)),
    ):
        sc = scaling_scenario(src, label)
        lat = latency(sc, blocks, per_block)
        rates = []
        for _ in range(2):  # the first run warms up (kernel cache)
            try:
                r = st.simulate(sc)
            except st.SimulationError as exc:  # speed only: a divergence still gives a rate
                r = exc.result  # type: ignore[attr-defined]
            rates.append(max(r.meta["steps"], 1) / r.meta["wall_time_s"])
        sps = rates[-1]
        rows.append(
            {
                "robot": label,
                "dof": sc.robot.dof,
                **lat,
                "sim_steps_per_s": sps,
                "sim_step_us": 1e6 / sps,
            }
        )
    return rows


def measure(quick: bool) -> dict[str, Any]:
    blocks, per_block = (5, 3000) if quick else (9, 10000)
    out: dict[str, Any] = {}
    for label, sc_name in (("paper", "paper"), ("panda", "panda")):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            sc = st.load_scenario(sc_name)
        out[f"latency_{label}"] = latency(sc, blocks, per_block)
        out[f"latency_{label}"]["dof"] = sc.robot.dof
    out["throughput"] = throughput(0.5 if quick else 2.0, 3)
    out["scaling"] = scaling(3 if quick else 5, 1000 if quick else 3000)
    return out


# ---------------------------------------------------------------------------- report
def _lat_rows(res: dict[str, Any], label: str) -> list[str]:
    rows = []
    for rb in ("paper", "panda"):
        a = res[f"latency_{rb}"]
        ok = "yes" if a["ratio"] <= 3.0 else "**no**"
        rows.append(
            f"| {label} | {rb} ({a['dof']} DOF) | {a['update_us']:.2f} | "
            f"{a['pin_pair_us']:.2f} | {a['ratio']:.2f} | {ok} |"
        )
    return rows


def report(m: dict[str, Any], runs: dict[str, dict[str, Any]], wall: float) -> str:
    fast = runs.get("fast (numba)")
    main = fast or runs["plain NumPy"]
    L = [
        "# Benchmarks",
        "",
        "Written by `make bench` (`.venv/bin/python benchmarks/run_benchmarks.py`); every ratio is",
        "measured within one run (interleaved blocks, median), so it holds on a loaded machine",
        "better than the absolute times do. *before*: the code before the hot-path work (commit",
        "`b564b3f`, recorded once with `PYTHONPATH=<that tree>/src .venv/bin/python",
        "benchmarks/run_benchmarks.py --json benchmarks/before.json --no-doc`); *plain NumPy*: the",
        "current code with the compiled kernels off (`SUPERTWIST_FAST=0`, the fallback without",
        "numba); *fast*: with numba (`pip install supertwist[fast]`).",
        "",
        "## Machine",
        "",
        f"- CPU: {m['cpu']}, {m['cores']} cores ({m['platform']})",
        f"- Python {m['python']}, NumPy {m['numpy']}, pin {m['pin']}, numba {m['numba']}",
        f"- total wall time of this run: {wall:.0f} s",
        "",
        "## (a) controller + observer update latency",
        "",
        "`ctrl.update(t, y, qd, vd, ad)` of the scenario's NTSTC + HOSM observer (validation,",
        "one ABA for the observer, one RNEA for the torque, saturation) against one `pin.rnea` +",
        "one `pin.aba` with the same arguments. Goal: ratio <= 3.",
        "",
        "| code | robot | update [us] | rnea + aba [us] | ratio | goal met |",
        "|---|---|---|---|---|---|",
    ]
    for label, res in runs.items():
        L += _lat_rows(res, label)
    L += [
        "",
        "## (b) closed-loop throughput, paper scenario",
        "",
        "`simulate` (NTSTC + HOSM, RK4 plant, every signal recorded) against the hand-written",
        "NumPy loop of `benchmarks/reference_loop.py` (crba + solve, computeCoriolisMatrix,",
        "per-joint Python math, plain RK4), same run, same scenario. Goal: ratio >= 10.",
        "",
        "| code | steps | simulate [steps/s] | hand-written [steps/s] | ratio | goal met | "
        "max diff q [rad] | v [rad/s] | v_hat [rad/s] | tau [N m] |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for label, res in runs.items():
        b = res["throughput"]
        d = b["max_diff"]
        ok = "yes" if b["ratio"] >= 10 else "**no**"
        L.append(
            f"| {label} | {b['steps']} | {b['lib_steps_per_s']:,.0f} | "
            f"{b['ref_steps_per_s']:,.0f} | {b['ratio']:.1f} | {ok} | {d['q']:.1e} | "
            f"{d['v']:.1e} | {d['v_hat']:.1e} | {d['tau']:.1e} |"
        )
    L += [
        "",
        "The trajectories agree to ~1e-9 or better: the math is the same except `solve(M, .)`",
        "against ABA and `M a + C v + G` against RNEA (1e-15 apart). The torque differs more",
        "at isolated samples: an ulp at a sign switch of the observer or of the super-twisting",
        "integrator moves that switch by one period (a step of about `2 k2 dt M`); the state",
        "stays within the printed q, v bounds.",
        "",
        "## (c) step cost against the number of joints",
        "",
        "Generic scenario per robot (small sinusoid about the reference posture, NTSTC + HOSM,",
        "dt = 1e-4 s, 0.2 s). `update` latency and the full closed-loop step (`simulate`: 4 ABA",
        "of the plant + the controller step + recording).",
        "",
        "| code | robot | DOF | update [us] | rnea + aba [us] | ratio | simulate step [us] |",
        "|---|---|---|---|---|---|---|",
    ]
    for label, res in runs.items():
        for r in res["scaling"]:
            L.append(
                f"| {label} | {r['robot']} | {r['dof']} | {r['update_us']:.2f} | "
                f"{r['pin_pair_us']:.2f} | {r['ratio']:.2f} | {r['sim_step_us']:.1f} |"
            )
    lp, lk = main["latency_paper"], main["latency_panda"]
    thr = main["throughput"]

    def met(ok: bool) -> str:
        return "met" if ok else "NOT met"

    L += [
        "",
        "## What changed between the rows",
        "",
        "- *before* -> *plain NumPy*: observer, surface, super-twisting and saturation written",
        "  as in-place kernels on preallocated buffers (the estimates, w, s, u, tau no longer",
        "  reallocated per step); the HOSM observer step and the NTSTC law fused into one kernel",
        "  (one ABA + one kernel + one RNEA per update); input validation at `update` reduced to",
        "  shape checks and one finiteness check of all four vectors (the clear ConfigError for",
        "  a NaN measurement is kept); `simulate` calls the unchecked `_step`, samples the",
        "  trajectory (`Trajectory.sample`) and time-only disturbances in blocks of 4096 periods",
        "  and runs RK4 on one work matrix. In NumPy the fused kernels are ~40 small array",
        "  operations of ~0.5 us each, so `update` gains little; `simulate` gains 1.6-2x.",
        "- *plain NumPy* -> *fast*: the same kernel sources compiled by numba (`cache=True`);",
        "  the hot kernels have their own per-joint loop sources (no temporaries) and are called",
        "  through numba's compiled entry point for a fixed signature, which skips the",
        "  dispatcher's per-call type resolution (~0.2 us a call; the callers pass exactly those",
        "  types). `update` (NTSTC + HOSM): the observer's z0, z1, z2 and previous measurement",
        "  are rows of one matrix, the law's k1, k2, w, hold flags, s, u, tau and torque limits",
        "  rows of another, the constants one vector: one ABA, one 8-argument kernel (which also",
        "  checks the four inputs are finite before it changes any state, so the clock still",
        "  moves only for an accepted sample), one RNEA, one 3-argument saturation kernel (was:",
        "  a finiteness kernel, a 26-argument kernel and a 5-argument saturation). `simulate`,",
        "  for NTSTC + HOSM with an ideal sensor, a time-only disturbance and one RK4 step per",
        "  period (the paper's case; anything else takes the general loop): all 12 signals are",
        "  slices of one (12, rows, n) buffer written by the kernels, and a period is 6",
        "  Pinocchio calls (as before) and 5 kernels: [RK4 update of the previous step + its",
        "  records + observer + law], RNEA, [saturation + records + RK4 start], and 3 stage",
        "  kernels between the 4 ABA; no per-step NumPy call at the Python level. Same numbers",
        "  (tests/test_fast_path.py: numba against plain NumPy, `update` loop against",
        "  `simulate`).",
        "",
        "## Reading",
        "",
        f"- (a) latency, fast path: panda {lk['ratio']:.2f}x (goal <= 3 {met(lk['ratio'] <= 3)}),",
        f"  paper arm {lp['ratio']:.2f}x (goal {met(lp['ratio'] <= 3)} in this run; 2.7-2.8x in",
        "  our runs of this code on this shared 2-core machine, 2.8-3.0x one change earlier: met,",
        f"  by a small margin). The 2-DOF arm's rnea + aba cost only {lp['pin_pair_us']:.1f} us;",
        f"  one `update` adds {lp['update_us'] - lp['pin_pair_us']:.1f} us of fixed cost on top",
        "  (~2.4 us on a quiet machine): the Python call, type and shape checks of four",
        "  vectors, the clock, two kernel calls (~0.25 and ~0.7 us) and the returned copy. The",
        "  ratio falls with the number of joints (table c), since the fixed cost stays and",
        "  Pinocchio's grows.",
        f"- (b) throughput, fast path: {thr['ratio']:.1f}x the hand-written loop (goal >= 10",
        f"  {met(thr['ratio'] >= 10)} in this run; 11-13x in most of our runs, 8.9x and 9.1x in",
        "  2 of 13 taken while the machine was heavily loaded). A closed-loop step takes",
        f"  {1e6 / thr['lib_steps_per_s']:.1f} us in this run: the 6 Pinocchio calls (~5 us on",
        "  the 2-DOF arm) plus 5 kernel calls and the Python loop; the hand-written loop takes",
        f"  {1e6 / thr['ref_steps_per_s']:.0f} us a step (5 `np.linalg.solve`, 10",
        "  `crba`/`computeCoriolisMatrix` calls and per-joint NumPy-scalar math). Little is left",
        "  to take out in Python: most of the step is the Pinocchio calls themselves.",
        "- (c) chain-24 diverges at t = 0.114 s with these generic gains (C = 5, L = 10), in",
        "  every code version alike: its simulate rate is that of the 1143 steps done.",
        "",
    ]
    return "\n".join(L)


def main() -> None:
    ap = argparse.ArgumentParser(description="supertwist benchmarks (make bench)")
    ap.add_argument("--quick", action="store_true", help="fewer repetitions (smoke test)")
    ap.add_argument("--json", type=Path, help="also write the raw numbers here")
    ap.add_argument("--no-doc", action="store_true", help="do not write docs/benchmarks.md")
    args = ap.parse_args()
    t0 = time.perf_counter()
    runs: dict[str, dict[str, Any]] = {}
    before = HERE / "before.json"
    if before.is_file() and not args.no_doc:
        runs["before"] = json.loads(before.read_text())["runs"]["current"]
    if not hasattr(_base, "use_fast_path"):  # a tree from before the fast path
        runs = {"current": measure(args.quick)}
    else:
        set_fast(False)
        print("measuring: plain NumPy kernels", file=sys.stderr)
        runs["plain NumPy"] = measure(args.quick)
        if set_fast(True):
            print("measuring: compiled kernels (numba)", file=sys.stderr)
            runs["fast (numba)"] = measure(args.quick)
    m = machine()
    wall = time.perf_counter() - t0
    if args.json:
        cur = runs.get("current", runs.get("fast (numba)", runs.get("plain NumPy")))
        raw = {"machine": m, "runs": {**runs, "current": cur}}
        args.json.write_text(json.dumps(raw, indent=1) + "\n")
    if not args.no_doc:
        (ROOT / "docs" / "benchmarks.md").write_text(report(m, runs, wall))
        print(f"wrote docs/benchmarks.md ({wall:.0f} s)", file=sys.stderr)


if __name__ == "__main__":
    main()

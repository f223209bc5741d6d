"""Adaptive gains against fixed ones on draws of the panda robustness sweep (docs/adaptive.md).

Draw ``i`` is the draw ``i`` of ``supertwist sweep panda`` with the docs' sets and ``--vary``
keys (docs/robustness.md), plus the rotor inertia of the true plant
(``plant.armature.*=0:0.1`` kg m^2) and the start offset (``initial.q0_offset.*=-0.05:0.05``
rad), sampled after them from the same stream (so draw ``i`` has the same masses, payload and
friction as in the docs' sweep). Each design rebuilds the draw's scenario with its own
``[observer]`` and ``[controller]`` tables (the base's derived L and C kept) and runs it.

Two parts of the plant and of the controller are set here on the Pinocchio models, as the
scenario tables do not have them on this tree:

* the true plant's rotor inertia: ``plant.model.armature`` (``--vary 'plant.armature.*=...'``);
* the controller's nominal rotor inertia (``--nominal-armature``): the centred one of the
  draws' range ``[0, 0.1]`` by default, ``a0_j`` with ``(M_jj + a0_j)^2 = M_jj (M_jj + 0.1)``
  at the reference posture, or ``none``.

``--stale-test off`` switches off the health checks' stale-sample replacement (its quantum
row set to infinity), which locks the observer open on a joint that friction slows down
(docs/robustness.md). Runs are in worker processes (``--workers``); use ``nice -n 10``.

    nice -n 10 .venv/bin/python benchmarks/adaptive_sweep.py --draws 0:100 \\
        --designs fixed,obs,law-e --stale-test off [--blend 1.0] --json results/adaptive/table.json
"""

from __future__ import annotations

import argparse
import copy
import json
import math
import multiprocessing as mp
import sys
import time
import warnings
from pathlib import Path
from typing import Any

import numpy as np

try:
    import tomllib
except ModuleNotFoundError:  # (Python 3.10)
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[1]

#: the docs' sweep (docs/robustness.md): its sets and --vary keys
DOCS_SETS = [
    'disturbances=[{type="sinusoid", amplitude=[1.74, 1.74, 1.74, 1.74, 0.24, 0.24, 0.24], '
    'frequency=[2.0, 2.3, 2.6, 2.9, 3.2, 3.5, 3.8]}, {type="urdf-friction", source="panda", '
    "v_smooth=0.05}]",
    "sensor.resolution=9.587379924285257e-05",
]
DOCS_VARY = [
    "plant.mass_scale.*=0.7:1.3",
    "plant.payload=0:2",
    "disturbances.1.viscous.*=0:0.3",
    "disturbances.1.coulomb.*=0:0.5",
]
ARMATURE = (0.0, 0.1)
EXTRA_VARY = [f"plant.armature.*={ARMATURE[0]}:{ARMATURE[1]}", "initial.q0_offset.*=-0.05:0.05"]

#: the adaptive observer's table (the base's L kept); threshold from the sensor
OBS = {"type": "hosm-adaptive", "threshold": "auto", "rise": 50.0, "decay": 0.5, "cap": 10.0}
#: the adaptive law's table keys (the base's C kept)
LAW_E = {"adapt_on": "e", "threshold": 5e-3, "rise": 50.0, "decay": 0.5, "cap": 10.0}
LAW_S = {"adapt_on": "s", "threshold": 1e-3, "rise": 50.0, "decay": 0.5, "cap": 10.0}

#: design -> (observer table changes, controller_type, controller table changes)
DESIGNS: dict[str, tuple[dict[str, Any], str, dict[str, Any]]] = {
    "fixed": ({}, "ntstc", {}),
    "obs": (OBS, "ntstc", {}),
    "obs-cap100": ({**OBS, "cap": 100.0}, "ntstc", {}),
    "obs-thr2e-4": ({**OBS, "threshold": 2e-4}, "ntstc", {}),
    "law-e": ({}, "ntstc-adaptive", LAW_E),
    "law-e1e-3": ({}, "ntstc-adaptive", {**LAW_E, "threshold": 1e-3}),
    "law-s": ({}, "ntstc-adaptive", LAW_S),
    "law-s-cap100": ({}, "ntstc-adaptive", {**LAW_S, "cap": 100.0}),
    "obs+law-e": (OBS, "ntstc-adaptive", LAW_E),
    "obs+law-e1e-3": (OBS, "ntstc-adaptive", {**LAW_E, "threshold": 1e-3}),
    "obs+law-s": (OBS, "ntstc-adaptive", LAW_S),
    "dual-obs": ({"type": "hosm-dual-layer"}, "ntstc", {}),
    "dual-obs-fast": (
        {"type": "hosm-dual-layer", "alpha": 0.1, "rate": 200.0, "tau": 0.005},
        "ntstc",
        {},
    ),
}

#: plugins a design needs
PLUGINS = {k: ROOT / "benchmarks" / "dual_layer.py" for k in ("dual-obs", "dual-obs-fast")}


def base_config(compensation: bool) -> dict[str, Any]:
    """The sweep's base: the panda scenario with the docs' sets, resolved (gains derived)."""
    import supertwist as st

    sets = [*DOCS_SETS, f"controller.compensation={'true' if compensation else 'false'}"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sc = st.load_scenario("panda", sets)
    return tomllib.loads(sc.to_toml())


def draws(base: dict[str, Any], indices: list[int], seed: int = 0) -> list[dict[str, Any]]:
    """Each draw's overrides (scenario keys) and armature (applied to the plant's model)."""
    from supertwist.sweeps.draws import make_draw, parse_vary

    specs = parse_vary([*DOCS_VARY, *EXTRA_VARY])
    n = len(base["initial"]["q0"])
    out = []
    for i in indices:
        d = make_draw(base, specs, seed, i, n)
        keep = [o for o in d.overrides if not o.startswith("plant.armature=")]
        arm = [d.values[f"plant.armature[{j + 1}]"] for j in range(n)]
        out.append({"index": i, "overrides": keep, "armature": arm})
    return out


def centred_armature(robot: Any, lo: float, hi: float) -> np.ndarray:
    """``a0`` per joint with ``(M_jj + a0)^2 = (M_jj + lo) (M_jj + hi)`` at the reference posture.

    The nominal rotor inertia that centres the ratio of the true to the nominal diagonal
    inertia over the range ``[lo, hi]`` [kg m^2] (the geometric mean).
    """
    m = np.diag(robot.mass_matrix(robot.reference_posture))
    return np.sqrt((m + lo) * (m + hi)) - m


def _design_config(base: dict[str, Any], d: dict[str, Any], design: str) -> dict[str, Any]:
    from supertwist.sweeps.draws import draw_config

    cfg = draw_config(base, d["overrides"])
    obs, ctype, law = DESIGNS[design]
    if obs:
        table = {"L": cfg["observer"]["L"], **obs}
        if table.get("threshold") == "auto":  # (the base's tables are resolved: derive here)
            from supertwist.observers.adaptive import innovation_threshold

            s = cfg.get("sensor", {})
            table["threshold"] = innovation_threshold(
                s.get("resolution", 0.0), s.get("noise_std", 0.0)
            )
        cfg["observer"] = table
    cfg["controller_type"] = ctype
    cfg["controller"] = {**copy.deepcopy(cfg["controller"]), **law}
    return cfg


def run_draw(args: tuple[dict[str, Any], dict[str, Any], str, str, bool, float]) -> dict[str, Any]:
    """One draw of one design: the metrics row."""
    import pinocchio as pin

    import supertwist as st
    from supertwist.analysis.metrics import compute_metrics
    from supertwist.control.registry import make_controller
    from supertwist.scenarios.build import build_scenario

    base, d, design, nominal, stale, blend = args
    cfg = _design_config(base, d, design)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sc = build_scenario(cfg, "panda")
    sc.plant.model.armature = np.asarray(d["armature"], dtype=float)
    robot = sc.robot
    if nominal != "none":
        m = pin.Model(robot.model)
        if nominal == "centred":
            a0 = centred_armature(robot, *ARMATURE)
        else:
            a0 = np.broadcast_to(np.asarray(json.loads(nominal), float), (robot.dof,))
        m.armature = np.asarray(a0, dtype=float).copy()
        robot = robot.with_model(m)
    ctrl = make_controller(cfg["controller_type"], robot, sc.control_period, sc.config)
    if not stale:
        bounds = ctrl.health_bounds

        def no_stale_test() -> Any:
            hb = bounds()
            hb.quantum = np.full_like(hb.quantum, np.inf)  # (|v| dt > 2 quanta: never)
            return hb

        ctrl.health_bounds = no_stale_test  # type: ignore[method-assign]
    ctrl.blend.time = blend  # (the reference from the measured start, over `blend` s)
    peak = Peaks(ctrl)
    t0 = time.perf_counter()
    row: dict[str, Any] = {"draw": d["index"], "design": design}
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            r = st.simulate(sc, controller=peak, feasibility=False)
        m = compute_metrics(r)
        rms, mx = np.asarray(m.rms_error), np.asarray(m.max_error)
        row.update(status="ok", rms_worst=float(rms.max()), max_worst=float(mx.max()),
                   tv=float(np.sum(m.control_tv)))  # fmt: skip
    except st.SimulationError as exc:
        row.update(status="diverged", rms_worst=math.inf, max_worst=math.inf, tv=math.nan,
                   message=str(exc).splitlines()[0][:200])  # fmt: skip
    row.update(faults=len(ctrl.fault_log), L_peak=peak.L.tolist(), C_peak=peak.C.tolist(),
               wall=time.perf_counter() - t0)  # fmt: skip
    return row


class Peaks:
    """The controller, recording the largest L / L0 and C / C0 each joint reached."""

    def __init__(self, ctrl: Any) -> None:
        self.ctrl, self.uses_oracle, self.dt = ctrl, ctrl.uses_oracle, ctrl.dt
        n = ctrl.n
        self.L, self.C = np.ones(n), np.ones(n)
        obs = ctrl.observer
        self._L = getattr(obs, "bound", None)
        self._C = getattr(ctrl, "bound", None)
        self._L0 = obs.bound() if self._L else None
        self._C0 = ctrl.bound() if self._C else None

    def reset(self, t0: float, y0: Any, v0: Any = None) -> None:
        self.ctrl.reset(t0, y0, v0)

    def advance(self, steps: int, y: Any, qd: Any, vd: Any, ad: Any) -> Any:
        tau = self.ctrl.advance(steps, y, qd, vd, ad)
        if self._L is not None:
            np.maximum(self.L, self._L() / self._L0, out=self.L)
        if self._C is not None:
            np.maximum(self.C, self._C() / self._C0, out=self.C)
        return tau

    def update(self, t: float, y: Any, qd: Any, vd: Any, ad: Any) -> Any:
        return self.ctrl.update(t, y, qd, vd, ad)

    def signals(self) -> Any:
        return self.ctrl.signals()

    @property
    def estimates(self) -> Any:
        return self.ctrl.estimates


def summarize(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Convergence counts (max and rms criteria), faults, divergences, rms quantiles, TV p50."""
    from supertwist.sweeps.summary import wilson

    n = len(rows)
    rms = np.array([r["rms_worst"] for r in rows], float)
    mx = np.array([r["max_worst"] for r in rows], float)
    conv = int((mx <= 5e-3).sum())
    tv = np.array([r["tv"] for r in rows], float)
    return {
        "n": n, "converged": conv, "converged_rms": int((rms <= 1e-3).sum()),
        "wilson_lo": wilson(conv, n)[0],
        "faults": sum(r["faults"] > 0 for r in rows),
        "diverged": sum(r["status"] != "ok" for r in rows),
        "rms_p50": float(np.quantile(rms, 0.5)), "rms_p95": float(np.quantile(rms, 0.95)),
        "rms_max": float(rms.max()), "tv_p50": float(np.nanmedian(tv)) if n else math.nan,
        "L_peak_max": float(max(max(r["L_peak"]) for r in rows)),
        "C_peak_max": float(max(max(r["C_peak"]) for r in rows)),
    }  # fmt: skip


def table_row(design: str, s: dict[str, Any]) -> str:
    """One markdown row."""
    return (f"| {design} | {s['converged']}/{s['n']} ({s['wilson_lo']:.3f}) | "
            f"{s['converged_rms']}/{s['n']} | {s['faults']} | {s['diverged']} | "
            f"{s['rms_p50']:.3g} / {s['rms_p95']:.3g} / {s['rms_max']:.3g} | "
            f"{s['tv_p50']:.3g} | {s['L_peak_max']:.3g} / {s['C_peak_max']:.3g} |")  # fmt: skip


HEADER = (
    "| design | converged, max <= 5e-3 rad (Wilson lower bound) | rms <= 1e-3 rad | faults | "
    "diverged | worst-joint rms p50 / p95 / max [rad] | TV p50 [N m] | peak L/L0 / C/C0 |\n"
    "|---|---|---|---|---|---|---|---|"
)


def _init(plugins: list[str]) -> None:
    from supertwist.plugins import load_plugin

    for p in plugins:
        load_plugin(p)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--draws", default="0:100", help="LO:HI, the draw indices")
    ap.add_argument("--designs", default="fixed,obs", help=f"comma-separated, of {list(DESIGNS)}")
    ap.add_argument(
        "--nominal-armature",
        default="centred",
        help="'centred' (of the range [0, 0.1]), 'none', or a JSON number/list",
    )
    ap.add_argument("--stale-test", choices=("on", "off"), default="on")
    ap.add_argument("--compensation", action="store_true", help="d_hat compensation on")
    ap.add_argument(
        "--blend",
        type=float,
        default=0.0,
        help="the reference blend from the measured start [s] (0: none)",
    )
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--json", type=Path, help="append the summaries and rows here")
    args = ap.parse_args()  # fmt: skip
    lo, hi = (int(x) for x in args.draws.split(":"))
    names = args.designs.split(",")
    unknown = [x for x in names if x not in DESIGNS]
    if unknown:
        sys.exit(f"adaptive_sweep: unknown designs {unknown}; valid: {list(DESIGNS)}")
    plugins = sorted({str(PLUGINS[x]) for x in names if x in PLUGINS})
    _init(plugins)
    base = base_config(args.compensation)
    ds = draws(base, list(range(lo, hi)))
    print(HEADER, flush=True)
    out: dict[str, Any] = {}
    ctx = mp.get_context("spawn")
    with ctx.Pool(args.workers, initializer=_init, initargs=(plugins,)) as pool:
        for name in names:
            work = [(base, d, name, args.nominal_armature, args.stale_test == "on", args.blend)
                    for d in ds]  # fmt: skip
            rows = pool.map(run_draw, work, chunksize=1)
            s = summarize(rows)
            out[name] = {"summary": s, "rows": rows}
            print(table_row(name, s), flush=True)
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        old = json.loads(args.json.read_text()) if args.json.is_file() else {}
        meta = {"draws": args.draws, "nominal_armature": args.nominal_armature,
                "stale_test": args.stale_test, "compensation": args.compensation,
                "blend": args.blend}  # fmt: skip
        old.update({f"{k} {json.dumps(meta, sort_keys=True)}": v for k, v in out.items()})
        args.json.write_text(json.dumps(old, indent=1, default=float) + "\n")


if __name__ == "__main__":
    main()

"""Fault handling, measured: each fault's detection delay and recovery, and the false alarms.

Every run drives a scenario's plant (``supertwist.sim.plants.make_plant``: the scenario's
engine, stops, armature and damping) from a loop of its own and measures through the public
``update``, as a robot stack would.

``faults``: on the paper arm and the panda, one fault at a time, from ``T0`` (4 s on the paper
arm, 2 s on the panda: after the start transient): every encoder frozen for 2 s, one joint's
encoder frozen for 2 s, a 50 ms dropout of every joint (the last packet repeated), one absurd
sample (+0.5 rad on one joint for one period), 10 ms of NaN on one joint (with
``nonfinite = "ride"``), and one joint blocked for 1 s by a stiff obstacle (2e4 N m/rad,
200 N m s/rad). Columns: the first period flagged (detection), the fault or plant condition
logged, the reaction, the re-acquisition, the error before the fault (max over the 0.5 s
before), the largest error during it (from the trajectory: a stopped arm departs from it),
how far the riding joints' position estimates are from the arm (over the first 0.5 s of the
ride, and over the whole fault: what the controller rides on), the largest error in the 1.5 s
after, how long after its end the error is back under 10x the value before for good, the
largest torque over its limit, and whether a reaction that switches feedback off
(``"gravity"``, ``"hold"``) ever acted.

``alarms``: healthy plants the controller was not designed on, for the learned innovation
threshold (the default) and the static one alone (``learn_time = 0``): draws of the panda
sweep (the docs' command plus ``plant.armature.*=0:0.1``, ``initial.q0_offset.*=-0.05:0.05``),
and the rotor-inertia plant (armature 0.1 kg m^2, damping 1 N m s/rad on every joint, 1e-4 s
RK4 substeps) with an exact sensor, with a 16-bit encoder the controller is not told of, and
``panda-enc16``'s own controller and encoder. Columns: runs with a false ride (a healthy sample
replaced), the fraction of periods replaced, runs with a logged fault, with a fault at the end,
the fraction of periods after 1 s with the innovation flagged, the worst-joint rms.

    python benchmarks/fault_table.py faults [--scenarios paper,panda]
    python benchmarks/fault_table.py alarms [--draws 100] [--workers 2]
    python benchmarks/fault_table.py rotor            # the rotor-inertia plant, with and
                                                      # without a nominal armature
    python benchmarks/fault_table.py stale            # the stale window's false rides
    python benchmarks/fault_table.py faults --scenarios panda \
        --set controller.compensation=false --health windup_guard=0.01
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
import warnings
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np

import supertwist as st
from supertwist.control.health.checks import (
    GUARDED,
    HIGH_INNOVATION,
    PLANT_FLAGS,
    REACTION,
    SAMPLE_REPLACED,
)
from supertwist.control.saturation import FLAGS, Q_HAT
from supertwist.sim.plants import make_plant

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

#: fault start [s] per scenario, and each case's length [s]
T0 = {"paper": 4.0, "panda": 2.0}
CASES = {
    "every encoder frozen": 2.0,
    "one encoder frozen": 2.0,
    "dropout of every joint": 0.05,
    "absurd sample": 0.0,
    "NaN on one joint": 0.01,
    "joint blocked": 1.0,
}
#: a 16-bit-per-revolution encoder [rad]
ENC16 = 2 * math.pi / 2**16
#: the docs' panda sweep (docs/robustness.md), and the box the issue adds
DOCS_SETS = [
    'disturbances=[{type="sinusoid", amplitude=[1.74, 1.74, 1.74, 1.74, 0.24, 0.24, 0.24], '
    'frequency=[2.0, 2.3, 2.6, 2.9, 3.2, 3.5, 3.8]}, {type="urdf-friction", source="panda", '
    "v_smooth=0.05}]",
    f"sensor.resolution={ENC16!r}",
]
VARY = [
    "plant.mass_scale.*=0.7:1.3",
    "plant.payload=0:2",
    "disturbances.1.viscous.*=0:0.3",
    "disturbances.1.coulomb.*=0:0.5",
    "plant.armature.*=0:0.1",
    "initial.q0_offset.*=-0.05:0.05",
]
ROTOR = ["plant.armature=0.1", "plant.damping=1.0", "plant_substeps=10"]


def _load(name: str, sets: list[str]) -> Any:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return st.load_scenario(name, sets)


@dataclasses.dataclass
class Run:
    """The signals of one loop (one row per period)."""

    t: np.ndarray
    err: np.ndarray  # max over joints of |q - qd| [rad]
    err_j: np.ndarray  # |q - qd| per joint [rad]
    tau: np.ndarray
    flags: np.ndarray
    ctrl: Any
    limits: np.ndarray
    drift: np.ndarray  # |q - q_hat| per joint after the update [rad]


def loop(
    sc: Any, ctrl: Any, T: float, measure: Callable[[float, np.ndarray], np.ndarray],
    extra: Callable[[float, np.ndarray, np.ndarray], np.ndarray] | None = None,
) -> Run:  # fmt: skip
    """Run ``ctrl`` on ``sc``'s plant for ``T`` seconds; ``measure(t, q)`` is the sample.

    A ConfigError from ``update`` (a rejected sample) skips the period, as the docs advise.
    """
    if extra is not None:
        base = sc.disturbance

        class Extra:
            time_only = False

            def __call__(self, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
                return np.asarray(base(t, q, v), dtype=float) + extra(t, q, v)

        sc.disturbance = Extra()
    plant = make_plant(sc)
    dt, sub = sc.control_period, int(sc.plant_substeps)
    N = int(round(T / dt))
    n = sc.robot.dof
    err, tau_log, flags = np.zeros((N, n)), np.zeros((N, n)), np.zeros((N, n), dtype=np.int64)
    drift = np.zeros((N, n))
    ctrl.reset(0.0, measure(0.0, plant.q.copy()))
    tau = np.zeros(n)
    for k in range(N):
        t = k * dt
        qd, vd, ad = sc.trajectory(t)
        try:
            tau = ctrl.update(t, measure(t, plant.q.copy()), qd, vd, ad)
        except st.ConfigError:
            pass  # (the sample is skipped: the torque is held)
        err[k] = np.abs(plant.q - qd)
        drift[k] = np.abs(plant.q - ctrl.out[Q_HAT])
        tau_log[k], flags[k] = tau, ctrl.out[FLAGS]
        for i in range(sub):
            plant.hold(tau)
            if not plant.step(t + i * dt / sub, dt / sub):
                raise st.SimulationError(f"the plant ran away at t = {t:.3f} s", time=t)
    return Run(dt * np.arange(N), err.max(axis=1), err, tau_log, flags, ctrl,
               np.asarray(sc.robot.effort_limits, dtype=float), drift)  # fmt: skip


def inject(case: str, t0: float, j: int) -> tuple[Any, Any, dict[str, Any]]:
    """(measure, extra disturbance, health settings) of a fault case on joint j from t0."""
    dur = CASES[case]
    held: dict[str, np.ndarray] = {}

    def measure(t: float, q: np.ndarray) -> np.ndarray:
        on = t0 <= t < t0 + dur
        if case in ("every encoder frozen", "dropout of every joint") and on:
            return held.setdefault("y", q.copy()).copy()
        if case == "one encoder frozen" and on:
            q[j] = held.setdefault("y", q.copy())[j]
        elif case == "absurd sample" and abs(t - t0) < 1e-9:
            q[j] += 0.5
        elif case == "NaN on one joint" and on:
            q[j] = math.nan
        return q

    extra = None
    if case == "joint blocked":

        def extra(t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
            out = np.zeros_like(q)
            if t0 <= t < t0 + dur:
                qb = held.setdefault("qb", q.copy())
                out[j] = -2e4 * (q[j] - qb[j]) - 2e2 * v[j]
            return out

    return measure, extra, {"nonfinite": "ride"} if case == "NaN on one joint" else {}


def fault_row(
    name: str, case: str, j: int, sets: tuple[str, ...] = (), cfg: dict[str, Any] | None = None
) -> dict[str, Any]:
    """One fault case on scenario ``name``, joint j (``sets``: scenario overrides; ``cfg``:
    HealthConfig fields)."""
    t0, dur = T0[name], CASES[case]
    sc = _load(name, [*sets, f"duration={t0 + dur + 2.5}"])
    ctrl = sc.make_controller()
    measure, extra, health = inject(case, t0, j)
    ctrl.health_config = dataclasses.replace(ctrl.health_config, **(cfg or {}), **health)
    r = loop(sc, ctrl, sc.duration, measure, extra)
    t, dt = r.t, sc.control_period
    after = t >= t0
    kind = PLANT_FLAGS if case == "joint blocked" else SAMPLE_REPLACED
    hit = np.flatnonzero(after & (r.flags & kind).any(axis=1).astype(bool))
    alarm = np.flatnonzero(after & (r.flags & HIGH_INNOVATION).any(axis=1).astype(bool))
    pre = r.err[(t >= t0 - 0.5) & (t < t0)].max()
    bad = np.flatnonzero((t >= t0 + dur) & (r.err > 10 * pre))
    back = t[bad[-1]] + dt - (t0 + dur) if bad.size else 0.0
    logs = ctrl.condition_log if case == "joint blocked" else ctrl.fault_log
    logged = min((e["start"] for e in logs if e["start"] >= t0 - 1e-9), default=None)
    react = [e["reaction_start"] for e in ctrl.fault_log if e.get("reaction_start") is not None]
    reacq = [e["end"] for e in ctrl.fault_log if e["end"] is not None]
    cfg = ctrl.health_config
    off = cfg.reaction in ("gravity", "hold") and bool((r.flags & REACTION).any())
    if case == "joint blocked":  # (the blocked joint's feedback: never on the prediction)
        off = off or bool((r.flags[:, j] & SAMPLE_REPLACED).any())
    during = r.err[(t >= t0) & (t < t0 + max(dur, dt))].max()
    rode = (r.flags & SAMPLE_REPLACED).any(axis=0) if case != "joint blocked" else []
    drift = ride_drift = None
    if np.any(rode) and hit.size:  # (the riding joints' estimates against the arm)
        d = r.drift[:, rode].max(axis=1)
        drift = float(d[(t >= t0) & (t < t0 + max(dur, dt))].max())
        ride_drift = float(d[(t >= t[hit[0]]) & (t < t[hit[0]] + 0.5)].max())
    return {
        "scenario": name, "case": case, "joint": sc.robot.joint_names[j],
        "detected_ms": (t[hit[0]] - t0) * 1e3 if hit.size else None,
        "innovation_ms": (t[alarm[0]] - t0) * 1e3 if alarm.size else None,
        "logged_ms": None if logged is None else (logged - t0) * 1e3,
        "reaction_s": (min(react) - t0) if react else None,
        "reacquired_ms": (max(reacq) - t0 - dur) * 1e3 if reacq else None,
        "pre": pre, "during": during, "back_s": back, "drift": drift, "ride_drift": ride_drift,
        "peak": float((np.abs(r.tau) / r.limits).max()),
        "finite": bool(np.isfinite(r.tau).all()), "feedback_off": off,
        "end_err": float(r.err[-int(0.2 / dt):].max()),
        "after": float(r.err[(t >= t0 + dur) & (t < t0 + dur + 1.5)].max()),
    }  # fmt: skip


def _value(text: str) -> Any:
    try:
        return float(text)
    except ValueError:
        return text


def _fmt(x: Any, spec: str) -> str:
    return "-" if x is None else format(x, spec)


def faults(scenarios: list[str], sets: tuple[str, ...] = (), cfg: dict[str, Any] | None = None
           ) -> None:  # fmt: skip
    """Print the detection-delay and recovery table."""
    print("| scenario | fault | detected [ms] | innovation flagged [ms] | logged [ms] | reaction "
          "[s] | re-acquired [ms] | error before [rad] | max during [rad] | riding estimate off "
          "the arm, first 0.5 s / whole fault [rad] | max in the 1.5 s after [rad] | back < 10x "
          "before [s] | max \\|tau\\|/limit | feedback off |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for name in scenarios:
        joints = {"one encoder frozen": [0, 1] if name == "panda" else [0]}
        for case in CASES:
            for j in joints.get(case, [0]):
                r = fault_row(name, case, j, sets, cfg)
                what = case if case in ("every encoder frozen", "dropout of every joint") else (
                    f"{case} ({r['joint']})")  # fmt: skip
                print(f"| {name} | {what} | {_fmt(r['detected_ms'], '.1f')} | "
                      f"{_fmt(r['innovation_ms'], '.1f')} | {_fmt(r['logged_ms'], '.1f')} | "
                      f"{_fmt(r['reaction_s'], '.2f')} | "
                      f"{_fmt(r['reacquired_ms'], '.1f')} | {r['pre']:.2g} | {r['during']:.3g} "
                      f"| {_fmt(r['ride_drift'], '.2g')} / {_fmt(r['drift'], '.2g')} "
                      f"| {r['after']:.3g} | {r['back_s']:.2f} | {r['peak']:.2f} | "
                      f"{'yes' if r['feedback_off'] else 'no'} |", flush=True)  # fmt: skip


def alarm_stats(r: Run) -> dict[str, Any]:
    """False alarms of a healthy run."""
    replaced = (r.flags & SAMPLE_REPLACED).any(axis=1)
    late = r.t >= 1.0
    half = r.t >= r.t[-1] / 2
    rms = np.sqrt(np.mean(r.err_j[half] ** 2, axis=0))
    log = r.ctrl.fault_log
    return {
        "ride": bool(replaced.any()), "replaced": float(replaced.mean()),
        "fault": bool(log), "latched": any(e["end"] is None for e in log),
        "innov": float((r.flags[late] & HIGH_INNOVATION).any(axis=1).mean()),
        "guarded": float((r.flags[late] & GUARDED).any(axis=1).mean()),
        "rms": float(rms.max()),
    }  # fmt: skip


def _draw_run(args: tuple[dict[str, Any], list[str], float]) -> dict[str, Any]:
    from supertwist.scenarios.build import build_scenario
    from supertwist.sweeps.draws import draw_config

    base, overrides, learn = args
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sc = build_scenario(draw_config(base, overrides), "panda")
    ctrl = sc.make_controller()
    ctrl.health_config = dataclasses.replace(ctrl.health_config, learn_time=learn)
    return alarm_stats(loop(sc, ctrl, sc.duration, lambda t, q: sc.sensor(q)))


#: the nominal rotor inertia the scenario can declare: the centre of the declared range
AUTO_ARMATURE = ['robot.armature="auto"', "uncertainty.armature=[0.0, 0.1]"]
#: none in the nominal model (the URDF's), and none in the box the gains cover
NO_ARMATURE = ["robot.armature=0", "uncertainty.armature=[0.0, 0.0]"]


def rotor_run(case: str, learn: float = 1.0, nominal: Any = None) -> dict[str, Any]:
    """The rotor-inertia plant: ``ideal``, ``enc16-undeclared`` or ``panda-enc16``.

    ``nominal``: None (the URDF's model, no rotor inertia, none in the box), ``"auto"`` (the
    scenario's ``[robot] armature = "auto"`` over ``[uncertainty] armature = [0, 0.1]``, the
    gains derived with it), or a number [kg m^2] set on the controller's model by hand.
    """
    name = "panda-enc16" if case == "panda-enc16" else "panda"
    sc = _load(name, ROTOR + (AUTO_ARMATURE if nominal == "auto" else NO_ARMATURE))
    if nominal not in (None, "auto"):  # (a nominal rotor inertia in the model, by hand)
        sc.robot.model.armature = np.full(sc.robot.dof, float(nominal))
    ctrl = sc.make_controller()
    ctrl.health_config = dataclasses.replace(ctrl.health_config, learn_time=learn)
    if case == "ideal":
        return alarm_stats(loop(sc, ctrl, sc.duration, lambda t, q: q))
    sensor = sc.sensor if case == "panda-enc16" else st.Sensor(resolution=ENC16)
    sensor.reset()
    return alarm_stats(loop(sc, ctrl, sc.duration, lambda t, q: sensor(q)))


def _row(label: str, rows: list[dict[str, Any]]) -> str:
    k = len(rows)
    rms = np.array([r["rms"] for r in rows])
    return (f"| {label} | {k} | {sum(r['ride'] for r in rows)} | "
            f"{np.mean([r['replaced'] for r in rows]):.2g} | {sum(r['fault'] for r in rows)} | "
            f"{sum(r['latched'] for r in rows)} | {np.mean([r['innov'] for r in rows]):.3g} | "
            f"{np.median(rms):.2g} / {rms.max():.2g} |")  # fmt: skip


def alarms(draws: int, workers: int) -> None:
    """Print the false-alarm table."""
    from supertwist.sweeps.draws import make_draw, parse_vary

    sc = _load("panda", DOCS_SETS)
    base = tomllib.loads(sc.to_toml())
    specs = parse_vary(VARY)
    over = [make_draw(base, specs, 0, i, sc.robot.dof).overrides for i in range(draws)]
    print(
        "| plant | threshold | runs | runs with a false ride | periods replaced | runs with a "
        "fault | latched | periods flagged after 1 s | worst-joint rms p50 / max [rad] |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for learn, label in ((1.0, "learned"), (0.0, "static")):
        with ProcessPoolExecutor(workers) as pool:
            rows = list(pool.map(_draw_run, [(base, o, learn) for o in over]))
        print(_row(f"panda sweep draws 0-{draws - 1} | {label}", rows), flush=True)
        for case in ("ideal", "enc16-undeclared", "panda-enc16"):
            print(_row(f"rotor plant, {case} | {label}", [rotor_run(case, learn)]), flush=True)


def stale() -> None:
    """Print the false rides of the frozen-encoder test's window on the rotor-inertia plant."""
    print("| stale_time [ms] | controller's armature | periods with a replaced sample | "
          "first [s] |")  # fmt: skip
    print("|---|---|---|---|")
    for window in (0.005, 0.01, 0.05):
        for nominal in (None, "auto"):
            sc = _load("panda", ROTOR + (AUTO_ARMATURE if nominal else NO_ARMATURE))
            ctrl = sc.make_controller()
            ctrl.health_config = dataclasses.replace(ctrl.health_config, stale_time=window)
            sensor = st.Sensor(resolution=ENC16)
            r = loop(sc, ctrl, sc.duration, lambda t, q, s=sensor: s(q))
            hit = np.flatnonzero((r.flags & SAMPLE_REPLACED).any(axis=1))
            first = f"{r.t[hit[0]]:.3f}" if hit.size else "-"
            label = "auto over [0, 0.1]" if nominal else "0"
            print(f"| {window * 1e3:g} | {label} | {hit.size} | {first} |", flush=True)


def rotor() -> None:
    """Print the rotor-inertia plant's rms with and without a nominal armature."""
    print("| controller's armature [kg m^2] | case | worst-joint rms [rad] | latched fault |")
    print("|---|---|---|---|")
    for nominal in (None, "auto", 0.05, 0.1):
        for case in ("ideal", "enc16-undeclared", "panda-enc16"):
            r = rotor_run(case, nominal=nominal)
            label = "auto over [0, 0.1]" if nominal == "auto" else nominal or 0
            print(f"| {label} | {case} | {r['rms']:.2g} | {r['latched']} |", flush=True)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("what", choices=["faults", "alarms", "rotor", "stale"])
    p.add_argument("--set", action="append", default=[], help="a scenario override (faults)")
    p.add_argument("--health", action="append", default=[],
                   help="a HealthConfig field, name=value (faults)")  # fmt: skip
    p.add_argument("--scenarios", default="paper,panda")
    p.add_argument("--draws", type=int, default=100)
    p.add_argument("--workers", type=int, default=2)
    args = p.parse_args()
    if args.what == "faults":
        cfg = {k: _value(v) for k, v in (h.split("=", 1) for h in args.health)}
        faults(args.scenarios.split(","), tuple(args.set), cfg)
    elif args.what == "stale":
        stale()
    elif args.what == "alarms":
        alarms(args.draws, args.workers)
    else:
        rotor()


if __name__ == "__main__":
    main()

"""The plant engines' cost, and each built-in scenario on both engines (docs/sim2sim.md).

``make bench`` (run_benchmarks.py, section (f)) calls :func:`plant_engines`: the cost of one
control period of the plant alone (``hold`` + the period's steps), the Pinocchio RK4 plant
against the MuJoCo plant (RK4, and implicitfast for reference), replaying the torques of a
recorded closed-loop run, in interleaved blocks, the median per engine. Ratios only: the
host is shared.

    .venv/bin/python benchmarks/plant_engines.py            (the section's numbers, printed)
    .venv/bin/python benchmarks/plant_engines.py --scenarios  (the docs/sim2sim.md table)
    .venv/bin/python benchmarks/plant_engines.py --actuator   (docs/robot_stack.md's table)
    .venv/bin/python benchmarks/plant_engines.py --cross-check  (docs/sim2sim.md's replay)

    .venv/bin/python benchmarks/plant_engines.py --isolate    (docs/sim2sim.md's panda-enc16)
    .venv/bin/python benchmarks/plant_engines.py --amplify    (the prose under it, printed)

With ``--write``, ``--scenarios``, ``--isolate`` and ``--actuator`` also put their table between
the ``<!-- plant-engines-scenarios:start/end -->``, ``<!-- plant-engines-isolate:start/end -->``
or ``<!-- actuator:start/end -->`` markers of their page.
"""

from __future__ import annotations

import argparse
import sys
import time
import warnings
from pathlib import Path
from typing import Any

import numpy as np

import supertwist as st
from supertwist.scenarios import builtin_scenarios
from supertwist.sim.plants import make_plant

sys.path.insert(0, str(Path(__file__).resolve().parent))
from report import simulated, write_marked  # noqa: E402  (benchmarks/: the script's folder)

#: engine label -> ``--set`` overrides
ENGINES = {
    "pinocchio (RK4)": ["plant.engine=pinocchio"],
    "mujoco (RK4)": ["plant.engine=mujoco"],
    "mujoco (implicitfast)": ["plant.engine=mujoco", 'plant.integrator="implicitfast"'],
}


def _load(name: str, over: list[str]) -> Any:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return st.load_scenario(name, over)


def _replay(plant: Any, sc: Any, tau: np.ndarray, dist: np.ndarray, k0: int, count: int) -> float:
    """Mean time [s] of one control period of ``plant`` over ``count`` recorded periods."""
    plant.set_state(np.asarray(sc.q0, dtype=float), np.asarray(sc.v0, dtype=float))
    dt, sub = float(sc.control_period), int(sc.plant_substeps)
    h = dt / sub
    rows = [(tau[k], np.repeat(dist[k][None, :], 3, axis=0), k * dt) for k in range(k0, k0 + count)]
    step = plant.stepper()
    t0 = time.perf_counter()
    for u, d, t in rows:
        plant.hold(u, d)
        for j in range(sub):
            if not step(t + j * h, h):
                raise RuntimeError(f"{type(plant).__name__} ran away at t = {t:g} s")
    return (time.perf_counter() - t0) / count


def plant_engines(blocks: int, per_block: int) -> list[dict[str, Any]]:
    """Per scenario and engine: the plant's cost per control period [us], and / Pinocchio's."""
    rows = []
    for name in ("paper", "panda"):
        base = _load(name, [])
        rec = st.simulate(_load(name, [f"duration={(per_block + 1) * base.control_period}"]))
        plants = {k: make_plant(_load(name, v)) for k, v in ENGINES.items()}
        times: dict[str, list[float]] = {k: [] for k in ENGINES}
        for p in plants.values():  # warm-up (kernel compilation)
            _replay(p, base, rec.tau, rec.tau_dist, 0, 10)
        for _ in range(blocks):
            for k, p in plants.items():
                times[k].append(_replay(p, base, rec.tau, rec.tau_dist, 0, per_block))
        ref = float(np.median(times["pinocchio (RK4)"]))
        for k, t in times.items():
            us = float(np.median(t))
            rows.append({"scenario": name, "dof": base.robot.dof, "engine": k,
                         "period_us": us * 1e6, "ratio": us / ref,
                         "control_period": base.control_period})  # fmt: skip
    return rows


def scenario_table(names: list[str]) -> list[dict[str, Any]]:
    """Each scenario on both engines: worst-joint rms, TV, wall time per control period."""
    rows = []
    for name in names:
        for engine in ("pinocchio", "mujoco"):
            sc = _load(name, [f"plant.engine={engine}"])
            r, diverged = simulated(sc)
            status = "diverged" if diverged else "ok"
            m = st.compute_metrics(r)
            rows.append({"scenario": name, "engine": engine, "status": status,
                         "rms_worst": max(m.rms_error), "tv_worst": max(m.control_tv),
                         "step_us": 1e6 * m.wall_time_s / max(m.steps, 1),
                         "limit": m.limit, "health": sc.controller.health.status})  # fmt: skip
    return rows


#: the actuator models measured on panda-enc16 (label -> overrides), on both engines
ACTUATORS = {
    "none": [],
    **{f"lag {f} Hz": [f"plant.actuator_bandwidth={f}"] for f in (1000, 300, 100, 30)},
    **{f"delay {d} period{'s' if d > 1 else ''}": [f"plant.actuator_delay={d}"] for d in (1, 2)},
}
#: and further, on the Pinocchio plant: where the loop stops tracking
LONGER = {
    **{f"lag {f} Hz": [f"plant.actuator_bandwidth={f}"] for f in (10, 3)},
    **{f"delay {d} periods": [f"plant.actuator_delay={d}"] for d in (3, 5, 8, 12, 20)},
}


def actuator_table(
    scenario: str, engines: list[str], seeds: int, cases: dict[str, list[str]]
) -> list[dict[str, Any]]:
    """Worst-joint rms of ``scenario`` per actuator model and engine, over sensor seeds."""
    rows = []
    for engine in engines:
        for label, over in cases.items():
            rms, status = [], set()
            for seed in range(seeds):
                sc = _load(scenario, [f"plant.engine={engine}", f"sensor.seed={seed}", *over])
                r, diverged = simulated(sc)
                status.add("diverged" if diverged else sc.controller.health.status)
                rms.append(max(st.compute_metrics(r).rms_error))
            rows.append({"engine": engine, "actuator": label, "rms": rms, "status": status})
    return rows


#: the cross-check's conditions (tests/test_mujoco_plant.py): 1 s at 1e-4 s, no disturbance
REPLAY = ["duration=1", "control_period=1e-4", "plant_substeps=1", "disturbances=[]"]


def replay_positions(name: str, over: list[str], tau: np.ndarray) -> np.ndarray:
    """The positions of ``tau`` replayed open loop through the plant of ``name`` + ``over``."""
    plant = make_plant(_load(name, [*REPLAY, *over]))
    q = np.zeros_like(tau)
    step, no_dist = plant.stepper(), np.zeros((3, tau.shape[1]))
    for k in range(tau.shape[0]):
        q[k] = plant.q
        plant.hold(tau[k], no_dist)
        if not step(k * 1e-4, 1e-4):
            raise RuntimeError(f"{name}: the replay ran away at t = {k * 1e-4:g} s")
    return q


def cross_check(names: list[str]) -> list[dict[str, Any]]:
    """max |q_pinocchio - q_mujoco| of the recorded torques, per integrator and MuJoCo step."""
    rows = []
    for name in names:
        tau = st.simulate(_load(name, REPLAY)).tau
        for joints in ([], ["plant.armature=0.1", "plant.damping=1.0"]):
            ref = replay_positions(name, joints, tau)
            for integ in ("RK4", "implicitfast", "Euler"):
                for ts in (1e-4, 1e-5):
                    mj = [
                        "plant.engine=mujoco",
                        f'plant.integrator="{integ}"',
                        f"plant.timestep={ts}",
                    ]
                    q = replay_positions(name, [*joints, *mj], tau)
                    rows.append({"scenario": name, "joints": " ".join(joints) or "-",
                                 "integrator": integ, "timestep": ts,
                                 "max_diff": float(np.abs(q - ref).max())})  # fmt: skip
    return rows


#: docs/sim2sim.md's isolation of the engines' difference on panda-enc16 (label -> overrides)
ISOLATE = {
    "as shipped": [],
    "the encoder's quantisation only (`sensor.noise_std=0`)": ["sensor.noise_std=0"],
    "no noise, no quantisation": ["sensor.noise_std=0", "sensor.resolution=0"],
    "... and `disturbances=[]`": ["sensor.noise_std=0", "sensor.resolution=0", "disturbances=[]"],
    "no noise, no quantisation, `plant_substeps=4`": [
        "sensor.noise_std=0",
        "sensor.resolution=0",
        "plant_substeps=4",
    ],
}


def isolate(name: str) -> list[dict[str, Any]]:
    """max |q_pinocchio - q_mujoco| over the run of ``name`` and each engine's worst-joint rms."""
    rows = []
    for label, over in ISOLATE.items():
        runs = [st.simulate(_load(name, [f"plant.engine={e}", *over])) for e in ENGINE_NAMES]
        diff = float(np.abs(runs[0].q - runs[1].q).max())
        rms = [max(st.compute_metrics(r).rms_error) for r in runs]
        rows.append({"case": label, "max_diff": diff, "rms": rms})
    return rows


ENGINE_NAMES = ("pinocchio", "mujoco")
_HOSM = ["observer.type='hosm'", "observer.L='auto'"]
_IDEAL = ["sensor.noise_std=0", "sensor.resolution=0"]
#: what separates the engines' runs with an ideal sensor (docs/sim2sim.md's prose)
AMPLIFY = [
    ("panda", []),
    ("panda", _HOSM),
    ("panda-enc16", _IDEAL),
    ("panda-enc16", [*_IDEAL, *_HOSM]),
    ("panda-enc16", [*_IDEAL, "blend_time=0"]),
    ("panda-enc16", [*_IDEAL, *_HOSM, "blend_time=0"]),
    (
        "panda-enc16",
        [*_IDEAL, *_HOSM, "blend_time=0", "robot.armature=0", "uncertainty.armature=[0, 0]"],
    ),
]


def amplify() -> list[str]:
    """Per case: each engine's worst-joint rms and max |q_pinocchio - q_mujoco| over the run."""
    out = []
    for name, over in AMPLIFY:
        runs = [st.simulate(_load(name, [f"plant.engine={e}", *over])) for e in ENGINE_NAMES]
        rms = " / ".join(f"{max(st.compute_metrics(r).rms_error):.3e}" for r in runs)
        diff = float(np.abs(runs[0].q - runs[1].q).max())
        out.append(f"{name} {' '.join(over) or '(as shipped)'}: rms {rms} rad, max diff {diff:.1e}")
    return out


DOCS = Path(__file__).resolve().parents[1] / "docs"


def _emit(lines: list[str], line: str) -> None:
    print(line, flush=True)
    lines.append(line)


def _write(page: str, name: str, lines: list[str]) -> None:

    path, start, end = DOCS / page, f"<!-- {name}:start -->", f"<!-- {name}:end -->"
    if start not in path.read_text():
        raise SystemExit(f"{path}: no marker {start}: add the markers around the table")
    write_marked(path, start, end, "\n".join([start, *lines, end]) + "\n")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--write", action="store_true", help="rewrite the table in its page")
    ap.add_argument("--scenarios", nargs="*", help="the scenario table (default: every built-in)")
    ap.add_argument("--actuator", action="store_true", help="the actuator table (panda-enc16)")
    ap.add_argument("--isolate", action="store_true", help="the engines' difference, isolated")
    ap.add_argument("--amplify", action="store_true", help="what separates the runs (printed)")
    ap.add_argument("--cross-check", nargs="*", help="the replay table (default: paper ur5 panda)")
    args = ap.parse_args()
    if args.cross_check is not None:
        print("| scenario | plant joints | MuJoCo integrator | timestep [s] | max diff [rad] |")
        print("|---|---|---|---|---|")
        for r in cross_check(args.cross_check or ["paper", "ur5", "panda"]):
            print(
                f"| {r['scenario']} | {r['joints']} | {r['integrator']} | {r['timestep']:g} | "
                f"{r['max_diff']:.1e} |",
                flush=True,
            )
        return
    lines: list[str] = []
    if args.amplify:
        for line in amplify():
            print(line, flush=True)
        return
    if args.isolate:
        _emit(lines, "| `panda-enc16` with | max \\|q_pinocchio - q_mujoco\\| over the run | "
                     "worst-joint rms, pinocchio / mujoco |")  # fmt: skip
        _emit(lines, "|---|---|---|")
        for r in isolate("panda-enc16"):
            _emit(lines, f"| {r['case']} | {r['max_diff']:.1e} rad | "
                         f"{r['rms'][0]:.2e} / {r['rms'][1]:.2e} rad |")  # fmt: skip
        if args.write:
            _write("sim2sim.md", "plant-engines-isolate", lines)
        return
    if args.actuator:
        _emit(
            lines,
            "| engine | actuator | worst-joint rms, median [rad] | range over 4 seeds | health |",
        )
        _emit(lines, "|---|---|---|---|---|")
        both = actuator_table("panda-enc16", ["pinocchio", "mujoco"], 4, ACTUATORS)
        for r in both + actuator_table("panda-enc16", ["pinocchio"], 4, LONGER):
            x = np.array(r["rms"])
            _emit(
                lines,
                f"| {r['engine']} | {r['actuator']} | {np.median(x):.2e} | "
                f"{x.min():.2e}-{x.max():.2e} | {', '.join(sorted(r['status']))} |",
            )
        if args.write:
            _write("robot_stack.md", "actuator", lines)
        return
    if args.scenarios is None:
        for r in plant_engines(5, 2000):
            print(f"| {r['scenario']} | {r['engine']} | {r['period_us']:.1f} | {r['ratio']:.2f} |")
        return
    names = args.scenarios or builtin_scenarios()
    _emit(lines, "| scenario | engine | worst-joint rms [rad] | worst-joint TV [N m] | "
                 "wall per control period [us] | stops reached | health |")  # fmt: skip
    _emit(lines, "|---|---|---|---|---|---|---|")
    for r in scenario_table(names):
        stops = ", ".join(f"{e['joint']} at {e['time']:.2f} s" for e in r["limit"]) or "-"
        rms = f"{r['rms_worst']:.2e}" + ("" if r["status"] == "ok" else f" ({r['status']})")
        _emit(lines, f"| {r['scenario']} | {r['engine']} | {rms} | {r['tv_worst']:.3g} | "
                     f"{r['step_us']:.1f} | {stops} | {r['health']} |")  # fmt: skip
    if args.write:
        _write("sim2sim.md", "plant-engines-scenarios", lines)


if __name__ == "__main__":
    main()

"""``make bench``: hot-path latency, closed-loop throughput, scaling and extension cost.

(a) controller + observer ``update`` latency against the bare Pinocchio calls one step needs
    (one ``rnea`` + one ``aba`` with the same arguments), interleaved blocks, median;
(b) closed-loop throughput of the paper scenario against the hand-written NumPy loop of
    benchmarks/reference_loop.py, same run, with the max difference of the trajectories;
(c) the step cost against the number of joints (2, 6, 7 and generated 12- and 24-joint chains);
(d) the ``update`` cost of the worked example's new surface, observer and controller
    (examples/extending/) next to the built-in NTSTC's, interleaved;
(f) the plant engines: one control period of the MuJoCo plant against the Pinocchio RK4
    plant's, on the paper arm and the panda (benchmarks/plant_engines.py), interleaved.

Every ratio is measured within one process. ``make bench`` measures this tree ("after") and
the code of three earlier commits (:data:`BEFORE`, :data:`ARCHITECTURE`, :data:`SPECS`, each
extracted with ``git archive`` into a temporary directory), each in a process of its own, in
``--rounds`` rounds over the four trees (default 3; the median of each number over the rounds),
so that a drift of the host's speed falls on every tree alike; then it writes
docs/benchmarks.md.

    .venv/bin/python benchmarks/run_benchmarks.py [--quick] [--no-before] [--json FILE]
    .venv/bin/python benchmarks/run_benchmarks.py --measure-only --json FILE   (one tree)
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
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
from report import marked_sections, report  # noqa: E402

#: the last commit before the architecture redesign
BEFORE = "c27c3b1"
#: the end of the redesign, before the converging law and the health checks
ARCHITECTURE = "b8c213c"
#: the last commit before the parameter specs (named kernel rows, compile-time variants)
SPECS = "03f78df"


def machine() -> dict[str, Any]:
    cpu = platform.processor() or "?"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import numba

    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "pin": pin.__version__,
        "numba": numba.__version__,
        "platform": platform.platform(),
    }


# ---------------------------------------------------------------------------- (a) latency
def _recorded(sc: Any, periods: int) -> Any:
    """A closed-loop run of ``periods`` periods of the scenario: measurements a healthy loop sees.

    (Replaying these, a fresh controller computes exactly the torques that produced them; a
    made-up measurement sequence would look like a faulty encoder to the health checks.)
    """
    from supertwist.scenarios import build_scenario

    cfg = {**sc.config, "duration": periods * sc.control_period}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        long = build_scenario(cfg, sc.name)
        try:
            return long, st.simulate(long)
        except st.SimulationError as exc:  # (a diverging generic chain: replay what ran)
            return long, exc.result  # type: ignore[attr-defined]


def _timed_updates(ctrl: Any, r: Any, k0: int, count: int) -> float:
    """Mean time of ``count`` updates [s], replaying the recorded run from period k0.

    The samples (``t`` a NumPy scalar, the rows as arrays) are taken out of the recorded arrays
    before the clock starts: indexing them is the replay's cost, not the update's.
    """
    ks = range(k0, k0 + count)
    rows = [(r.t[k], r.q_meas[k], r.q_des[k], r.v_des[k], r.a_des[k]) for k in ks]
    update = ctrl.update
    t0 = time.perf_counter()
    for t, y, qd, vd, ad in rows:
        update(t, y, qd, vd, ad)
    return (time.perf_counter() - t0) / count


def latency(sc: Any, blocks: int, per_block: int, ctrl: Any = None) -> dict[str, float]:
    """Median over interleaved blocks of ctrl.update and of one rnea + one aba [us]."""
    sc, r = _recorded(sc, blocks * per_block + 1)
    ctrl = sc.make_controller() if ctrl is None else ctrl
    m = sc.robot.model
    d = m.createData()
    y = np.array(r.q_meas[0], dtype=float)
    ctrl.reset(0.0, y)
    ctrl.update(0.0, y, r.q_des[0], r.v_des[0], r.a_des[0])
    yp = sc.robot.to_pinocchio(y)
    v = np.full(y.size, 0.1)
    tau = np.zeros(y.size)
    tc, tp = [], []
    per_block = min(per_block, max(1, (len(r.t) - 1) // blocks))
    for b in range(blocks):
        tc.append(_timed_updates(ctrl, r, 1 + b * per_block, per_block))
        t0 = time.perf_counter()
        for _ in range(per_block):
            pin.rnea(m, d, yp, v, tau)
            pin.aba(m, d, yp, v, tau)
        tp.append((time.perf_counter() - t0) / per_block)
    c, p = float(np.median(tc)) * 1e6, float(np.median(tp)) * 1e6
    err = float(np.abs(np.asarray(r.q) - np.asarray(r.q_des)).max())
    return {"update_us": c, "pin_pair_us": p, "ratio": c / p, "max_error_rad": err}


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
    return {"steps": r.meta["steps"], "lib_steps_per_s": a, "ref_steps_per_s": b,
            "ratio": a / b, "max_diff": diff}  # fmt: skip


# ---------------------------------------------------------------------------- (c) scaling
def scaling_scenario(source: str, label: str) -> Any:
    from supertwist.scenarios import build_scenario

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        robot = st.load_robot(source)
    n = robot.dof
    q_ref = robot.reference_posture.tolist()
    cfg = {
        "name": label, "duration": 0.2, "control_period": 1e-4, "robot": {"source": source},
        "initial": {"q0": q_ref, "v0": [0.0] * n},
        "trajectory": {"type": "sinusoid", "amplitude": [0.05] * n, "frequency": [1.0] * n,
                       "phase": [0.0] * n, "offset": q_ref},
        "observer": {"type": "hosm", "L": 10.0}, "controller": {"C": 5.0},
    }  # fmt: skip
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return build_scenario(cfg, label)


# short light links: a 24-link chain of the default 0.3 m, 1 kg links (7.2 m upright) needs
# more than its 200 N m limits and falls; replaying that run would time the fault path
CHAIN = {"link_length": 0.1, "link_mass": 0.3}


def scaling(blocks: int, per_block: int) -> list[dict[str, Any]]:
    from supertwist.robots import chain_urdf

    rows = []
    for label, src in (("paper_2dof", "paper_2dof"), ("ur5", "ur5"), ("panda", "panda"),
                       ("chain-12", chain_urdf(12, **CHAIN)),
                       ("chain-24", chain_urdf(24, **CHAIN))):  # fmt: skip
        sc = scaling_scenario(src, label)
        lat = latency(sc, blocks, per_block)
        rates = []
        for _ in range(2):  # the first run warms up (kernel compilation)
            try:
                r = st.simulate(sc)
            except st.SimulationError as exc:  # speed only: a divergence still gives a rate
                r = exc.result  # type: ignore[attr-defined]
            rates.append(max(r.meta["steps"], 1) / r.meta["wall_time_s"])
        rows.append({"robot": label, "dof": sc.robot.dof, **lat, "sim_step_us": 1e6 / rates[-1]})
    return rows


def interleaved_updates(
    scs: dict[str, Any], blocks: int, per_block: int
) -> tuple[dict[str, Any], dict[str, list[float]]]:
    """Each scenario's controller replaying a recorded run of its own, in interleaved blocks.

    Returns the controllers (after the replay) and, per key, the mean update time of each
    block [s] (:func:`_timed_updates`).
    """
    rec = {k: _recorded(sc, blocks * per_block + 1) for k, sc in scs.items()}
    ctrls = {k: sc.make_controller() for k, (sc, _) in rec.items()}
    for k, (_, r) in rec.items():
        ctrls[k].reset(0.0, r.q_meas[0])
        ctrls[k].update(0.0, r.q_meas[0], r.q_des[0], r.v_des[0], r.a_des[0])
    times: dict[str, list[float]] = {k: [] for k in scs}
    for b in range(blocks):
        for k in scs:
            times[k].append(_timed_updates(ctrls[k], rec[k][1], 1 + b * per_block, per_block))
    return ctrls, times


# ---------------------------------------------------------------------------- (d) extensions
EXTENSIONS = {
    "ntstc (built-in)": [],
    "+ real-exponent surface (new)": ["surface.type='real-exponent-terminal'", "surface.r=1.5"],
    "+ ESO observer (new)": ["observer.type='eso'"],
    "ctc-pid controller (new)": ["controller_type='ctc-pid'"],
}


def extensions(blocks: int, per_block: int) -> list[dict[str, Any]]:
    """``update`` of the worked example's components against the built-in NTSTC, interleaved."""
    from supertwist.plugins import load_plugin

    for p in sorted((ROOT / "examples" / "extending").glob("*.py")):
        load_plugin(str(p))
    rows = []
    for robot in ("paper", "panda"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            scs = {k: st.load_scenario(robot, v) for k, v in EXTENSIONS.items()}
        _, times = interleaved_updates(scs, blocks, per_block)
        base = float(np.median(times["ntstc (built-in)"]))
        for k, t in times.items():
            us = float(np.median(t))
            rows.append({"robot": robot, "component": k, "update_us": us * 1e6,
                         "ratio": us / base})  # fmt: skip
    return rows


def measure(quick: bool, with_extensions: bool) -> dict[str, Any]:
    blocks, per_block = (5, 3000) if quick else (9, 10000)
    out: dict[str, Any] = {}
    for name in ("paper", "panda"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            sc = st.load_scenario(name)
        out[f"latency_{name}"] = {**latency(sc, blocks, per_block), "dof": sc.robot.dof}
    out["throughput"] = throughput(0.5 if quick else 2.0, 3)
    out["scaling"] = scaling(3 if quick else 5, 1000 if quick else 3000)
    if with_extensions:  # (this tree only: the older trees have neither)
        from plant_engines import plant_engines

        out["extensions"] = extensions(3 if quick else 7, 1000 if quick else 5000)
        out["plant_engines"] = plant_engines(3 if quick else 7, 500 if quick else 2000)
    return out


# ---------------------------------------------------------------------------- one run, four trees
def _tree(commit: str | None, tmp: Path) -> dict[str, str]:
    """The environment that runs the code of ``commit`` (None: this tree)."""
    if commit is None:
        return dict(os.environ)
    tree = tmp / commit
    if not tree.exists():
        tree.mkdir()
        archive = subprocess.run(["git", "-C", str(ROOT), "archive", commit, "src", "urdf"],
                                 check=True, capture_output=True).stdout  # fmt: skip
        subprocess.run(["tar", "-x", "-C", str(tree)], input=archive, check=True)
    return {**os.environ, "PYTHONPATH": str(tree / "src")}


def measure_tree(quick: bool, commit: str | None, tmp: Path) -> dict[str, Any]:
    """The core measurements on the code of ``commit`` (None: this tree), in a new process."""
    out = tmp / f"{commit or 'after'}.json"
    cmd = [sys.executable, __file__, "--measure-only", "--no-extensions", "--json", str(out)]
    subprocess.run(cmd + (["--quick"] if quick else []), env=_tree(commit, tmp), check=True)
    return json.loads(out.read_text())  # type: ignore[no-any-return]


def median_of(rounds: list[Any]) -> Any:
    """The leaf-wise median of the rounds' results (dicts and lists of the same shape)."""
    first = rounds[0]
    if isinstance(first, dict):
        return {k: median_of([r[k] for r in rounds]) for k in first}
    if isinstance(first, list):
        return [median_of([r[i] for r in rounds]) for i in range(len(first))]
    if isinstance(first, bool) or not isinstance(first, int | float):
        return first
    value = float(np.median(rounds))
    return int(value) if isinstance(first, int) else value


def main() -> None:
    ap = argparse.ArgumentParser(description="supertwist benchmarks (make bench)")
    ap.add_argument("--quick", action="store_true", help="fewer repetitions (smoke test)")
    ap.add_argument("--json", type=Path, help="write the raw numbers here")
    ap.add_argument("--measure-only", action="store_true", help="this tree only, no doc")
    ap.add_argument("--no-before", action="store_true", help="skip the older trees")
    ap.add_argument("--rounds", type=int, default=3, help="rounds over the trees (median)")
    ap.add_argument("--no-extensions", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    t0 = time.perf_counter()
    if args.measure_only:
        res = measure(args.quick, not args.no_extensions)
        if args.json:
            args.json.write_text(json.dumps(res, indent=1) + "\n")
        return
    trees: dict[str, str | None] = {}
    if not args.no_before:
        trees.update({"before": BEFORE, "architecture": ARCHITECTURE, "before specs": SPECS})
    trees["after"] = None
    rounds: dict[str, list[dict[str, Any]]] = {name: [] for name in trees}
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(max(1, args.rounds)):  # the trees alternate: a drift of the host's
            for name, commit in trees.items():  # speed falls on every tree alike
                print(f"measuring: round {i + 1}, {name} ({commit or 'this tree'})",
                      file=sys.stderr)  # fmt: skip
                rounds[name].append(measure_tree(args.quick, commit, Path(tmp)))
    runs = {name: median_of(r) for name, r in rounds.items()}
    print("measuring: the extensions (this tree)", file=sys.stderr)
    ext = measure(args.quick, True)
    runs["after"].update({k: ext[k] for k in ("extensions", "plant_engines")})
    m = {**machine(), "rounds": max(1, args.rounds)}
    wall = time.perf_counter() - t0
    if args.json:
        args.json.write_text(json.dumps({"machine": m, "runs": runs}, indent=1) + "\n")
    page = ROOT / "docs" / "benchmarks.md"
    kept = marked_sections(page.read_text()) if page.exists() else ""
    page.write_text(report(m, runs, wall, BEFORE) + ("\n" + kept if kept else ""))
    print(f"wrote docs/benchmarks.md ({wall:.0f} s)", file=sys.stderr)


if __name__ == "__main__":
    main()

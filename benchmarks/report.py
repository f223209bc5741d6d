"""docs/benchmarks.md from the measurements of run_benchmarks.py (tables, goals, reading)."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

GOALS = {"panda": 2.0, "paper": 3.0}


def simulated(sc: Any) -> tuple[Any, bool]:
    """``st.simulate(sc)``, or the partial result of a run that lost control: (result, diverged)."""
    import supertwist as st

    try:
        return st.simulate(sc), False
    except st.SimulationError as exc:
        return exc.result, True  # type: ignore[attr-defined]


def _yes(ok: bool) -> str:
    return "yes" if ok else "**no**"


def _latency(runs: dict[str, dict[str, Any]]) -> list[str]:
    L = [
        "## (a) controller + observer update latency",
        "",
        "`ctrl.update(t, y, qd, vd, ad)` of the scenario's NTSTC + HOSM observer (validation,",
        "one ABA for the observer, one RNEA for the torque, saturation) against one `pin.rnea` +",
        "one `pin.aba` with the same arguments. Goals: ratio <= 2.0 on the panda, <= 3.0 on the",
        "paper arm. The updates replay a recorded closed-loop run, whose samples are taken out",
        "of its arrays before the clock starts (every tree alike; until this release the",
        "timed loop also indexed them, about 0.3 us a call).",
        "",
        "| code | robot | update [us] | rnea + aba [us] | ratio | goal | met |",
        "|---|---|---|---|---|---|---|",
    ]
    for label, res in runs.items():
        for rb in ("paper", "panda"):
            a = res[f"latency_{rb}"]
            g = GOALS[rb]
            L.append(
                f"| {label} | {rb} ({a['dof']} DOF) | {a['update_us']:.2f} | "
                f"{a['pin_pair_us']:.2f} | {a['ratio']:.2f} | <= {g} | {_yes(a['ratio'] <= g)} |"
            )
    return L


def _throughput(runs: dict[str, dict[str, Any]]) -> list[str]:
    L = [
        "",
        "## (b) closed-loop throughput, paper scenario",
        "",
        "`simulate` (NTSTC + HOSM, RK4 plant, every signal recorded) against the hand-written",
        "NumPy loop of `benchmarks/reference_loop.py` (crba + solve, computeCoriolisMatrix,",
        "per-joint Python math, plain RK4), same process, same scenario. Goal: ratio >= 10.",
        "",
        "| code | steps | simulate [steps/s] | hand-written [steps/s] | ratio | met | "
        "max diff q [rad] | v [rad/s] | v_hat [rad/s] | tau [N m] |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for label, res in runs.items():
        b = res["throughput"]
        d = b["max_diff"]
        L.append(
            f"| {label} | {b['steps']} | {b['lib_steps_per_s']:,.0f} | "
            f"{b['ref_steps_per_s']:,.0f} | {b['ratio']:.1f} | {_yes(b['ratio'] >= 10)} | "
            f"{d['q']:.1e} | {d['v']:.1e} | {d['v_hat']:.1e} | {d['tau']:.1e} |"
        )
    L += [
        "",
        "The math is the same except `solve(M, .)` against ABA and `M a + C v + G` against RNEA",
        "(1e-15 apart): the positions agree to the printed max diff. The velocities and torques",
        "differ more at isolated samples: an ulp at a sign switch of the observer or of the",
        "super-twisting integrator moves that switch by one period (a step of about `2 k2 dt M`),",
        "and the converging law's `sig(s)^(1/3)` is steeper at a switch than `sig(s)^(1/2)`.",
    ]
    return L


def _scaling(runs: dict[str, dict[str, Any]]) -> list[str]:
    L = [
        "",
        "## (c) step cost against the number of joints",
        "",
        "Generic scenario per robot (small sinusoid about the reference posture, NTSTC + HOSM,",
        "dt = 1e-4 s, 0.2 s). `update` latency and the full closed-loop step (`simulate`: 4 ABA",
        "of the plant + the controller step + recording). The chains are generated with 0.1 m,",
        "0.3 kg links: with the default 0.3 m, 1 kg links a 24-link chain (7.2 m upright)",
        "needs more than its 200 N m limits, falls, and its replay would time the fault path",
        "instead of an update. The max error of the replayed run shows each one tracks.",
        "",
        "| code | robot | DOF | update [us] | rnea + aba [us] | ratio | simulate step [us] | "
        "max error of the replayed run [rad] |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for label, res in runs.items():
        for r in res["scaling"]:
            L.append(
                f"| {label} | {r['robot']} | {r['dof']} | {r['update_us']:.2f} | "
                f"{r['pin_pair_us']:.2f} | {r['ratio']:.2f} | {r['sim_step_us']:.1f} | "
                f"{r.get('max_error_rad', float('nan')):.1e} |"
            )
    return L


def _extensions(after: dict[str, Any]) -> list[str]:
    L = [
        "",
        "## (d) a new component's cost",
        "",
        "`update` of the worked example's components (examples/extending/: a surface, an",
        "observer and a controller, each one file registered as a plugin) on the `paper` and",
        "`panda` scenarios, interleaved with the built-in NTSTC's. Goal: within 1.5x of a",
        "built-in component.",
        "",
        "| robot | component | update [us] | / built-in ntstc | met |",
        "|---|---|---|---|---|",
    ]
    for r in after.get("extensions", []):
        L.append(
            f"| {r['robot']} | {r['component']} | {r['update_us']:.2f} | {r['ratio']:.2f} | "
            f"{_yes(r['ratio'] <= 1.5)} |"
        )
    return L


def _plant_engines(after: dict[str, Any]) -> list[str]:
    rows = after.get("plant_engines", [])
    if not rows:
        return []
    L = [
        "",
        "## (f) plant engines",
        "",
        "One control period of the true plant alone (`hold` + its step: the scenario's own",
        "period, `plant_substeps = 1`), replaying the torques of a recorded closed-loop run:",
        "the Pinocchio RK4 plant against the MuJoCo plant built from the same URDF (RK4, the",
        "default; implicitfast for reference, a first-order integrator: docs/sim2sim.md),",
        "interleaved blocks, the median per engine (`benchmarks/plant_engines.py`).",
        "",
        "| scenario | control period [s] | engine | plant per period [us] | / Pinocchio RK4 |",
        "|---|---|---|---|---|",
    ]
    for r in rows:
        L.append(
            f"| {r['scenario']} ({r['dof']} DOF) | {r['control_period']:g} | {r['engine']} | "
            f"{r['period_us']:.1f} | {r['ratio']:.2f} |"
        )
    return L


def report(m: dict[str, Any], runs: dict[str, dict[str, Any]], wall: float, before: str) -> str:
    """The whole page."""
    L = [
        "# Benchmarks",
        "",
        "Written by `make bench` (`.venv/bin/python benchmarks/run_benchmarks.py`). Every ratio",
        "is measured within one process (interleaved blocks, median), so it holds on a loaded",
        "machine better than the absolute times do. *before*: the code before the architecture",
        f"redesign (commit `{before}`); *architecture*: the end of the redesign, before the",
        "converging law and the health checks (commit `b8c213c`); *before specs*: the last",
        "commit before the parameter specs (`03f78df`); *after*: this tree. Each is extracted",
        "by `git archive` and measured by the same script in a process of its own, in the same",
        f"run: {m.get('rounds', 1)} rounds over the four trees, each number the median over the",
        "rounds, so that a drift of the host's speed falls on every tree alike.",
        "",
        "## Machine",
        "",
        f"- CPU: {m['cpu']}, {m['cores']} cores ({m['platform']})",
        f"- Python {m['python']}, NumPy {m['numpy']}, pin {m['pin']}, numba {m['numba']}",
        f"- total wall time of this run: {wall:.0f} s",
        "",
    ]
    L += _latency(runs) + _throughput(runs) + _scaling(runs)
    if "after" in runs:
        L += _extensions(runs["after"]) + _plant_engines(runs["after"])
    L += [
        "",
        "## What changed between the rows",
        "",
        "- *before*: hand-fused kernels special-cased for the built-in surfaces and the HOSM",
        "  observer (a per-joint numba twin of each NumPy kernel; a fused simulate loop that read",
        "  the controller's private arrays); any other component fell onto a slower generic path.",
        "- *architecture*: each per-joint equation is written once (numba compiles the same Python",
        "  source; `SUPERTWIST_JIT=0` runs it uncompiled). A controller's period is one kernel",
        "  composed at construction from its observer's step, its surface and its law, so every",
        "  registered component runs on it; `simulate` drives the public fast-step protocol",
        "  (`advance`, `signals`): per period one ABA + the period kernel + one RNEA + the",
        "  saturation kernel for the controller, one record kernel, and the plant's 4 ABA with",
        "  the RK4 stage kernels between them.",
        "- *after*: the converging law (a power of 1/3 and the drift band per joint) and the",
        "  health checks inside the period kernel (innovation, sample replacement, the clamps of",
        "  the estimates and the integrators, fault counting: 4 more kernel arguments and a",
        "  dozen comparisons per joint), the observer's two-sample step, and the fault and gap",
        "  handling around the kernel call; then the cost of the calls cut (the math unchanged):",
        "  the common period is one closure with its arguments bound at reset; the period kernel",
        "  takes 14 arguments (its constants packed in one matrix and one layout vector) where",
        "  it took 22; the torque returned is RNEA's new array, saturated in place, instead of a",
        "  copy; the time is converted to a float before the clock arithmetic (a NumPy scalar `t`",
        "  cost 0.6 us); the kernels keep the GIL (releasing it costs about 60 ns a call) and use",
        "  NumPy's error model (no test per division); `simulate` takes the trajectory rows as",
        "  views made once per block and the plant's RK4 step as one bound closure.",
        "- *after* against *before specs*: the parameters declared once (the kernels read their",
        "  constants by named rows, frozen by numba into the same constants as the literal",
        "  indices), the explicit/implicit and sign/sat choices compiled in (two kernels, no",
        "  flag read per joint), the surface's state update composed into the period (a no-op",
        "  call for a surface without state, compiled inline), a law returning `(u, s)`.",
        "",
    ]
    return "\n".join(L)


def write_marked(path: Path, start: str, end: str, text: str) -> Path:
    """Replace the section from ``start`` to ``end`` (a line each) of ``path`` by ``text``.

    ``text`` holds both markers; the section is appended when the file has none.
    """
    doc = path.read_text()
    if start in doc and end in doc:
        a, b = doc.index(start), doc.index(end) + len(end) + 1
        doc = doc[:a] + text + doc[b:]
    else:
        doc = doc.rstrip("\n") + "\n\n" + text
    path.write_text(doc)
    return path


def marked_sections(doc: str) -> str:
    """Every ``<!-- name:start -->`` ... ``<!-- name:end -->`` section of ``doc``, in order.

    The other benchmarks' sections, kept when this script rewrites the page's head.
    """
    return "\n".join(
        m.group(0) + "\n"
        for m in re.finditer(r"^<!-- ([\w-]+):start -->\n.*?^<!-- \1:end -->$", doc, re.S | re.M)
    )

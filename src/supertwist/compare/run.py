"""``supertwist compare``: several controllers on one scenario, same plant, disturbance and sensor.

Each worker process loads the scenario once and swaps only the controller
(:meth:`Scenario.make_controller` + ``simulate(sc, controller=...)``), so every controller sees
the identical plant, disturbance, sensor noise sequence, trajectory and initial state. Writes
``comparison.csv``, ``comparison.md`` and the figures of :mod:`supertwist.compare.plot`
(``comparison_ranked.png``, ``comparison_error.png``, ``comparison_torque.png``).

Oracle controllers (``uses_oracle``: they read the plant's true velocity, e.g.
``ctc-pd-oracle``) are labelled "oracle" in every output: they are not position-only.
"""

from __future__ import annotations

import math
import os
import sys
import time
import traceback
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from ..analysis.metrics import compute_metrics
from ..analysis.status import classify
from ..control.registry import CONTROLLERS
from ..errors import ConfigError, SimulationError
from ..scenarios import Scenario, load_scenario
from .plot import plot_comparison
from .report import to_csv, to_markdown, write_text
from .rows import DEFAULT_CONTROLLERS, PER_JOINT, Comparison, ComparisonRow

__all__ = ["DEFAULT_CONTROLLERS", "Comparison", "ComparisonRow", "compare"]


#: at most this many samples per curve in the figures
_PLOT_POINTS = 4000

_WORKER: dict[str, Any] = {}


def _init_worker(source: str, overrides: list[str] | dict[str, Any] | None) -> None:
    import warnings

    from ..errors import MissingMeshWarning

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MissingMeshWarning)
        _WORKER["sc"] = load_scenario(source, overrides)


def _run_in_worker(name: str) -> ComparisonRow:
    return _run(_WORKER["sc"], name)


def _downsample(x: np.ndarray, m: int) -> np.ndarray:
    step = max(1, int(math.ceil(x.shape[0] / m)))
    return x[::step].copy()


def _run(sc: Scenario, name: str) -> ComparisonRow:
    """Simulate one controller on the scenario; never raises for a failing closed loop."""
    try:
        ctrl = sc.make_controller(name)
    except Exception as exc:  # a bad gain table: report it in the row
        return ComparisonRow(name, False, "error", message=f"{type(exc).__name__}: {exc}")
    oracle = bool(getattr(ctrl, "uses_oracle", False))
    t0 = time.perf_counter()
    try:
        r = _simulate(sc, ctrl)
    except SimulationError as exc:
        part = getattr(exc, "result", None)
        row = ComparisonRow(
            name,
            oracle,
            "diverged",
            diverged_at=float(exc.time) if exc.time is not None else None,
            wall_time_s=time.perf_counter() - t0,
            message=str(exc).splitlines()[0],
        )
        if part is not None and len(part.t) > 1:
            row.t = _downsample(part.t, _PLOT_POINTS)
            row.error = _downsample(part.error, _PLOT_POINTS)
            row.tau = _downsample(part.tau, _PLOT_POINTS)
        return row
    except Exception as exc:  # pragma: no cover - a bug, not a closed-loop failure
        return ComparisonRow(
            name,
            oracle,
            "error",
            wall_time_s=time.perf_counter() - t0,
            message=f"{type(exc).__name__}: {exc}\n{traceback.format_exc()}",
        )
    m = compute_metrics(r)
    metrics = {k: list(getattr(m, k)) for k in PER_JOINT}
    st = classify(r, sc.plant.effort_limits, m, resolution=float(sc.sensor.resolution))
    return ComparisonRow(
        name,
        oracle,
        st.status,
        metrics=metrics,
        message="" if st.ok else st.reason,
        wall_time_s=float(r.meta.get("wall_time_s", float("nan"))),
        t=_downsample(r.t, _PLOT_POINTS),
        error=_downsample(r.error, _PLOT_POINTS),
        tau=_downsample(r.tau, _PLOT_POINTS),
    )


def _simulate(sc: Scenario, ctrl: Any) -> Any:
    from ..sim.simulate import simulate

    return simulate(sc, controller=ctrl)


# ---------------------------------------------------------------------------- public
def check_controller_names(names: Sequence[str]) -> list[str]:
    """The names, validated against the registry (ConfigError listing the valid ones)."""
    names = [str(x).strip() for x in names if str(x).strip()]
    if not names:
        raise ConfigError(f"no controllers given; valid: {', '.join(sorted(CONTROLLERS))}")
    unknown = [x for x in names if x not in CONTROLLERS]
    if unknown:
        raise ConfigError(
            f"unknown controller(s) {', '.join(map(repr, unknown))}; valid: "
            f"{', '.join(sorted(CONTROLLERS))}"
        )
    dup = sorted({x for x in names if names.count(x) > 1})
    if dup:
        raise ConfigError(f"controller(s) listed twice: {', '.join(dup)}")
    return names


def compare(
    scenario: str | Path | Scenario,
    controllers: Sequence[str] | None = None,
    out: str | Path | None = None,
    *,
    jobs: int | None = None,
    overrides: list[str] | dict[str, Any] | None = None,
    figures: bool = True,
    stream: TextIO | None = None,
) -> Comparison:
    """Run several controllers on one scenario and write the comparison.

    Args:
        scenario: built-in name, TOML path (run in parallel worker processes), or a built
            :class:`Scenario` (run in this process, one controller after the other).
        controllers: registered names (default :data:`DEFAULT_CONTROLLERS`).
        out: output directory (default ``results/compare-<scenario>``); None with a Scenario
            object and no ``out`` writes nothing.
        jobs: worker processes (default ``os.cpu_count()``; capped at the number of
            controllers).
        overrides: ``["key=value"]`` or a nested dict applied to a name or path.
        figures: draw the figures.
        stream: where the progress lines go (default stderr; None-like: ``io.StringIO()``).

    Returns:
        The :class:`Comparison` (rows in the order given).

    Raises:
        ConfigError: unknown controller names (listing the valid ones) or a bad scenario.
    """
    names = check_controller_names(list(controllers or DEFAULT_CONTROLLERS))
    stream = stream if stream is not None else sys.stderr
    if isinstance(scenario, Scenario):
        sc = scenario
        label = sc.name
    else:
        sc = load_scenario(scenario, overrides)  # validate before starting any worker
        label = sc.name
    jobs = max(1, min(int(jobs or os.cpu_count() or 1), len(names)))
    rows: dict[str, ComparisonRow] = {}
    t0 = time.perf_counter()
    report = _progress(rows, len(names), stream)
    if isinstance(scenario, Scenario) or jobs == 1:
        for name in names:
            report(_run(sc, name))
    else:
        _run_parallel(str(scenario), overrides, names, jobs, report)
    ordered = [rows[n] for n in names]
    comp = Comparison(label, list(sc.robot.joint_names), ordered, None, [])
    if out is None and isinstance(scenario, Scenario):
        return comp
    d = Path(out) if out is not None else Path("results") / f"compare-{Path(str(label)).stem}"
    d.mkdir(parents=True, exist_ok=True)
    comp.directory = d
    comp.files.append(write_text(d / "comparison.csv", to_csv(comp)))
    comp.files.append(write_text(d / "comparison.md", to_markdown(comp, time.perf_counter() - t0)))
    if figures:
        comp.files.extend(plot_comparison(comp, d))
    return comp


def _progress(
    rows: dict[str, ComparisonRow], total: int, stream: TextIO
) -> Callable[[ComparisonRow], None]:
    """A function that stores a finished row in ``rows`` and prints one progress line."""

    def report(row: ComparisonRow) -> None:
        rows[row.controller] = row
        if row.completed:
            rms = ", ".join(f"{x:.2e}" for x in row.metrics["rms_error"])  # type: ignore[str-format]
            what = f"rms error [{rms}] rad" + ("" if row.status == "ok" else f"  {row.status}")
        elif row.status == "diverged":
            what = f"DIVERGED at t = {row.diverged_at:g} s"
        else:
            what = f"ERROR {row.message.splitlines()[0]}"
        print(
            f"[{len(rows)}/{total}] {row.label:24s} {what}  ({row.wall_time_s:.1f} s)",
            file=stream,
            flush=True,
        )

    return report


def _run_parallel(
    source: str,
    overrides: list[str] | dict[str, Any] | None,
    names: list[str],
    jobs: int,
    report: Callable[[ComparisonRow], None],
) -> None:
    """Run the controllers ``names`` in ``jobs`` processes, reporting each row as it finishes."""
    with ProcessPoolExecutor(
        max_workers=jobs, initializer=_init_worker, initargs=(source, overrides)
    ) as ex:
        futs: dict[Future[ComparisonRow], str] = {
            ex.submit(_run_in_worker, name): name for name in names
        }
        pending = set(futs)
        while pending:
            done, pending = wait(pending, return_when=FIRST_COMPLETED)
            for f in done:
                try:
                    report(f.result())
                except Exception as exc:  # a worker died: keep the others
                    report(ComparisonRow(futs[f], False, "error", message=repr(exc)))

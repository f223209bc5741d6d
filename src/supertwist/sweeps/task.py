"""One sweep task, as it runs on a worker: rebuild each draw's scenario, run its controllers.

A task receives plain data only: the resolved base configuration (a dict of TOML values), the
scenario label and its work items (draw number, seed, sampled values, overrides, controllers).
It rebuilds each draw's :class:`~supertwist.Scenario` from that configuration on the worker
(no Pinocchio object crosses a process boundary), runs every controller on the same draw and
returns one row per (draw, controller): the columns of ``draws.parquet``.
"""

from __future__ import annotations

import math
import time
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..analysis.metrics import compute_metrics
from ..analysis.status import classify
from ..errors import MissingMeshWarning, RunawayWarning, SimulationError
from ..scenarios.build import Scenario, build_scenario
from ..sim.simulate import simulate
from .draws import draw_config

__all__ = ["WorkItem", "result_columns", "run_chunk", "run_item"]


@dataclass
class WorkItem:
    """The controllers still to run on one draw.

    Attributes:
        draw: draw number.
        seed: the draw's seed.
        values: sampled values per column.
        overrides: the draw's ``key=value`` overrides of the base configuration.
        controllers: registered controller names.
    """

    draw: int
    seed: int
    values: dict[str, float]
    overrides: list[str]
    controllers: list[str] = field(default_factory=list)


def result_columns(n: int) -> list[tuple[str, str]]:
    """``(name, kind)`` of the result columns for ``n`` joints (kind: f, i, s, b)."""
    cols = [
        ("status", "s"),
        ("converged", "b"),
        ("converged_rms", "b"),
        ("oracle", "b"),
        ("diverged_at", "f"),
        ("faults", "i"),
        ("saturated_fraction", "f"),
    ]
    for metric in ("rms_error", "max_error"):
        cols += [(f"{metric}_j{j + 1}", "f") for j in range(n)]
    return cols + [
        ("rms_worst", "f"),
        ("max_worst", "f"),
        ("control_tv", "f"),
        ("peak_torque_ratio", "f"),
        ("convergence_time", "f"),
        ("wall_time_s", "f"),
        ("message", "s"),
    ]


def _empty(n: int) -> dict[str, Any]:
    """A row with every result null (a value that does not exist is null, not NaN)."""
    row: dict[str, Any] = dict.fromkeys((k for k, _ in result_columns(n)), None)
    row.update(converged=False, converged_rms=False, oracle=False, message="")
    return row


def _fill_metrics(row: dict[str, Any], sc: Scenario, result: Any) -> None:
    m = compute_metrics(result)
    n = len(m.rms_error)
    for j in range(n):
        row[f"rms_error_j{j + 1}"] = float(m.rms_error[j])
        row[f"max_error_j{j + 1}"] = float(m.max_error[j])
    row["rms_worst"] = float(max(m.rms_error))
    row["max_worst"] = float(max(m.max_error))
    row["control_tv"] = float(sum(m.control_tv))
    limits = np.asarray(sc.robot.effort_limits, dtype=float)
    peak = np.asarray(m.max_torque, dtype=float)
    ratio = np.where(limits > 0, peak / np.where(limits > 0, limits, 1.0), np.nan)
    row["peak_torque_ratio"] = float(np.nanmax(ratio)) if np.any(limits > 0) else None
    times = [float("nan") if t is None else float(t) for t in m.convergence_time]
    finite = all(math.isfinite(t) for t in times)
    row["convergence_time"] = float(max(times)) if finite else None
    # converged: every joint within the tolerance over the whole metrics window (second half)
    st = classify(result, sc.plant.effort_limits, m, resolution=float(sc.sensor.resolution))
    row["converged"], row["converged_rms"] = st.converged, st.converged_rms
    row["status"] = st.status
    row["faults"] = len(st.faults)
    row["saturated_fraction"] = max(st.saturated_in_window.values(), default=0.0)
    if not st.ok:
        row["message"] = st.reason


def run_one(sc: Scenario, name: str) -> dict[str, Any]:
    """Simulate controller ``name`` on the built draw; the result columns (never raises)."""
    n = sc.robot.dof
    row = _empty(n)
    t0 = time.perf_counter()
    try:
        ctrl = sc.make_controller(name)
        row["oracle"] = bool(getattr(ctrl, "uses_oracle", False))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RunawayWarning)  # (the status says it)
            result = simulate(sc, controller=ctrl, feasibility=False)
        _fill_metrics(row, sc, result)
    except SimulationError as exc:
        row["status"] = "diverged"
        row["diverged_at"] = float(exc.time) if exc.time is not None else None
        row["message"] = str(exc).splitlines()[0]
    except Exception as exc:  # a bad gain table or a bug: reported in the row
        row["status"] = "error"
        row["message"] = f"{type(exc).__name__}: {exc}".splitlines()[0]
    row["wall_time_s"] = time.perf_counter() - t0
    return row


#: the nominal robots this worker process has loaded (every draw of a sweep shares one)
_ROBOTS: dict[Any, Any] = {}


def run_item(base: dict[str, Any], label: str, item: WorkItem) -> list[dict[str, Any]]:
    """The rows of one draw: its scenario rebuilt from ``base`` + overrides, each controller."""
    head = {"draw": item.draw, "seed": item.seed, **item.values}
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", MissingMeshWarning)
            sc = build_scenario(draw_config(base, item.overrides), label, _ROBOTS)
    except Exception as exc:  # an invalid sampled value: every controller's row says so
        n = len(base.get("initial", {}).get("v0", []))  # (q0 may be symbolic)
        rows = []
        for name in item.controllers:
            row = _empty(n) | head | {"controller": name, "status": "error"}
            row["message"] = f"{type(exc).__name__}: {exc}".splitlines()[0]
            rows.append(row)
        return rows
    return [head | {"controller": name} | run_one(sc, name) for name in item.controllers]


def run_chunk(base: dict[str, Any], label: str, items: Sequence[WorkItem]) -> list[dict[str, Any]]:
    """One Dask task: the rows of every (draw, controller) of ``items``."""
    rows: list[dict[str, Any]] = []
    for item in items:
        rows.extend(run_item(base, label, item))
    return rows

"""Tracking, estimation and control-effort metrics of a run (``metrics.json``)."""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..sim.result import SimResult

__all__ = ["Metrics", "compute_metrics", "settling_time"]

#: default tolerance of the convergence times [rad] (position error) and [rad/s] (observer)
DEFAULT_TOLERANCE = 5e-3


def settling_time(t: np.ndarray, err: np.ndarray, tol: float) -> list[float | None]:
    """Per column: the first time after which ``|err| <= tol`` for the rest of the run.

    Returns None for a column that is outside the tolerance at the last sample.
    """
    out: list[float | None] = []
    for j in range(err.shape[1]):
        outside = np.flatnonzero(np.abs(err[:, j]) > tol)
        if outside.size == 0:
            out.append(float(t[0]))
        elif outside[-1] == len(t) - 1:
            out.append(None)
        else:
            out.append(float(t[outside[-1] + 1]))
    return out


@dataclass
class Metrics:
    """The metrics of a run, the keys of ``metrics.json`` (docs/scenarios.md shows measured ones).

    Lists are per joint; the errors are taken over the second half of the run.

    Attributes:
        rms_error: rms of q - q_des [rad].
        max_error: max ``|q - q_des|`` [rad].
        rms_velocity_error: rms of v - v_des [rad/s].
        rms_velocity_estimation_error: rms of v_hat - v [rad/s].
        convergence_time: first time after which ``|q - q_des| <= convergence_tolerance`` [s]
            (None: not converged).
        control_tv: total variation of tau, ``sum |tau[k+1] - tau[k]|`` [N m] (chattering).
        max_torque: max ``|tau|`` over the whole run [N m].
        steps: control periods simulated.
        wall_time_s: wall-clock time of the simulation [s].
        steps_per_s: steps / wall_time_s.
        convergence_tolerance: the tolerance of ``convergence_time`` [rad].
        observer_convergence_time: first time after which ``|v_hat - v| <= convergence_tolerance``
            [rad/s] and ``|q_hat - q| <= convergence_tolerance`` [rad] for good [s].
        window: [start, end] of the window of the error metrics [s].
        status: what the run's outcome was (``supertwist.analysis.status``: ``status``,
            ``converged``, ``saturated``, ``faults``, ``reason``, ...), where it was classified
            (``supertwist run`` does), else None.
        limit: the joint stops the plant reached, in the order of first contact: per stop its
            ``joint``, ``side`` (lower/upper), ``time`` of the first contact [s], ``position``
            (the limit) [rad] and ``max_overshoot`` [rad] (empty: no stop reached).
        plant_engine: the plant engine of the run (``pinocchio`` or ``mujoco``).
    """

    rms_error: list[float]
    max_error: list[float]
    rms_velocity_error: list[float]
    rms_velocity_estimation_error: list[float]
    convergence_time: list[float | None]
    control_tv: list[float]
    max_torque: list[float]
    steps: int
    wall_time_s: float
    steps_per_s: float
    convergence_tolerance: float
    observer_convergence_time: list[float | None]
    window: list[float]
    status: dict[str, Any] | None = None
    limit: list[dict[str, Any]] = field(default_factory=list)
    plant_engine: str = "pinocchio"

    def to_dict(self) -> dict[str, Any]:
        """Plain dict (JSON-ready)."""
        return asdict(self)

    def save(self, path: str | Path) -> Path:
        """Write ``metrics.json`` (``path`` is a directory or a file name)."""
        p = Path(path)
        if p.suffix != ".json":
            p = p / "metrics.json"
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(json.dumps(self.to_dict(), indent=2) + "\n")
        return p

    @classmethod
    def load(cls, path: str | Path) -> Metrics:
        """Read ``metrics.json``."""
        p = Path(path)
        if p.is_dir():
            p = p / "metrics.json"
        return cls(**json.loads(p.read_text()))


def _rms(x: np.ndarray) -> list[float]:
    return [float(v) for v in np.sqrt(np.mean(x**2, axis=0))]


def compute_metrics(result: SimResult, tolerance: float = DEFAULT_TOLERANCE) -> Metrics:
    """Metrics of a run; the error metrics use the second half ``t >= t_end / 2``.

    Args:
        result: the recorded run.
        tolerance: of the convergence times [rad] and [rad/s].
    """
    t = result.t
    half = t >= 0.5 * t[-1]
    e = result.error
    obs_err = np.maximum(np.abs(result.v_hat - result.v), np.abs(result.q_hat - result.q))
    wall = float(result.meta.get("wall_time_s", float("nan")))
    steps = int(result.meta.get("steps", len(t) - 1))
    return Metrics(
        rms_error=_rms(e[half]),
        max_error=[float(v) for v in np.abs(e[half]).max(axis=0)],
        rms_velocity_error=_rms(result.velocity_error[half]),
        rms_velocity_estimation_error=_rms((result.v_hat - result.v)[half]),
        convergence_time=settling_time(t, e, tolerance),
        control_tv=[float(v) for v in np.abs(np.diff(result.tau[half], axis=0)).sum(axis=0)],
        max_torque=[float(v) for v in np.abs(result.tau).max(axis=0)],
        steps=steps,
        wall_time_s=wall,
        steps_per_s=float(steps / wall) if wall > 0 else float("nan"),
        convergence_tolerance=float(tolerance),
        observer_convergence_time=settling_time(t, obs_err, tolerance),
        window=[float(t[half][0]), float(t[-1])],
        limit=[dict(e) for e in result.meta.get("limit", [])],
        plant_engine=str(result.meta.get("plant_engine", "pinocchio")),
    )

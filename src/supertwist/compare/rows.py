"""The comparison's data: one row per controller, and the names of its columns."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

__all__ = ["DEFAULT_CONTROLLERS", "PER_JOINT", "UNITS", "Comparison", "ComparisonRow"]

#: what ``supertwist compare`` runs without ``--controllers``
DEFAULT_CONTROLLERS = (
    "ntstc",
    "ntstc-accel",
    "ntstc-paper",
    "cta",
    "ntstc-levant",
    "stc-linear",
    "ntsm-sign",
    "smc-sign",
    "smc-sat",
    "ctc-pd-hosm",
    "ctc-pd-oracle",
)

#: per-joint metrics, in the column order of comparison.csv
PER_JOINT = (
    "rms_error",
    "max_error",
    "convergence_time",
    "control_tv",
    "max_torque",
    "rms_velocity_estimation_error",
)
#: the unit of each per-joint metric
UNITS = {
    "rms_error": "rad",
    "max_error": "rad",
    "convergence_time": "s",
    "control_tv": "N m",
    "max_torque": "N m",
    "rms_velocity_estimation_error": "rad/s",
}


@dataclass
class ComparisonRow:
    """One controller's outcome.

    Attributes:
        controller: registered name.
        oracle: True when it read the plant's true velocity (not position-only).
        status: what the run's outcome was (:mod:`supertwist.analysis.status`): ``"ok"``
            (it tracked), ``"saturated"``, ``"not-converged"``, ``"fault"``, ``"diverged"``
            (the closed loop blew up), or ``"error"`` (the controller could not be built).
        diverged_at: time of the divergence [s] (None unless diverged).
        metrics: per-joint lists of :data:`PER_JOINT` (empty unless ok).
        wall_time_s: wall time of the simulation [s].
        message: the failure, if any.
        t: plot time grid [s]; error: q - q_des [rad]; tau: torque [N m] (downsampled).
    """

    controller: str
    oracle: bool
    status: str
    diverged_at: float | None = None
    metrics: dict[str, list[float | None]] = field(default_factory=dict)
    wall_time_s: float = float("nan")
    message: str = ""
    t: np.ndarray | None = None
    error: np.ndarray | None = None
    tau: np.ndarray | None = None

    @property
    def completed(self) -> bool:
        """True when the run finished (its metrics exist), whatever its status."""
        return self.status not in ("diverged", "error")

    @property
    def label(self) -> str:
        """Name for tables and legends (oracles marked)."""
        return f"{self.controller} (oracle)" if self.oracle else self.controller

    def finite(self) -> bool:
        """True when ok and every metric is a finite number (a convergence time exists)."""
        if not self.completed:
            return False
        vals = [x for k in PER_JOINT for x in self.metrics.get(k, [None])]
        return all(x is not None and math.isfinite(x) for x in vals) and math.isfinite(
            self.wall_time_s
        )


@dataclass
class Comparison:
    """What :func:`compare` wrote."""

    scenario: str
    joint_names: list[str]
    rows: list[ComparisonRow]
    directory: Path | None
    files: list[Path]

"""What a run's outcome was, in one word and its reasons: ``ok`` only when it tracked.

Every command that reports runs (``run``, ``compare``, ``sweep``) classifies them the same way:

* ``diverged``: the run stopped (non-finite state or torque, the plant's bounds, a runaway with
  ``strict``);
* ``fault``: a joint was in fault when the run ended (a fault that cleared is listed, not a
  failure);
* ``not-converged``: some joint left the tolerance in the metrics window (the second half of the
  run): ``max |q - q_des| > tolerance``;
* ``saturated``: it converged, but a joint's torque sat at its limit for more than
  :data:`SATURATION_FRACTION` of the window;
* ``ok``: it converged with the torque within its limits.

The tolerance is stated in radians and, for an encoder of known resolution, in counts. The
stricter rms criterion (worst-joint rms <= :data:`RMS_TOLERANCE`) is reported beside it.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from ..sim.result import SimResult
from .metrics import DEFAULT_TOLERANCE, Metrics, compute_metrics

__all__ = ["RMS_TOLERANCE", "SATURATION_FRACTION", "STATUSES", "RunStatus", "classify"]

#: the words, worst first
STATUSES = ("diverged", "fault", "not-converged", "saturated", "ok")
#: the rms criterion reported beside the max one [rad]
RMS_TOLERANCE = 1e-3
#: more of the metrics window than this with a torque at its limit is "saturated"
SATURATION_FRACTION = 0.01


@dataclass
class RunStatus:
    """A run's outcome.

    Attributes:
        status: one of :data:`STATUSES`.
        converged: every joint within ``tolerance`` over the metrics window (max criterion).
        converged_rms: worst-joint rms within ``rms_tolerance`` over the window.
        tolerance: the max criterion [rad].
        tolerance_counts: the same in encoder counts (None: resolution unknown).
        rms_tolerance: the rms criterion [rad].
        saturated: joint -> fraction of the whole run with the torque at its limit (the joints
            that reached it).
        saturated_in_window: joint -> the same fraction over the metrics window.
        faults: the faults of the run (joint, start, end [s] or None when still in fault,
            flags).
        reason: the status in words.
    """

    status: str
    converged: bool
    converged_rms: bool
    tolerance: float
    tolerance_counts: float | None
    rms_tolerance: float
    saturated: dict[str, float] = field(default_factory=dict)
    saturated_in_window: dict[str, float] = field(default_factory=dict)
    faults: list[dict[str, Any]] = field(default_factory=list)
    reason: str = ""

    def to_dict(self) -> dict[str, Any]:
        """Plain dict (JSON-ready)."""
        return asdict(self)

    @property
    def ok(self) -> bool:
        """True when the status is ``ok``."""
        return self.status == "ok"


def _saturation(tau: np.ndarray, limits: np.ndarray, names: list[str]) -> dict[str, float]:
    at = np.abs(tau) >= np.where(np.isfinite(limits), limits, np.inf) * (1.0 - 1e-9)
    frac = at.mean(axis=0) if at.size else np.zeros(len(names))
    return {names[j]: float(frac[j]) for j in range(len(names)) if frac[j] > 0}


def classify(
    result: SimResult,
    effort_limits: Any,
    metrics: Metrics | None = None,
    *,
    tolerance: float = DEFAULT_TOLERANCE,
    rms_tolerance: float = RMS_TOLERANCE,
    resolution: float = 0.0,
) -> RunStatus:
    """The status of a run (see the module docstring).

    Args:
        result: the run (partial, with ``meta["failure"]``, for a diverged one).
        effort_limits: the torque limits [N m] per joint (inf: none).
        metrics: its metrics, if already computed.
        tolerance: the max criterion [rad].
        rms_tolerance: the rms criterion [rad].
        resolution: the encoder's quantum [rad] (0: unknown), to state the tolerance in counts.
    """
    names = list(result.meta.get("joint_names") or [str(j) for j in range(result.dof)])
    lim = np.broadcast_to(np.asarray(effort_limits, dtype=float), (result.dof,))
    counts = float(tolerance / resolution) if resolution > 0 else None
    faults = [dict(f) for f in result.meta.get("faults", [])]
    sat = _saturation(result.tau, lim, names)

    def status_of(
        word: str, conv: bool, conv_rms: bool, window: dict[str, float], why: str
    ) -> RunStatus:
        return RunStatus(word, conv, conv_rms, float(tolerance), counts, float(rms_tolerance),
                         sat, window, faults, why)  # fmt: skip

    if result.meta.get("failure") or len(result.t) < 2:
        why = str(result.meta.get("failure", "the run did not finish")).splitlines()[0]
        return status_of("diverged", False, False, {}, why)
    m = metrics if metrics is not None else compute_metrics(result, tolerance)
    half = result.t >= m.window[0]
    sat_w = _saturation(result.tau[half], lim, names)
    converged = bool(np.all(np.asarray(m.max_error) <= tolerance))
    conv_rms = bool(max(m.rms_error) <= rms_tolerance)
    latched = [f for f in faults if f.get("end") is None]
    worst = int(np.argmax(m.max_error))
    if latched:
        status = "fault"
        reason = "in fault at the end: " + ", ".join(
            f"{f['joint']} from t = {f['start']:.4g} s" for f in latched
        )
    elif not converged:
        status = "not-converged"
        reason = (
            f"{names[worst]} reached {m.max_error[worst]:.3g} rad from its reference in the "
            f"window (tolerance {tolerance:g} rad)"
        )
    elif any(v > SATURATION_FRACTION for v in sat_w.values()):
        status = "saturated"
        reason = "torque at its limit in the window: " + ", ".join(
            f"{k} {v:.1%}" for k, v in sat_w.items() if v > SATURATION_FRACTION
        )
    else:
        status, reason = "ok", f"within {tolerance:g} rad over the window"
    return status_of(status, converged, conv_rms, sat_w, reason)

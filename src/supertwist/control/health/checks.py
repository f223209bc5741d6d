"""Health of a controller: innovation, estimate bounds, rejected samples, faults.

Every period the controller's period kernel checks, per joint:

* the **innovation** ``|y - q_hat|`` (the new measurement against the observer's estimate of
  the same instant) against a threshold derived from the observer's precision at the period
  and the sensor's noise level (flag :data:`HIGH_INNOVATION`);
* a measurement that jumps beyond :attr:`HealthBounds.reject` (an absurd sample), or that
  repeats the previous one exactly while the estimated velocity says the joint moves by more
  than the encoder's quantum (a stale sample): the law then uses the observer's prediction
  instead and the observer is not corrected by it (flag :data:`SAMPLE_REPLACED`);
* the estimates v_hat and d_hat and the law's integrator against physically derived bounds:
  they are clamped there (flags :data:`V_CLAMPED`, :data:`D_CLAMPED`, :data:`W_CLAMPED`).

A joint whose disturbance estimate sits at its bound, or whose samples are replaced, for
:attr:`HealthBounds.fault_periods` consecutive periods is in **fault** (a frozen encoder, a
blocked joint, a long dropout): the controller then applies its fault reaction.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np

__all__ = [
    "D_CLAMPED",
    "FAULT_FLAGS",
    "HIGH_INNOVATION",
    "NHB",
    "SAMPLE_REPLACED",
    "SATURATED",
    "V_CLAMPED",
    "W_CLAMPED",
    "Health",
    "HealthBounds",
    "HealthConfig",
    "Status",
    "flag_names",
]

#: flag bits of the FLAGS row
V_CLAMPED, D_CLAMPED, W_CLAMPED, HIGH_INNOVATION, SAMPLE_REPLACED, SATURATED = 1, 2, 4, 8, 16, 32
#: the flags that count towards a fault
FAULT_FLAGS = D_CLAMPED | SAMPLE_REPLACED
#: rows of the bounds matrix the kernel reads
HB_V, HB_D, HB_W, HB_THR, HB_REJECT, HB_QUANT, HB_GUARD = range(7)
NHB = 7

Status = Literal["ok", "degraded", "fault"]

_FLAG_NAMES = {
    V_CLAMPED: "velocity estimate at its bound",
    D_CLAMPED: "disturbance estimate at its bound",
    W_CLAMPED: "integrator at its bound",
    HIGH_INNOVATION: "innovation above threshold",
    SAMPLE_REPLACED: "measurement replaced by the prediction (absurd or stale sample)",
    SATURATED: "torque at its limit",
}


def flag_names(bits: int) -> list[str]:
    """The names of the checks a FLAGS value holds."""
    return [v for k, v in _FLAG_NAMES.items() if bits & k]


@dataclass
class HealthBounds:
    """Per-joint bounds and thresholds of the health checks (SI units).

    Attributes:
        v_max: bound of the velocity estimate [rad/s].
        d_max: bound of the disturbance estimate [rad/s^2].
        w_max: bound of the law's integrator [rad/s^2].
        innovation: threshold of ``|y - q_hat|`` [rad].
        reject: a sample further than this from the estimate is replaced [rad].
        quantum: the encoder's resolution [rad] (0: unknown, no stale-sample test).
        guard: the law's integrator is held while ``|e| > guard`` (a blocked joint) [rad]
            (0: off).
        fault_periods: consecutive periods of a fault flag that make a fault.
    """

    v_max: np.ndarray
    d_max: np.ndarray
    w_max: np.ndarray
    innovation: np.ndarray
    reject: np.ndarray
    quantum: np.ndarray
    guard: np.ndarray
    fault_periods: int = 100

    def matrix(self) -> np.ndarray:
        """The (7, n) matrix the period kernel reads."""
        rows = (self.v_max, self.d_max, self.w_max, self.innovation, self.reject, self.quantum,
                self.guard)  # fmt: skip
        return np.ascontiguousarray(np.array(rows, dtype=np.float64))


@dataclass
class HealthConfig:
    """How a controller watches itself and reacts to a fault.

    Attributes:
        noise: the measurement noise's standard deviation [rad] (raises the innovation
            threshold).
        resolution: the encoder's quantum [rad] (raises the threshold; enables the stale-sample
            test).
        threshold_factor: the innovation threshold is this many times the observer's nominal
            precision plus the noise terms.
        fault_periods: consecutive periods of a fault flag that make a fault.
        reaction: on a fault, ``"raise"`` a :class:`~supertwist.FaultError`, ``"hold"`` the last
            torque, or ``"gravity"``: output the nominal gravity torque only.
        windup_guard: hold the law's integrator while ``|e| > windup_guard`` [rad] (a blocked
            joint); 0 disables it.
        max_gap: the longest gap between two updates the controller catches up on [s]; beyond
            it ``gap_policy`` applies.
        gap_policy: ``"reset"`` (restart the observer at the new measurement, keep the law's
            state) or ``"raise"`` (a :class:`~supertwist.FaultError`).
    """

    noise: float = 0.0
    resolution: float = 0.0
    threshold_factor: float = 30.0
    fault_periods: int = 100
    reaction: Literal["raise", "hold", "gravity"] = "gravity"
    windup_guard: float = 0.1
    max_gap: float = 0.1
    gap_policy: Literal["reset", "raise"] = "reset"


@dataclass
class Health:
    """The health report after the last period.

    Attributes:
        status: ``"ok"``, ``"degraded"`` (some check flagged) or ``"fault"``.
        innovation: ``|y - q_hat|`` per joint [rad].
        threshold: its threshold per joint [rad].
        flags: per joint, the names of the checks that flagged this period.
        fault_periods: per joint, consecutive periods with a fault flag.
        faulty_joints: the joints in fault.
        reaction: what the controller does about the fault (``"none"`` without one,
            ``"raise"``, ``"hold"`` or ``"gravity"``).
    """

    status: Status
    innovation: np.ndarray
    threshold: np.ndarray
    flags: list[list[str]] = field(default_factory=list)
    fault_periods: np.ndarray = field(default_factory=lambda: np.zeros(0))
    faulty_joints: list[int] = field(default_factory=list)
    reaction: str = "none"

    @staticmethod
    def from_rows(
        innov: np.ndarray, thr: np.ndarray, flags: np.ndarray, count: np.ndarray, nfault: int,
        reaction: str,
    ) -> Health:  # fmt: skip
        """Build the report from the kernel's rows."""
        bits = flags.astype(np.int64)
        names = [flag_names(int(b)) for b in bits]
        faulty = [int(j) for j in np.flatnonzero(count >= nfault)]
        status: Status = "fault" if faulty else ("degraded" if bits.any() else "ok")
        return Health(status, innov.copy(), thr.copy(), names, count.copy(), faulty, reaction)

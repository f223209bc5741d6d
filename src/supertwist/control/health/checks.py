"""Health of a controller: the flags, the bounds, the configuration and the report.

Every period the controller's period kernel (:mod:`supertwist.control.health.kernel`) tells two
kinds of trouble apart, per joint:

* **sensor faults**: a sample that cannot be the joint's position. A non-finite sample (with
  ``nonfinite = "ride"``), an **absurd** jump (further from the last accepted sample than the
  joint can move in the time since), a **stale** sample (the raw sample of *every* joint
  repeated while the velocity estimate of one of them moves it beyond the encoder's resolution
  in a period: a dropped packet; or one joint's sample repeated for ``stale_time`` while its
  reference moves by more than ``stale_counts`` quanta: a frozen encoder). The joint then
  **rides on the prediction**: the observer runs on its own prediction and the law on the
  predicted position, its integrator held. A ride longer than ``fault_periods`` is a fault
  (``status = "fault"``, an entry of the controller's ``fault_log``); one longer than
  ``ride_time`` takes the **reaction** (``"stop"``: the arm's reference comes to rest, the
  riding joints hold their predicted positions with feedback on the prediction). When the
  samples are healthy again the joint **re-acquires**: its estimates restart at the measurement
  (the velocity from two fresh samples) and the reference is blended back into the trajectory
  over ``reacquire_time``.
* **plant conditions**: a blocked joint, a saturated torque, a disturbance beyond the model's
  bound, a tracking error beyond the windup guard. They are flagged and logged (the
  controller's ``condition_log``), never a reaction: feedback stays on, and the windup guard
  and the saturation anti-windup hold the law's integrator.

The **innovation** ``|y - q_hat|`` is flagged (``degraded``) above a threshold that allows for
the observer's precision, the declared sensor and what the joint has shown: the larger of the
static threshold and ``learn_factor`` times its own rms innovation, learned online
(exponentially weighted over ``learn_time``, ten times slower while flagged, not during a
ride), with hysteresis (the flag clears below half the threshold). An undeclared encoder's
quantisation and a model error that persists are learned; a sudden departure is not.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from ...errors import ConfigError

if TYPE_CHECKING:
    from ...robot import Robot

__all__ = [
    "ABSURD_SAMPLE",
    "D_CLAMPED",
    "FAULT_FLAGS",
    "GUARDED",
    "HIGH_INNOVATION",
    "NHB",
    "NONFINITE_SAMPLE",
    "PLANT_FLAGS",
    "REACQUIRED",
    "REACQUIRING",
    "REACTION",
    "RESTARTED",
    "RESUMED",
    "SAMPLE_REPLACED",
    "SATURATED",
    "SENSOR_FLAGS",
    "STALE_SAMPLE",
    "V_CLAMPED",
    "W_CLAMPED",
    "Health",
    "HealthBounds",
    "HealthConfig",
    "Status",
    "check_config",
    "derive_bounds",
    "flag_names",
]

#: flag bits of the FLAGS row: estimate clamps, innovation, sensor faults, plant conditions,
#: and the fault handling's own stages
V_CLAMPED, D_CLAMPED, W_CLAMPED, HIGH_INNOVATION, SAMPLE_REPLACED, SATURATED = 1, 2, 4, 8, 16, 32
STALE_SAMPLE, ABSURD_SAMPLE, NONFINITE_SAMPLE, GUARDED = 64, 128, 256, 512
REACQUIRING, REACQUIRED, REACTION, RESTARTED, RESUMED = 1024, 2048, 4096, 8192, 16384
#: a sensor fault: the sample was replaced by the prediction (and why)
SENSOR_FLAGS = SAMPLE_REPLACED | STALE_SAMPLE | ABSURD_SAMPLE | NONFINITE_SAMPLE
#: the sensor-fault flags (the name of earlier releases)
FAULT_FLAGS = SENSOR_FLAGS
#: a plant condition: logged, never a reaction
PLANT_FLAGS = D_CLAMPED | W_CLAMPED | SATURATED | GUARDED

#: rows of the bounds matrix the kernel reads: the clamps (v_hat, d_hat, the law's
#: integrator), the static innovation threshold, the absurd-jump allowance, the declared
#: quantum, the windup guard, the stale test (periods, counts), the ride's length [periods],
#: the learning rate of the innovation scale [1/period] and its factor, 1 where a non-finite
#: sample rides, the drift beyond which a ride ends in a re-acquisition [rad], and the time of
#: the governor's blend back [s]
HB_V, HB_D, HB_W, HB_THR, HB_REJECT, HB_QUANT, HB_GUARD = range(7)
HB_NSTALE, HB_MSTALE, HB_RIDE, HB_LEARN, HB_KLEARN, HB_NONFINITE, HB_DRIFT = range(7, 14)
HB_TBLEND = 14
NHB = 15

Status = Literal["ok", "degraded", "fault"]
Reaction = Literal["stop", "raise", "hold", "gravity"]

_FLAG_NAMES = {
    V_CLAMPED: "velocity estimate at its bound",
    D_CLAMPED: "disturbance estimate at its bound",
    W_CLAMPED: "integrator at its bound",
    HIGH_INNOVATION: "innovation above threshold",
    SAMPLE_REPLACED: "measurement replaced by the prediction",
    SATURATED: "torque at its limit",
    STALE_SAMPLE: "stale sample (repeated while the joint should move)",
    ABSURD_SAMPLE: "absurd sample (a jump the joint cannot make)",
    NONFINITE_SAMPLE: "non-finite sample",
    GUARDED: "tracking error beyond the windup guard (integrator held)",
    REACQUIRING: "re-acquiring the measurement",
    REACQUIRED: "measurement re-acquired (estimates restarted, reference blended back)",
    REACTION: "riding past ride_time: the fault reaction applies",
    RESTARTED: "estimates and integrator restarted at the measurement (beyond the windup guard)",
    RESUMED: "measurement resumed (the prediction had not drifted off)",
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
        innovation: the static threshold of ``|y - q_hat|`` [rad].
        reject: a sample further than this (plus ``v_max`` times the time since the last
            accepted sample) from the last accepted sample is absurd [rad].
        quantum: the declared encoder resolution [rad] (0: unknown; the kernel learns it as
            the smallest step it sees).
        guard: the law's integrator is held while ``|e| > guard`` [rad] (0: off).
        stale_periods: a joint's sample repeated this many periods may be stale.
        stale_counts: ... when its reference moved by more than this many quanta meanwhile.
        ride_periods: the longest ride on the prediction before the reaction [periods].
        learn_rate: the innovation scale's learning rate [1/period] (0: a fixed threshold).
        learn_factor: the learned threshold is this many times the rms innovation.
        nonfinite: 1 where a non-finite sample rides on the prediction (0: it is rejected).
        reacquire_drift: a ride ending with the sample further than this from the prediction
            re-acquires [rad]; nearer, the joint resumes.
        blend_time: the error governor's blend back into the trajectory [s].
        fault_periods: a ride this long is a fault (and a plant condition this long is
            logged).
    """

    v_max: np.ndarray
    d_max: np.ndarray
    w_max: np.ndarray
    innovation: np.ndarray
    reject: np.ndarray
    quantum: np.ndarray
    guard: np.ndarray
    stale_periods: float = 50.0
    stale_counts: float = 3.0
    ride_periods: float = 500.0
    learn_rate: float = 1e-3
    learn_factor: float = 6.0
    nonfinite: float = 0.0
    reacquire_drift: float = 0.01
    blend_time: float = 1.0
    fault_periods: int = 100

    def matrix(self) -> np.ndarray:
        """The (:data:`NHB`, n) matrix the period kernel reads."""
        n = self.v_max.shape[0]
        rows = [self.v_max, self.d_max, self.w_max, self.innovation, self.reject, self.quantum,
                self.guard]  # fmt: skip
        scalars = (self.stale_periods, self.stale_counts, self.ride_periods, self.learn_rate,
                   self.learn_factor, self.nonfinite, self.reacquire_drift,
                   self.blend_time)  # fmt: skip
        rows += [np.full(n, float(x)) for x in scalars]
        return np.ascontiguousarray(np.array(rows, dtype=np.float64))


@dataclass
class HealthConfig:
    """How a controller watches itself, rides through sensor faults and reacts to them.

    Attributes:
        noise: the measurement noise's standard deviation [rad] (raises the static innovation
            threshold).
        resolution: the encoder's quantum [rad] (raises the threshold; 0: unknown, learned as
            the smallest step the samples show).
        threshold_factor: the static innovation threshold is this many times the observer's
            nominal precision plus the noise terms.
        learn_time: time constant of the learned innovation scale [s] (0: the static threshold
            alone).
        learn_factor: the learned threshold is this many times the rms innovation.
        fault_periods: a ride on the prediction this many periods long is a fault (logged in
            ``fault_log``); a plant condition this long is logged in ``condition_log``.
        stale_time: a joint whose raw sample repeats for this long [s] while its reference
            moves by more than ``stale_counts`` quanta has a frozen encoder (50 ms: shorter,
            a joint slower than its model, e.g. an undeclared rotor inertia at a start from
            rest, rides falsely while its quantised samples repeat).
        stale_counts: see ``stale_time``.
        ride_time: the longest ride on the prediction before the reaction [s].
        reaction: after ``ride_time``: ``"stop"`` (the reference comes to rest over
            ``stop_time``; riding joints hold their predicted positions, feedback on the
            prediction, the others on their measurements), ``"raise"`` a
            :class:`~supertwist.FaultError`, ``"hold"`` the last torque, or ``"gravity"``: the
            nominal gravity torque only (the last two switch feedback off).
        stop_time: the reference's deceleration to rest in the ``"stop"`` reaction [s].
        reacquire_time: the blend of the reference from the re-acquired measurement back into
            the trajectory [s] (0: none).
        reacquire_drift: when the samples are healthy again, a joint whose sample is further
            than this from its prediction re-acquires (estimates restarted, reference blended
            back) [rad]; nearer, it resumes (the observer corrects itself, no blend).
        nonfinite: a non-finite sample: ``"reject"`` (``update`` raises
            :class:`~supertwist.ConfigError`, nothing changed) or ``"ride"`` (a sensor fault of
            that joint: it rides on the prediction).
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
    learn_time: float = 1.0
    learn_factor: float = 6.0
    fault_periods: int = 100
    stale_time: float = 0.05
    stale_counts: float = 3.0
    ride_time: float = 0.5
    reaction: Reaction = "stop"
    stop_time: float = 0.5
    reacquire_time: float = 0.75
    reacquire_drift: float = 0.01
    nonfinite: Literal["reject", "ride"] = "reject"
    windup_guard: float = 0.1
    max_gap: float = 0.1
    gap_policy: Literal["reset", "raise"] = "reset"

    def periods(self, seconds: float, dt: float) -> float:
        """``seconds`` as a whole number of periods of ``dt`` (at least 1)."""
        return float(max(1, math.ceil(seconds / dt - 1e-9)))


@dataclass
class Health:
    """The health report after the last period.

    Attributes:
        status: ``"ok"``, ``"degraded"`` (some check flagged, a short ride, a plant condition)
            or ``"fault"`` (a joint has ridden on the prediction for ``fault_periods``).
        innovation: ``|y - q_hat|`` per joint [rad].
        threshold: its threshold per joint (the learned one where larger) [rad].
        flags: per joint, the names of the checks that flagged this period.
        fault_periods: per joint, the periods of its ride on the prediction (0: measured).
        faulty_joints: the joints in fault.
        reaction: what the controller does about a sensor fault: ``"none"``, ``"ride"``
            (riding, within ``ride_time``), or the configured reaction past it.
        conditions: the joints in a plant condition (flagged for ``fault_periods``).
    """

    status: Status
    innovation: np.ndarray
    threshold: np.ndarray
    flags: list[list[str]] = field(default_factory=list)
    fault_periods: np.ndarray = field(default_factory=lambda: np.zeros(0))
    faulty_joints: list[int] = field(default_factory=list)
    reaction: str = "none"
    conditions: list[int] = field(default_factory=list)

    @staticmethod
    def from_rows(
        innov: np.ndarray, thr: np.ndarray, flags: np.ndarray, ride: np.ndarray, nfault: int,
        reaction: str, conditions: np.ndarray | None = None,
    ) -> Health:  # fmt: skip
        """Build the report from the kernel's rows (``ride``: periods riding per joint)."""
        bits = flags.astype(np.int64)
        names = [flag_names(int(b)) for b in bits]
        faulty = [int(j) for j in np.flatnonzero(ride >= nfault)]
        cond = [] if conditions is None else [int(j) for j in np.flatnonzero(conditions)]
        status: Status = "fault" if faulty else ("degraded" if bits.any() or cond else "ok")
        return Health(status, innov.copy(), thr.copy(), names, ride.copy(), faulty, reaction,
                      cond)  # fmt: skip


def check_config(cfg: HealthConfig) -> None:
    """Refuse a configuration the checks cannot run with (ConfigError naming the fix)."""
    choices = {"reaction": ("stop", "raise", "hold", "gravity"), "nonfinite": ("reject", "ride"),
               "gap_policy": ("reset", "raise")}  # fmt: skip
    for name, allowed in choices.items():
        if getattr(cfg, name) not in allowed:
            names = ", ".join(repr(a) for a in allowed)
            what = "fault reaction" if name == "reaction" else f"health {name}"
            raise ConfigError(f"{what} must be one of {names}, got {getattr(cfg, name)!r}")
    for name in ("noise", "resolution", "windup_guard", "learn_time", "stale_time",
                 "stale_counts", "stop_time", "reacquire_time", "reacquire_drift"):  # fmt: skip
        v = float(getattr(cfg, name))
        if not (math.isfinite(v) and v >= 0):
            raise ConfigError(f"health {name} must be finite and >= 0, got {v}")
    for name in ("max_gap", "ride_time"):
        v = float(getattr(cfg, name))
        if not (math.isfinite(v) and v > 0):
            raise ConfigError(f"health {name} must be finite and > 0 [s], got {v}")
    for name in ("threshold_factor", "learn_factor"):
        v = float(getattr(cfg, name))
        if not (math.isfinite(v) and v > 0):
            raise ConfigError(f"health {name} must be > 0, got {v}")
    if int(cfg.fault_periods) < 1:
        raise ConfigError(f"health fault_periods must be >= 1, got {cfg.fault_periods}")


def derive_bounds(
    robot: Robot, dt: float, effort_limits: Any, precision: Any, cfg: HealthConfig
) -> HealthBounds:
    """The per-joint bounds and thresholds of the health checks, from the model.

    * ``v_max``: 5 x the URDF velocity limit (1e3 rad/s where none);
    * ``d_max``, ``w_max``: 10 x the acceleration the effort limit gives at the reference
      posture, ``effort / M0_jj`` (1e5 rad/s^2 where no limit);
    * the static innovation threshold: ``threshold_factor`` x (the observer's precision at the
      period + 3 noise + resolution);
    * ``reject``: 100 x that threshold + 10 x ``v_max`` dt (a jump no joint makes in a period);
    * the times of the configuration in periods of ``dt``; the learning rate ``dt /
      learn_time``.

    Args:
        robot: the nominal model.
        dt: the control period [s].
        effort_limits: the torque limits [N m] (inf: none).
        precision: the observer's precision at ``dt`` per joint [rad] (None: no observer).
        cfg: the configuration.
    """
    n = robot.dof
    vl = robot.velocity_limits
    v_max = np.where(np.isfinite(vl), 5.0 * vl, 1e3)
    m_jj = np.clip(np.diag(robot.mass_matrix(robot.reference_posture)), 1e-9, None)
    eff = np.asarray(effort_limits, dtype=float)
    d_max = np.where(np.isfinite(eff), 10.0 * eff / m_jj, 1e5)
    prec = np.zeros(n) if precision is None else np.asarray(precision, dtype=float)
    thr = cfg.threshold_factor * (prec + 3.0 * cfg.noise + cfg.resolution) + 1e-12
    learn = min(1.0, dt / cfg.learn_time) if cfg.learn_time > 0 else 0.0
    stale = cfg.periods(cfg.stale_time, dt) if cfg.stale_time > 0 else 0.0
    return HealthBounds(
        v_max=v_max, d_max=d_max, w_max=d_max.copy(), innovation=thr,
        reject=100.0 * thr + 10.0 * v_max * dt, quantum=np.full(n, float(cfg.resolution)),
        guard=np.full(n, float(cfg.windup_guard)), stale_periods=stale,
        stale_counts=float(cfg.stale_counts), ride_periods=cfg.periods(cfg.ride_time, dt),
        learn_rate=learn, learn_factor=float(cfg.learn_factor),
        nonfinite=1.0 if cfg.nonfinite == "ride" else 0.0,
        reacquire_drift=float(cfg.reacquire_drift), blend_time=float(cfg.reacquire_time),
        fault_periods=int(cfg.fault_periods),
    )  # fmt: skip

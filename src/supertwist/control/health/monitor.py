"""The controller's side of the fault handling: the health record and the reference it shapes.

The period kernel flags each joint's sensor faults and plant conditions and returns an
``EVENT`` bit in the periods where one starts, reaches its reaction or ends; then
:meth:`HealthMonitor.after_period` (called by the controller with the period's time and
reference) records it and reshapes the reference:

* ``fault_log``: one entry per sensor fault (a ride of ``fault_periods`` or more): ``joint``,
  ``start`` (the first replaced sample [s]), ``cause`` and ``flags`` (what started it),
  ``reaction`` (``"ride"``, or the configured reaction once it rode ``ride_time``) and
  ``reaction_start`` [s], ``end`` and ``reacquired`` [s] (None while it lasts);
* ``condition_log``: one entry per plant condition: ``joint``, ``start``, ``end`` [s] (None
  while it lasts), ``condition`` (the flags seen);
* the reaction ``"stop"``: each joint's reference decelerates from where it is to rest over
  ``stop_time`` (the quintic blend of :mod:`supertwist.control.reference` into the constant
  ``q + T v / 2``) and holds there; riding joints hold their predicted positions (feedback on
  the prediction), the others their measured ones;
* a re-acquisition (after a ride, or a restart beyond the windup guard): the joint's reference
  starts at its measurement and fresh velocity and is blended back over ``reacquire_time``
  into the reference it had (each joint's blend on its own clock, on top of the controller's
  start blend); after a stop, once no joint rides any more, every joint from where its
  reference is back into the trajectory. While other joints still ride, a re-acquired joint
  comes to rest from its measurement.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..reference import blend_shapes
from ..saturation import CAUSE, CBITS, CSTATE, FLAGS, RIDE, STAGE, V_HAT, Y_USED
from .checks import (
    ABSURD_SAMPLE,
    NONFINITE_SAMPLE,
    REACQUIRED,
    RESTARTED,
    RESUMED,
    STALE_SAMPLE,
    HealthConfig,
    flag_names,
)

__all__ = ["HealthMonitor", "cause_name"]


def cause_name(bits: int) -> str:
    """The sensor fault a ride's first flags name."""
    if bits & NONFINITE_SAMPLE:
        return "non-finite sample"
    if bits & ABSURD_SAMPLE:
        return "absurd sample"
    if bits & STALE_SAMPLE:
        return "stale sample"
    return "replaced sample"


class HealthMonitor:
    """The health record and the reference changes of one controller (module docstring).

    Args:
        joint_names: the joints' names (for the record).
        dt: the control period [s].

    Attributes:
        fault_log: the sensor faults since the reset.
        condition_log: the plant conditions since the reset.
        hold: the stop's rest positions [rad] while the arm is stopped, else None.
        pending: an event to record after this period.
    """

    def __init__(self, joint_names: list[str], dt: float) -> None:
        self.names = list(joint_names)
        self.dt = float(dt)
        n = len(self.names)
        self.config = HealthConfig()
        self.fault_log: list[dict[str, Any]] = []
        self.condition_log: list[dict[str, Any]] = []
        self.open_faults: dict[int, dict[str, Any]] = {}
        self.open_conditions: dict[int, dict[str, Any]] = {}
        self.hold: np.ndarray | None = None
        self.pending = False
        #: a stop or a joint's blend shapes the reference
        self.active = False
        #: per joint: the blend's first period (-1: none), offsets [rad, rad/s] and length [s]
        self.k0 = np.full(n, -1, dtype=np.int64)
        self.dq, self.dv, self.T = np.zeros(n), np.zeros(n), np.ones(n)
        self._in: tuple[int, np.ndarray, np.ndarray] = (-1, np.zeros(n), np.zeros(n))

    def reset(self, config: HealthConfig) -> None:
        """Start a new record (the lists are cleared in place) under ``config``."""
        self.config = config
        self.fault_log.clear()
        self.condition_log.clear()
        self.open_faults.clear()
        self.open_conditions.clear()
        self.hold = None
        self.pending = self.active = False
        self.k0[:] = -1

    def shape(
        self, k: int, qd: np.ndarray, vd: np.ndarray, ad: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The reference of period ``k``: the trajectory or the stop's rest, and the blends."""
        if self.hold is not None:
            qd, vd = self.hold, np.zeros_like(self.hold)
            ad = vd
        self._in = (k, np.array(qd, dtype=float), np.array(vd, dtype=float))
        on = self.k0 >= 0
        if not on.any():
            self.active = self.hold is not None
            return qd, vd, ad
        tau = np.where(on, (k - self.k0) * self.dt / self.T, 1.0)
        self.k0[tau >= 1.0] = -1
        self.active = self.hold is not None or bool((self.k0 >= 0).any())
        # (the scalar shapes, elementwise on the per-joint tau; all 0 at tau = 1)
        a, da, dda, b, db, ddb = blend_shapes(np.clip(tau, 0.0, 1.0))  # type: ignore[arg-type]
        T, dq, dv = self.T, self.dq, self.dv
        return (qd + a * dq + T * b * dv, vd + da * dq / T + db * dv,
                ad + dda * dq / (T * T) + ddb * dv / T)  # fmt: skip

    def _blend(self, k: int, joints: Any, q: Any, v: Any, q_to: Any, v_to: Any, T: float) -> None:
        """Blend ``joints`` from (q, v) at period k into the reference (q_to, v_to) over T."""
        if T <= 0.0:
            return
        self.k0[joints] = k
        self.dq[joints] = np.asarray(q) - q_to
        self.dv[joints] = np.asarray(v) - v_to
        self.T[joints] = T
        self.active = True

    def after_period(
        self, t: float, k: int, out: np.ndarray, traj: tuple[np.ndarray, np.ndarray],
        used: tuple[np.ndarray, np.ndarray],
    ) -> None:  # fmt: skip
        """Record this period's events and reshape the reference from the next period on.

        Args:
            t: the period's time [s].
            k: its index (the blends' clock).
            out: the controller's output rows after the period.
            traj: the trajectory's (qd, vd) this period.
            used: the reference (qd, vd) the period used.
        """
        cfg = self.config
        stop = self.record(t, out)
        re = np.flatnonzero(out[FLAGS].astype(np.int64) & REACQUIRED)
        if not (stop or re.size):
            return
        q, v = np.array(used[0], dtype=float), np.array(used[1], dtype=float)
        q[re], v[re] = out[Y_USED, re], out[V_HAT, re]  # (re-acquired: at the measurement)
        ts, tr, every = float(cfg.stop_time), float(cfg.reacquire_time), slice(None)
        if stop:  # the arm comes to rest from where each joint's reference is
            self.hold = q + 0.5 * ts * v
            self._blend(k, every, q, v, self.hold, 0.0, ts)
        elif self.hold is not None and bool((out[RIDE] > 0).any() or (out[STAGE] > 0).any()):
            self.hold[re] = q[re] + 0.5 * ts * v[re]  # (others still ride: hold at y)
            self._blend(k, re, q[re], v[re], self.hold[re], 0.0, ts)
        elif self.hold is not None:  # back into the trajectory, every joint from where it is
            self.hold = None
            self._blend(k, every, q, v, traj[0], traj[1], tr)
        else:  # the re-acquired joints blend back into the reference they had
            k_in, q_in, v_in = self._in
            if k_in != k:
                q_in, v_in = np.array(used[0], dtype=float), np.array(used[1], dtype=float)
            self._blend(k, re, q[re], v[re], q_in[re], v_in[re], tr)

    def record(self, t: float, out: np.ndarray) -> bool:
        """Record the events of the period at ``t`` [s]; True when the arm must stop now."""
        self.pending = False
        nf = int(self.config.fault_periods)
        stop = self._faults(t, out, nf, self.config.periods(self.config.ride_time, self.dt))
        self._conditions(t, out, nf)
        return stop

    def _faults(self, t: float, out: np.ndarray, nf: int, ride_p: float) -> bool:
        """Open, update and close the fault entries; True when the arm must stop now."""
        cfg, stop = self.config, False
        ride = out[RIDE]
        for j in np.flatnonzero(ride >= nf):
            entry = self.open_faults.get(int(j))
            if entry is None:
                bits = int(out[CAUSE, j])
                start = t - (ride[j] - 1.0) * self.dt
                entry = {"joint": self.names[j], "start": start, "end": None,
                         "flags": flag_names(bits), "cause": cause_name(bits), "reaction": "ride",
                         "reaction_start": None, "reacquired": None}  # fmt: skip
                self.fault_log.append(entry)
                self.open_faults[int(j)] = entry
            if ride[j] >= ride_p and entry["reaction_start"] is None:
                entry["reaction"] = cfg.reaction
                entry["reaction_start"] = t - (ride[j] - ride_p) * self.dt
                stop = stop or (cfg.reaction == "stop" and self.hold is None)
        bits = out[FLAGS].astype(np.int64)
        for j in np.flatnonzero(bits & (REACQUIRED | RESUMED)):
            entry = self.open_faults.pop(int(j), None)
            if entry is not None:
                entry["end"] = t
                entry["reacquired"] = t if bits[j] & REACQUIRED else None
        return stop

    def _conditions(self, t: float, out: np.ndarray, nf: int) -> None:
        """Open and close the plant-condition entries; record the restarts."""
        for j in np.flatnonzero(out[FLAGS].astype(np.int64) & RESTARTED):
            self.condition_log.append({"joint": self.names[j], "start": t, "end": t,
                                       "condition": flag_names(int(out[FLAGS, j]))})  # fmt: skip
        now = {int(j) for j in np.flatnonzero(out[CSTATE] != 0.0)}
        for i in sorted(now - set(self.open_conditions)):
            entry = {"joint": self.names[i], "start": t - (nf - 1) * self.dt, "end": None,
                     "condition": flag_names(int(out[CBITS, i]))}  # fmt: skip
            self.condition_log.append(entry)
            self.open_conditions[i] = entry
        for i in sorted(set(self.open_conditions) - now):
            entry = self.open_conditions.pop(i)
            entry["end"] = t - (nf - 1) * self.dt
            entry["condition"] = flag_names(int(out[CBITS, i]))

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
* the reaction ``"stop"``: the reference decelerates from where it is to rest over
  ``stop_time`` (a blend into the constant reference ``q + T v / 2``, whose velocity falls as
  ``v (1 - r)^2 (1 + 2 r)``, ``r = t / T``) and holds there; riding joints hold their predicted
  positions, the others their measured ones;
* a re-acquisition: the re-acquired joints' reference starts at their measurement and fresh
  velocity and is blended back into the trajectory over ``reacquire_time`` (the others continue
  from their current reference); after a stop, once no joint rides any more. While other joints
  still ride, a re-acquired joint holds at its measurement.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ..saturation import CAUSE, CBITS, CSTATE, FLAGS, RIDE, STAGE, V_HAT, Y_USED
from .checks import (
    ABSURD_SAMPLE,
    NONFINITE_SAMPLE,
    REACQUIRED,
    STALE_SAMPLE,
    HealthConfig,
    flag_names,
)

if TYPE_CHECKING:
    from ..reference import ReferenceBlend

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
        self.config = HealthConfig()
        self.fault_log: list[dict[str, Any]] = []
        self.condition_log: list[dict[str, Any]] = []
        self.open_faults: dict[int, dict[str, Any]] = {}
        self.open_conditions: dict[int, dict[str, Any]] = {}
        self.hold: np.ndarray | None = None
        self.pending = False

    def reset(self, config: HealthConfig) -> None:
        """Start a new record (the lists are cleared in place) under ``config``."""
        self.config = config
        self.fault_log.clear()
        self.condition_log.clear()
        self.open_faults.clear()
        self.open_conditions.clear()
        self.hold = None
        self.pending = False

    def shape(
        self, qd: np.ndarray, vd: np.ndarray, ad: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The reference the controller follows: the trajectory, or the stop's rest."""
        if self.hold is None:
            return qd, vd, ad
        z = np.zeros_like(self.hold)
        return self.hold, z, z

    def after_period(
        self, t: float, k: int, out: np.ndarray, blend: ReferenceBlend,
        traj: tuple[np.ndarray, np.ndarray], used: tuple[np.ndarray, np.ndarray],
    ) -> None:  # fmt: skip
        """Record this period's events and reshape the reference from the next period on.

        Args:
            t: the period's time [s].
            k: its index (the blend's clock).
            out: the controller's output rows after the period.
            blend: the controller's reference blend.
            traj: the trajectory's (qd, vd) this period.
            used: the reference (qd, vd) the period used.
        """
        cfg = self.config
        stop = self.record(t, out)
        reacq = np.flatnonzero(out[FLAGS].astype(np.int64) & REACQUIRED)
        if not (stop or reacq.size):
            return
        q, v = np.array(used[0], dtype=float), np.array(used[1], dtype=float)
        q[reacq], v[reacq] = out[Y_USED, reacq], out[V_HAT, reacq]
        still = bool((out[RIDE] > 0).any() or (out[STAGE] > 0).any())
        if stop or (self.hold is not None and still):  # (stop, or stay stopped: hold at y)
            T = float(cfg.stop_time)
            self.hold = q + 0.5 * T * v
            blend.start(k, q, v, self.hold, np.zeros_like(v), T)
        else:  # back into the trajectory
            self.hold = None
            blend.start(k, q, v, traj[0], traj[1], float(cfg.reacquire_time))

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
        for j in np.flatnonzero(out[FLAGS].astype(np.int64) & REACQUIRED):
            entry = self.open_faults.pop(int(j), None)
            if entry is not None:
                entry["end"] = entry["reacquired"] = t
        return stop

    def _conditions(self, t: float, out: np.ndarray, nf: int) -> None:
        """Open and close the plant-condition entries."""
        now = {int(j) for j in np.flatnonzero(out[CSTATE] != 0.0)}
        for j in sorted(now - set(self.open_conditions)):
            entry = {"joint": self.names[j], "start": t - (nf - 1) * self.dt, "end": None,
                     "condition": flag_names(int(out[CBITS, j]))}  # fmt: skip
            self.condition_log.append(entry)
            self.open_conditions[j] = entry
        for j in sorted(set(self.open_conditions) - now):
            entry = self.open_conditions.pop(j)
            entry["end"] = t - (nf - 1) * self.dt
            entry["condition"] = flag_names(int(out[CBITS, j]))

"""The controller interface: measured positions in, torque out, at a fixed rate."""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from ..errors import ConfigError

if TYPE_CHECKING:
    from ..observers.hosm import Observer
    from ..robot import Robot

__all__ = ["Controller"]


class Controller(ABC):
    """Base of every controller: fixed period, torque saturation, a clock that counts periods.

    Use: ``reset(t0, y0)`` once, then ``update(t, y, qd, vd, ad)`` at ``t = t0 + k dt``. The first
    update may be at ``t0`` itself. A call that skips periods (a missed sample) advances the
    internal states over the whole gap, holding the last torque; a call that does not move time
    forward raises. One instance per control loop: instances are not thread-safe.

    Args:
        robot: nominal model M0, C0, G0.
        dt: control period [s].
        observer: the state observer (None for controllers with an oracle).
        saturate: clip the torque at ``effort_limits``.
        effort_limits: per-joint |tau| bound [N m]; default the URDF's (inf where none).
    """

    #: short name used by ``supertwist compare`` and in tables
    name: str = "controller"

    def __init__(
        self,
        robot: Robot,
        dt: float,
        observer: Observer | None = None,
        saturate: bool = True,
        effort_limits: Any = None,
    ) -> None:
        if not (np.isfinite(dt) and dt > 0):
            raise ConfigError(f"control period dt must be finite and > 0 [s], got {dt}")
        self.robot = robot
        self.dt = float(dt)
        self.n = robot.dof
        self.observer = observer
        self.saturate = bool(saturate)
        lim = robot.effort_limits if effort_limits is None else np.asarray(effort_limits, float)
        lim = np.broadcast_to(lim, (self.n,)).astype(float)
        if np.any(np.isnan(lim)) or np.any(lim <= 0):
            raise ConfigError(f"effort_limits must be > 0 [N m] (inf for none), got {lim}")
        self.effort_limits = lim
        self._model = robot.model
        self._data = robot.model.createData()
        self._t_last: float | None = None
        self._t0 = 0.0
        self._k_last = 0
        self._tau = np.zeros(self.n)
        self._sat = np.zeros(self.n, dtype=bool)
        self._s = np.zeros(self.n)
        self._ready = False

    # ------------------------------------------------------------------ interface
    def reset(self, t0: float, y0: Any, v0: Any = None) -> None:
        """Start at time t0 [s] from the measured positions y0 (n,).

        Args:
            t0: start time [s].
            y0: measured joint positions [rad].
            v0: initial velocity guess for the observer (default 0).
        """
        y0 = self._check_vec(y0, "y0")
        self._t0 = float(t0)
        self._t_last = None
        self._k_last = 0
        self._tau = np.zeros(self.n)
        self._sat = np.zeros(self.n, dtype=bool)
        self._s = np.zeros(self.n)
        self._ready = True
        if self.observer is not None:
            self.observer.reset(y0, None if v0 is None else self._check_vec(v0, "v0"))
        self._reset_states(y0)

    def update(self, t: float, y: Any, qd: Any, vd: Any, ad: Any) -> np.ndarray:
        """One control period: measured positions in, joint torque out.

        Args:
            t: time of the measurement [s], ``t0 + k dt``.
            y: measured joint positions (n,) [rad].
            qd: desired positions (n,) [rad].
            vd: desired velocities (n,) [rad/s].
            ad: desired accelerations (n,) [rad/s^2].

        Returns:
            The joint torque (n,) [N m] to hold until the next period (saturated).

        Raises:
            ConfigError: non-finite or wrongly shaped input, time not moving forward, or
                update before reset.
        """
        steps = self._steps(t)
        y = self._check_vec(y, "measurement y")
        qd = self._check_vec(qd, "qd")
        vd = self._check_vec(vd, "vd")
        ad = self._check_vec(ad, "ad")
        if steps and self.observer is not None:
            self.observer.update(y, self._tau, steps)
        tau = self._compute(steps, y, qd, vd, ad)
        if self.saturate:
            out = np.clip(tau, -self.effort_limits, self.effort_limits)
            self._sat = out != tau
        else:
            out = tau
        if not np.all(np.isfinite(out)):
            raise ConfigError(
                f"controller produced a non-finite torque at t = {t}: {out}; check the gains "
                "and the measurement"
            )
        self._tau = out
        return out.copy()

    @property
    def estimates(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q_hat, v_hat, d_hat) after the last update."""
        if self.observer is None:
            z = np.zeros(self.n)
            return z, z.copy(), z.copy()
        return self.observer.estimates

    @property
    def sliding_variable(self) -> np.ndarray:
        """S after the last update (the tracking error for controllers without a surface)."""
        return self._s.copy()

    @property
    def torque(self) -> np.ndarray:
        """The torque returned by the last update [N m]."""
        return self._tau.copy()

    @property
    def saturated(self) -> np.ndarray:
        """Per joint: True where the last torque hit the effort limit."""
        return self._sat.copy()

    # ------------------------------------------------------------------ for subclasses
    @abstractmethod
    def _compute(
        self, steps: int, y: np.ndarray, qd: np.ndarray, vd: np.ndarray, ad: np.ndarray
    ) -> np.ndarray:
        """The unsaturated torque; ``steps`` periods elapsed since the last call (0 at first)."""

    def _reset_states(self, y0: np.ndarray) -> None:
        """Reset the controller's own integrators (after the observer); none by default."""
        return None

    def _rnea(self, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        """Nominal M0(q) a + C0(q, v) v + G0(q) in one RNEA call."""
        return pin.rnea(self._model, self._data, self.robot._to_pin(q), v, a)

    # ------------------------------------------------------------------ helpers
    def _steps(self, t: float) -> int:
        if not self._ready:
            raise ConfigError("call reset(t0, y0) before the first update")
        if not np.isfinite(t):
            raise ConfigError(f"time t must be finite, got {t}")
        k = round((float(t) - self._t0) / self.dt)
        if self._t_last is None:
            if k < 0:
                raise ConfigError(f"first update at t = {t} is before reset time t0 = {self._t0}")
            steps = k
        else:
            steps = k - self._k_last
            if steps <= 0:
                raise ConfigError(
                    f"update at t = {t} does not move time forward (last update at "
                    f"t = {self._t_last}, period {self.dt} s); call update once per period"
                )
        self._t_last = float(t)
        self._k_last = k
        return steps

    def _check_vec(self, x: Any, what: str) -> np.ndarray:
        arr = np.asarray(x, dtype=float)
        if arr.shape != (self.n,):
            raise ConfigError(f"{what} must have shape ({self.n},), got {arr.shape}")
        if not np.isfinite(arr).all():
            raise ConfigError(
                f"{what} is not finite: {arr}. Drop the sample and call update at the next "
                "period (the controller holds its states over the gap), or stop the robot"
            )
        return arr

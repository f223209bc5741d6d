"""The estimator interface: encoder positions in, velocity and acceleration out, at a fixed rate.

Every estimator is used the same way: ``reset(t0, y0)`` once, then ``update(t, y)`` at
``t = t0 + k dt``, which returns an :class:`Estimate` ``(v, a)`` of the velocity and the
acceleration at the time of the sample ``y`` (not of an earlier one: the estimators correct their
own time alignment where their discretisation shifts it). A call that skips periods (missed
samples) feeds the estimator the straight line from the last sample to the new one, one sample
per missed period, so that every estimator sees a uniformly sampled signal.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from typing import Any, ClassVar, NamedTuple

import numpy as np

from ..errors import ConfigError

__all__ = ["Estimate", "VelocityEstimator"]


class Estimate(NamedTuple):
    """Velocity and acceleration estimates at the time of the last sample.

    Attributes:
        v: velocity [rad/s], (n,).
        a: acceleration [rad/s^2], (n,).
    """

    v: np.ndarray
    a: np.ndarray


class VelocityEstimator(ABC):
    """Velocity and acceleration of n joints from sampled positions, one update per period.

    Subclasses implement :meth:`_start` (state at rest at ``y0``) and :meth:`_step` (one
    sample, the estimates written into :attr:`v` and :attr:`a`).

    Args:
        dt: sampling period [s], > 0.
        n: number of joints, >= 1.

    Attributes:
        v: the velocity estimate after the last update [rad/s] (updated in place).
        a: the acceleration estimate after the last update [rad/s^2] (updated in place).
    """

    #: the registered name (``supertwist.estimation.ESTIMATORS``)
    kind: ClassVar[str] = ""
    #: the degree of the polynomials whose velocity and acceleration it reproduces exactly
    #: without noise (after its start-up transient)
    order: ClassVar[int] = 1
    #: True when :meth:`update` needs the torque applied over the last period
    needs_torque: ClassVar[bool] = False

    def __init__(self, dt: float, n: int) -> None:
        if not (isinstance(dt, int | float) and math.isfinite(dt) and dt > 0):
            raise ConfigError(f"estimator period dt must be a finite number > 0 [s], got {dt!r}")
        if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1:
            raise ConfigError(f"estimator joint count n must be an integer >= 1, got {n!r}")
        self.dt = float(dt)
        self.n = int(n)
        self.v = np.zeros(self.n)
        self.a = np.zeros(self.n)
        self.y_last = np.zeros(self.n)
        self._t0 = 0.0
        self._k = -1  # period index of the last sample; -1 before reset

    def reset(self, t0: float, y0: Any) -> None:
        """Start at time ``t0`` [s] at rest at the measured positions ``y0`` (n,) [rad]."""
        y = self._vector(y0, "y0")
        if not math.isfinite(float(t0)):
            raise ConfigError(f"estimator reset time t0 must be finite, got {t0!r}")
        self._t0 = float(t0)
        self._k = 0
        self.y_last[:] = y
        self.v[:] = 0.0
        self.a[:] = 0.0
        self._start(y)

    def update(self, t: float, y: Any, tau: Any = None) -> Estimate:
        """One sample: positions at time ``t`` in, velocity and acceleration at ``t`` out.

        Args:
            t: time of the sample [s], ``t0 + k dt`` with k > the last update's.
            y: measured joint positions (n,) [rad].
            tau: the torque applied over the last period (n,) [N m]; needed only by
                estimators with a model (:attr:`needs_torque`), ignored by the others.

        Returns:
            ``Estimate(v, a)``, copies of :attr:`v` and :attr:`a`.

        Raises:
            ConfigError: before :meth:`reset`, a time that does not move forward by whole
                periods, a malformed or non-finite input, or a missing torque.
        """
        if self._k < 0:
            raise ConfigError("call reset(t0, y0) before the first update")
        yk = self._vector(y, "measurement y")
        tk = self._vector(tau, "torque tau") if self.needs_torque or tau is not None else None
        if self.needs_torque and tk is None:  # pragma: no cover - _vector raises first
            raise ConfigError(f"{type(self).__name__}.update needs the applied torque tau")
        try:
            k = round((float(t) - self._t0) / self.dt)
        except (TypeError, ValueError, OverflowError):
            raise ConfigError(f"time t must be a finite number [s], got {t!r}") from None
        steps = k - self._k
        if steps < 1:
            raise ConfigError(
                f"update at t = {t} does not move time forward by a period (last sample at "
                f"t = {self._t0 + self._k * self.dt:.6g} s, period {self.dt} s)"
            )
        y0 = self.y_last.copy() if steps > 1 else self.y_last
        for i in range(1, steps):  # missed samples: the straight line to the new one
            self._step(y0 + (yk - y0) * (i / steps), tk)
        self._step(yk, tk)
        self.y_last[:] = yk
        self._k = k
        return Estimate(self.v.copy(), self.a.copy())

    def _vector(self, x: Any, what: str) -> np.ndarray:
        if x is None:
            raise ConfigError(
                f"{type(self).__name__}.update needs {what} (n,); it estimates with a model"
            )
        try:
            arr = np.asarray(x, dtype=float)
        except (TypeError, ValueError):
            raise ConfigError(f"{what} must be {self.n} numbers, got {x!r}") from None
        if arr.shape != (self.n,):
            raise ConfigError(f"{what} must have shape ({self.n},), got {arr.shape}")
        if not np.isfinite(arr).all():
            raise ConfigError(f"{what} is not finite: {arr}; skip the sample instead")
        return arr

    @abstractmethod
    def _start(self, y0: np.ndarray) -> None:
        """Set the state at rest at ``y0`` (v and a are already 0)."""

    @abstractmethod
    def _step(self, y: np.ndarray, tau: np.ndarray | None) -> None:
        """Take the next sample ``y`` (one period after the last); write :attr:`v`, :attr:`a`."""

    def to_config(self) -> dict[str, Any]:
        """The parameters that rebuild this estimator (``kind`` and its keyword arguments)."""
        return {"type": self.kind}

"""Higher-order sliding-mode observers: the model-injected HOSM observer, Levant's differentiator.

Both are the non-recursive second-order robust exact differentiator (Levant 2003), discretised
with explicit Euler at the control period, with measurement ``y = q`` and ``eps = y - z0``:

.. code-block:: text

    z0' = z1 + a1 sig(eps)^(2/3)
    z1' = z2 + a2 sig(eps)^(1/3) + f0(y, z1, tau)       # f0 = M0^-1 (tau - C0 z1 - G0)
    z2' = a3 sign(eps)

Time alignment: ``update(y_k, tau, steps)`` advances the estimates from t_(k-1) to t_k with
the previous measurement and the torque held over that period (explicit Euler), so that after
the update (z0, z1, z2) estimate the state at t_k, the time of ``y_k``; ``y_k`` enters at the
next update. (Using ``y_k`` in the step would give estimates of t_(k+1), one period ahead.)

With the nominal forward dynamics ``f0`` injected (:class:`HOSMObserver`), ``z0 -> q``,
``z1 -> q'`` and ``z2 -> d = q'' - f0(q, q', tau)``, the lumped disturbance at acceleration
level, in finite time when ``|d'| <= L``. Without it (:class:`LevantDifferentiator`), ``z2 -> q''``.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence
from typing import TYPE_CHECKING, Literal

import numpy as np
import pinocchio as pin

from ..control.base import kernel
from ..errors import ConfigError

if TYPE_CHECKING:
    from ..robot import Robot

__all__ = ["STANDARD_LAMBDAS", "HOSMObserver", "LevantDifferentiator", "Observer", "hosm_gains"]

#: Levant's gains of the non-recursive second-order differentiator: (l1, l2, l3).
STANDARD_LAMBDAS = (2.0, 2.12, 1.1)


def hosm_gains(
    L: float | None = None,
    gains: Literal["standard", "paper-printed"] | Sequence[float] = "standard",
    lambdas: Sequence[float] = STANDARD_LAMBDAS,
) -> tuple[float, float, float]:
    """Observer gains (a1, a2, a3).

    Args:
        L: bound on |d'| (HOSM) or |q'''| (differentiator) [rad/s^3]; needed unless ``gains``
            is explicit.
        gains: ``"standard"``: a1 = l1 L^(1/3), a2 = l2 L^(2/3), a3 = l3 L with ``lambdas``;
            ``"paper-printed"``: the values the paper prints, a1 = 1.45 * 10^(1/3),
            a2 = 16 * 10^(1/2), a3 = 2 * 10 (L = 10); or an explicit (a1, a2, a3).
        lambdas: (l1, l2, l3) for ``"standard"``.

    Returns:
        (a1, a2, a3), all > 0.
    """
    if isinstance(gains, str):
        if gains == "paper-printed":
            a = (1.45 * 10 ** (1 / 3), 16 * 10**0.5, 2.0 * 10)
        elif gains == "standard":
            if L is None or not np.isfinite(L) or L <= 0:
                raise ConfigError(f"observer bound L must be finite and > 0 [rad/s^3], got {L}")
            lam = tuple(float(x) for x in lambdas)
            if len(lam) != 3 or not all(np.isfinite(x) and x > 0 for x in lam):
                raise ConfigError(f"observer lambdas must be three positive numbers, got {lambdas}")
            a = (lam[0] * L ** (1 / 3), lam[1] * L ** (2 / 3), lam[2] * L)
        else:
            raise ConfigError(
                f"unknown observer gains {gains!r}: use 'standard', 'paper-printed' or (a1, a2, a3)"
            )
    else:
        a = tuple(float(x) for x in gains)  # type: ignore[assignment]
        if len(a) != 3:
            raise ConfigError(f"explicit observer gains must be (a1, a2, a3), got {gains}")
    if not all(np.isfinite(x) and x > 0 for x in a):
        raise ConfigError(f"observer gains must be finite and > 0, got {a}")
    return (float(a[0]), float(a[1]), float(a[2]))


class Observer(ABC):
    """Estimates (q, q', d) of n joints from position measurements, one update per period.

    The second-order sliding-mode differentiator with gains (a1, a2, a3) from :func:`hosm_gains`.

    Args:
        robot: nominal model (its Pinocchio model is copied into a private Data buffer).
        dt: update period [s].
        L: the bound of the gains [rad/s^3] (see the subclass).
        gains: ``"standard"``, ``"paper-printed"`` or explicit (a1, a2, a3).
        lambdas: (l1, l2, l3) of the standard gains.
    """

    def __init__(
        self,
        robot: Robot,
        dt: float,
        L: float | None = 10.0,
        gains: Literal["standard", "paper-printed"] | Sequence[float] = "standard",
        lambdas: Sequence[float] = STANDARD_LAMBDAS,
    ) -> None:
        self.L = L
        self.gains = gains
        self.a1, self.a2, self.a3 = hosm_gains(L, gains, lambdas)
        if not (np.isfinite(dt) and dt > 0):
            raise ConfigError(f"observer period dt must be > 0 [s], got {dt}")
        self.robot = robot
        self.dt = float(dt)
        self.n = robot.dof
        self._model = robot.model
        self._data = robot.model.createData()
        self._to_pin = robot._to_pin
        # z0, z1, z2 and the previous measurement: rows of one matrix (one kernel argument)
        self._Z = np.zeros((4, self.n))
        self.z0, self.z1, self.z2, self._y = self._Z
        self._step_k = _SOSMD_STEP.pick()

    def reset(self, y0: np.ndarray, v0: np.ndarray | None = None) -> None:
        """Start from z0 = y0, z1 = v0 (default 0), z2 = 0.

        The estimates ``z0, z1, z2`` are then updated in place by :meth:`update` (read
        :attr:`estimates` for copies).
        """
        Z = self._Z
        self.z0, self.z1, self.z2, self._y = Z
        Z[0] = y0
        Z[1] = 0.0 if v0 is None else v0
        Z[2] = 0.0
        Z[3] = Z[0]

    @abstractmethod
    def update(self, y: np.ndarray, tau: np.ndarray, steps: int = 1) -> None:
        """Advance over ``steps`` periods with the measurement y and the held torque tau."""

    @property
    def estimates(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q_hat, v_hat, d_hat) after the last update (copies)."""
        return self.z0.copy(), self.z1.copy(), self.disturbance()

    def disturbance(self) -> np.ndarray:
        """Estimate of the lumped disturbance d [rad/s^2]."""
        return self.z2.copy()

    def _disturbance_view(self) -> np.ndarray:
        """d_hat, possibly without a copy (valid until the next update; controllers read it)."""
        return self.disturbance()

    def _f0(self, y: np.ndarray, v: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """Nominal forward dynamics M0^-1(y) (tau - C0(y, v) v - G0(y)) (one ABA)."""
        return pin.aba(self._model, self._data, self._to_pin(y), v, tau)


def _sosmd_step(
    z0: np.ndarray,
    z1: np.ndarray,
    z2: np.ndarray,
    y: np.ndarray,
    f0: np.ndarray,
    a1: float,
    a2: float,
    a3: float,
    h: float,
) -> None:
    """One explicit Euler step of the 2nd-order differentiator, in place (f0 = 0: Levant's)."""
    eps = y - z0
    sg = np.sign(eps)
    c = np.cbrt(np.abs(eps))
    z0 += h * (z1 + a1 * c * c * sg)
    z1 += h * (z2 + a2 * c * sg + f0)
    z2 += h * (a3 * sg)


_SOSMD_STEP = kernel(_sosmd_step)


class HOSMObserver(Observer):
    """Second-order sliding-mode observer with the nominal model injected (DESIGN.md).

    Args:
        robot: nominal model M0, C0, G0.
        dt: update period [s].
        L: bound on |d'| [rad/s^3] for the standard gains.
        gains: ``"standard"``, ``"paper-printed"`` or explicit (a1, a2, a3); see :func:`hosm_gains`.
        lambdas: (l1, l2, l3) of the standard gains.
    """

    def update(self, y: np.ndarray, tau: np.ndarray, steps: int = 1) -> None:
        """Euler step(s) from the previous measurement and the held torque; then store y."""
        h, a1, a2, a3 = self.dt, self.a1, self.a2, self.a3
        y_prev = self._y
        yp = self._to_pin(y_prev)
        z0, z1, z2 = self.z0, self.z1, self.z2
        step, model, data, aba = self._step_k, self._model, self._data, pin.aba
        for _ in range(steps):
            step(z0, z1, z2, y_prev, aba(model, data, yp, z1, tau), a1, a2, a3, h)
        y_prev[:] = y

    def _disturbance_view(self) -> np.ndarray:
        return self.z2


class LevantDifferentiator(Observer):
    """Model-free robust exact differentiator (Levant 2003), the same interface.

    ``z2`` estimates q''. :attr:`estimates` reports ``d_hat = z2 - f0(y, z1, tau)``, the nominal
    model's view of the disturbance, so that a controller can compensate it the same way (this
    costs one ABA per update, outside the differentiator's own dynamics).

    Args:
        robot: nominal model (used only for ``d_hat``).
        dt: update period [s].
        L: bound on |q'''| [rad/s^3].
        gains: as for :class:`HOSMObserver`.
        lambdas: (l1, l2, l3) of the standard gains.
    """

    def __init__(
        self,
        robot: Robot,
        dt: float,
        L: float | None = 10.0,
        gains: Literal["standard", "paper-printed"] | Sequence[float] = "standard",
        lambdas: Sequence[float] = STANDARD_LAMBDAS,
    ) -> None:
        super().__init__(robot, dt, L, gains, lambdas)
        self._tau = np.zeros(self.n)
        self._zero = np.zeros(self.n)
        self._d: np.ndarray | None = None

    def reset(self, y0: np.ndarray, v0: np.ndarray | None = None) -> None:  # noqa: D102
        super().reset(y0, v0)
        self._tau = np.zeros(self.n)
        self._d = None

    def update(self, y: np.ndarray, tau: np.ndarray, steps: int = 1) -> None:
        """Euler step(s) from the previous measurement; then store y."""
        h, a1, a2, a3 = self.dt, self.a1, self.a2, self.a3
        y_prev, z0, z1, z2, zero, step = (
            self._y,
            self.z0,
            self.z1,
            self.z2,
            self._zero,
            self._step_k,
        )
        for _ in range(steps):
            step(z0, z1, z2, y_prev, zero, a1, a2, a3, h)
        y_prev[:] = y
        self._tau[:] = tau
        self._d = None

    def disturbance(self) -> np.ndarray:
        """z2 - f0(y, z1, tau): measured acceleration minus the nominal model's (one ABA)."""
        return self._disturbance_view().copy()

    def _disturbance_view(self) -> np.ndarray:
        """z2 - f0(y, z1, tau): measured acceleration minus the nominal model's (one ABA)."""
        if self._d is None:
            self._d = self.z2 - self._f0(self._y, self.z1, self._tau)
        return self._d

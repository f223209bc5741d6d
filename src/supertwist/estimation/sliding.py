"""Sliding-mode estimators: Levant's differentiator (no model) and the HOSM observer (a model).

Both run the observers' own equations (:mod:`supertwist.observers.differentiator`): the
model-free one the compiled step of :class:`~supertwist.LevantDifferentiator`, the model-based
one a :class:`~supertwist.HOSMObserver`. They differ from the observers inside the controllers in
one respect: the new sample enters the step that ends at its own time (the controllers advance
from the previous sample, see :mod:`supertwist.observers.base`), and the returned velocity is
moved to that time. With the implicit discretisation (the default) the step is

.. code-block:: text

    z_k = z_(k-1) + h F(z_k, y_k)          (the sign terms solved exactly)

whose equilibrium on a quadratic ``y(t)`` (``y''' = 0``) is ``z0 = y``, ``z2 = y''`` (or
``y'' - f0`` with the model) and ``z1 = y'(t_k) - h/2 y''``: the estimator returns
``v = z1 + h/2 a`` and ``a = z2 (+ f0)``, exact on quadratics. With the explicit discretisation
(``z_k = z_(k-1) + h F(z_(k-1), y_k)``) the equilibrium is ``z1 = y'(t_k + 3h/2)``, and
``v = z1 - 3h/2 a``; the sign terms then chatter, by about ``a3 h^2`` in ``a`` and ``a3 h^3`` in
``v`` around that equilibrium.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, ClassVar, Literal

import numpy as np

from .._math import param_matrix
from ..errors import ConfigError
from ..observers import HOSMObserver, LevantDifferentiator
from ..observers.base import UPDATE_SIG, update_kernel_for
from ..observers.gains import hosm_gains
from .base import VelocityEstimator

if TYPE_CHECKING:
    from ..robot import Robot

__all__ = ["DEFAULT_L", "HOSMEstimator", "LevantEstimator", "SlidingModeEstimator"]

#: the default bound of the standard gains [rad/s^3] (docs/estimation.md: chosen from the table)
DEFAULT_L = 1000.0

Discretization = Literal["explicit", "implicit"]


def _alignment(discretization: str, dt: float) -> float:
    """The factor c of ``v = z1 + c a`` that moves z1 to the sample's time (module docstring)."""
    if discretization == "implicit":
        return 0.5 * dt
    if discretization == "explicit":
        return -1.5 * dt
    raise ConfigError(
        f"estimator discretization must be 'explicit' or 'implicit', got {discretization!r}"
    )


def _per_joint(L: float | Sequence[float], n: int) -> np.ndarray:
    Ls = np.asarray(L, dtype=float).reshape(-1)
    if Ls.size not in (1, n):
        raise ConfigError(f"estimator L has {Ls.size} values; give 1 or n = {n}")
    return np.broadcast_to(Ls, (n,)).copy()


class SlidingModeEstimator(VelocityEstimator):
    """Base of the two sliding-mode estimators: the bound L, the discretisation, the alignment.

    Attributes:
        L: the bound per joint [rad/s^3].
        c: the alignment factor of ``v = z1 + c a`` [s] (module docstring).
    """

    order: ClassVar[int] = 2

    def _setup(self, L: float | Sequence[float], discretization: str) -> None:
        self.c = _alignment(discretization, self.dt)
        self.discretization = discretization
        self.L = _per_joint(L, self.n)

    def to_config(self) -> dict[str, Any]:  # noqa: D102
        L = float(self.L[0]) if np.all(self.L == self.L[0]) else self.L.tolist()
        return {"type": self.kind, "L": L, "discretization": self.discretization}


class LevantEstimator(SlidingModeEstimator):
    """Levant's second-order robust exact differentiator, no model (Levant 2003).

    Exact when ``|y'''| <= L`` (in continuous time; module docstring for the discrete one),
    in finite time. Gains ``a1 = 2 L^(1/3)``, ``a2 = 2.12 L^(2/3)``, ``a3 = 1.1 L``.

    Args:
        dt: sampling period [s].
        n: number of joints.
        L: bound on ``|q'''|`` [rad/s^3], one value or one per joint.
        discretization: ``"implicit"`` (the default) or ``"explicit"`` Euler.
    """

    kind = "levant"

    def __init__(
        self,
        dt: float,
        n: int,
        L: float | Sequence[float] = DEFAULT_L,
        discretization: Discretization = "implicit",
    ) -> None:
        super().__init__(dt, n)
        self._setup(L, discretization)
        gains = [hosm_gains(float(x)) for x in self.L]
        cols = tuple(np.array([g[i] for g in gains]) for i in range(3))
        self.P = param_matrix(cols, self.n)  # (rows a1, a2, a3)
        self.Z = np.zeros((3, self.n))
        self._f0 = np.zeros(self.n)
        self._bind_step()

    def _bind_step(self) -> None:
        step = (LevantDifferentiator.kernel_implicit if self.discretization == "implicit"
                else LevantDifferentiator.kernel)  # fmt: skip
        self._kn_step = update_kernel_for(step).entry(UPDATE_SIG)

    def _start(self, y0: np.ndarray) -> None:
        self.Z[:] = 0.0
        self.Z[0] = y0

    def _step(self, y: np.ndarray, tau: np.ndarray | None) -> None:
        Z = self.Z
        self._kn_step(Z, self.P, self.dt, y, self._f0)
        self.a[:] = Z[2]
        np.multiply(Z[2], self.c, out=self.v)
        self.v += Z[1]

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state.pop("_kn_step", None)
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._bind_step()


class HOSMEstimator(SlidingModeEstimator):
    """The HOSM observer with the nominal model injected: velocity, acceleration, disturbance.

    A :class:`~supertwist.HOSMObserver` (one ABA per step) fed with the new sample and the
    torque applied over the last period; ``a = d_hat + f0(y, v_hat, tau)``, the model's
    acceleration plus the estimated lumped disturbance. Exact when ``|d'| <= L``: the model
    removes the known part of the motion, so L bounds only what the model misses.

    Args:
        robot: the nominal model.
        dt: sampling period [s].
        L: bound on ``|d'|`` [rad/s^3], one value or one per joint.
        discretization: ``"implicit"`` (the default) or ``"explicit"`` Euler.

    Attributes:
        observer: the observer (its ``Z`` rows z0, z1, z2 = d_hat).
    """

    kind = "hosm"
    needs_torque: ClassVar[bool] = True

    def __init__(
        self,
        robot: Robot,
        dt: float,
        L: float | Sequence[float] = DEFAULT_L,
        discretization: Discretization = "implicit",
    ) -> None:
        super().__init__(dt, robot.dof)
        self._setup(L, discretization)
        Lo: Any = float(self.L[0]) if np.all(self.L == self.L[0]) else self.L.tolist()
        self.observer = HOSMObserver(robot, self.dt, L=Lo, discretization=discretization)

    @property
    def disturbance(self) -> np.ndarray:
        """The lumped disturbance estimate d_hat [rad/s^2] (a copy)."""
        return self.observer.disturbance()

    def _start(self, y0: np.ndarray) -> None:
        self.observer.reset(y0)

    def _step(self, y: np.ndarray, tau: np.ndarray | None) -> None:
        obs = self.observer
        obs.y_prev[:] = y
        obs.advance_held(tau, 1)  # type: ignore[arg-type]
        Z = obs.Z
        np.add(Z[obs.DISTURBANCE], obs.model_acceleration(tau), out=self.a)  # type: ignore[arg-type]
        np.multiply(self.a, self.c, out=self.v)
        self.v += Z[obs.VELOCITY]

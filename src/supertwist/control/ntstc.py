"""Non-singular terminal super-twisting control with a HOSM observer (NTSTC)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import ConfigError
from .base import Controller
from .super_twisting import SuperTwisting, stc_gains
from .surfaces import NonsingularTerminalSurface, Surface

if TYPE_CHECKING:
    from ..observers.hosm import Observer
    from ..robot import Robot

__all__ = ["NTSTController"]


class NTSTController(Controller):
    """Non-singular terminal sliding surface + super-twisting law on computed torque.

    With ``e = y - qd``, ``ev = v_hat - qd'`` and the observer's estimates (q_hat, v_hat, d_hat):

    .. code-block:: text

        s   = e + (1/beta) sig(ev)^(p/q)                      (the surface; Feng et al. 2002)
        v   = -k1 sig(s)^(1/2) + w,     w' = -k2 sign(s)      (super-twisting; Levant 1993)
        u   = qd'' - beta (q/p) sig(ev)^(2 - p/q) + v - d_hat (non-singular law; DESIGN.md)
        tau = M0(y) u + C0(y, v_hat) v_hat + G0(y)            (one nominal RNEA call)

    so that ``s' = (p / (q beta)) |ev|^(p/q - 1) (v + delta)``. The paper's eq. (18)/(35)
    multiplies the super-twisting term by ``|ev|^(1 - p/q)``, unbounded at ev = 0; we do not.
    ``w`` is integrated with the current ``sign(s)`` (semi-implicit Euler) and held on joints
    whose torque was saturated in the previous period (anti-windup).

    Args:
        robot: nominal model.
        dt: control period [s].
        observer: HOSM observer (or Levant differentiator) giving (q_hat, v_hat, d_hat).
        surface: sliding surface (default non-singular terminal, beta = 2.5, p/q = 5/3).
        C: bound on |delta'| [rad/s^3] for the gains k1 = 1.5 sqrt(C), k2 = 1.1 C.
        k1: explicit gain [rad^(1/2)/s^2] (with k2, instead of C).
        k2: explicit gain [rad/s^3].
        compensation: subtract the observer's disturbance estimate d_hat from u.
        saturate: clip tau at ``effort_limits`` with anti-windup.
        effort_limits: |tau| bounds [N m]; default the URDF's.
    """

    name = "ntstc"

    def __init__(
        self,
        robot: Robot,
        dt: float,
        observer: Observer,
        surface: Surface | None = None,
        C: float | None = 5.0,
        k1: Any = None,
        k2: Any = None,
        compensation: bool = True,
        saturate: bool = True,
        effort_limits: Any = None,
    ) -> None:
        super().__init__(robot, dt, observer, saturate, effort_limits)
        if observer is None:
            raise ConfigError("NTSTController needs an observer (HOSMObserver(robot, dt, L=...))")
        self.surface = surface if surface is not None else NonsingularTerminalSurface()
        if (k1 is None) != (k2 is None):
            raise ConfigError("give both k1 and k2, or neither (then C sets them)")
        if k1 is None:
            if C is None:
                raise ConfigError("give the bound C or the gains k1, k2")
            k1, k2 = stc_gains(C)
        self.C = C
        self.stc = SuperTwisting(self.n, k1, k2)
        self.compensation = bool(compensation)

    def _reset_states(self, y0: np.ndarray) -> None:
        self.stc.reset()

    def _compute(
        self, steps: int, y: np.ndarray, qd: np.ndarray, vd: np.ndarray, ad: np.ndarray
    ) -> np.ndarray:
        obs = self.observer
        assert obs is not None
        v_hat = obs.z1
        e = y - qd
        ev = v_hat - vd
        s = self.surface.value(e, ev)
        if steps:
            self.stc.advance(s, steps * self.dt, hold=self._sat)
        u = ad - self.surface.drift(e, ev) + self.stc.output(s)
        if self.compensation:
            u = u - obs.disturbance()
        self._s = s
        return self._rnea(y, v_hat, u)

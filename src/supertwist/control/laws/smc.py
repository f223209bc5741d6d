"""First-order sliding-mode control on computed torque, sign or boundary-layer switching."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from ..._math import sgn
from ...errors import ConfigError
from ..computed_torque import ComputedTorqueController
from ..surfaces import LinearSurface, Surface
from .pd import gain_vector

if TYPE_CHECKING:
    from ...observers.base import Observer
    from ...robot import Robot

__all__ = ["SlidingModeController"]

_SWITCHING = {"sign": 0.0, "sat": 1.0}


class SlidingModeController(ComputedTorqueController):
    """First-order sliding-mode control on computed torque, sign or boundary-layer switching.

    .. code-block:: text

        s   = s(e, ev)            (linear: e + ev / lam; NTSM: e + sig(ev)^(p/q) / beta)
        u   = qd'' - drift(e, ev) - K switch(s) [- d_hat]
        switch(s) = sign(s)  or  sat(s / phi) = clip(s / phi, -1, 1)
        tau = M0(y) u + C0(y, v_hat) v_hat + G0(y)

    so that ``s' = (ds/dev) (-K switch(s) + delta)``: ``s`` reaches 0 in finite time when
    ``K > |delta|`` (with ``sign``), or a band ``|s| <= phi`` (with ``sat``). Linear surface +
    sign: Utkin 1977, Slotine & Li 1991 sec. 7.1; + sat: Slotine & Sastry 1983; non-singular
    terminal surface + sign: Feng, Yu & Man 2002, eq. 9.

    Args:
        robot: nominal model.
        dt: control period [s].
        observer: the HOSM observer giving v_hat (and d_hat).
        surface: sliding surface (default linear, lam = 5 1/s).
        K: switching gain [rad/s^2], > ``|delta|``, scalar or per joint.
        switching: ``"sign"`` or ``"sat"``.
        phi: boundary-layer width [rad] of ``"sat"``.
        compensation: subtract d_hat from u (default off: the classical law).
        saturate: clip tau at ``effort_limits``.
        effort_limits: ``|tau|`` bounds [N m]; default the URDF's.
    """

    name = "smc"
    requires_observer = True

    def __init__(
        self,
        robot: Robot,
        dt: float,
        observer: Observer,
        surface: Surface | None = None,
        K: Any = 1.0,
        switching: Literal["sign", "sat"] = "sign",
        phi: float = 0.01,
        compensation: bool = False,
        saturate: bool = True,
        effort_limits: Any = None,
    ) -> None:
        if switching not in _SWITCHING:
            raise ConfigError(f"switching must be 'sign' or 'sat', got {switching!r}")
        self.K = gain_vector(K, robot.dof, "K", "rad/s^2")
        self.switching = switching
        self.phi = float(phi)
        if not (np.isfinite(self.phi) and self.phi > 0):
            raise ConfigError(f"boundary layer phi must be finite and > 0 [rad], got {phi}")
        super().__init__(
            robot, dt, observer, surface if surface is not None else LinearSurface(),
            compensation=compensation, saturate=saturate, effort_limits=effort_limits,
        )  # fmt: skip

    @staticmethod
    def law(
        X: np.ndarray,
        j: int,
        e: float,
        ev: float,
        s: float,
        ds: float,
        drift: float,
        ad: float,
        h: float,
        hold: bool,
        P: np.ndarray,
    ) -> float:
        """``u = qd'' - drift - K switch(s)``; P rows K, phi, switching (0 sign, 1 sat)."""
        if P[2, j] == 0.0:
            sw = sgn(s)
        else:
            sw = min(max(s / P[1, j], -1.0), 1.0)
        return ad - drift - P[0, j] * sw

    def law_params(self) -> tuple[Any, ...]:  # noqa: D102
        return (self.K, self.phi, _SWITCHING[self.switching])

"""First-order sliding-mode control on computed torque, sign or boundary-layer switching."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ..._math import sgn
from ...params import Param, literal, num
from ..computed_torque import BASE_SPEC, ComputedTorqueController
from ..surfaces import LinearSurface, Surface

if TYPE_CHECKING:
    from ...robot import Robot

__all__ = ["SlidingModeController"]

SPEC = BASE_SPEC.extend(
    Param("K", num(0, open_lo=True), "switching gain, > |delta|", "rad/s^2", 1.0,
          per_joint=True, row=True),
    Param("switching", literal("sign", "sat"), "sign(s), or the boundary layer sat(s / phi)",
          "", "sign"),
    Param("phi", num(0, open_lo=True), "boundary-layer width of 'sat'", "rad", 0.01, row=True),
    Param("compensation", BASE_SPEC["compensation"].type,
          "subtract the observer's disturbance estimate d_hat from u (off: the classical law)",
          "", False),
)  # fmt: skip
R = SPEC.rows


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
    terminal surface + sign: Feng, Yu & Man 2002, eq. 9. The switching is a compile-time
    choice (each has its own law).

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
    spec = SPEC
    K: Any
    switching: str
    phi: float

    def default_surface(self) -> Surface:  # noqa: D102
        return LinearSurface()

    def setup(self, robot: Robot) -> None:  # noqa: D102
        return None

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
    ) -> tuple[float, float]:
        """``u = qd'' - drift - K sign(s)``."""
        return ad - drift - P[R.K, j] * sgn(s), s

    @staticmethod
    def law_sat(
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
    ) -> tuple[float, float]:
        """``u = qd'' - drift - K sat(s / phi)``."""
        return ad - drift - P[R.K, j] * min(max(s / P[R.phi, j], -1.0), 1.0), s

    def law_kernel(self) -> Any:  # noqa: D102
        return type(self).law_sat if self.switching == "sat" else type(self).law

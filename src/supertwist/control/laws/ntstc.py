"""Non-singular terminal super-twisting control with a HOSM observer (NTSTC)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from ..._math import sgn
from ...errors import ConfigError
from ..computed_torque import ComputedTorqueController
from ..super_twisting import SuperTwisting, stc_gains, stc_implicit_step, stc_step
from ..surfaces import NonsingularTerminalSurface, Surface

if TYPE_CHECKING:
    from ...observers.base import Observer
    from ...robot import Robot

__all__ = ["DISCRETIZATIONS", "NTSTController", "check_discretization"]

#: the super-twisting law's discretisations (``[controller] discretization``)
DISCRETIZATIONS = ("explicit", "implicit")


def check_discretization(value: Any) -> str:
    """``value`` if it names a discretisation of the super-twisting law, else a ConfigError."""
    if value not in DISCRETIZATIONS:
        raise ConfigError(
            f"controller discretization must be 'explicit' or 'implicit', got {value!r}"
        )
    return str(value)


class NTSTController(ComputedTorqueController):
    """Non-singular terminal sliding surface + super-twisting law on computed torque.

    With ``e = y - qd``, ``ev = v_hat - qd'`` and the observer's estimates (q_hat, v_hat, d_hat):

    .. code-block:: text

        s   = e + (1/beta) sig(ev)^(p/q)                      (the surface; Feng et al. 2002)
        v   = -k1 sig(s)^rho + w,      w' = -k2 sign(s)       (super-twisting structure)
        u   = qd'' - drift_band(ev) + v [- d_hat]
        tau = M0(y) u + C0(y, v_hat) v_hat + G0(y)            (one nominal RNEA call)

    ``drift = beta (q/p) sig(ev)^(2 - p/q)`` is the surface's drift; with ``p/q > 3/2`` it is
    steeper than ``sig(ev)^(1/2)`` at ``ev = 0`` and ``drift_band`` replaces it on
    ``|ev| < band`` by ``drift(band) sig(ev / band)^(1/2)`` (continuous at the band's edge).
    The defaults ``rho = 1/3``, ``band = 1e-2`` rad/s make the reduced loop converge (no limit
    cycle; docs/math.md gives the argument and the measurements); ``rho = 1/2``, ``band = 0``
    is the law of earlier releases (``ntstc-accel``), which settles on a limit cycle of about
    1e-3 rad because ``s' = (p / (q beta)) |ev|^(p/q - 1) (v + delta)`` loses its input gain
    at ``ev = 0``. ``w`` is held on joints whose torque was saturated in the previous period
    (anti-windup).

    Discretisation (``discretization``): ``"explicit"`` integrates ``w`` with the current
    ``sign(s)`` (semi-implicit Euler; the default); ``"implicit"`` solves the law at the
    period's end (:func:`~supertwist.control.super_twisting.stc_implicit_step`) on the
    prediction ``s+ = s + h ds/dev (drift - drift_band(ev) + v)`` (``s' = ds/dev (v + delta)``
    with the surface's own drift, plus the band's residual; ``delta`` taken 0): ``s+`` and the
    set-valued ``sign(s+)`` solve ``s+ + h g (k1 sig(s+)^rho + h k2 sign(s+)) = s + h g (m + w)``
    with ``g = ds/dev`` and ``m`` the band's residual, then ``w+ = w - h k2 sign(s+)``,
    ``v = -k1 sig(s+)^rho + w+`` (Brogliato, Polyakov & Efimov 2020).

    Args:
        robot: nominal model.
        dt: control period [s].
        observer: HOSM observer (or Levant differentiator) giving (q_hat, v_hat, d_hat).
        surface: sliding surface (default non-singular terminal, beta = 2.5, p/q = 5/3).
        C: bound on ``|delta'|`` [rad/s^3] for the gains k1 = 1.5 sqrt(C), k2 = 1.1 C.
        k1: explicit gain (with k2, instead of C).
        k2: explicit gain [rad/s^3].
        compensation: subtract the observer's disturbance estimate d_hat from u.
        saturate: clip tau at ``effort_limits`` with anti-windup.
        effort_limits: ``|tau|`` bounds [N m]; default the URDF's.
        exponent: rho, the exponent of the proportional term, in (0, 1).
        band: the drift band [rad/s], >= 0 (0: no band).
        oracle: use the plant's true velocity (``feed_oracle``) instead of an observer; not
            position-only, for experiments that isolate the observer's effect.
        health: the health checks and fault reaction
            (:class:`~supertwist.control.health.checks.HealthConfig`).
        discretization: the super-twisting law's scheme, ``"explicit"`` or ``"implicit"``.
    """

    name = "ntstc"
    requires_observer = True
    law_state = ("w",)
    integrator_rows = 1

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
        exponent: float = 1.0 / 3.0,
        band: float = 1e-2,
        oracle: bool = False,
        health: Any = None,
        discretization: str = "explicit",
    ) -> None:
        self.discretization = check_discretization(discretization)
        if oracle:  # the plant's true velocity instead of an observer (for experiments)
            self.requires_observer = False
        self.band = float(band)
        if not (math.isfinite(self.band) and self.band >= 0.0):
            raise ConfigError(f"drift band must be finite and >= 0 [rad/s], got {band}")
        if (k1 is None) != (k2 is None):
            raise ConfigError("give both k1 and k2, or neither (then C sets them)")
        if k1 is None:
            if C is None:
                raise ConfigError("give the bound C or the gains k1, k2")
            k1, k2 = stc_gains(C)
        self.C = C
        self.stc = SuperTwisting(robot.dof, k1, k2, exponent)
        super().__init__(
            robot,
            dt,
            observer,
            surface if surface is not None else NonsingularTerminalSurface(),
            compensation=compensation,
            saturate=saturate,
            effort_limits=effort_limits,
            oracle=oracle,
            health=health,
        )
        self.stc.w = self.X[0]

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
        """``u = qd'' - drift + v``, v the super-twisting step; X row w.

        P rows: k1, k2, the exponent rho, the band eps, the drift at its edge (0: no band), the
        scheme (0 explicit, 1 implicit).
        """
        de, d0 = P[4, j], drift
        if de != 0.0:
            eps, a = P[3, j], abs(ev)
            if a < eps:
                drift = de * sgn(ev) * math.sqrt(a / eps)
        if P[5, j] == 0.0:
            v, w = stc_step(s, X[0, j], P[0, j], P[1, j], P[2, j], h, hold)
        else:
            g, w = max(ds, 0.0), X[0, j]
            r = s + h * g * (d0 - drift + w)
            v, w = stc_implicit_step(r, w, P[0, j], P[1, j], P[2, j], h, g, hold)
        X[0, j] = w
        return ad - drift + v

    def law_params(self) -> tuple[Any, ...]:  # noqa: D102
        scheme = 1.0 if self.discretization == "implicit" else 0.0
        return (self.stc.k1, self.stc.k2, self.stc.rho, self.band, self.band_drift(), scheme)

    def band_drift(self) -> np.ndarray:
        """The surface's drift at ``ev = band`` (``e = 0``) where the band applies, else 0.

        The band replaces a drift steeper than ``sig(ev)^(1/2)`` near ``ev = 0`` (the
        non-singular terminal surface with p/q > 3/2) by ``drift(band) sig(ev / band)^(1/2)``
        for ``|ev| < band``; a drift that is not steeper (p/q <= 3/2, the linear surface) is
        kept as it is.
        """
        n, eps = self.n, self.band
        if eps <= 0.0:
            return np.zeros(n)
        zero = np.zeros(n)
        d_eps = self.surface.drift(zero, np.full(n, eps))
        d_quarter = self.surface.drift(zero, np.full(n, eps / 4.0))
        steeper = np.abs(d_eps) < 2.0 * np.abs(d_quarter)  # exponent < 1/2
        return np.where(steeper, d_eps, 0.0)

    def _reset_states(self, y0: np.ndarray) -> None:
        super()._reset_states(y0)
        self.stc.w = self.X[0]

    def _bind_views(self) -> None:
        super()._bind_views()
        self.stc.w = self.X[0]

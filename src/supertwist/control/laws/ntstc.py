"""Non-singular terminal super-twisting control with a HOSM observer (NTSTC)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from ..._jit import jitable
from ..._math import sgn
from ...errors import ConfigError
from ...params import Param, Spec, literal, num
from ..computed_torque import BASE_SPEC, ComputedTorqueController
from ..super_twisting import SuperTwisting, stc_explicit, stc_gains, stc_implicit
from ..surfaces import NonsingularTerminalSurface, Surface

if TYPE_CHECKING:
    from ...robot import Robot

__all__ = [
    "DISCRETIZATIONS",
    "SPEC",
    "NTSTController",
    "check_discretization",
    "fixed_gains",
    "ntstc_law",
]

#: the super-twisting law's discretisations (``[controller] discretization``)
DISCRETIZATIONS = ("explicit", "implicit")


def check_discretization(value: Any) -> str:
    """``value`` if it names a discretisation of the super-twisting law, else a ConfigError."""
    if value not in DISCRETIZATIONS:
        raise ConfigError(
            f"controller discretization must be 'explicit' or 'implicit', got {value!r}"
        )
    return str(value)


#: the parameters of the NTSTC family (``[controller]`` of ``ntstc``)
SPEC = Spec(
    Param("C", num(0, open_lo=True), "bound on |delta'| for the gains k1 = 1.5 sqrt(C), "
          "k2 = 1.1 C", "rad/s^3", 5.0, per_joint=True, auto=True),
    Param("k1", num(0, open_lo=True), "explicit proportional gain (with k2, instead of C)",
          "rad^(1-rho)/s^2", None, per_joint=True),
    Param("k2", num(0, open_lo=True), "explicit integral gain (with k1, instead of C)",
          "rad/s^3", None, per_joint=True),
    *BASE_SPEC.params,
    Param("exponent", num(0, 1, open_lo=True, open_hi=True),
          "rho, the exponent of the proportional term", "", 1.0 / 3.0),
    Param("band", num(0), "the drift band (0: none)", "rad/s", 1e-2),
    Param("discretization", literal(*DISCRETIZATIONS), "the super-twisting law's scheme", "",
          "explicit"),
    rows=("k1", "k2", "rho", "band", "band_drift"),
)  # fmt: skip
R = SPEC.rows


@jitable
def fixed_gains(
    X: np.ndarray, j: int, e: float, s: float, h: float, hold: bool, P: np.ndarray
) -> tuple[float, float]:
    """The super-twisting gains (k1, k2) of joint j: the constant rows k1, k2."""
    return P[R.k1, j], P[R.k2, j]


def ntstc_law(stc: Any, gains: Any) -> Any:
    """The NTSTC law around a super-twisting step and a source of its gains.

    Both are chosen at compile time: ``stc`` is :func:`~supertwist.control.super_twisting.
    stc_explicit` or ``stc_implicit``; ``gains(X, j, e, s, h, hold, P) -> (k1, k2)`` is
    :func:`fixed_gains` or an adaptation (``ntstc-adaptive``), which may keep state in the rows
    of X after ``w``. The law reads the rows of :data:`SPEC` (a spec that extends it keeps them
    first).
    """

    def law(
        X: np.ndarray, j: int, e: float, ev: float, s: float, ds: float, drift: float, ad: float,
        h: float, hold: bool, P: np.ndarray,
    ) -> tuple[float, float]:  # fmt: skip
        de, d0 = P[R.band_drift, j], drift
        if de != 0.0:
            eps, a = P[R.band, j], abs(ev)
            if a < eps:
                drift = de * sgn(ev) * math.sqrt(a / eps)
        k1, k2 = gains(X, j, e, s, h, hold, P)
        g, w = max(ds, 0.0), X[0, j]
        r = s + h * g * (d0 - drift + w)  # (the implicit step's prediction of s)
        v, X[0, j] = stc(s, r, w, k1, k2, P[R.rho, j], h, g, hold)
        return ad - drift + v, s

    return law


_LAW_EXPLICIT = ntstc_law(stc_explicit, fixed_gains)
_LAW_IMPLICIT = ntstc_law(stc_implicit, fixed_gains)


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
        discretization: the super-twisting law's scheme, ``"explicit"`` or ``"implicit"`` (a
            compile-time choice: each has its own law).
        oracle: use the plant's true velocity (``feed_oracle``) instead of an observer; not
            position-only, for experiments that isolate the observer's effect.
        health: the health checks and fault reaction
            (:class:`~supertwist.control.health.HealthConfig`).
    """

    name = "ntstc"
    requires_observer = True
    law_state: ClassVar[tuple[str, ...]] = ("w",)
    integrator_rows = 1
    spec = SPEC
    C: Any
    k1: Any
    k2: Any
    exponent: float
    band: float
    discretization: str

    def __init__(self, *args: Any, **kw: Any) -> None:
        if kw.get("oracle"):  # the plant's true velocity instead of an observer (experiments)
            self.requires_observer = False
        super().__init__(*args, **kw)
        self.stc.w = self.X[0]

    def default_surface(self) -> Surface:  # noqa: D102
        return NonsingularTerminalSurface()

    def setup(self, robot: Robot) -> None:
        """The super-twisting gains: k1 = 1.5 sqrt(C), k2 = 1.1 C per joint, or k1, k2."""
        if (self.k1 is None) != (self.k2 is None):
            raise ConfigError("give both k1 and k2, or neither (then C sets them)")
        if self.k1 is None:
            if self.C is None:
                raise ConfigError("give the bound C or the gains k1, k2")
            Cs = np.broadcast_to(np.asarray(self.C, dtype=float), (robot.dof,))
            gains = [stc_gains(float(c)) for c in Cs]
            k1, k2 = [g[0] for g in gains], [g[1] for g in gains]
        else:
            k1, k2 = self.k1, self.k2
        self.stc = SuperTwisting(robot.dof, k1, k2, self.exponent)

    law = staticmethod(_LAW_EXPLICIT)
    law_implicit = staticmethod(_LAW_IMPLICIT)

    def law_kernel(self) -> Any:  # noqa: D102
        t = type(self)
        return t.law_implicit if self.discretization == "implicit" else t.law

    def row_values(self) -> dict[str, Any]:  # noqa: D102
        stc = self.stc
        return {"k1": stc.k1, "k2": stc.k2, "rho": stc.rho, "band": self.band,
                "band_drift": self.band_drift()}  # fmt: skip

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

    @classmethod
    def auto(cls, name: str, table: dict[str, Any], ctx: Any) -> Any:
        """``C = "auto"``: the derived bound on ``|delta'|`` per joint."""
        return [float(c) for c in ctx.derived.C]

    def _reset_states(self, y0: np.ndarray) -> None:
        super()._reset_states(y0)
        self.stc.w = self.X[0]

    def _bind_views(self) -> None:
        super()._bind_views()
        self.stc.w = self.X[0]

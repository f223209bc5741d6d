"""The non-recursive second-order sliding-mode differentiator (Levant 2003), one step.

With measurement ``y`` and ``eps = y - z0``, explicit Euler at the period ``h``:

.. code-block:: text

    z0' = z1 + a1 sig(eps)^(2/3)
    z1' = z2 + a2 sig(eps)^(1/3) + f0          # f0: the injected model (0 for Levant's)
    z2' = a3 sign(eps)

Gains (a1, a2, a3) from a bound L: :func:`~supertwist.observers.gains.hosm_gains`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .._jit import jitable
from .._math import sgn
from ..params import Param, Spec, list_of, literal, num
from .base import Observer
from .gains import STANDARD_LAMBDAS, hosm_gains

__all__ = ["SecondOrderDifferentiator", "explicit_step", "implicit_step"]


@jitable
def explicit_step(
    Z: np.ndarray, j: int, y: float, f0: float, a1: float, a2: float, a3: float, h: float
) -> None:
    """Explicit Euler of the differentiator from the sample y at the step's start.

    With ``eps = y - z0``: ``z0 += h (z1 + a1 sig(eps)^(2/3))``, ``z1 += h (z2 + a2
    sig(eps)^(1/3) + f0)``, ``z2 += h a3 sign(eps)`` (the module docstring's equations).
    """
    z0, z1, z2 = Z[0, j], Z[1, j], Z[2, j]
    eps = y - z0
    sg = sgn(eps)
    c = np.cbrt(abs(eps))
    Z[0, j] = z0 + h * (z1 + a1 * c * c * sg)
    Z[1, j] = z1 + h * (z2 + a2 * c * sg + f0)
    Z[2, j] = z2 + h * (a3 * sg)


@jitable
def implicit_step(
    Z: np.ndarray, j: int, y1: float, f0: float, a1: float, a2: float, a3: float, h: float
) -> None:
    """Implicit Euler of the differentiator at the new sample y1 (the sign set-valued).

    With ``r = y1 - z0 - h z1 - h^2 z2 - h^2 f0`` the end-point error ``eps1 = y1 - z0+`` solves
    ``r = eps1 + sign(eps1) (h a1 |eps1|^(2/3) + h^2 a2 |eps1|^(1/3) + h^3 a3)``: ``eps1 = 0``
    with ``sign = r / (h^3 a3)`` when ``|r| <= h^3 a3``, else ``|eps1| = u^3`` with u > 0 the
    root of ``u^3 + h a1 u^2 + h^2 a2 u + h^3 a3 - |r|`` (Newton, monotone from above).
    """
    z0, z1, z2 = Z[0, j], Z[1, j], Z[2, j]
    r = y1 - z0 - h * z1 - h * h * z2 - h * h * f0
    c3 = h * h * h * a3
    a = abs(r)
    if a <= c3:
        u = 0.0
        sg = r / c3
    else:
        b, c, d = h * a1, h * h * a2, c3 - a
        u = np.cbrt(a)
        for _ in range(60):
            f = ((u + b) * u + c) * u + d
            step = f / ((3.0 * u + 2.0 * b) * u + c)
            u -= step
            if abs(step) <= 1e-15 * (u + 1e-300):
                break
        sg = sgn(r)
    z2n = z2 + h * a3 * sg
    z1n = z1 + h * (z2n + a2 * u * sg + f0)
    Z[0, j] = y1 - sg * u * u * u
    Z[1, j] = z1n
    Z[2, j] = z2n


#: the parameters of the second-order differentiators (``hosm``, ``levant``)
SPEC = Spec(
    Param("L", num(0, open_lo=True), "the bound of the standard gains: |d'| for the HOSM "
          "observer, |q'''| for Levant's", "rad/s^3", 10.0, per_joint=True, auto=True),
    Param("gains", literal("standard", "paper-printed") | list_of(num(0, open_lo=True), 3),
          "'standard' (from L and lambdas), 'paper-printed', or explicit [a1, a2, a3]", "",
          "standard"),
    Param("lambdas", list_of(num(0, open_lo=True), 3), "(l1, l2, l3) of the standard gains",
          "", list(STANDARD_LAMBDAS)),
    Param("discretization", literal("explicit", "implicit"),
          "explicit Euler from the previous sample, or implicit Euler at the new one", "",
          "explicit"),
    rows=("a1", "a2", "a3"),
)  # fmt: skip
R = SPEC.rows


class SecondOrderDifferentiator(Observer):
    """Base of the observers built on the second-order differentiator (gains a1, a2, a3).

    Args:
        robot: nominal model.
        dt: update period [s].
        L: the bound of the standard gains [rad/s^3], one for all joints or one per joint.
        gains: ``"standard"``, ``"paper-printed"`` or explicit (a1, a2, a3); see
            :func:`~supertwist.observers.gains.hosm_gains`.
        lambdas: (l1, l2, l3) of the standard gains.
        discretization: ``"explicit"`` Euler from the previous sample (the default), or
            ``"implicit"`` Euler at the new sample (the sign terms solved exactly: a scalar
            monotone equation per joint; no numerical chattering on a constant signal;
            Brogliato, Polyakov & Efimov 2020, Carvajal-Rubio et al. 2021). A compile-time
            choice: each has its own kernel.
    """

    spec = SPEC
    L: float | list[float]
    gains: Any
    lambdas: list[float]
    discretization: str
    a1: Any
    a2: Any
    a3: Any

    def setup(self) -> None:
        """The gains (a1, a2, a3) from L, gains and lambdas."""
        if isinstance(self.L, list):
            per = [hosm_gains(float(x), self.gains, self.lambdas) for x in self.L]
            self.a1, self.a2, self.a3 = (np.array([g[i] for g in per]) for i in range(3))
        else:
            self.a1, self.a2, self.a3 = hosm_gains(float(self.L), self.gains, self.lambdas)

    @staticmethod
    def kernel(
        Z: np.ndarray, j: int, y: float, y1: float, f0: float, P: np.ndarray, h: float
    ) -> None:
        """One explicit Euler step of joint j from the previous sample y."""
        explicit_step(Z, j, y, f0, P[R.a1, j], P[R.a2, j], P[R.a3, j], h)

    @staticmethod
    def kernel_implicit(
        Z: np.ndarray, j: int, y: float, y1: float, f0: float, P: np.ndarray, h: float
    ) -> None:
        """One implicit Euler step of joint j at the new sample y1."""
        implicit_step(Z, j, y1, f0, P[R.a1, j], P[R.a2, j], P[R.a3, j], h)

    def step_kernel(self) -> Any:  # noqa: D102
        t = type(self)
        return t.kernel_implicit if self.discretization == "implicit" else t.kernel

    def precision(self, h: float) -> np.ndarray:
        """``a3 h^3`` per joint: the order of ``|z0 - q|`` with sampling h (Levant 2003)."""
        return np.broadcast_to(np.asarray(self.a3, dtype=float) * h**3, (self.n,)).copy()

    def to_config(self) -> dict[str, Any]:  # noqa: D102
        out = super().to_config()
        if out.get("lambdas") == list(STANDARD_LAMBDAS):
            del out["lambdas"]
        if out.get("discretization") == "explicit":
            del out["discretization"]
        return out

    @classmethod
    def auto(cls, name: str, table: dict[str, Any], ctx: Any) -> Any:
        """``L = "auto"``: the derived bound.

        One for all joints (the largest), or one per joint with ``[gains]
        per_joint_observer = true`` (a wrist's bound no longer sets the shoulder's gains).
        """
        g = ctx.derived
        return [float(c) for c in g.C] if ctx.per_joint_observer else float(g.L)

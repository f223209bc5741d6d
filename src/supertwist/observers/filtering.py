"""Levant's filtering differentiator (Levant & Livne 2019) with the nominal model injected.

The second-order differentiator of :mod:`~supertwist.observers.differentiator` driven not by
the output error ``z0 - y`` but by ``w1``, its integral taken ``nf`` times (the filtering
order, 1 or 2): A. Levant and M. Livne, "Robust exact filtering differentiators", European
Journal of Control 55 (2020) 33-44 (online 2019), doi:10.1016/j.ejcon.2019.08.006. With
``N = 2 + nf``, ``[x]^a = |x|^a sign(x)`` and ``f0`` the nominal model's acceleration:

.. code-block:: text

    nf = 1 (N = 3)                                nf = 2 (N = 4)
    w1' = -l3 L^(1/4) [w1]^(3/4) + z0 - y         w1' = -l4 L^(1/5) [w1]^(4/5) + w2
                                                  w2' = -l3 L^(2/5) [w1]^(3/5) + z0 - y
    z0' = -l2 L^(2/4) [w1]^(2/4) + z1             z0' = -l2 L^(3/5) [w1]^(2/5) + z1
    z1' = -l1 L^(3/4) [w1]^(1/4) + z2 + f0        z1' = -l1 L^(4/5) [w1]^(1/5) + z2 + f0
    z2' = -l0 L sign(w1)                          z2' = -l0 L sign(w1)

(in general the k-th of the N + 1 equations has the gain ``l_(N+1-k) L^(k/(N+1))`` and the
power ``(N+1-k)/(N+1)`` of ``w1``), with the differentiator gains of order N (the paper's
Table; Levant 2018): ``(l0, ..., l3) = (1.1, 3.06, 4.16, 3)`` for nf = 1 and
``(l0, ..., l4) = (1.1, 4.57, 9.30, 10.03, 5)`` for nf = 2. ``z0 -> q``, ``z1 -> q'`` and
``z2 -> d`` (the lumped disturbance, as for :class:`~supertwist.HOSMObserver`) in finite time
when ``|d'| <= L``, exactly without noise; a noise ``eta`` enters only through its iterated
integrals, so a noise of small local average (sensor noise, quantisation) is filtered out.

Discretisation (Livne & Levant 2014, as the paper proposes): explicit Euler of the ``w`` rows
and of the correction terms, with the Taylor terms of the ``z`` chain over the period h,

.. code-block:: text

    z0+ = z0 + h (-k_z0 [w1]^.. + z1) + h^2/2 (z2 + f0)
    z1+ = z1 + h (-k_z1 [w1]^.. + z2 + f0)
    z2+ = z2 - h l0 L sign(w1)

from the previous sample (the time alignment of :mod:`~supertwist.observers.base`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, ClassVar

import numpy as np

from .._jit import jitable
from .._math import sgn
from ..errors import ConfigError
from ..params import Param, Spec, integer, list_of, num
from .base import OBSERVERS, Observer

__all__ = ["FILTERING_LAMBDAS", "FilteringDifferentiator", "filtering_gains"]

#: the differentiator gains of order N = 2 + nf, (l0, ..., l_N), per filtering order nf
FILTERING_LAMBDAS: dict[int, tuple[float, ...]] = {
    1: (1.1, 3.06, 4.16, 3.0),
    2: (1.1, 4.57, 9.30, 10.03, 5.0),
}


def filtering_gains(
    L: float, filtering: int = 1, lambdas: Sequence[float] | None = None
) -> tuple[float, float, float, float, float]:
    """The gains ``(k_w1, k_w2, k_z0, k_z1, k_z2)`` of the filtering differentiator.

    The k-th equation's gain is ``l_(N+1-k) L^(k/(N+1))`` (``N = 2 + filtering``); ``k_w2`` is
    0 for filtering order 1.

    Args:
        L: the bound on ``|d'|`` (model injected) [rad/s^3], finite and > 0.
        filtering: the filtering order nf, 1 or 2.
        lambdas: (l0, ..., l_N); default :data:`FILTERING_LAMBDAS`.
    """
    if filtering not in FILTERING_LAMBDAS:
        raise ConfigError(f"filtering order must be 1 or 2, got {filtering!r}")
    if not (np.isfinite(L) and L > 0):
        raise ConfigError(f"observer bound L must be finite and > 0 [rad/s^3], got {L}")
    n1 = 3 + filtering  # N + 1
    lam = tuple(float(x) for x in (FILTERING_LAMBDAS[filtering] if lambdas is None else lambdas))
    if len(lam) != n1 or not all(np.isfinite(x) and x > 0 for x in lam):
        raise ConfigError(
            f"filtering order {filtering} needs {n1} positive lambdas (l0, ..., l{n1 - 1}), "
            f"got {lambdas}"
        )
    k = [lam[n1 - i] * L ** (i / n1) for i in range(1, n1 + 1)]  # equations 1 .. N + 1
    if filtering == 1:
        return (k[0], 0.0, k[1], k[2], k[3])
    return (k[0], k[1], k[2], k[3], k[4])


@jitable
def _z_chain(
    Z: np.ndarray, j: int, z0: float, z1: float, z2: float, f0: float, sg: float, p1: float,
    p2: float, kz0: float, kz1: float, kz2: float, h: float,
) -> None:  # fmt: skip
    """The z rows of one step: the Taylor terms of the chain and the corrections by ``w1``."""
    acc = z2 + f0
    Z[0, j] = z0 + h * (-kz0 * p2 * sg + z1) + 0.5 * h * h * acc
    Z[1, j] = z1 + h * (-kz1 * p1 * sg + acc)
    Z[2, j] = z2 - h * kz2 * sg


SPEC = Spec(
    Param("L", num(0, open_lo=True), "bound on |d'|", "rad/s^3", 10.0, per_joint=True,
          auto=True),
    Param("filtering", integer(1, 2), "the filtering order nf", "", 1),
    Param("lambdas", list_of(num(0, open_lo=True)), "(l0, ..., l_(2 + nf)); not set: the "
          "paper's gains of the order", "", None),
    rows=("k_w1", "k_w2", "k_z0", "k_z1", "k_z2"),
)  # fmt: skip
R = SPEC.rows


@OBSERVERS.register("filtering", "Levant's filtering differentiator with the model injected")
class FilteringDifferentiator(Observer):
    """Levant & Livne's filtering differentiator, second order, with the nominal model injected.

    The equations are in the module docstring (:mod:`supertwist.observers.filtering`); rows
    ``z0, z1, z2`` estimate ``(q, q', d)`` as for :class:`~supertwist.HOSMObserver`, so a
    controller compensates ``d_hat = z2`` the same way; ``w1, w2`` are the filter's iterated
    integrals of ``z0 - y`` (``w2`` unused for filtering order 1). One ABA per step. The
    filtering order is a compile-time choice (each order has its own kernel).

    Args:
        robot: nominal model M0, C0, G0.
        dt: update period [s].
        L: bound on ``|d'|`` [rad/s^3], one for all joints or one per joint.
        filtering: the filtering order nf, 1 or 2.
        lambdas: (l0, ..., l_(2 + nf)); default the paper's (:data:`FILTERING_LAMBDAS`).
    """

    spec = SPEC
    state: ClassVar[tuple[str, ...]] = ("z0", "z1", "z2", "w1", "w2")
    L: float | list[float]
    filtering: int
    lambdas: list[float] | None

    def setup(self) -> None:
        """The gains of each equation from L, the order and the lambdas."""
        Ls = self.L if isinstance(self.L, list) else [self.L]
        per = [filtering_gains(float(x), self.filtering, self.lambdas) for x in Ls]
        self.gains = np.array(per).T  # (5, n or 1)

    def row_values(self) -> dict[str, Any]:  # noqa: D102
        return dict(zip(self.spec.row_names, self.gains, strict=True))

    @staticmethod
    def kernel(
        Z: np.ndarray, j: int, y: float, y1: float, f0: float, P: np.ndarray, h: float
    ) -> None:
        """One step of joint j, filtering order 1 (powers 3/4, 2/4, 1/4 of ``|w1|``)."""
        z0, z1, z2, w1 = Z[0, j], Z[1, j], Z[2, j], Z[3, j]
        sg, a = sgn(w1), abs(w1)
        p1 = math.sqrt(math.sqrt(a))
        p2 = p1 * p1
        Z[3, j] = w1 + h * (-P[R.k_w1, j] * p2 * p1 * sg + z0 - y)
        _z_chain(Z, j, z0, z1, z2, f0, sg, p1, p2, P[R.k_z0, j], P[R.k_z1, j], P[R.k_z2, j], h)

    @staticmethod
    def kernel_order2(
        Z: np.ndarray, j: int, y: float, y1: float, f0: float, P: np.ndarray, h: float
    ) -> None:
        """One step of joint j, filtering order 2 (powers 4/5, 3/5, 2/5, 1/5 of ``|w1|``)."""
        z0, z1, z2, w1, w2 = Z[0, j], Z[1, j], Z[2, j], Z[3, j], Z[4, j]
        sg, a = sgn(w1), abs(w1)
        p1 = a**0.2
        p2 = p1 * p1
        Z[3, j] = w1 + h * (-P[R.k_w1, j] * p2 * p2 * sg + w2)
        Z[4, j] = w2 + h * (-P[R.k_w2, j] * p2 * p1 * sg + z0 - y)
        _z_chain(Z, j, z0, z1, z2, f0, sg, p1, p2, P[R.k_z0, j], P[R.k_z1, j], P[R.k_z2, j], h)

    def step_kernel(self) -> Any:  # noqa: D102
        t = type(self)
        return t.kernel_order2 if self.filtering == 2 else t.kernel

    def precision(self, h: float) -> np.ndarray:
        """``l0 L h^3`` per joint: the order of ``|z0 - q|`` with sampling h (Levant & Livne)."""
        return np.broadcast_to(self.gains[4] * h**3, (self.n,)).copy()

    @classmethod
    def auto(cls, name: str, table: dict[str, Any], ctx: Any) -> Any:
        """``L = "auto"``: the derived bound, as for the HOSM observer."""
        g = ctx.derived
        return [float(c) for c in g.C] if ctx.per_joint_observer else float(g.L)

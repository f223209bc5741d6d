"""The paper's control law, eq. (35), as printed except for its proven typos."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ..._math import spow
from ...params import Param, num
from ..super_twisting import stc_explicit, stc_implicit
from .ntstc import SPEC as NTSTC_SPEC
from .ntstc import NTSTController

if TYPE_CHECKING:
    from ...robot import Robot

__all__ = ["PaperNTSTController"]

SPEC = NTSTC_SPEC.without("exponent", "band").extend(
    Param("eps", num(0, open_lo=True), "regularisation of the singular factor", "rad/s", 1e-3),
    Param("alpha2", num(0), "gain of the term -alpha2 sig(e)^(1/3) of eq. (35)",
          "rad^(2/3)/s^2", 0.0, row=True),
    rows=("k1", "k2", "rho", "slope_eps", "alpha2"),
)  # fmt: skip
R = SPEC.rows


def _law(stc: Any) -> Any:
    """Eq. (35) around a super-twisting step (explicit or implicit, chosen at compile time)."""

    def law(
        X: np.ndarray, j: int, e: float, ev: float, s: float, ds: float, drift: float, ad: float,
        h: float, hold: bool, P: np.ndarray,
    ) -> tuple[float, float]:  # fmt: skip
        scale, a2 = max(ds, P[R.slope_eps, j]), P[R.alpha2, j] * spow(e, 1.0 / 3.0)
        g, w = max(ds, 0.0) / scale, X[0, j]
        r = s + h * (g * w - max(ds, 0.0) * a2)  # (the implicit step's prediction of s)
        v, X[0, j] = stc(s, r, w, P[R.k1, j], P[R.k2, j], P[R.rho, j], h, g, hold)
        return ad - drift + v / scale - a2, s

    return law


class PaperNTSTController(NTSTController):
    """NTSTC with the paper's eq. (35): the super-twisting term scaled by the inverse slope.

    .. code-block:: text

        s = e + (1/beta) sig(ev)^(p/q)
        v = -k1 sig(s)^(1/2) + w,      w' = -k2 sign(s)
        u = qd'' - beta (q/p) sig(ev)^(2 - p/q) + (beta q/p) max(|ev|, eps)^(1 - p/q) v
              - alpha2 sig(e)^(1/3) [- d_hat]

    so that ``s' = v + delta`` outside ``|ev| < eps``: the super-twisting algorithm acts on
    ``s`` with unit input gain. Two typos of the printed equation are corrected: the sign of
    the k1 and k2 terms (as printed the loop runs away), and the factor
    ``|ev|^(1 - p/q)``, unbounded at ``ev = 0``, is regularised as ``max(|ev|, eps)^(1 - p/q)``
    (``eps`` [rad/s] documented, not in the paper). For a surface other than the non-singular
    terminal one the factor is ``1 / max(ds/dev, ds/dev at eps)``.

    Args:
        robot, dt, observer, surface, C, k1, k2, compensation, saturate, effort_limits: as for
            :class:`~supertwist.NTSTController` (rho = 1/2 and no drift band: the paper's).
        eps: regularisation of the singular factor [rad/s], > 0.
        alpha2: gain of the term ``-alpha2 sig(e)^(1/3)`` of eq. (35) [rad^(2/3)/s^2], >= 0.
        discretization: ``"explicit"`` or ``"implicit"`` as for the NTSTC; the implicit step's
            input gain is ``g = ds/dev / max(ds/dev, ds/dev at eps)`` and its prediction
            ``s + h (g w - ds/dev alpha2 sig(e)^(1/3))``.
    """

    name = "ntstc-paper"
    spec = SPEC
    eps: float
    alpha2: float

    def setup(self, robot: Robot) -> None:  # noqa: D102
        self.exponent, self.band = 0.5, 0.0  # (the paper's super-twisting, no drift band)
        super().setup(robot)

    law = staticmethod(_law(stc_explicit))
    law_implicit = staticmethod(_law(stc_implicit))

    def row_values(self) -> dict[str, Any]:  # noqa: D102
        n, stc = self.n, self.stc
        slope_eps = self.surface.slope(np.zeros(n), np.full(n, self.eps))
        return {"k1": stc.k1, "k2": stc.k2, "rho": stc.rho, "slope_eps": slope_eps,
                "alpha2": self.alpha2}  # fmt: skip

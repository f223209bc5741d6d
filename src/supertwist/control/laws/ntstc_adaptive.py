"""The NTSTC with its super-twisting bound C adapted per joint (``ntstc-adaptive``).

The fixed NTSTC's gains ``k1 = 1.5 sqrt(C)``, ``k2 = 1.1 C`` cover a bound ``C >= |delta'|``
chosen in advance. This law raises each joint's bound while that joint's adapting signal stays
above a threshold and lets it decay back to the designed one otherwise (per joint j, per
period h; Shtessel, Taleb & Plestan 2012 adapt on ``|s|``):

.. code-block:: text

    sigma = |e|  (adapt_on = "e", the default)   or   |s|  (adapt_on = "s")
    k  <- k (1 + h r_up / 2)     if sigma > threshold and the joint is not held
    k  <- k                      if sigma > threshold and the joint is held (saturated,
                                 guarded, in fault: no rise)
    k  <- k (1 - h r_down / 2)   otherwise                    (k = sqrt(C / C0))
    k  <- clip(k, 1, sqrt(cap))
    k1 = k1_0 k,  k2 = k2_0 k^2,  then the super-twisting step with these gains

so that ``d ln C / dt = +r_up`` or ``-r_down`` [1/s] and ``C0 <= C <= cap C0``. One state row
(``scale``, k) per joint after the integrator ``w``; a reset zeroes it (``k = 1``). The
signal is a compile-time choice (its own law variant). docs/adaptive.md gives the
measurements behind the defaults: on a 16-bit encoder ``|s|`` is dominated by the
velocity-error term ``sig(ev)^(p/q) / beta``, whose chatter grows with the gains, so adapting
on it runs away to the cap; ``|e|`` with the threshold at the convergence tolerance only acts
when tracking is lost.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import numpy as np

from ..._jit import jitable
from ...observers.gains import adapt_scale
from ...params import Param, literal, num
from ..super_twisting import stc_explicit, stc_implicit
from .ntstc import SPEC as NTSTC_SPEC
from .ntstc import NTSTController, ntstc_law

__all__ = ["ADAPT_SIGNALS", "SPEC", "AdaptiveNTSTController"]

#: the signals the bound may adapt on (``[controller] adapt_on``)
ADAPT_SIGNALS = ("e", "s")

#: the row of X holding k = sqrt(C / C0)
SCALE = 1

#: the parameters of ``ntstc-adaptive``: the NTSTC's, then the adaptation's
SPEC = NTSTC_SPEC.extend(
    Param("adapt_on", literal(*ADAPT_SIGNALS), "the signal the bound adapts on: 'e' the "
          "position error, 's' the sliding variable", "", "e"),
    Param("threshold", num(0, open_lo=True), "the signal's threshold above which C rises",
          "rad", 5e-3, per_joint=True),
    Param("rise", num(0), "rate at which ln C rises while the signal is above the threshold "
          "(and the joint not held)", "1/s", 50.0),
    Param("decay", num(0), "rate at which ln C falls back while it is below", "1/s", 0.5),
    Param("cap", num(1), "the largest C / C0", "", 10.0),
    rows=(*NTSTC_SPEC.row_names, "threshold", "up", "down", "k_max"),
)  # fmt: skip
R = SPEC.rows


@jitable
def _adapted(
    X: np.ndarray, j: int, signal: float, h: float, hold: bool, P: np.ndarray
) -> tuple[float, float]:
    """(k1, k2) of joint j after one period of the adaptation on ``signal`` (module docstring)."""
    k = X[SCALE, j]
    if h > 0.0:
        k = adapt_scale(k, signal > P[R.threshold, j], hold, P[R.up, j], P[R.down, j],
                        P[R.k_max, j], h)  # fmt: skip
        X[SCALE, j] = k
    elif k < 1.0:  # (the first update after a reset: the designed gains)
        k = 1.0
    return P[R.k1, j] * k, P[R.k2, j] * k * k


@jitable
def gains_on_e(
    X: np.ndarray, j: int, e: float, s: float, h: float, hold: bool, P: np.ndarray
) -> tuple[float, float]:
    """The gains adapted on the position error ``|e|``."""
    return _adapted(X, j, abs(e), h, hold, P)


@jitable
def gains_on_s(
    X: np.ndarray, j: int, e: float, s: float, h: float, hold: bool, P: np.ndarray
) -> tuple[float, float]:
    """The gains adapted on the sliding variable ``|s|``."""
    return _adapted(X, j, abs(s), h, hold, P)


class AdaptiveNTSTController(NTSTController):
    """The NTSTC with its bound C adapted per joint (module docstring).

    Args:
        robot: nominal model.
        dt: control period [s].
        observer: gives (q_hat, v_hat, d_hat), e.g. :class:`~supertwist.HOSMObserver` or
            :class:`~supertwist.observers.AdaptiveHOSMObserver`.
        surface: sliding surface (default non-singular terminal).
        C: the designed bound C0 [rad/s^3], the adaptation's floor (or k1, k2 explicit).
        adapt_on: ``"e"`` (the position error, the default) or ``"s"`` (the sliding
            variable) [a compile-time choice].
        threshold: the signal's threshold [rad], > 0 (one or per joint).
        rise: ``d ln C / dt`` while above [1/s], >= 0.
        decay: ``-d ln C / dt`` while below [1/s], >= 0.
        cap: the largest ``C / C0``, >= 1 (1: fixed gains).
        **kw: the NTSTC's other parameters (:class:`~supertwist.NTSTController`).
    """

    name = "ntstc-adaptive"
    law_state: ClassVar[tuple[str, ...]] = ("w", "scale")
    integrator_rows = 1
    spec = SPEC
    adapt_on: str
    threshold: Any
    rise: float
    decay: float
    cap: float

    law = staticmethod(ntstc_law(stc_explicit, gains_on_e))
    law_implicit = staticmethod(ntstc_law(stc_implicit, gains_on_e))
    law_on_s = staticmethod(ntstc_law(stc_explicit, gains_on_s))
    law_implicit_on_s = staticmethod(ntstc_law(stc_implicit, gains_on_s))

    def law_kernel(self) -> Any:  # noqa: D102
        t, implicit = type(self), self.discretization == "implicit"
        if self.adapt_on == "s":
            return t.law_implicit_on_s if implicit else t.law_on_s
        return t.law_implicit if implicit else t.law

    def row_values(self) -> dict[str, Any]:  # noqa: D102
        return {**super().row_values(), "threshold": self.threshold, "up": self.rise / 2.0,
                "down": self.decay / 2.0, "k_max": math.sqrt(float(self.cap))}  # fmt: skip

    def bound(self) -> np.ndarray:
        """The bound in force per joint, ``C0 k^2`` with ``C0 = k2_0 / 1.1`` [rad/s^3]."""
        return self.stc.k2 / 1.1 * np.maximum(self.X[SCALE], 1.0) ** 2

"""A sliding surface with state, in one file: the PI sliding surface (an integral of the error).

.. code-block:: text

    s = e + ev / lam + ki sigma,      sigma' = e           (sigma: the surface's state row)
    ds/dev = 1 / lam,                 drift = lam (ev + ki e)

so that ``s' = (ds/dev) (v + delta)`` under ``u = qd'' - drift + v``, as for every surface. On
``s = 0`` the error obeys ``e'' + lam e' + lam ki e = 0`` (a double pole at -10 1/s with the
defaults) with the integral removing a constant offset (PI-type sliding surface, e.g. Slotine &
Li 1991, sec. 7.1.3). ``sigma`` starts where ``s = 0``: no reaching phase, during which the
integral would wind up. Two parameters, declared once in ``SPEC``; one registration line (the
decorator); the state is declared in ``state`` and advanced in ``advance``, which the
controllers compile into their period like the kernel.
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from supertwist import SURFACES, Surface
from supertwist.params import Param, Spec, num

SPEC = Spec(
    Param("lam", num(0, open_lo=True), "bandwidth", "1/s", 20.0, row=True),
    Param("ki", num(0), "integral gain", "1/s", 5.0, row=True),
)
R = SPEC.rows


@SURFACES.register("pi", "s = e + ev / lam + ki integral(e): a PI sliding surface (with state)")
class PISurface(Surface):
    """``s = e + ev / lam + ki sigma``, ``sigma' = e``; see the module docstring.

    Args:
        lam: bandwidth [1/s], > 0.
        ki: integral gain [1/s], >= 0.
    """

    spec = SPEC
    state: ClassVar[tuple[str, ...]] = ("sigma",)
    lam: float
    ki: float

    @staticmethod
    def kernel(  # type: ignore[override]
        e: float, ev: float, P: np.ndarray, j: int, S: np.ndarray
    ) -> tuple[float, float, float]:
        """(s, ds/dev, drift) of joint j with its state row sigma."""
        lam, ki = P[R.lam, j], P[R.ki, j]
        return e + ev / lam + ki * S[0, j], 1.0 / lam, lam * (ev + ki * e)

    @staticmethod
    def advance(e: float, ev: float, P: np.ndarray, j: int, S: np.ndarray, h: float) -> None:
        """sigma += h e; at the first period (h = 0) sigma starts where s = 0 (ki > 0)."""
        if h == 0.0:
            ki = P[R.ki, j]
            S[0, j] = -(e + ev / P[R.lam, j]) / ki if ki > 0.0 else 0.0
        else:
            S[0, j] += h * e

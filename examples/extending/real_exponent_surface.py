"""A new sliding surface in one file: the non-singular terminal surface with a real exponent.

``s = e + sig(ev)^r / beta`` for any real ``1 < r < 2`` (the built-in surface takes odd p, q;
with sig() the parity is not needed, and r = 3/2 makes the reduced loop homogeneous). The only
registration is the decorator; import this file (``supertwist --plugin real_exponent_surface.py``
or ``import real_exponent_surface``) and ``[surface] type = "real-exponent-terminal"`` works.

Its two parameters are declared once, in ``SPEC``: the constructor
(``RealExponentTerminalSurface(beta=2.0, r=1.5)``), its checks, ``to_config``, the scenario
schema of ``[surface]``, the kernel's rows (``P[R.beta, j]``) and the docs table come from it.
"""

from __future__ import annotations

import numpy as np

from supertwist import SURFACES, Surface
from supertwist._math import sgn
from supertwist.params import Param, Spec, num

SPEC = Spec(
    Param("beta", num(0, open_lo=True), "gain of the velocity term", "rad^(r-1) s^-r", 2.5,
          row=True),
    Param("r", num(1, 2, open_lo=True, open_hi=True), "the exponent, in (1, 2)", "", 1.5,
          row=True),
)  # fmt: skip
R = SPEC.rows


@SURFACES.register("real-exponent-terminal", "s = e + sig(ev)^r / beta, any real 1 < r < 2")
class RealExponentTerminalSurface(Surface):
    """``s = e + sig(ev)^r / beta``; ``ds/dev = r |ev|^(r-1) / beta``; ``beta sig(ev)^(2-r) / r``.

    Args:
        beta: [rad^(r-1) s^-r], > 0.
        r: the exponent, in (1, 2).
    """

    spec = SPEC
    beta: float
    r: float

    @staticmethod
    def kernel(e: float, ev: float, P: np.ndarray, j: int) -> tuple[float, float, float]:
        """(s, ds/dev, drift) of joint j."""
        beta, r = P[R.beta, j], P[R.r, j]
        a = abs(ev)
        return (
            e + sgn(ev) * a**r / beta,
            r * a ** (r - 1.0) / beta,
            beta * sgn(ev) * a ** (2.0 - r) / r,
        )

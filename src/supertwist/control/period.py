"""The period kernel of a computed-torque controller, composed from its components.

One call per control period runs, joint by joint: the observer's step and the health checks
of the new sample (:mod:`supertwist.control.health.checks`), the surface, the law, the clamps of the
law's integrators, the compensation, and writes the controller's output rows
(:mod:`supertwist.control.saturation`). It is built by :func:`period_kernel` from the
observer's, the surface's and the law's scalar functions (:func:`~supertwist._jit.compose`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .._jit import Kernel, compose, jitable
from .health.checks import (
    D_CLAMPED,
    FAULT_FLAGS,
    HB_D,
    HB_GUARD,
    HB_QUANT,
    HB_REJECT,
    HB_THR,
    HB_V,
    HB_W,
    HIGH_INNOVATION,
    SAMPLE_REPLACED,
    SATURATED,
    V_CLAMPED,
    W_CLAMPED,
)
from .saturation import D_HAT, FCOUNT, FLAGS, HOLD, INNOV, Q_HAT, V_HAT, Y_LAST, Y_USED, S, U

__all__ = ["FAULT", "OK", "PERIOD_SIG", "REJECTED", "no_step", "pack", "period_kernel"]


#: argument types of the period kernel (see :func:`_build_period`)
PERIOD_SIG = (
    "(float64[:, ::1], float64[::1], float64[:], float64, boolean, float64[:], float64[:],"
    " float64[:], float64[:], float64, float64[:, ::1], float64[:, ::1], float64[:, ::1],"
    " float64[:, ::1], int64[::1])"
)

#: entries of the layout vector L of the period kernel: the observer's position, velocity and
#: disturbance rows, the law's integrator rows, the fault periods, the compensation flag, and
#: the first rows of the observer's, the surface's and the law's constants in K (and K's end)
L_P, L_V, L_D, L_NCLAMP, L_NFAULT, L_COMP, L_PO, L_PS, L_PL, L_END = range(10)

#: return codes of the period kernel
REJECTED, OK, FAULT = 0, 1, 2


@jitable
def no_step(Z: np.ndarray, j: int, y: float, y1: float, f0: float, P: np.ndarray, h: float) -> None:
    """The observer step of a controller without an observer (never called)."""


@jitable
def _clamp(x: float, bound: float) -> tuple[float, bool]:
    """(x clipped to [-bound, bound], whether it was clipped)."""
    if x > bound:
        return bound, True
    if x < -bound:
        return -bound, True
    return x, False


@jitable
def _check_sample(
    Z: np.ndarray, j: int, y: float, quiet: bool, prow: int, vrow: int, drow: int, ho: float,
    HB: np.ndarray, out: np.ndarray,
) -> tuple[float, int]:  # fmt: skip
    """The health checks of joint j's new sample y after the observer's step.

    Returns the measurement the law uses (y, or the prediction when y is replaced: an absurd
    jump, or the same raw sample again while the estimate moves) and the flags.
    """
    flags = 0
    innov = abs(y - Z[prow, j])
    out[INNOV, j] = innov
    if innov > HB[HB_THR, j]:
        flags |= HIGH_INNOVATION
    moves = abs(Z[vrow, j]) * ho > 2.0 * HB[HB_QUANT, j] + 1e-9
    if innov > HB[HB_REJECT, j] or (quiet and moves):
        y = Z[prow, j]  # the prediction stands in for the sample
        flags |= SAMPLE_REPLACED
    Z[vrow, j], c = _clamp(Z[vrow, j], HB[HB_V, j])
    if c:
        flags |= V_CLAMPED
    Z[drow, j], c = _clamp(Z[drow, j], HB[HB_D, j])
    if c:
        flags |= D_CLAMPED
    return y, flags


@jitable
def _count_faults(
    out: np.ndarray, j: int, y: float, flags: int, nfault: int, Z: np.ndarray, prow: int,
    y_prev: np.ndarray,
) -> bool:  # fmt: skip
    """Update joint j's fault count; True when it is in fault after this period.

    The count rises by one per period with a fault flag (up to 2 nfault) and falls by one per
    clean period; in fault (count >= nfault) a period only counts as clean when the raw
    measurement changed, so a frozen encoder keeps the fault. A joint leaving the fault restarts
    its estimates at the measurement (every state row 0, as :meth:`Observer.reset` does, and
    the position row at y).
    """
    fc = out[FCOUNT, j]
    if fc == 0.0 and not flags & FAULT_FLAGS:  # the common case: healthy, and no count to undo
        out[Y_LAST, j] = y
        return False
    was = fc >= nfault
    if flags & FAULT_FLAGS:
        fc = min(fc + 1.0, 2.0 * nfault)
    elif not was or y != out[Y_LAST, j]:
        fc = max(fc - 1.0, 0.0)
    out[FCOUNT, j] = fc
    out[Y_LAST, j] = y
    now = fc >= nfault
    if was and not now:  # restart joint j's estimates as a reset does: every row 0, q_hat = y
        for r in range(Z.shape[0]):
            Z[r, j] = 0.0
        Z[prow, j] = y
        y_prev[j] = y
    return now


def pack(
    HB: np.ndarray, PO: np.ndarray, PS: np.ndarray, PL: np.ndarray, rows: tuple[int, int, int],
    nclamp: int, nfault: int, comp: bool,
) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """The constants K (rows: health bounds, observer, surface, law) and the layout vector L."""
    o_po = HB.shape[0]
    o_ps = o_po + PO.shape[0]
    o_pl = o_ps + PS.shape[0]
    K = np.ascontiguousarray(np.vstack([HB, PO, PS, PL]), dtype=float)
    L = np.array([*rows, nclamp, nfault, int(comp), o_po, o_ps, o_pl, K.shape[0]], dtype=np.int64)
    return K, L


def _build_period(obs_step: Any, surface: Any, advance: Any, law: Any) -> Any:
    def period(
        Z: np.ndarray,
        y_prev: np.ndarray,
        f0: np.ndarray,
        ho: float,
        do_obs: bool,
        y: np.ndarray,
        qd: np.ndarray,
        vd: np.ndarray,
        ad: np.ndarray,
        h: float,
        X: np.ndarray,
        XS: np.ndarray,
        out: np.ndarray,
        K: np.ndarray,
        L: np.ndarray,
    ) -> int:
        """One period: observer step and health checks (do_obs), surface, law.

        ``Z, y_prev``: the observer's state and previous sample; ``f0``: the nominal forward
        dynamics; ``ho``, ``h``: the observer's step and the time since the last period; ``X``:
        the law's state; ``XS``: the surface's state; ``out``: the output rows; ``K``, ``L``:
        the constants and their layout
        (:func:`pack`). Returns REJECTED (a non-finite input; nothing changed), OK, or FAULT
        (some joint has had a fault flag for nfault periods).
        """
        n = y.shape[0]
        for j in range(n):
            if not (
                math.isfinite(y[j])
                and math.isfinite(qd[j])
                and math.isfinite(vd[j])
                and math.isfinite(ad[j])
            ):
                return REJECTED
        prow, vrow, drow, nclamp, nfault = L[L_P], L[L_V], L[L_D], L[L_NCLAMP], L[L_NFAULT]
        comp = L[L_COMP] != 0
        HB, PO = K[: L[L_PO]], K[L[L_PO] : L[L_PS]]
        PS, PL = K[L[L_PS] : L[L_PL]], K[L[L_PL] : L[L_END]]
        code = OK
        for j in range(n):
            yj, flags = y[j], 0
            if do_obs:
                quiet = yj == out[Y_LAST, j]  # the same raw sample as the last one
                obs_step(Z, j, y_prev[j], yj, f0[j], PO, ho)
                yj, flags = _check_sample(Z, j, yj, quiet, prow, vrow, drow, ho, HB, out)
                y_prev[j] = yj
            e = yj - qd[j]
            ev = Z[vrow, j] - vd[j]
            advance(e, ev, PS, j, XS, h)
            s, ds, drift = surface(e, ev, PS, j, XS)
            g = HB[HB_GUARD, j]
            if out[HOLD, j] != 0.0:
                flags |= SATURATED
            in_fault = out[FCOUNT, j] >= nfault
            hold = out[HOLD, j] != 0.0 or (g > 0.0 and abs(e) > g) or in_fault
            u, s_law = law(X, j, e, ev, s, ds, drift, ad[j], h, hold, PL)
            for r in range(nclamp):
                X[r, j], c = _clamp(X[r, j], HB[HB_W, j])
                if c:
                    flags |= W_CLAMPED
            if comp:
                u = u - Z[drow, j]
            out[S, j] = s_law
            out[U, j] = u
            out[Y_USED, j] = yj
            out[FLAGS, j] = flags
            if _count_faults(out, j, y[j], flags, nfault, Z, prow, y_prev):
                code = FAULT
            out[Q_HAT, j] = Z[prow, j]
            out[V_HAT, j] = Z[vrow, j]
            out[D_HAT, j] = Z[drow, j]
        return code

    return period


def period_kernel(obs_step: Any, surface: Any, advance: Any, law: Any) -> Kernel:
    """The period kernel of an observer step, a surface (and its state update), and a law."""
    return compose(_build_period, obs_step, surface, advance, law)

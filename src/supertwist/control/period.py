"""The period kernel of a computed-torque controller, composed from its components.

One call per control period runs, joint by joint: the health checks of the new sample and the
observer's step on it, or on its own prediction when the sample is a sensor fault
(:mod:`supertwist.control.health.kernel`), the surface, the law (its integrators held while the
joint rides, re-acquires, saturates or is beyond the windup guard), the clamps of the law's
integrators, the compensation, the plant-condition count, and writes the controller's output
rows (:mod:`supertwist.control.saturation`). It is built by :func:`period_kernel` from the
observer's, the surface's and the law's scalar functions (:func:`~supertwist._jit.compose`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .._jit import Kernel, compose, jitable
from .health.checks import (
    GUARDED,
    HB_GUARD,
    HB_NONFINITE,
    HB_RIDE,
    HB_W,
    REACQUIRED,
    REACQUIRING,
    REACTION,
    RESTARTED,
    RESUMED,
    SAMPLE_REPLACED,
    SATURATED,
    W_CLAMPED,
)
from .health.kernel import (
    accept,
    clamp,
    clamps,
    condition,
    dropped,
    ride,
    sample_fault,
    snapshot,
)
from .saturation import D_HAT, FLAGS, HOLD, NQ, Q_HAT, RIDE, STAGE, TRACKED, V_HAT, Y_USED, S, U

__all__ = ["EVENT", "FAULT", "OK", "PERIOD_SIG", "REJECTED", "no_step", "pack", "period_kernel"]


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

#: return codes of the period kernel: REJECTED (a non-finite input, nothing changed), or OK
#: with the bits FAULT (a joint rides past ride_time: the reaction applies) and EVENT (a joint
#: entered a fault, reached its reaction, re-acquired, or entered or left a plant condition:
#: the controller logs it and reshapes the reference)
REJECTED, OK, FAULT, EVENT = 0, 1, 2, 4


@jitable
def no_step(Z: np.ndarray, j: int, y: float, y1: float, f0: float, P: np.ndarray, h: float) -> None:
    """The observer step of a controller without an observer (never called)."""


@jitable
def _inputs_ok(
    y: np.ndarray, qd: np.ndarray, vd: np.ndarray, ad: np.ndarray, HB: np.ndarray, do_obs: bool
) -> bool:
    """The reference is finite, and so is y (or a non-finite sample may ride)."""
    for j in range(y.shape[0]):
        if not (math.isfinite(qd[j]) and math.isfinite(vd[j]) and math.isfinite(ad[j])):
            return False
        if not math.isfinite(y[j]) and not (do_obs and HB[HB_NONFINITE, j] != 0.0):
            return False
    return True


@jitable
def _ride_code(out: np.ndarray, HB: np.ndarray, j: int, flags: int, nfault: int) -> int:
    """The return-code bits of joint j's ride and re-acquisition this period."""
    r = out[RIDE, j]
    code = 0
    if HB[HB_RIDE, j] > 0.0 and r >= HB[HB_RIDE, j]:
        code |= FAULT
        if r == HB[HB_RIDE, j]:
            code |= EVENT
    if r == nfault or flags & (REACQUIRED | RESUMED):
        code |= EVENT
    return code


@jitable
def _checked(
    Z: np.ndarray, X: np.ndarray, out: np.ndarray, HB: np.ndarray, j: int,
    sample: tuple[float, float, float, float], fault: int, rows: tuple[int, int, int],
    ho: float, h: float, nclamp: int,
) -> tuple[float, float, float, int]:  # fmt: skip
    """After the observer's step: (the position the law uses, its reference qd and vd, flags).

    ``sample``: the raw sample, the reference (qd, vd) and the prediction of the sample. A
    sensor fault rides on the prediction; a healthy sample is checked and may re-acquire (the
    reference then starts at the measurement; after a restart beyond the guard the law's
    integrators restart too). The estimates are clamped.
    """
    y, qd, vd, pred = sample
    _, vrow, drow = rows
    if fault:
        y, flags = ride(Z, X, j, y, fault, out, rows, nclamp), fault
    else:
        flags = accept(Z, j, y, qd, abs(y - pred), out, HB, rows, ho, h)
        if flags & (REACQUIRING | REACQUIRED):  # (the reference at the measurement)
            qd, vd = y, Z[vrow, j]
        if flags & RESTARTED:
            for r in range(nclamp):
                X[r, j] = 0.0
    return y, qd, vd, flags | clamps(Z, j, vrow, drow, HB)


@jitable
def _hold(out: np.ndarray, HB: np.ndarray, j: int, e: float, flags: int) -> tuple[int, bool]:
    """(flags, whether the law's integrators hold): saturated, beyond the guard, riding."""
    if out[HOLD, j] != 0.0:
        flags |= SATURATED
    g = HB[HB_GUARD, j]
    if g > 0.0 and abs(e) > g:
        flags |= GUARDED
    else:
        out[TRACKED, j] = 1.0
    if HB[HB_RIDE, j] > 0.0 and out[RIDE, j] >= HB[HB_RIDE, j]:
        flags |= REACTION
    riding = out[RIDE, j] > 0.0 or out[STAGE, j] > 0.0 or (flags & REACQUIRED) != 0
    return flags, out[HOLD, j] != 0.0 or (flags & GUARDED) != 0 or riding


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
        the constants and their layout (:func:`pack`). Returns REJECTED (a non-finite input;
        nothing changed) or OK with the bits FAULT and EVENT.
        """
        prow, vrow, drow, nclamp, nfault = L[L_P], L[L_V], L[L_D], L[L_NCLAMP], L[L_NFAULT]
        rows = (prow, vrow, drow)
        HB, PO = K[: L[L_PO]], K[L[L_PO] : L[L_PS]]
        if not _inputs_ok(y, qd, vd, ad, HB, do_obs):
            return REJECTED
        comp = L[L_COMP] != 0
        PS, PL = K[L[L_PS] : L[L_PL]], K[L[L_PL] : L[L_END]]
        drop = do_obs and dropped(Z, y, out, HB, prow, vrow, ho)
        code = OK
        for j in range(y.shape[0]):
            yj, qdj, vdj, flags = y[j], qd[j], vd[j], 0
            if do_obs:
                pred = Z[prow, j] + ho * Z[vrow, j]  # (the sample the prediction expects)
                fault = sample_fault(out, HB, j, yj, (qdj, vdj), pred, f0[j], ho, drop)
                obs_step(Z, j, y_prev[j], pred if fault else yj, f0[j], PO, ho)
                yj, qdj, vdj, flags = _checked(
                    Z, X, out, HB, j, (yj, qdj, vdj, pred), fault, rows, ho, h, nclamp,
                )  # fmt: skip
                y_prev[j] = yj
                code |= _ride_code(out, HB, j, flags, nfault)
            e = yj - qdj
            ev = Z[vrow, j] - vdj
            advance(e, ev, PS, j, XS, h)
            s, ds, drift = surface(e, ev, PS, j, XS)
            flags, hold = _hold(out, HB, j, e, flags)
            u, s_law = law(X, j, e, ev, s, ds, drift, ad[j], h, hold, PL)
            for r in range(nclamp):
                X[r, j], c = clamp(X[r, j], HB[HB_W, j])
                if c:
                    flags |= W_CLAMPED
            if comp:
                u = u - Z[drow, j]
            out[S, j] = s_law
            out[U, j] = u
            out[Y_USED, j] = yj
            out[FLAGS, j] = flags
            if condition(out, j, flags, nfault):
                code |= EVENT
            out[Q_HAT, j] = Z[prow, j]
            out[V_HAT, j] = Z[vrow, j]
            out[D_HAT, j] = Z[drow, j]
            if do_obs and out[NQ, j] == 0.0 and not flags & SAMPLE_REPLACED:
                snapshot(Z, X, out, j, rows, nclamp)
        return code

    return period


def period_kernel(obs_step: Any, surface: Any, advance: Any, law: Any) -> Kernel:
    """The period kernel of an observer step, a surface (and its state update), and a law."""
    return compose(_build_period, obs_step, surface, advance, law)

"""The classical fourth-order Runge-Kutta step for ``q'' = a(t, q, v)``, written once.

The stage arithmetic runs in two kernels on a work matrix ``W`` (rows :data:`Q` .. :data:`D4`,
one column per joint); the accelerations between them come from the caller (Pinocchio's ABA in
:class:`~supertwist.sim.plant.Plant`, any function in :func:`rk4_step`).

.. code-block:: text

    a1 = a(t, q, v)
    a2 = a(t + h/2, q + h/2 v,  v + h/2 a1)         (q2, v2)
    a3 = a(t + h/2, q + h/2 v2, v + h/2 a2)         (q3, v3)
    a4 = a(t + h,   q + h v3,   v + h a3)           (q4, v4)
    q <- q + h/6 (v + 2 v2 + 2 v3 + v4),   v <- v + h/6 (a1 + 2 a2 + 2 a3 + a4)
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from .._jit import kernel
from ..errors import NumericalError

__all__ = [
    "NW",
    "Q",
    "TAU",
    "TAUS",
    "V",
    "rk4_final",
    "rk4_final_stops",
    "rk4_stage",
    "rk4_stages",
    "rk4_step",
]

# rows of the work matrix: state, stage points, accelerations, torque, disturbance samples
Q, V, Q2, V2, Q3, V3, Q4, V4, A1, A2, A3, TAU, TAUS, D1, D2, D4 = range(16)
NW = 16

STAGE_SIG = "(float64[:, ::1], float64[:], int64, float64)"
FINAL_SIG = "(float64[:, ::1], float64[:], float64, float64, float64)"
FINAL_STOPS_SIG = (
    "(float64[:, ::1], float64[:], float64, float64, float64, float64[::1], float64[::1])"
)


@kernel
def rk4_stage(W: np.ndarray, a: np.ndarray, i: int, c: float) -> None:
    """After stage ``i`` (1, 2, 3) with acceleration ``a``: the next stage point, in place.

    Stores ``a`` in row A_i, the point ``q_(i+1) = q + c dq_i``, ``v_(i+1) = v + c a``
    (``dq_1 = v``, ``dq_2 = v2``, ``dq_3 = v3``) and its input ``TAUS = TAU + D2`` (stages 1
    and 2) or ``TAU + D4`` (stage 3).
    """
    dq = V if i == 1 else (V2 if i == 2 else V3)
    dr = D4 if i == 3 else D2
    for j in range(W.shape[1]):
        aj = a[j]
        W[A1 + i - 1, j] = aj
        W[Q2 + 2 * (i - 1), j] = W[Q, j] + c * W[dq, j]
        W[V2 + 2 * (i - 1), j] = W[V, j] + c * aj
        W[TAUS, j] = W[TAU, j] + W[dr, j]


@kernel
def rk4_final(W: np.ndarray, a4: np.ndarray, c: float, q_max: float, v_max: float) -> bool:
    """The RK4 update of (q, v) in place (``c = h/6``).

    Returns False, with the state untouched, when the new state is not finite or beyond
    ``|q| < q_max``, ``|v| < v_max``.
    """
    n = W.shape[1]
    for j in range(n):
        qn = W[Q, j] + c * (W[V, j] + 2.0 * W[V2, j] + 2.0 * W[V3, j] + W[V4, j])
        vn = W[V, j] + c * (W[A1, j] + 2.0 * W[A2, j] + 2.0 * W[A3, j] + a4[j])
        if not (math.isfinite(qn) and math.isfinite(vn) and abs(qn) < q_max and abs(vn) < v_max):
            return False
    for j in range(n):
        qn = W[Q, j] + c * (W[V, j] + 2.0 * W[V2, j] + 2.0 * W[V3, j] + W[V4, j])
        vn = W[V, j] + c * (W[A1, j] + 2.0 * W[A2, j] + 2.0 * W[A3, j] + a4[j])
        W[Q, j] = qn
        W[V, j] = vn
    return True


@kernel
def rk4_final_stops(
    W: np.ndarray,
    a4: np.ndarray,
    c: float,
    q_max: float,
    v_max: float,
    lo: np.ndarray,
    hi: np.ndarray,
) -> int:
    """:func:`rk4_final`, and whether the new state is beyond a joint stop ``[lo, hi]``.

    Returns 0 (the state ran away, left untouched), 1 (updated, every joint within its stops)
    or 2 (updated, some joint beyond a stop).
    """
    n = W.shape[1]
    for j in range(n):
        qn = W[Q, j] + c * (W[V, j] + 2.0 * W[V2, j] + 2.0 * W[V3, j] + W[V4, j])
        vn = W[V, j] + c * (W[A1, j] + 2.0 * W[A2, j] + 2.0 * W[A3, j] + a4[j])
        if not (math.isfinite(qn) and math.isfinite(vn) and abs(qn) < q_max and abs(vn) < v_max):
            return 0
    code = 1
    for j in range(n):
        qn = W[Q, j] + c * (W[V, j] + 2.0 * W[V2, j] + 2.0 * W[V3, j] + W[V4, j])
        vn = W[V, j] + c * (W[A1, j] + 2.0 * W[A2, j] + 2.0 * W[A3, j] + a4[j])
        W[Q, j] = qn
        W[V, j] = vn
        if qn < lo[j] or qn > hi[j]:
            code = 2
    return code


def rk4_stages(
    W: np.ndarray,
    acc: Callable[[float, np.ndarray, np.ndarray], np.ndarray],
    t: float,
    h: float,
    stage: Callable[..., None],
    final: Callable[..., bool],
    q_max: float = math.inf,
    v_max: float = math.inf,
) -> bool:
    """The four stages of one RK4 step on ``W``, the accelerations from ``acc(t, q, v)``.

    ``acc`` gets the rows of W (views: copy them to keep them) and returns float64 (n,).
    Returns what :func:`rk4_final` returns (False: the state ran away, left as it was).
    """
    hh = 0.5 * h
    stage(W, acc(t, W[Q], W[V]), 1, hh)
    stage(W, acc(t + hh, W[Q2], W[V2]), 2, hh)
    stage(W, acc(t + hh, W[Q3], W[V3]), 3, h)
    return bool(final(W, acc(t + h, W[Q4], W[V4]), h / 6.0, q_max, v_max))


def rk4_step(
    acc: Callable[[float, np.ndarray, np.ndarray], np.ndarray],
    t: float,
    q: np.ndarray,
    v: np.ndarray,
    h: float,
) -> tuple[np.ndarray, np.ndarray]:
    """One classical RK4 step of ``q'' = acc(t, q, v)`` over ``h`` [s].

    Args:
        acc: the acceleration [rad/s^2] at (t, q, v).
        t: time [s].
        q: positions (n,) [rad].
        v: velocities (n,) [rad/s].
        h: step [s].

    Returns:
        (q, v) at t + h (new arrays).

    Raises:
        NumericalError: the new state is not finite.
    """
    W = np.zeros((NW, np.size(q)))
    W[Q], W[V] = q, v

    def a(ti: float, qi: np.ndarray, vi: np.ndarray) -> np.ndarray:
        return np.ascontiguousarray(acc(ti, qi.copy(), vi.copy()), dtype=float)

    if not rk4_stages(W, a, t, h, rk4_stage.pick(), rk4_final.pick()):
        raise NumericalError(f"rk4_step: the state at t = {t + h:g} s is not finite", time=t + h)
    return W[Q].copy(), W[V].copy()

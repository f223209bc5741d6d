"""The reference starts where the arm is: a smooth blend from the measured start.

A controller started on a trajectory that is not where the arm is (a start offset, a reset
after a fault) sees a step in ``e`` and ``ev`` at its first period: the reaching transient
that light arms needed a large safety factor for. With a blend of length ``T`` from ``t0``, the
controller tracks instead

.. code-block:: text

    tau = (t - t0) / T in [0, 1]
    qb  = qd + a(tau) dq + T b(tau) dv          dq = y0 - qd(t0),  dv = v0 - qd'(t0)
    a(tau) = 1 - 10 tau^3 + 15 tau^4 - 6 tau^5   (a(0) = 1, a(1) = a'(1) = a''(1) = 0, a'(0) = 0)
    b(tau) = tau - 6 tau^3 + 8 tau^4 - 3 tau^5   (b(0) = 0, b'(0) = 1, b(1) = b'(1) = b''(1) = 0)

and its derivatives (``vb``, ``ab``): at ``t0`` the reference is the measured position with
the start velocity ``v0`` (0 unless known), and from ``t0 + T`` on it is the trajectory itself,
continuous in position, velocity and acceleration. :class:`BlendedReference` gives the same
reference to the gain derivation, so that the bounds cover the blend's accelerations.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .._jit import jitable, kernel
from ..errors import ConfigError

__all__ = ["BLEND_SIG", "BlendedReference", "ReferenceBlend", "blend_reference", "blend_shapes"]


@jitable
def blend_shapes(tau: float) -> tuple[float, float, float, float, float, float]:
    """(a, a', a'', b, b', b'') of the blend at ``tau`` in [0, 1] (derivatives in tau)."""
    t2 = tau * tau
    t3 = t2 * tau
    a = 1.0 - t3 * (10.0 - 15.0 * tau + 6.0 * t2)
    da = -t2 * (30.0 - 60.0 * tau + 30.0 * t2)
    dda = -tau * (60.0 - 180.0 * tau + 120.0 * t2)
    b = tau - t3 * (6.0 - 8.0 * tau + 3.0 * t2)
    db = 1.0 - t2 * (18.0 - 32.0 * tau + 15.0 * t2)
    ddb = -tau * (36.0 - 96.0 * tau + 60.0 * t2)
    return a, da, dda, b, db, ddb


@kernel
def blend_reference(
    qd: np.ndarray, vd: np.ndarray, ad: np.ndarray, dq: np.ndarray, dv: np.ndarray,
    tau: float, T: float, out: np.ndarray,
) -> None:  # fmt: skip
    """The blended reference at ``tau`` into rows 0, 1, 2 of ``out`` (3, n)."""
    a, da, dda, b, db, ddb = blend_shapes(min(max(tau, 0.0), 1.0))
    for j in range(qd.shape[0]):
        out[0, j] = qd[j] + a * dq[j] + T * b * dv[j]
        out[1, j] = vd[j] + (da * dq[j]) / T + db * dv[j]
        out[2, j] = ad[j] + (dda * dq[j]) / (T * T) + (ddb * dv[j]) / T


#: the argument types of :func:`blend_reference` (called through its compiled entry point)
BLEND_SIG = (
    "(float64[:], float64[:], float64[:], float64[::1], float64[::1], float64, float64,"
    " float64[:, ::1])"
)


class BlendedReference:
    """A trajectory blended from a start ``(q0, v0)`` at ``t0`` over ``T`` seconds.

    Has the trajectories' ``sample(ts) -> (Q, V, A)``; the gain derivation samples it to bound
    the disturbance along the reference a blended controller really tracks.

    Args:
        trajectory: the trajectory (``sample(ts)``).
        q0: the start position [rad] (n,).
        T: the blend's length [s], > 0.
        v0: the start velocity [rad/s] (default 0).
        t0: the start time [s].
    """

    def __init__(self, trajectory: Any, q0: Any, T: float, v0: Any = None, t0: float = 0.0) -> None:
        self.trajectory, self.T, self.t0 = trajectory, float(T), float(t0)
        Q, V, _ = trajectory.sample(np.array([self.t0]))
        q0 = np.asarray(q0, dtype=float)
        self.dq = np.ascontiguousarray(q0 - Q[0])
        v0 = np.zeros_like(q0) if v0 is None else np.asarray(v0, dtype=float)
        self.dv = np.ascontiguousarray(v0 - V[0])

    def sample(self, ts: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(Q, V, A) of the blended reference at the times ``ts`` [s], each (N, n)."""
        ts = np.asarray(ts, dtype=float)
        Q, V, A = (np.array(x, dtype=float) for x in self.trajectory.sample(ts))
        out = np.empty((3, Q.shape[1]))
        for i, t in enumerate(ts):
            tau = (t - self.t0) / self.T
            if tau < 1.0:
                blend_reference(Q[i], V[i], A[i], self.dq, self.dv, tau, self.T, out)
                Q[i], V[i], A[i] = out
        return Q, V, A

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(qd, vd, ad) at time ``t`` [s]."""
        Q, V, A = self.sample(np.array([float(t)]))
        return Q[0], V[0], A[0]


class ReferenceBlend:
    """A controller's reference blend, shaping (qd, qd', qd'') for :attr:`time` seconds.

    It starts at the first update after a reset, or at :meth:`start` (a re-acquisition).

    Args:
        n: joints.
        dt: the control period [s].

    Attributes:
        time: the blend's length [s] (0: no blend at a reset).
        on: a blend runs or starts at the next period.
    """

    def __init__(self, n: int, dt: float) -> None:
        self.n, self.dt = n, float(dt)
        self.time = 0.0
        self.on = False
        self.v0 = np.zeros(n)
        self._state: tuple[int, np.ndarray, np.ndarray, float] | None = None
        self.out = np.zeros((3, n))
        self._bind()

    def _bind(self) -> None:
        self._kn = blend_reference.entry(BLEND_SIG)

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state.pop("_kn", None)
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._bind()

    def reset(self, v0: np.ndarray | None = None) -> None:
        """After a controller's reset: blend from the first measurement (if ``time > 0``)."""
        if not (np.isfinite(self.time) and self.time >= 0.0):
            raise ConfigError(f"reference blend time must be finite and >= 0 [s], got {self.time}")
        self.v0 = np.zeros(self.n) if v0 is None else np.asarray(v0, dtype=float)
        self._state = None
        self.on = self.time > 0.0

    def start(self, k: int, y: Any, v: Any, qd: Any, vd: Any, T: float | None = None) -> None:
        """Blend from (y, v) at period ``k`` into the trajectory over ``T`` (default ``time``)."""
        T = self.time if T is None else float(T)
        if T <= 0.0:
            self._state, self.on = None, False
            return
        dq = np.ascontiguousarray(np.asarray(y, dtype=float) - qd)
        dv = np.ascontiguousarray(np.asarray(v, dtype=float) - vd)
        self._state, self.on = (k, dq, dv, T), True

    def apply(
        self, k: int, y: np.ndarray, qd: np.ndarray, vd: np.ndarray, ad: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The reference of period ``k`` (views of :attr:`out` while the blend runs)."""
        if self._state is None:
            y, qd, vd = (np.asarray(x, dtype=float) for x in (y, qd, vd))
            if not (np.isfinite(y).all() and np.isfinite(qd).all() and np.isfinite(vd).all()):
                return qd, vd, ad  # (a rejected first sample: the next one starts the blend)
            self.start(k, y, self.v0, qd, vd)
            if self._state is None:
                return qd, vd, ad
        k0, dq, dv, T = self._state
        tau = (k - k0) * self.dt / T
        if tau >= 1.0:
            self._state, self.on = None, False
            return qd, vd, ad
        self._kn(qd, vd, ad, dq, dv, tau, T, self.out)
        out = self.out
        return out[0], out[1], out[2]

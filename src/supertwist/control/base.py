"""The controller interface: measured positions in, torque out, at a fixed rate.

Also the optional compiled kernels of the hot path (the ``fast`` extra): :func:`kernel` pairs a
plain NumPy function with its numba compilation; :func:`use_fast_path` switches between them
(both give the same numbers; the plain one is the reference).
"""

from __future__ import annotations

import math
import os
from abc import ABC, abstractmethod
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np
import pinocchio as pin

from ..errors import ConfigError

if TYPE_CHECKING:
    from ..observers.hosm import Observer
    from ..robot import Robot

__all__ = ["Controller", "Kernel", "fast_path_available", "kernel", "use_fast_path"]

try:  # the optional ``fast`` extra
    import numba as _numba
except ImportError:  # pragma: no cover - exercised where numba is not installed
    _numba = None  # type: ignore[assignment]

_FAST = _numba is not None and os.environ.get("SUPERTWIST_FAST", "1") != "0"
_F8 = np.dtype(np.float64)


class Kernel(NamedTuple):
    """A hot-path function: ``plain`` (NumPy, the reference) and ``fast`` (numba, or plain)."""

    plain: Callable[..., Any]
    fast: Callable[..., Any]

    def pick(self) -> Callable[..., Any]:
        """The implementation in force (see :func:`use_fast_path`)."""
        return self.fast if _FAST else self.plain


def kernel(fn: Callable[..., Any] | None = None, *, fast: Callable[..., Any] | None = None) -> Any:
    """Pair ``fn`` (NumPy) with its numba compilation (``fast``: another source to compile).

    Kernels compile lazily on first use and cache to disk (``cache=True``).
    """

    def wrap(f: Callable[..., Any]) -> Kernel:
        src = fast if fast is not None else f
        comp = _numba.njit(cache=True, nogil=True)(src) if _numba is not None else f
        return Kernel(f, comp)

    return wrap(fn) if fn is not None else wrap


def _entry(k: Kernel, signature: str) -> Callable[..., Any]:
    """``k.pick()``; with numba, its compilation for ``signature`` called without the dispatcher.

    The entry point skips numba's per-call type resolution (~0.2 us a call) and does not check
    the argument types: the caller must pass exactly ``signature``'s (use 'A'-layout arrays for
    anything it does not own). Falls back to the dispatcher if numba does not offer it.
    """
    fn = k.pick()
    if fn is k.plain:
        return fn
    try:
        entry = fn.compile(signature)  # type: ignore[attr-defined]
    except Exception:  # pragma: no cover - a numba without Dispatcher.compile
        return fn
    return entry if callable(entry) else fn


def fast_path_available() -> bool:
    """True when numba is installed (``pip install supertwist[fast]``)."""
    return _numba is not None


def use_fast_path(enabled: bool) -> bool:
    """Use the compiled kernels in controllers and observers built from now on.

    Args:
        enabled: True for numba (when installed), False for the plain NumPy reference. The
            environment variable ``SUPERTWIST_FAST=0`` sets the default to False.

    Returns:
        The previous setting.
    """
    global _FAST
    old = _FAST
    _FAST = bool(enabled) and _numba is not None
    return old


def _saturate_plain(
    tau: np.ndarray, lo: np.ndarray, hi: np.ndarray, out: np.ndarray, sat: np.ndarray
) -> bool:
    np.minimum(np.maximum(tau, lo), hi, out=out)
    np.not_equal(out, tau, out=sat)
    s = sum(out.tolist())  # inf or nan iff some entry is (or, rarely, overflow: checked below)
    return math.isfinite(s) or bool(np.isfinite(out).all())


def _saturate_fast(
    tau: np.ndarray, lo: np.ndarray, hi: np.ndarray, out: np.ndarray, sat: np.ndarray
) -> bool:  # pragma: no cover - compiled
    ok = True
    for i in range(tau.shape[0]):
        x = min(max(tau[i], lo[i]), hi[i]) if tau[i] == tau[i] else tau[i]
        out[i] = x
        sat[i] = x != tau[i]
        if not math.isfinite(x):
            ok = False
    return ok


#: ``out = clip(tau, lo, hi)``, ``sat = out != tau``; returns whether out is finite
SATURATE = kernel(_saturate_plain, fast=_saturate_fast)


def _finite4_plain(a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray) -> bool:
    s = sum(a.tolist()) + sum(b.tolist()) + sum(c.tolist()) + sum(d.tolist())
    return math.isfinite(s) or all(bool(np.isfinite(x).all()) for x in (a, b, c, d))


def _finite4_fast(
    a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray
) -> bool:  # pragma: no cover - compiled
    for x in (a, b, c, d):
        for i in range(x.shape[0]):
            if not math.isfinite(x[i]):
                return False
    return True


#: True when the four vectors are finite
FINITE4 = kernel(_finite4_plain, fast=_finite4_fast)


class Controller(ABC):
    """Base of every controller: fixed period, torque saturation, a clock that counts periods.

    Use: ``reset(t0, y0)`` once, then ``update(t, y, qd, vd, ad)`` at ``t = t0 + k dt``. The first
    update may be at ``t0`` itself. A call that skips periods (a missed sample) advances the
    internal states over the whole gap, holding the last torque; a call that does not move time
    forward raises. One instance per control loop: instances are not thread-safe.

    Oracle controllers (``uses_oracle = True``, e.g. ``ctc-pd-oracle``) are not position-only:
    they need the plant's true velocity, given with :meth:`feed_oracle` before each update
    (:func:`~supertwist.simulate` does this). For all others ``feed_oracle`` is never needed.

    Args:
        robot: nominal model M0, C0, G0.
        dt: control period [s].
        observer: the state observer (None for controllers with an oracle).
        saturate: clip the torque at ``effort_limits``.
        effort_limits: per-joint |tau| bound [N m]; default the URDF's (inf where none).
    """

    #: short name used by ``supertwist compare`` and in tables
    name: str = "controller"
    #: the control law reads the observer's estimates: constructing without one raises
    requires_observer: bool = False
    #: True when the controller needs the plant's true velocity (see :meth:`feed_oracle`)
    uses_oracle: bool = False

    def __init__(
        self,
        robot: Robot,
        dt: float,
        observer: Observer | None = None,
        saturate: bool = True,
        effort_limits: Any = None,
    ) -> None:
        if not (np.isfinite(dt) and dt > 0):
            raise ConfigError(f"control period dt must be finite and > 0 [s], got {dt}")
        self.robot = robot
        self.dt = float(dt)
        self.n = robot.dof
        if self.requires_observer and observer is None:
            raise ConfigError(
                f"{type(self).__name__} needs an observer, e.g. HOSMObserver(robot, dt, L=10.0)"
            )
        self.observer = observer
        self.saturate = bool(saturate)
        lim = robot.effort_limits if effort_limits is None else np.asarray(effort_limits, float)
        lim = np.broadcast_to(lim, (self.n,)).astype(float)
        if np.any(np.isnan(lim)) or np.any(lim <= 0):
            raise ConfigError(f"effort_limits must be > 0 [N m] (inf for none), got {lim}")
        self.effort_limits = lim
        self._hi = lim.copy() if self.saturate else np.full(self.n, np.inf)
        self._lo = -self._hi
        self._model = robot.model
        self._data = robot.model.createData()
        self._to_pin = robot._to_pin
        self._shape = (self.n,)
        self._t_last: float | None = None
        self._t0 = 0.0
        self._k_last = 0
        self._tau = np.zeros(self.n)
        self._sat = np.zeros(self.n, dtype=bool)
        self._s = np.zeros(self.n)
        self._y = np.zeros(self.n)
        self._v_oracle: np.ndarray | None = None
        self._ready = False
        self._saturate_k = SATURATE.pick()
        self._finite4 = FINITE4.pick()

    # ------------------------------------------------------------------ interface
    def reset(self, t0: float, y0: Any, v0: Any = None) -> None:
        """Start at time t0 [s] from the measured positions y0 (n,).

        Args:
            t0: start time [s].
            y0: measured joint positions [rad].
            v0: initial velocity guess for the observer (default 0).
        """
        y0 = self._check_vec(y0, "y0")
        self._t0 = float(t0)
        self._t_last = None
        self._k_last = 0
        self._tau = np.zeros(self.n)
        self._sat = np.zeros(self.n, dtype=bool)
        self._s = np.zeros(self.n)
        self._y[:] = y0
        self._v_oracle = None
        self._ready = True
        if self.observer is not None:
            self.observer.reset(y0, None if v0 is None else self._check_vec(v0, "v0"))
        self._reset_states(y0)

    def update(self, t: float, y: Any, qd: Any, vd: Any, ad: Any) -> np.ndarray:
        """One control period: measured positions in, joint torque out.

        Args:
            t: time of the measurement [s], ``t0 + k dt``.
            y: measured joint positions (n,) [rad].
            qd: desired positions (n,) [rad].
            vd: desired velocities (n,) [rad/s].
            ad: desired accelerations (n,) [rad/s^2].

        Returns:
            The joint torque (n,) [N m] to hold until the next period (saturated).

        Raises:
            ConfigError: non-finite or wrongly shaped input, time not moving forward, update
                before reset, or (oracle controllers) no true velocity fed.
        """
        arr, f8 = np.ndarray, _F8  # (float64 arrays pass as they are, without a call)
        if not (type(y) is arr and y.dtype is f8):
            y = np.asarray(y, dtype=float)
        if not (type(qd) is arr and qd.dtype is f8):
            qd = np.asarray(qd, dtype=float)
        if not (type(vd) is arr and vd.dtype is f8):
            vd = np.asarray(vd, dtype=float)
        if not (type(ad) is arr and ad.dtype is f8):
            ad = np.asarray(ad, dtype=float)
        sh = self._shape
        if y.shape != sh or qd.shape != sh or vd.shape != sh or ad.shape != sh:
            self._reject(y, qd, vd, ad)
        return self._update(t, y, qd, vd, ad).copy()

    def feed_oracle(self, q: Any, v: Any) -> None:
        """Give an oracle controller the plant's true state before the next update.

        Only controllers with ``uses_oracle`` read it (a no-op check for the others).

        Args:
            q: true joint positions [rad] (unused by the built-in oracles).
            v: true joint velocities [rad/s].
        """
        self._v_oracle = self._check_vec(v, "oracle velocity v").copy()

    @property
    def estimates(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q_hat, v_hat, d_hat) after the last update.

        Without an observer: (last measurement, the oracle's velocity or 0, 0).
        """
        if self.observer is None:
            v = self._v_oracle if self._v_oracle is not None else np.zeros(self.n)
            return self._y.copy(), v.copy(), np.zeros(self.n)
        return self.observer.estimates

    @property
    def sliding_variable(self) -> np.ndarray:
        """S after the last update (the tracking error for controllers without a surface)."""
        return self._s.copy()

    @property
    def torque(self) -> np.ndarray:
        """The torque returned by the last update [N m]."""
        return self._tau.copy()

    @property
    def saturated(self) -> np.ndarray:
        """Per joint: True where the last torque hit the effort limit."""
        return self._sat.copy()

    def _update(
        self, t: float, y: np.ndarray, qd: np.ndarray, vd: np.ndarray, ad: np.ndarray
    ) -> np.ndarray:
        """:meth:`update` after the shape checks: finiteness, clock, one period (torque buffer)."""
        if not self._finite4(y, qd, vd, ad):
            self._reject(y, qd, vd, ad)
        steps = self._steps(t)  # after validation: a rejected sample does not move the clock
        return self._step(steps, y, qd, vd, ad)

    def _reject(self, y: np.ndarray, qd: np.ndarray, vd: np.ndarray, ad: np.ndarray) -> None:
        """Raise the ConfigError naming the first malformed input (when one is)."""
        for arr, what in ((y, "measurement y"), (qd, "qd"), (vd, "vd"), (ad, "ad")):
            self._check_vec(arr, what)

    # ------------------------------------------------------------------ for subclasses
    @abstractmethod
    def _compute(
        self, steps: int, y: np.ndarray, qd: np.ndarray, vd: np.ndarray, ad: np.ndarray
    ) -> np.ndarray:
        """The unsaturated torque; ``steps`` periods elapsed since the last call (0 at first)."""

    def _reset_states(self, y0: np.ndarray) -> None:
        """Reset the controller's own integrators (after the observer); none by default."""
        return None

    def _step(
        self, steps: int, y: np.ndarray, qd: np.ndarray, vd: np.ndarray, ad: np.ndarray
    ) -> np.ndarray:
        """One period on validated inputs; returns the internal torque buffer (do not keep it).

        :meth:`update` validates and calls this; :func:`~supertwist.simulate` calls it directly
        with inputs it knows to be well formed (same numbers).
        """
        if steps and self.observer is not None:
            self.observer.update(y, self._tau, steps)
        else:
            self._y[:] = y
        tau = self._compute(steps, y, qd, vd, ad)
        return self._finish(tau)

    def _finish(self, tau: np.ndarray) -> np.ndarray:
        """Saturate ``tau`` into the torque buffer (anti-windup flags) and check it is finite."""
        if not self._saturate_k(tau, self._lo, self._hi, self._tau, self._sat):
            raise ConfigError(
                f"controller produced a non-finite torque at t = {self._t_last}: {self._tau}; "
                "check the gains and the measurement"
            )
        return self._tau

    def _velocity(self) -> np.ndarray:
        """The velocity the law uses: the oracle's (oracle controllers) or the observer's z1."""
        if self.uses_oracle:
            if self._v_oracle is None:
                raise ConfigError(
                    f"{self.name} is an oracle controller: call feed_oracle(q, v) with the "
                    "plant's true state before each update (simulate does this)"
                )
            return self._v_oracle
        if self.observer is None:
            raise ConfigError(f"{self.name} has no observer and no oracle velocity")
        return self.observer.z1

    def _rnea(self, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        """Nominal M0(q) a + C0(q, v) v + G0(q) in one RNEA call."""
        return pin.rnea(self._model, self._data, self._to_pin(q), v, a)

    # ------------------------------------------------------------------ helpers
    def _steps(self, t: float) -> int:
        if not self._ready:
            raise ConfigError("call reset(t0, y0) before the first update")
        t = float(t)
        if not math.isfinite(t):
            raise ConfigError(f"time t must be finite, got {t}")
        k = round((t - self._t0) / self.dt)
        if self._t_last is None:
            if k < 0:
                raise ConfigError(f"first update at t = {t} is before reset time t0 = {self._t0}")
            steps = k
        else:
            steps = k - self._k_last
            if steps <= 0:
                raise ConfigError(
                    f"update at t = {t} does not move time forward (last update at "
                    f"t = {self._t_last}, period {self.dt} s); call update once per period"
                )
        self._t_last = t
        self._k_last = k
        return steps

    def _check_vec(self, x: Any, what: str) -> np.ndarray:
        arr = np.asarray(x, dtype=float)
        if arr.shape != (self.n,):
            raise ConfigError(f"{what} must have shape ({self.n},), got {arr.shape}")
        if not np.isfinite(arr).all():
            raise ConfigError(
                f"{what} is not finite: {arr}. Drop the sample and call update at the next "
                "period (the controller holds its states over the gap), or stop the robot"
            )
        return arr

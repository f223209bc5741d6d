"""The controller interface: measured positions in, torque out, at a fixed rate.

Any object with ``reset``, ``update`` and ``estimates`` (:class:`ControllerProtocol`) can be
driven by :func:`~supertwist.simulate` or by a user's own loop. :class:`Controller` is the base
class of the built-in controllers: it validates inputs, keeps the clock, saturates the torque and
provides the fast-step protocol (:meth:`Controller.advance`, :meth:`Controller.signals`)
that :func:`~supertwist.simulate` uses when a controller offers it.
"""

from __future__ import annotations

import math
import warnings
from abc import ABC, abstractmethod
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from .._jit import use_compiled
from ..dynamics import Dynamics
from ..errors import ConfigError, FaultError, NumericalError
from .health.checks import HealthConfig
from .health.monitor import HealthMonitor
from .protocol import ControllerProtocol, FastStepController
from .reference import ReferenceBlend
from .saturation import (
    D_HAT,
    HI,
    HOLD,
    LAST_P,
    LO,
    NROWS,
    NSIGNALS,
    Q_HAT,
    QREF,
    RSINCE,
    SATURATE_SIG,
    SH_P,
    TAU,
    V_HAT,
    Y_ACC,
    Y_LAST,
    Y_USED,
    S,
    saturate,
)

if TYPE_CHECKING:
    from ..observers.base import Observer
    from ..robot import Robot

__all__ = ["Controller", "ControllerProtocol", "FastStepController"]


def use_fast_path(enabled: bool) -> bool:
    """Deprecated: use :func:`supertwist.use_compiled` (same meaning)."""
    warnings.warn(
        "supertwist.control.base.use_fast_path is deprecated; use supertwist.use_compiled",
        DeprecationWarning,
        stacklevel=2,
    )
    return use_compiled(enabled)


def fast_path_available() -> bool:
    """Deprecated: numba is a required dependency now; always True."""
    warnings.warn(
        "supertwist.control.base.fast_path_available is deprecated (numba is required)",
        DeprecationWarning,
        stacklevel=2,
    )
    return True


_F8 = np.dtype(np.float64)
_NOT_A_TIME = (str, bytes, bytearray, bool, np.bool_)  # (refused even where float() converts)


class Controller(ABC):
    """Base of the built-in controllers: fixed period, torque saturation, a clock of periods.

    Use: ``reset(t0, y0)`` once, then ``update(t, y, qd, vd, ad)`` at ``t = t0 + k dt``. The first
    update may be at ``t0`` itself. A call that skips periods (a missed sample) advances the
    internal states over the whole gap, holding the last torque (up to ``max_gap`` and
    :attr:`max_catch_up`; beyond, the gap policy); a call that does not move time forward
    raises. One instance per control loop: instances are not thread-safe.

    Oracle controllers (``uses_oracle = True``, e.g. ``ctc-pd-oracle``) are not position-only:
    they need the plant's true velocity, given with :meth:`feed_oracle` before each update
    (:func:`~supertwist.simulate` does this). For all others ``feed_oracle`` is never needed.

    Subclasses implement :meth:`_step` (one period on validated inputs).

    Args:
        robot: nominal model M0, C0, G0.
        dt: control period [s].
        observer: the state observer (None for controllers with an oracle).
        saturate: clip the torque at ``effort_limits``.
        effort_limits: per-joint ``|tau|`` bound [N m]; default the URDF's (inf where none).

    Attributes:
        out: the outputs of the last period, rows ``Q_HAT, V_HAT, D_HAT, S, TAU, U, HOLD, LO,
            HI`` of :mod:`supertwist.control.saturation` (estimates, sliding variable, torque,
            acceleration, saturated flag, torque limits).
    """

    #: short name used by ``supertwist compare`` and in tables
    name: str = "controller"
    #: the control law reads the observer's estimates: constructing without one raises
    requires_observer: bool = False
    #: True when the controller needs the plant's true velocity (see :meth:`feed_oracle`)
    uses_oracle: bool = False
    #: the common period (one period after the last, inputs validated) as one bound callable
    #: ``(y, qd, vd, ad)`` that returns the torque as a new array (equal to ``out[TAU]``), or
    #: None, with no state changed, when an input is not finite; set by subclasses in
    #: :meth:`_bind_kernels`. None: :meth:`_step` serves every period
    _kn_period1: Callable[[np.ndarray, np.ndarray, np.ndarray, np.ndarray], Any] | None = None
    #: most periods one update catches up on (each an observer step); beyond, the gap policy
    max_catch_up: int = 100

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
        self.dynamics = Dynamics(robot)
        self.out = np.zeros((NROWS, self.n))
        self._tau_row = self.out[TAU]
        #: estimates of a controller without an observer: (last y, oracle velocity, 0)
        self.Z_oracle = np.zeros((3, self.n))
        self._shape = (self.n,)
        #: the longest gap caught up on [s], and what happens beyond it ("reset" or "raise")
        self.max_gap = 0.1
        self.gap_policy = "reset"
        self._started = False  # (an update or advance since the reset)
        self._t0 = 0.0
        self._k_last = 0
        self._oracle_fed = False
        self._ready = False
        #: the reference blend from the measured start (``blend.time`` [s], 0: none); see
        #: :mod:`supertwist.control.reference`
        self.blend = ReferenceBlend(self.n, self.dt)
        if not hasattr(self, "health_config"):
            self.health_config = HealthConfig()
        #: the health record and the reference it reshapes (control/health/monitor.py)
        self.monitor = HealthMonitor(robot.joint_names, self.dt)
        self._set_limits()
        self._bind_kernels()

    def _set_limits(self) -> None:
        hi = self.effort_limits if self.saturate else np.full(self.n, np.inf)
        self.out[HI] = hi
        self.out[LO] = -hi

    def _bind_kernels(self) -> None:
        """Fetch the kernels (after init and unpickling; attributes named ``_kn_*``)."""
        self._kn_saturate = saturate.entry(SATURATE_SIG)

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        for k in [k for k in state if k.startswith("_kn_")]:
            del state[k]
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._bind_views()
        self._bind_kernels()

    def _bind_views(self) -> None:
        """Re-make the attributes that are views of the state matrices (pickling copies views)."""
        self._tau_row = self.out[TAU]

    # ------------------------------------------------------------------ interface
    def reset(self, t0: float, y0: Any, v0: Any = None) -> None:
        """Start at time t0 [s] from the measured positions y0 (n,).

        Parameters (gains, limits) are read here: change them before calling it.

        Args:
            t0: start time [s] (a finite number: not NaN, inf, a string or a bool).
            y0: measured joint positions [rad].
            v0: initial velocity guess for the observer (default 0).
        """
        t0 = self._check_time(t0, "reset time t0")
        y0 = self._check_vec(y0, "y0")
        self._t0 = t0
        self._started = False
        self._k_last = 0
        self._set_limits()
        out = self.out
        out[:LO] = 0.0  # everything but the limits
        out[HI + 1 :] = 0.0
        out[Y_LAST] = out[Y_USED] = out[Y_ACC] = out[LAST_P] = out[SH_P] = y0  # (at rest at y0)
        out[QREF] = np.nan  # (the first reference: set by the first checked period)
        out[RSINCE] = np.inf
        self.Z_oracle[:] = 0.0
        self.Z_oracle[0] = y0
        self._oracle_fed = False
        self._ready = True
        self.blend.reset(None if v0 is None else self._check_vec(v0, "v0"))
        self.monitor.reset(self.health_config)
        if self.observer is not None:
            self.observer.reset(y0, None if v0 is None else self._check_vec(v0, "v0"))
        self._sync_estimates()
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
            ConfigError: non-finite or wrongly shaped input or time (a string...), time not
                moving forward, update before reset, or (oracle controllers) no true velocity
                fed. A rejected sample changes nothing (as if it had been skipped).
            FaultError: a gap beyond the limits of :meth:`_gap` with ``gap_policy = "raise"``.
            NumericalError: the control law produced a non-finite torque.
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
        try:  # the common case inline (a NumPy float's arithmetic costs ten times a float's)
            tf: Any = t if type(t) is float else None if isinstance(t, _NOT_A_TIME) else float(t)
            k = round((tf - self._t0) / self.dt)
            steps = k - self._k_last if self._started else 0
        except (TypeError, ValueError, OverflowError):
            steps = 0
        if steps != 1:
            k, steps = self._clock(t)
            if steps > 1:
                steps = self._gap(k, steps, y)
        qt, vt, mon = qd, vd, self.monitor
        if self.blend.on or mon.active:
            qd, vd, ad = self._reference(k, y, qd, vd, ad)
        p1 = self._kn_period1
        if steps == 1 and p1 is not None:
            tau = p1(y, qd, vd, ad)
            if tau is None:
                self._reject(y, qd, vd, ad)
        elif self._step(steps, y, qd, vd, ad):
            tau = self._tau_row.copy()
        else:
            self._reject(y, qd, vd, ad)
        self._k_last = k
        self._started = True
        if mon.pending:  # (a fault's or a condition's event this period: record, reshape)
            mon.after_period(self._t0 + k * self.dt, k, self.out, (qt, vt), (qd, vd))
        return tau  # type: ignore[no-any-return]

    def advance(
        self, steps: int, y: np.ndarray, qd: np.ndarray, vd: np.ndarray, ad: np.ndarray
    ) -> np.ndarray:
        """The fast-step protocol: one period on inputs the caller guarantees well formed.

        ``y, qd, vd, ad`` must be finite float64 arrays of shape (n,); ``steps`` is the number
        of periods since the last call (0 at the first, after :meth:`reset`). The clock moves
        by ``steps``. Gives the same numbers as :meth:`update`.

        Returns:
            The torque buffer [N m] (valid until the next period; copy it to keep it).
        """
        k, qt, vt, mon = self._k_last + steps, qd, vd, self.monitor
        if self.blend.on or mon.active:
            qd, vd, ad = self._reference(k, y, qd, vd, ad)
        p1 = self._kn_period1
        if steps == 1 and p1 is not None:
            if p1(y, qd, vd, ad) is None:
                self._reject(y, qd, vd, ad)
        elif not self._step(steps, y, qd, vd, ad):
            self._reject(y, qd, vd, ad)
        self._k_last = k
        self._started = True
        if mon.pending:
            mon.after_period(self._t0 + k * self.dt, k, self.out, (qt, vt), (qd, vd))
        return self._tau_row

    def _reference(
        self, k: int, y: np.ndarray, qd: np.ndarray, vd: np.ndarray, ad: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The reference of period k: the start blend, then the health monitor's changes."""
        mon = self.monitor
        if self.blend.on and mon.hold is None:
            qd, vd, ad = self.blend.apply(k, y, qd, vd, ad)
        return mon.shape(k, qd, vd, ad) if mon.active else (qd, vd, ad)

    def signals(self) -> np.ndarray:
        """The fast-step protocol's live signals: rows q_hat, v_hat, d_hat, s, tau, (5, n).

        A view of :attr:`out` that every period updates in place (do not write to it).
        """
        return self.out[:NSIGNALS]

    def signal_views(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(q_hat, v_hat, d_hat, s): live rows of :meth:`signals`."""
        out = self.out
        return out[Q_HAT], out[V_HAT], out[D_HAT], out[S]

    def feed_oracle(self, q: Any, v: Any) -> None:
        """Give an oracle controller the plant's true state before the next update.

        Only controllers with ``uses_oracle`` read it.

        Args:
            q: true joint positions [rad] (unused by the built-in oracles).
            v: true joint velocities [rad/s].
        """
        self.Z_oracle[1] = self._check_vec(v, "oracle velocity v")
        self._oracle_fed = True

    @property
    def estimates(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q_hat, v_hat, d_hat) after the last update (copies).

        Without an observer: (last measurement, the oracle's velocity or 0, 0).
        """
        out = self.out
        return out[Q_HAT].copy(), out[V_HAT].copy(), out[D_HAT].copy()

    @property
    def sliding_variable(self) -> np.ndarray:
        """S after the last update (the tracking error for controllers without a surface)."""
        return self.out[S].copy()

    @property
    def torque(self) -> np.ndarray:
        """The torque returned by the last update [N m]."""
        return self.out[TAU].copy()

    @property
    def saturated(self) -> np.ndarray:
        """Per joint: True where the last torque hit the effort limit."""
        return self.out[HOLD] != 0.0

    # ------------------------------------------------------------------ for subclasses
    @abstractmethod
    def _step(
        self, steps: int, y: np.ndarray, qd: np.ndarray, vd: np.ndarray, ad: np.ndarray
    ) -> bool:
        """One period on well-shaped float64 inputs: advance the observer, set the torque.

        Returns False, with no state changed, when an input is not finite. On success the
        saturated torque is in ``out[TAU]`` (use :meth:`_finish`).
        """

    def _reset_states(self, y0: np.ndarray) -> None:
        """Reset the controller's own integrators (after the observer); none by default."""
        return None

    def _gap(self, k: int, steps: int, y: np.ndarray) -> int:
        """Periods to integrate for an update at period ``k``, ``steps`` after the last (or reset).

        ``steps`` within :attr:`max_gap` and :attr:`max_catch_up`; beyond, :attr:`gap_policy`:
        ``"reset"`` restarts the observer at the measurement y (velocity and disturbance
        estimates 0; the law's integrators are kept) and returns 0, so the update costs the
        same as any other (whatever the time given); ``"raise"`` raises a FaultError.
        """
        if steps <= max(1, min(self.max_catch_up, self.max_gap / self.dt + 0.5)):
            return steps
        if self.gap_policy == "raise" or not np.isfinite(y).all():
            since = f"the last update at t = {self._t_last():.6g}" if self._started else (
                f"reset(t0 = {self._t0:.6g}) (epoch seconds after reset(0.0)? reset at the "
                "first measurement's time)")  # fmt: skip
            raise FaultError(
                f"{self.name}: {steps} periods ({steps * self.dt:.6g} s) since {since}, more "
                f"than max_gap = {self.max_gap} s or max_catch_up = {self.max_catch_up} "
                "periods; call reset(t, y) or set gap_policy = 'reset'",
                time=self._t0 + k * self.dt,
                health=None,
            )
        if self.observer is not None:
            self.observer.reset(y)
        self._sync_estimates()
        return 0

    def _sync_estimates(self) -> None:
        """Copy the observer's estimates (or the oracle's) into the signal rows of :attr:`out`."""
        obs, out = self.observer, self.out
        if obs is None:
            out[Q_HAT : D_HAT + 1] = self.Z_oracle
        else:
            Z = obs.Z
            out[Q_HAT], out[V_HAT], out[D_HAT] = (
                Z[obs.POSITION],
                Z[obs.VELOCITY],
                Z[obs.DISTURBANCE],
            )

    def _finish(self, tau: np.ndarray) -> None:
        """Saturate ``tau`` (in place) into ``out[TAU]`` (anti-windup flags in ``out[HOLD]``).

        Also copies the estimates into :attr:`out` (the computed-torque kernel does it itself).
        """
        self._sync_estimates()
        if not self._kn_saturate(tau, self.out):
            raise NumericalError(
                f"{self.name} produced a non-finite torque at t = {self._t_next()}: "
                f"{self.out[TAU]}; check the gains and the measurement",
                time=self._t_next(),
                values=self.out[TAU].copy(),
            )

    def _oracle_velocity(self) -> np.ndarray:
        """The fed true velocity (oracle controllers), or a ConfigError naming the fix."""
        if not self._oracle_fed:
            raise ConfigError(
                f"{self.name} is an oracle controller: call feed_oracle(q, v) with the "
                "plant's true state before each update (simulate does this)"
            )
        return self.Z_oracle[1]

    # ------------------------------------------------------------------ helpers
    def _t_last(self) -> float:
        return self._t0 + self._k_last * self.dt

    def _t_next(self) -> float:
        return self._t0 + (self._k_last + 1) * self.dt

    def _clock(self, t: float) -> tuple[int, int]:
        """(period index k of t, periods since the last update); raises on a bad time."""
        if not self._ready:
            raise ConfigError("call reset(t0, y0) before the first update")
        t = self._check_time(t, "time t")
        k = round((t - self._t0) / self.dt)
        if not self._started:
            if k < 0:
                raise ConfigError(f"first update at t = {t} is before reset time t0 = {self._t0}")
            return k, k
        steps = k - self._k_last
        if steps <= 0:
            raise ConfigError(
                f"update at t = {t} does not move time forward (last update at "
                f"t = {self._t_last():.6g}, period {self.dt} s); call update once per period"
            )
        return k, steps

    def _check_time(self, t: Any, what: str) -> float:
        """``t`` as a float: a finite number (not a string or bool) that resolves a period."""
        try:
            tf = math.nan if isinstance(t, _NOT_A_TIME) else float(t)
        except (TypeError, ValueError):
            tf = math.nan
        if not (math.isfinite(tf) and math.ulp(tf) <= 0.1 * self.dt):
            msg = f"{what} must be a number [s], finite and fine enough to tell periods of"
            raise ConfigError(f"{msg} {self.dt} s apart (count from the loop's start), got {t!r}")
        return tf

    def _reject(self, y: np.ndarray, qd: np.ndarray, vd: np.ndarray, ad: np.ndarray) -> None:
        """Raise the ConfigError naming the first malformed input."""
        for arr, what in ((y, "measurement y"), (qd, "qd"), (vd, "vd"), (ad, "ad")):
            self._check_vec(arr, what)
        raise ConfigError("the inputs were rejected")  # pragma: no cover - one of them is bad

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

"""Computed-torque controllers: a per-joint law ``u`` on a sliding surface, one RNEA for tau.

Every built-in law is written in the acceleration channel of the nominal computed torque,

.. code-block:: text

    e = y - qd,   ev = v - qd',   (s, ds/dev, drift) = surface(e, ev)
    u = law(e, ev, s, ds/dev, drift, qd'') [- d_hat]
    tau = sat(M0(y) u + C0(y, v) v + G0(y))          (one nominal RNEA call)

with ``v`` the observer's velocity estimate (or, for an oracle, the plant's true velocity).
A law is the scalar :meth:`ComputedTorqueController.law` of one joint, with its own state rows
(:attr:`~ComputedTorqueController.law_state`, e.g. the super-twisting integrator). Per period
one kernel runs, joint by joint, the observer's step, the surface and the law: it is composed
from the three components' scalar functions (:func:`~supertwist._jit.compose`), so any
registered observer, surface and law runs on the same compiled path.
"""

from __future__ import annotations

import inspect
from abc import abstractmethod
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np
import pinocchio as pin

from .._jit import jitable_static
from .._math import param_matrix
from ..errors import ConfigError, FaultError
from ..params import BOOL, KernelLayoutError, Param, Spec, audit_rows, bind_args, kernel_names
from ..params import num as num_type
from .base import Controller
from .health.checks import (
    HB_KLEARN,
    HB_THR,
    NHB,
    Health,
    HealthBounds,
    HealthConfig,
    check_config,
    derive_bounds,
)
from .period import EVENT, FAULT, OK, PERIOD_SIG, REJECTED, no_step, pack, period_kernel
from .saturation import CSTATE, FLAGS, INNOV, IVAR, Q_HAT, RIDE, TAU, Y_USED, U
from .surfaces.base import Surface
from .surfaces.tracking_error import TrackingError

if TYPE_CHECKING:
    from ..observers.base import Observer
    from ..robot import Robot

__all__ = ["ComputedTorqueController"]


#: the parameters every computed-torque law takes
BASE_SPEC = Spec(
    Param("compensation", BOOL, "subtract the observer's disturbance estimate d_hat from u", "",
          True),
    Param("saturate", BOOL, "clip the torque at the effort limits (with anti-windup)", "", True),
    Param("effort_limits", num_type(0, open_lo=True, inf=True),
          "|tau| bounds; not set: the URDF's", "N m", None, per_joint=True),
)  # fmt: skip


class ComputedTorqueController(Controller):
    """Base of the computed-torque laws (see the module docstring).

    Subclasses declare :attr:`spec` (their parameters, :data:`BASE_SPEC` extended: the
    constructor takes them after ``robot, dt, observer, surface``, as keywords or in order, and
    sets them as attributes) and the static, scalar :meth:`law` (numba's nopython subset; the
    base class makes it compilable), which reads its constants by name (``P[R.k1, j]``,
    ``R = spec.rows``) and returns ``(u, s)``; optionally :attr:`law_state`, :meth:`setup`
    (derived attributes), :meth:`row_values` (rows derived from the parameters),
    :meth:`default_surface`, and variants ``law_<name>`` chosen by :meth:`law_kernel` (a
    compile-time choice). Every law variant's rows are checked when the class is defined
    (:func:`~supertwist.params.audit_rows`).

    Args:
        robot: nominal model.
        dt: control period [s].
        observer: gives (q_hat, v_hat, d_hat); None for an oracle (``oracle=True``).
        surface: the sliding surface (default :meth:`default_surface`).
        *args: the parameters of :attr:`spec` in its order (for every law:
            ``compensation``, ``saturate``, ``effort_limits``).
        **kw: the same by name.
        oracle: use the plant's true velocity fed through :meth:`feed_oracle`.
        health: the health checks and the fault reaction
            (:class:`~supertwist.control.health.HealthConfig`; default: noise-free sensor, a
            sensor fault rides on the prediction, then the ``"stop"`` reaction; docs/health.md).

    Attributes:
        X: the law's state, rows :attr:`law_state` (at least one row).
        HB: the health bounds the period kernel reads (see :meth:`health_bounds`).
    """

    #: leading rows of :attr:`X` that are integrators at acceleration level (clamped to the
    #: bound ``w_max`` of the health checks)
    integrator_rows: ClassVar[int] = 0

    #: names of the rows of :attr:`X`
    law_state: ClassVar[tuple[str, ...]] = ()
    #: the parameters (and the law's constant rows)
    spec: ClassVar[Spec] = BASE_SPEC
    compensation: bool
    saturate: bool
    effort_limits: Any

    def __init_subclass__(cls, **kw: Any) -> None:
        super().__init_subclass__(**kw)
        for name in kernel_names(cls, "law"):
            jitable_static(cls, name)
        cls.__signature__ = _signature(cls)  # type: ignore[attr-defined]
        own = [k for k in cls.__dict__ if k == "spec" or k.startswith("law")]
        if not inspect.isabstract(cls) and own:
            _audit(cls)

    def __init__(
        self,
        robot: Robot,
        dt: float,
        observer: Observer | None = None,
        surface: Surface | None = None,
        *args: Any,
        oracle: bool = False,
        health: HealthConfig | None = None,
        **kw: Any,
    ) -> None:
        where = f"controller {self.name!r}"
        for name, value in bind_args(self.spec, args, kw, where, robot.dof).items():
            if self.spec[name].per_joint and value is not None:  # (n values, a copy)
                value = np.broadcast_to(np.asarray(value, dtype=float), (robot.dof,)).copy()
            setattr(self, name, value)
        compensation, saturate, effort_limits = self.compensation, self.saturate, self.effort_limits
        self.uses_oracle = bool(oracle)
        self.health_config = health if health is not None else HealthConfig()
        check_config(self.health_config)
        if self.requires_observer and observer is None:
            raise ConfigError(
                f"{type(self).__name__} needs an observer, e.g. HOSMObserver(robot, dt, L=10.0)"
            )
        if self.uses_oracle and observer is not None:
            raise ConfigError(f"{type(self).__name__}: an oracle controller takes no observer")
        if compensation and observer is None:
            raise ConfigError("compensation needs an observer (its d_hat)")
        surface = self.default_surface() if surface is None else surface
        if not isinstance(surface, Surface):
            raise ConfigError(f"surface must be a Surface, got {type(surface).__name__}")
        self.surface = surface
        self.setup(robot)
        self.X = np.zeros((max(1, len(self.law_state)), robot.dof))
        self.XS = surface.initial_state(robot.dof)
        self.PS = self.PL = np.zeros((0, robot.dof))
        self.HB = np.zeros((NHB, robot.dof))
        self._params_bound = False
        self._kn_period1 = None
        super().__init__(robot, dt, observer, bool(saturate), effort_limits)
        self.max_gap = float(self.health_config.max_gap)
        self.gap_policy = self.health_config.gap_policy
        if observer is None and not self.uses_oracle:
            raise ConfigError(
                f"{type(self).__name__} needs a velocity source: an observer, or oracle=True"
            )
        self._bind_params()

    def setup(self, robot: Robot) -> None:  # noqa: B027 (an optional hook)
        """Derive attributes from the parameters (raise ConfigError); nothing by default."""

    def default_surface(self) -> Surface:
        """The surface when none is given: the position error itself (no slope, no drift)."""
        return TrackingError()

    @staticmethod
    @abstractmethod
    def law(
        X: np.ndarray,
        j: int,
        e: float,
        ev: float,
        s: float,
        ds: float,
        drift: float,
        ad: float,
        h: float,
        hold: bool,
        P: np.ndarray,
    ) -> tuple[float, float]:
        """(u, s): the acceleration of joint ``j`` [rad/s^2] and the sliding variable it reports.

        ``u`` is before the d_hat compensation; ``s`` is recorded (usually the surface's ``s``;
        a law with a sliding variable of its own reports that).

        Args:
            X: the law's state (rows :attr:`law_state`), updated in place.
            j: the joint.
            e: position error [rad].
            ev: velocity error [rad/s].
            s: sliding variable [rad].
            ds: ds/dev [s].
            drift: the surface's drift term [rad/s^2].
            ad: desired acceleration [rad/s^2].
            h: time since the last period [s] (0 at the first update).
            hold: the torque of this joint was saturated in the last period (anti-windup).
            P: the constants (m, n), rows :attr:`spec` ``.rows``.
        """

    def law_kernel(self) -> Any:
        """The scalar law the period composes (:meth:`law`, or a variant of it)."""
        return type(self).law

    def row_values(self) -> dict[str, Any]:
        """The value of each constant row of the law; by default the parameters."""
        return {r: getattr(self, r) for r in self.spec.row_names}

    def law_params(self) -> tuple[Any, ...]:
        """The law's constants in its row order (each a number or n values)."""
        vals = self.row_values()
        return tuple(vals[r] for r in self.spec.row_names)

    def to_config(self) -> dict[str, Any]:
        """The law's parameters as a ``[controller]`` table (from :attr:`spec`)."""
        return self.spec.config(self)

    # ------------------------------------------------------------------ binding
    def _bind_params(self) -> None:
        """The constants of the surface, the law and the health checks, packed with the observer's.

        Read at construction and at reset.
        """
        self.PS = self.surface.param_matrix(self.n)
        self.PL = param_matrix(self.law_params(), self.n)
        self.HB = self.health_bounds().matrix()
        obs = self.observer
        PO = obs.P if obs is not None else np.zeros((0, self.n))
        rows = (obs.POSITION, obs.VELOCITY, obs.DISTURBANCE) if obs is not None else (0, 1, 2)
        self._K, self._L = pack(
            self.HB, PO, self.PS, self.PL, rows, int(self.integrator_rows),
            int(self.health_config.fault_periods), self.compensation,
        )  # fmt: skip
        self._params_bound = True
        self._kn_period1 = self._hot_path()

    def _bind_kernels(self) -> None:
        super()._bind_kernels()
        obs, surf = self.observer, self.surface
        step = obs.step_kernel() if obs is not None else no_step
        k = period_kernel(step, surf.kernel_function(), surf.advance_function(), self.law_kernel())
        self._kn_period = k.entry(PERIOD_SIG)
        self._kn_period1 = self._hot_path()  # (None until the parameters are bound)

    def _hot_path(self) -> Callable[[np.ndarray, np.ndarray, np.ndarray, np.ndarray], Any] | None:
        """The common period with a fusable observer, its arguments bound once (a closure).

        None when that does not apply (no observer, a non-fusable one, continuous joints).
        """
        obs = self.observer
        if obs is None or not obs.fusable or not obs.injects_model or not self._params_bound:
            return None
        od, cd = obs.dynamics, self.dynamics
        if not (od.angles_are_configuration and cd.angles_are_configuration):
            return None
        period, sat, aba, rnea = self._kn_period, self._kn_saturate, pin.aba, pin.rnea
        Z, yp, ho, h, X, XS, out, K, L = (
            obs.Z, obs.y_prev, obs.dt, self.dt, self.X, self.XS, self.out, self._K, self._L,
        )  # fmt: skip
        om, odata, cm, cdata = od.model, od.data, cd.model, cd.data
        tau, u, v, yu = out[TAU], out[U], Z[obs.VELOCITY], out[Y_USED]

        def period1(y: np.ndarray, qd: np.ndarray, vd: np.ndarray, ad: np.ndarray) -> Any:
            code = period(
                Z, yp, aba(om, odata, yp, v, tau), ho, True, y, qd, vd, ad, h, X, XS, out, K, L
            )
            if code == OK:
                t = rnea(cm, cdata, yu, v, u)
                if sat(t, out):  # (t saturated in place: a new array, returned as it is)
                    return t
            return tau.copy() if self._conclude(code) else None

        return period1

    def _reset_states(self, y0: np.ndarray) -> None:
        self.X[:] = 0.0
        self.XS[:] = self.surface.initial_state(self.n)
        check_config(self.health_config)
        self.max_gap = float(self.health_config.max_gap)
        self.gap_policy = self.health_config.gap_policy
        self._bind_params()
        self._bind_kernels()  # the surface or the observer may have been replaced

    # ------------------------------------------------------------------ one period
    def _step(
        self, steps: int, y: np.ndarray, qd: np.ndarray, vd: np.ndarray, ad: np.ndarray
    ) -> bool:
        p1 = self._kn_period1
        if steps == 1 and p1 is not None:  # the common period, arguments bound at reset
            return p1(y, qd, vd, ad) is not None
        return self._conclude(self._step_general(steps, y, qd, vd, ad))

    def _conclude(self, code: int) -> bool:
        """After the period kernel: the torque (one RNEA), the fault reaction, or a rejection."""
        if code == REJECTED:
            return False
        if code & EVENT:
            self.monitor.pending = True  # (recorded by the update, which knows the period)
        if code & FAULT and self.health_config.reaction != "stop":
            self._react()
            return True
        out = self.out
        self._finish(self.dynamics.rnea(out[Y_USED].copy(), self._velocity_row(), out[U]))
        return True

    def _velocity_row(self) -> np.ndarray:
        obs = self.observer
        return self.Z_oracle[1] if obs is None else obs.Z[obs.VELOCITY]

    def _step_general(
        self, steps: int, y: np.ndarray, qd: np.ndarray, vd: np.ndarray, ad: np.ndarray
    ) -> int:
        """A first update, a missed sample, an oracle or a non-fusable observer: the kernel code."""
        obs, out, K, L, X, XS = self.observer, self.out, self._K, self._L, self.X, self.XS
        h = steps * self.dt
        if obs is None:
            Z = self.Z_oracle
            self._oracle_velocity()
            code = self._kn_period(Z, Z[0], Z[2], 0.0, False, y, qd, vd, ad, h, X, XS, out, K, L)
            if code != REJECTED:
                Z[0] = y
                out[Q_HAT] = y
            return int(code)
        fused = obs.fusable and steps > 0
        if not all_finite(qd, vd, ad) or not (fused and self.health_config.nonfinite == "ride"
                                               or all_finite(y)):  # fmt: skip
            return REJECTED
        if fused:
            obs.advance_held(out[TAU], steps - 1)
            f0 = obs.model_acceleration(out[TAU])
        else:
            if steps:
                obs.advance(y, out[TAU], steps)
            f0 = obs.y_prev  # (not read)
        return int(
            self._kn_period(
                obs.Z, obs.y_prev, f0, obs.dt, fused, y, qd, vd, ad, h, X, XS, out, K, L
            )
        )

    # ------------------------------------------------------------------ health
    def health_bounds(self) -> HealthBounds:
        """The per-joint bounds and thresholds of the health checks, from the model.

        See :func:`~supertwist.control.health.checks.derive_bounds`.
        """
        prec = self.observer.precision(self.dt) if self.observer is not None else None
        return derive_bounds(self.robot, self.dt, self.effort_limits, prec, self.health_config)

    @property
    def health(self) -> Health:
        """The health report of the last period (innovation, flags, status, reaction)."""
        out, cfg = self.out, self.health_config
        nf, ride = int(cfg.fault_periods), out[RIDE]
        reaction = "none"
        if (ride > 0).any():
            past = (ride >= cfg.periods(cfg.ride_time, self.dt)).any()
            reaction = cfg.reaction if past else "ride"
        thr = np.maximum(self.HB[HB_THR], self.HB[HB_KLEARN] * np.sqrt(out[IVAR]))
        return Health.from_rows(out[INNOV], thr, out[FLAGS], ride, nf, reaction, out[CSTATE])

    @property
    def fault_log(self) -> list[dict[str, Any]]:
        """The sensor faults since the reset (see :mod:`supertwist.control.health.monitor`)."""
        return self.monitor.fault_log

    @property
    def condition_log(self) -> list[dict[str, Any]]:
        """The plant conditions since the reset (see :mod:`supertwist.control.health.monitor`)."""
        return self.monitor.condition_log

    def _react(self) -> None:
        """Riding past ride_time, reaction raise (FaultError), hold (the last torque) or gravity."""
        reaction, out = self.health_config.reaction, self.out
        if reaction == "raise":
            t = self._t_next()
            self.monitor.record(t, out)
            h = self.health
            raise FaultError(
                f"{self.name}: sensor fault at t = {t:.6g} s on joint(s) {h.faulty_joints} "
                f"(riding on the prediction for {self.health_config.ride_time} s): {h.flags}",
                time=t,
                health=h,
                state=self.estimates,
            )
        if reaction == "gravity":
            tau = self.robot.gravity_vector(out[Y_USED].copy())
            self._kn_saturate(np.ascontiguousarray(tau), out)
        # "hold": out[TAU] keeps the last torque

    @property
    def acceleration(self) -> np.ndarray:
        """The acceleration u of the last period [rad/s^2]."""
        return self.out[U].copy()


def all_finite(*arrays: np.ndarray) -> bool:
    """True when every entry of every array is finite."""
    return all(bool(np.isfinite(a).all()) for a in arrays)


def _signature(cls: type[ComputedTorqueController]) -> inspect.Signature:
    """(robot, dt, observer=None, surface=None, <the spec's parameters>, oracle, health)."""
    P = inspect.Parameter
    lead = [P("robot", P.POSITIONAL_OR_KEYWORD), P("dt", P.POSITIONAL_OR_KEYWORD),
            P("observer", P.POSITIONAL_OR_KEYWORD, default=None),
            P("surface", P.POSITIONAL_OR_KEYWORD, default=None)]  # fmt: skip
    own = [
        P(p.name, P.POSITIONAL_OR_KEYWORD, default=P.empty if p.required else p.default)
        for p in cls.spec
    ]
    tail = [P("oracle", P.KEYWORD_ONLY, default=False), P("health", P.KEYWORD_ONLY, default=None)]
    return inspect.Signature(lead + own + tail)


#: sample inputs of the law audit: (e, ev, s, ds, drift, ad, h, hold)
_AUDIT = [
    (e, ev, s, 0.3, 0.2, 0.1, h, hold)
    for e, ev, s in ((0.0, 0.0, 0.0), (0.1, -0.2, 0.05), (-0.3, 1e-3, -0.1))
    for h in (0.0, 1e-3)
    for hold in (False, True)
]


def _audit(cls: type[ComputedTorqueController]) -> None:
    """Each law variant reads declared rows and state only, returns (u, s); all rows are read."""
    names = kernel_names(cls, "law")
    who = f"controller {cls.__name__}"
    X = np.zeros((max(1, len(cls.law_state)), 1))
    m = len(_AUDIT)

    def call(P: Any, i: int) -> None:
        e, ev, s, ds, drift, ad, h, hold = (
            x if isinstance(x, bool) else np.float64(x) for x in _AUDIT[i % m]
        )
        try:
            out = getattr(cls, names[i // m])(X, 0, e, ev, s, ds, drift, ad, h, hold, P)
        except IndexError:
            raise KernelLayoutError(
                f"{who}: {names[i // m]} reads a state row beyond its law_state {cls.law_state}"
            ) from None
        if not (isinstance(out, tuple) and len(out) == 2):
            raise KernelLayoutError(
                f"{who}: {names[i // m]} must return (u, s), the acceleration and the sliding "
                f"variable it reports; got {out!r}"
            )

    audit_rows(who, cls.spec.row_names, call, m * len(names))

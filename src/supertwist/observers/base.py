"""The observer interface: estimates (q, q', d) of n joints from position measurements.

An observer's state is a matrix ``Z`` (rows named by :attr:`Observer.state`, one column per
joint) and the previous measurement ``y_prev``. Its equations are written once, as the scalar
:meth:`Observer.kernel` that advances one joint by one explicit step; :meth:`Observer.advance`
runs it over every joint, and the controllers compile the same kernel into their period.

Time alignment: ``advance(y_k, tau, steps)`` moves the estimates from t_(k-1) to t_k with the
previous measurement and the torque held over that period, so that after it (z0, z1, z2)
estimate the state at t_k, the time of ``y_k``; ``y_k`` enters at the next update. (Using
``y_k`` in the step would give estimates of t_(k+1), one period ahead.)
"""

from __future__ import annotations

import inspect
from abc import ABC, abstractmethod
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from .._jit import Kernel, compose, jitable_static
from .._math import param_matrix
from ..dynamics import Dynamics
from ..errors import ConfigError
from ..params import KernelLayoutError, Spec, audit_rows, bind_args, kernel_names, signature
from ..registry import Registry

if TYPE_CHECKING:
    from ..robot import Robot

__all__ = ["OBSERVERS", "UPDATE_SIG", "Observer", "update_kernel_for"]

#: the registered observers (``[observer] type = ...``)
OBSERVERS: Registry[type[Observer]] = Registry("observer type")

#: argument types of the update kernel (see :func:`_build_update`)
UPDATE_SIG = "(float64[:, ::1], float64[:, ::1], float64, float64[::1], float64[:])"


class Observer(ABC):
    """Estimates (q_hat, v_hat, d_hat) from position measurements, one update per period.

    Subclasses declare :attr:`spec` (their parameters: the constructor takes them after
    ``robot, dt``, as keywords or in order, and sets them as attributes), :attr:`state`, the row
    indices :attr:`POSITION`, :attr:`VELOCITY` and :attr:`DISTURBANCE` of the estimates in it,
    and :meth:`kernel` (static, scalar, numba's nopython subset; the base class makes it
    compilable), which reads its constants by name (``P[R.a1, j]``, ``R = spec.rows``).
    Optionally :meth:`setup` (derived attributes, after the parameters are set),
    :meth:`row_values` (rows derived from the parameters) and variants ``kernel_<name>`` chosen
    by :meth:`step_kernel` (a compile-time choice, e.g. the discretisation). Register them in
    :data:`OBSERVERS` to make them available from TOML and the command line.

    Every kernel's rows are checked when the class is defined: it must read each declared row
    and no other (:func:`~supertwist.params.audit_rows`).

    Args:
        robot: nominal model M0, C0, G0.
        dt: update period [s].
        *args: the parameters of :attr:`spec`, in its order.
        **kw: the same by name.

    Attributes:
        Z: the state, rows :attr:`state` (updated in place).
        y_prev: the previous measurement [rad].
        P: the constants of :meth:`params`, a (m, n) matrix.
        dynamics: the nominal model's Pinocchio calls (its own Data).
    """

    kind: ClassVar[str] = ""
    #: the parameters (and the kernel's constant rows)
    spec: ClassVar[Spec] = Spec()
    #: names of the rows of :attr:`Z`
    state: ClassVar[tuple[str, ...]] = ("z0", "z1", "z2")
    POSITION: ClassVar[int] = 0
    VELOCITY: ClassVar[int] = 1
    DISTURBANCE: ClassVar[int] = 2
    #: the kernel receives the nominal forward dynamics f0 = M0^-1 (tau - C0 v_hat - G0)
    injects_model: ClassVar[bool] = True
    #: the disturbance row is final after the kernel (no model call after the step), so a
    #: controller may run the kernel inside its own period kernel
    fusable: ClassVar[bool] = True

    def __init_subclass__(cls, **kw: Any) -> None:
        super().__init_subclass__(**kw)
        for name in kernel_names(cls, "kernel"):
            jitable_static(cls, name)
        cls.__signature__ = signature(cls.spec, ("robot", "dt"))  # type: ignore[attr-defined]
        own = [k for k in cls.__dict__ if k == "spec" or k.startswith("kernel")]
        if not inspect.isabstract(cls) and own:
            _audit(cls)

    def __init__(self, robot: Robot, dt: float, *args: Any, **kw: Any) -> None:
        if not (np.isfinite(dt) and dt > 0):
            raise ConfigError(f"observer period dt must be > 0 [s], got {dt}")
        where = f"observer {self.kind!r}"
        for name, value in bind_args(self.spec, args, kw, where, robot.dof).items():
            setattr(self, name, value)
        self.setup()
        self.robot = robot
        self.dt = float(dt)
        self.n = robot.dof
        self.dynamics = Dynamics(robot)
        self.Z = np.zeros((len(self.state), self.n))
        self.y_prev = np.zeros(self.n)
        self.P = np.zeros((0, self.n))
        self._f0_zero = np.zeros(self.n)
        self._bind()

    def setup(self) -> None:  # noqa: B027 (an optional hook)
        """Derive attributes from the parameters (raise ConfigError); nothing by default."""

    def _bind(self) -> None:
        """(Re)build the constants and the compiled update (after init, unpickling, new gains)."""
        self.P = param_matrix(self.params(), self.n)
        self._kn_update = self.update_kernel().entry(UPDATE_SIG)

    def step_kernel(self) -> Any:
        """The scalar step the controllers compose (:meth:`kernel`, or a variant of it)."""
        return type(self).kernel

    def update_kernel(self) -> Kernel:
        """The kernel that advances every joint by one step: ``(Z, P, h, y, f0)``."""
        return update_kernel_for(self.step_kernel())

    def row_values(self) -> dict[str, Any]:
        """The value of each constant row (a number or n values); by default the parameters."""
        return {r: getattr(self, r) for r in self.spec.row_names}

    @staticmethod
    @abstractmethod
    def kernel(
        Z: np.ndarray, j: int, y: float, y1: float, f0: float, P: np.ndarray, h: float
    ) -> None:
        """One step of joint ``j`` over ``h`` [s], in Z.

        Args:
            Z: the state (rows :attr:`state`).
            j: the joint.
            y: the measurement at the step's start [rad] (the previous sample; an explicit
                scheme uses it).
            y1: the measurement at the step's end [rad] (the new sample; an implicit scheme
                uses it; equal to ``y`` when catching up over missed samples).
            f0: the nominal forward dynamics of joint j [rad/s^2] (0 unless
                :attr:`injects_model`).
            P: the constants (m, n).
            h: the step [s].
        """

    def params(self) -> tuple[Any, ...]:
        """The constants in the kernel's row order (each a number or n values)."""
        vals = self.row_values()
        return tuple(vals[r] for r in self.spec.row_names)

    # ------------------------------------------------------------------ interface
    def reset(self, y0: np.ndarray, v0: np.ndarray | None = None) -> None:
        """Start from q_hat = y0, v_hat = v0 (default 0), every other row 0."""
        self.Z[:] = 0.0
        self.Z[self.POSITION] = y0
        if v0 is not None:
            self.Z[self.VELOCITY] = v0
        self.y_prev[:] = y0
        self.after_step(np.zeros(self.n))

    def advance(self, y: np.ndarray, tau: np.ndarray, steps: int = 1) -> None:
        """Advance over ``steps`` periods with the previous measurement and the held torque.

        Then store ``y`` as the measurement of the next update.
        """
        self.advance_held(tau, steps)
        self.y_prev[:] = y
        self.after_step(tau)

    def advance_held(self, tau: np.ndarray, steps: int) -> None:
        """``steps`` explicit steps from ``y_prev`` with the torque ``tau`` (y_prev unchanged)."""
        Z, P, h, yp, upd = self.Z, self.P, self.dt, self.y_prev, self._kn_update
        for _ in range(steps):
            upd(Z, P, h, yp, self.model_acceleration(tau))

    def model_acceleration(self, tau: np.ndarray) -> np.ndarray:
        """f0 = M0^-1(y_prev) (tau - C0 v_hat - G0) fed to the kernel (zeros unless injected)."""
        if not self.injects_model:
            return self._f0_zero
        return self.dynamics.aba(self.y_prev, self.Z[self.VELOCITY], tau)

    def precision(self, h: float) -> np.ndarray:
        """The nominal ``|q_hat - q|`` at period ``h`` [s] with exact measurements [rad].

        The innovation threshold of the health checks scales with it. The default is a
        conservative 1e-6 rad; observers with a known accuracy override it.
        """
        return np.full(self.n, 1e-6)

    def after_step(self, tau: np.ndarray) -> None:  # noqa: B027 (an optional hook)
        """Hook after :meth:`advance` (a non-fusable observer refreshes its estimates here)."""

    update = advance  # the name of earlier releases

    @property
    def z0(self) -> np.ndarray:
        """q_hat, a live view of the state [rad]."""
        return self.Z[self.POSITION]

    @property
    def z1(self) -> np.ndarray:
        """v_hat, a live view of the state [rad/s]."""
        return self.Z[self.VELOCITY]

    @property
    def z2(self) -> np.ndarray:
        """The third row of the state (d_hat for the HOSM observer, q'' for Levant's)."""
        return self.Z[2]

    @property
    def estimates(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q_hat, v_hat, d_hat) after the last update (copies)."""
        Z = self.Z
        return Z[self.POSITION].copy(), Z[self.VELOCITY].copy(), Z[self.DISTURBANCE].copy()

    def disturbance(self) -> np.ndarray:
        """Estimate of the lumped disturbance d [rad/s^2] (a copy)."""
        return self.Z[self.DISTURBANCE].copy()

    def to_config(self) -> dict[str, Any]:
        """The TOML table that rebuilds this observer (its parameters, from :attr:`spec`)."""
        return {"type": self.kind, **self.spec.config(self)}

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state.pop("_kn_update", None)
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._kn_update = self.update_kernel().entry(UPDATE_SIG)


def _audit(cls: type[Observer]) -> None:
    """The kernel variants read only declared rows and state, and every row is read by one.

    (A variant may leave a row to another: the filtering differentiator of order 1 does not
    read the second filter gain.)
    """
    ys = [0.0, 1e-3, -2e-4]
    names = kernel_names(cls, "kernel")
    who = f"observer {cls.__name__}"
    Z = np.full((len(cls.state), 1), 1e-3)

    def call(P: Any, i: int) -> None:
        fn, y = getattr(cls, names[i // 3]), np.float64(ys[i % 3])
        try:
            fn(Z, 0, y, y + np.float64(1e-4), np.float64(0.1), P, np.float64(1e-3))
        except IndexError:
            raise KernelLayoutError(
                f"{who}: {names[i // 3]} reads a state row beyond its declared state {cls.state}"
            ) from None

    audit_rows(who, cls.spec.row_names, call, 3 * len(names))


def update_kernel_for(step: Any) -> Kernel:
    """The kernel that advances every joint by one step of ``step``: ``(Z, P, h, y, f0)``."""
    return compose(_build_update, step)


def _build_update(step: Any) -> Any:
    def update(Z: np.ndarray, P: np.ndarray, h: float, y: np.ndarray, f0: np.ndarray) -> None:
        for j in range(y.shape[0]):
            step(Z, j, y[j], y[j], f0[j], P, h)

    return update

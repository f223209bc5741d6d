"""Desired joint trajectories with exact first and second derivatives.

Every trajectory maps a time ``t`` [s] to ``(qd, vd, ad)``: desired positions [rad or m],
velocities [rad/s or m/s] and accelerations [rad/s^2 or m/s^2], each of shape ``(n,)``. The
derivatives are analytic (or the spline's own polynomial derivatives), never finite differences,
because the controller feeds ``ad`` forward and differentiates ``vd`` in its surface.

* :class:`Sinusoid`: ``qd = offset + A sin(w t + phase)`` per joint; the paper's
  ``qd(t) = [sin t, cos t]`` is ``Sinusoid([1, 1], [1, 1], phase=[0, pi/2])``.
* :class:`Quintic`: rest-to-rest minimum-jerk point-to-point motion.
* :class:`~supertwist.sim.spline.Spline`: a cubic spline through waypoints (in its own
  module, :mod:`supertwist.sim.spline`).

:func:`check_limits` verifies a trajectory against a robot's position and velocity limits and
:func:`trajectory_from_config` builds one from a TOML scenario table (the inverse of each class's
``to_config``).
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Mapping, Sequence
from typing import Any, ClassVar

import numpy as np

from ..errors import ConfigError
from ..params import ANY, Param, Spec, num
from ..registry import Registry

__all__ = [
    "TRAJECTORIES",
    "Quintic",
    "Sinusoid",
    "Trajectory",
    "trajectory_from_config",
]

ArrayLike = float | Sequence[float] | np.ndarray

#: the registered trajectory types (``[trajectory] type = ...``)
TRAJECTORIES: Registry[type[Trajectory]] = Registry("trajectory type")


# ---------------------------------------------------------------------------- validation helpers
def _vector(x: Any, name: str, dof: int | None, *, cls: str) -> np.ndarray:
    """A finite float vector of length ``dof`` (scalars broadcast); ConfigError otherwise."""
    try:
        arr = np.array(x, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ConfigError(
            f"{cls}: {name} must be a number or a list of numbers, got {x!r}"
        ) from exc
    if arr.ndim > 1:
        raise ConfigError(
            f"{cls}: {name} must be a scalar or a 1-D list (one value per joint), "
            f"got shape {arr.shape}"
        )
    if arr.ndim == 1 and arr.size == 0:
        raise ConfigError(f"{cls}: {name} is empty; give one value per joint")
    if not np.all(np.isfinite(arr)):
        raise ConfigError(f"{cls}: {name} must be finite, got {arr.tolist()}; replace NaN/inf")
    if dof is not None:
        if arr.ndim == 0:
            arr = np.full(dof, float(arr))
        elif arr.size != dof:
            raise ConfigError(
                f"{cls}: {name} has {arr.size} values but the trajectory has {dof} joints; "
                f"give {dof} values or a single scalar"
            )
    return arr


def _common_dof(cls: str, dof: int | None, **params: Any) -> int:
    """The joint count implied by the vector parameters (and ``dof`` when given)."""
    sizes: dict[str, int] = {}
    for name, value in params.items():
        arr = _vector(value, name, None, cls=cls)
        if arr.ndim == 1:
            sizes[name] = arr.size
    if dof is not None:
        if isinstance(dof, bool) or not isinstance(dof, int | np.integer) or dof < 1:
            raise ConfigError(f"{cls}: dof must be a positive integer, got {dof!r}")
        sizes = {"dof": int(dof), **sizes}
    distinct = set(sizes.values())
    if len(distinct) > 1:
        desc = ", ".join(f"{k} has {v}" for k, v in sizes.items())
        raise ConfigError(
            f"{cls}: parameters disagree on the number of joints ({desc}); "
            "give every per-joint list the same length (or scalars)"
        )
    return distinct.pop() if distinct else 1


def positive_value(x: Any, name: str, cls: str) -> float:
    try:
        val = float(x)
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"{cls}: {name} must be a number [s], got {x!r}") from exc
    if not math.isfinite(val) or val <= 0.0:
        raise ConfigError(f"{cls}: {name} must be a finite number > 0 [s], got {x!r}")
    return val


def _finite(x: Any, name: str, cls: str) -> float:
    try:
        val = float(x)
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"{cls}: {name} must be a number [s], got {x!r}") from exc
    if not math.isfinite(val):
        raise ConfigError(f"{cls}: {name} must be finite [s], got {x!r}")
    return val


def sample_times(ts: Any) -> np.ndarray:
    """``ts`` as a 1-D float array of times [s] (ConfigError otherwise)."""
    arr = np.asarray(ts, dtype=float)
    if arr.ndim != 1:
        raise ConfigError(f"sample: ts must be a 1-D array of times [s], got shape {arr.shape}")
    return arr


# ---------------------------------------------------------------------------- base class
class Trajectory(ABC):
    """A desired joint trajectory ``t -> (qd, vd, ad)`` with exact derivatives.

    Subclasses implement :meth:`sample` (vectorised over time) and :meth:`to_config`;
    ``__call__`` evaluates one instant.
    """

    #: the registered name (set by ``TRAJECTORIES.register``)
    kind: ClassVar[str] = ""
    #: the keys of the TOML table (besides ``type``), with their types
    spec: ClassVar[Spec] = Spec()
    #: the required and the optional keys (from :attr:`spec`; a class that declares only
    #: these gets a spec of untyped keys)
    required_keys: ClassVar[tuple[str, ...]] = ()
    optional_keys: ClassVar[tuple[str, ...]] = ()

    def __init_subclass__(cls, **kw: Any) -> None:
        super().__init_subclass__(**kw)
        if "spec" in cls.__dict__:
            cls.required_keys = tuple(p.name for p in cls.spec if p.required)
            cls.optional_keys = tuple(p.name for p in cls.spec if not p.required)
        elif "required_keys" in cls.__dict__ or "optional_keys" in cls.__dict__:
            cls.spec = Spec(
                *(Param(k, ANY, "(undeclared)") for k in cls.required_keys),
                *(Param(k, ANY, "(undeclared)", "", None) for k in cls.optional_keys),
            )

    @classmethod
    def from_config(cls, kw: dict[str, Any], dof: int) -> Trajectory:
        """Build from the table's keys (validated against :attr:`spec`)."""
        return cls(**kw, dof=dof)  # type: ignore[call-arg]

    @property
    @abstractmethod
    def dof(self) -> int:
        """Number of joints n."""

    @abstractmethod
    def sample(self, ts: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Evaluate at many times.

        Args:
            ts: times [s], shape (N,).

        Returns:
            ``(Q, V, A)``: positions, velocities and accelerations, each of shape (N, n).
        """

    @abstractmethod
    def to_config(self) -> dict[str, Any]:
        """The TOML-ready table that :func:`trajectory_from_config` turns back into ``self``."""

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Evaluate at time ``t`` [s].

        Returns:
            ``(qd, vd, ad)``, each a fresh float array of shape (n,).
        """
        q, v, a = self.sample(np.array([float(t)]))
        return q[0].copy(), v[0].copy(), a[0].copy()

    def __repr__(self) -> str:
        cfg = self.to_config()
        cfg.pop("type")
        args = ", ".join(f"{k}={v!r}" for k, v in cfg.items())
        return f"{type(self).__name__}({args})"


# ---------------------------------------------------------------------------- sinusoid
@TRAJECTORIES.register("sinusoid", "offset + amplitude sin(frequency t + phase) per joint")
class Sinusoid(Trajectory):
    """Per-joint sinusoid ``qd_i(t) = offset_i + A_i sin(w_i t + phase_i)``.

    Scalars broadcast to every joint. The paper's reference ``qd(t) = [sin t, cos t]`` is
    ``Sinusoid(amplitude=[1, 1], frequency=[1, 1], phase=[0, pi/2])``.

    Args:
        amplitude: A [rad or m], scalar or (n,).
        frequency: angular frequency w [rad/s], scalar or (n,).
        phase: phase [rad], scalar or (n,).
        offset: constant offset [rad or m], scalar or (n,).
        dof: number of joints, needed only when every parameter is a scalar (default 1).

    Raises:
        ConfigError: non-finite values or per-joint lists of different lengths.
    """

    spec = Spec(
        Param("amplitude", num(), "amplitude A", "rad", per_joint=True),
        Param("frequency", num(), "angular frequency w", "rad/s", per_joint=True),
        Param("phase", num(), "phase", "rad", 0.0, per_joint=True),
        Param("offset", num(), "constant offset", "rad", 0.0, per_joint=True),
    )

    def __init__(
        self,
        amplitude: ArrayLike,
        frequency: ArrayLike,
        phase: ArrayLike = 0.0,
        offset: ArrayLike = 0.0,
        *,
        dof: int | None = None,
    ) -> None:
        cls = "Sinusoid"
        n = _common_dof(
            cls, dof, amplitude=amplitude, frequency=frequency, phase=phase, offset=offset
        )
        self._n = n
        self.amplitude = _vector(amplitude, "amplitude", n, cls=cls)
        self.frequency = _vector(frequency, "frequency", n, cls=cls)
        self.phase = _vector(phase, "phase", n, cls=cls)
        self.offset = _vector(offset, "offset", n, cls=cls)

    @property
    def dof(self) -> int:
        """Number of joints n."""
        return self._n

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Evaluate at time ``t`` [s] (fast path, no temporary (1, n) arrays).

        Returns:
            ``(qd, vd, ad)``, each a fresh float array of shape (n,).
        """
        w = self.frequency
        arg = w * float(t) + self.phase
        sn = self.amplitude * np.sin(arg)
        cs = self.amplitude * np.cos(arg)
        return self.offset + sn, w * cs, -(w * w) * sn

    def sample(self, ts: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Evaluate at many times; see :meth:`Trajectory.sample`."""
        t = sample_times(ts)[:, None]
        w = self.frequency
        arg = w * t + self.phase
        sn = self.amplitude * np.sin(arg)
        cs = self.amplitude * np.cos(arg)
        return self.offset + sn, w * cs, -(w * w) * sn

    def to_config(self) -> dict[str, Any]:
        """The ``{"type": "sinusoid", ...}`` table of this trajectory."""
        return {
            "type": "sinusoid",
            "amplitude": self.amplitude.tolist(),
            "frequency": self.frequency.tolist(),
            "phase": self.phase.tolist(),
            "offset": self.offset.tolist(),
        }


# ---------------------------------------------------------------------------- quintic
@TRAJECTORIES.register("quintic", "rest-to-rest minimum-jerk point-to-point motion")
class Quintic(Trajectory):
    """Rest-to-rest minimum-jerk motion from ``q_start`` to ``q_goal``.

    With ``tau = (t - t0) / duration`` clipped to [0, 1] and ``dq = q_goal - q_start``::

        qd = q_start + dq (10 tau^3 - 15 tau^4 + 6 tau^5)
        vd = dq / duration (30 tau^2 - 60 tau^3 + 30 tau^4)
        ad = dq / duration^2 (60 tau - 180 tau^2 + 120 tau^3)

    so velocity and acceleration are zero at both ends and the endpoints are held before ``t0``
    and after ``t0 + duration`` (position, velocity and acceleration continuous everywhere).

    Args:
        q_start: start posture [rad or m], scalar or (n,).
        q_goal: goal posture [rad or m], scalar or (n,).
        duration: motion time [s], > 0.
        t0: start time [s].
        dof: number of joints, needed only when both postures are scalars (default 1).

    Raises:
        ConfigError: non-finite values, mismatched lengths or ``duration <= 0``.
    """

    spec = Spec(
        Param("q_start", num(), "start posture", "rad", per_joint=True),
        Param("q_goal", num(), "goal posture", "rad", per_joint=True),
        Param("duration", num(0, open_lo=True), "motion time", "s"),
        Param("t0", num(), "start time", "s", 0.0),
    )

    def __init__(
        self,
        q_start: ArrayLike,
        q_goal: ArrayLike,
        duration: float,
        t0: float = 0.0,
        *,
        dof: int | None = None,
    ) -> None:
        cls = "Quintic"
        n = _common_dof(cls, dof, q_start=q_start, q_goal=q_goal)
        self._n = n
        self.q_start = _vector(q_start, "q_start", n, cls=cls)
        self.q_goal = _vector(q_goal, "q_goal", n, cls=cls)
        self.duration = positive_value(duration, "duration", cls)
        self.t0 = _finite(t0, "t0", cls)

    @property
    def dof(self) -> int:
        """Number of joints n."""
        return self._n

    def sample(self, ts: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Evaluate at many times; see :meth:`Trajectory.sample`."""
        t = sample_times(ts)
        T = self.duration
        s = np.clip((t - self.t0) / T, 0.0, 1.0)[:, None]
        dq = self.q_goal - self.q_start
        s2 = s * s
        pos = s2 * s * (10.0 + s * (-15.0 + 6.0 * s))
        vel = s2 * (30.0 + s * (-60.0 + 30.0 * s)) / T
        acc = s * (60.0 + s * (-180.0 + 120.0 * s)) / (T * T)
        return self.q_start + dq * pos, dq * vel, dq * acc

    def to_config(self) -> dict[str, Any]:
        """The ``{"type": "quintic", ...}`` table of this trajectory."""
        return {
            "type": "quintic",
            "q_start": self.q_start.tolist(),
            "q_goal": self.q_goal.tolist(),
            "duration": self.duration,
            "t0": self.t0,
        }


# ---------------------------------------------------------------------------- config
def trajectory_from_config(cfg: Mapping[str, Any], dof: int) -> Trajectory:
    """Build a trajectory from a scenario table (the inverse of ``Trajectory.to_config``).

    Examples of tables::

        {"type": "sinusoid", "amplitude": [1, 1], "frequency": [1, 1],
         "phase": [0, 1.5708], "offset": [0, 0]}
        {"type": "quintic", "q_start": [0, 0], "q_goal": [1, -1], "duration": 2.0, "t0": 0}
        {"type": "spline", "times": [0, 1, 2], "waypoints": [[0, 0], [1, 0.5], [0, 0]],
         "bc_type": "clamped"}

    Scalars broadcast to ``dof`` joints for the sinusoid and quintic.

    Args:
        cfg: the table; ``type`` is one of ``sinusoid``, ``quintic``, ``spline``.
        dof: the robot's number of joints n.

    Returns:
        The trajectory, with ``dof`` joints.

    Raises:
        ConfigError: unknown type, unknown or missing keys (the message lists the valid ones),
            invalid values, or a joint count different from ``dof``.
    """
    if not isinstance(cfg, Mapping):
        raise ConfigError(f"trajectory config must be a table (dict), got {type(cfg).__name__}")
    kind = cfg.get("type")
    if kind not in TRAJECTORIES:
        raise ConfigError(
            f"unknown trajectory type {kind!r}; valid types: {', '.join(TRAJECTORIES.names())}"
        )
    cls = TRAJECTORIES.get(str(kind))
    required, optional = cls.required_keys, cls.optional_keys
    cls.spec.check_table({k: v for k, v in cfg.items() if k != "type"}, "trajectory", n=dof)
    missing = [k for k in required if k not in cfg]
    if missing:
        raise ConfigError(
            f"{kind} trajectory lacks the key(s) {', '.join(missing)}; "
            f"required: {', '.join(required)}; optional: {', '.join(optional)}"
        )
    traj = cls.from_config({k: cfg[k] for k in (*required, *optional) if k in cfg}, dof)
    if traj.dof != dof:
        raise ConfigError(
            f"{kind} trajectory has {traj.dof} joints but the robot has {dof}; "
            f"give {dof} values per waypoint/parameter"
        )
    return traj

"""Gains derived from the model: the STC bound C, the observer bound L and the surface's beta.

The NTSTC needs a bound ``C >= |delta'|`` (super-twisting gains ``k1 = 1.5 sqrt(C)``,
``k2 = 1.1 C``) and the HOSM observer a bound ``L >= |d'|`` (gains ``a_i = l_i L^(i/3)``), where
``d`` is the lumped disturbance at acceleration level (docs/math.md):

.. code-block:: text

    d = q'' - M0^-1(q) (tau - C0(q, q') q' - G0(q))

Along the desired trajectory, with the plant tracking it exactly (``q = qd``, ``q' = qd'``,
``q'' = qd''``), the plant's torque is ``tau = ID(qd, vd, ad) - tau_d`` (``ID`` the true plant's
inverse dynamics), so

.. code-block:: text

    d(t) = M0^-1(qd) [ID0(qd, vd, ad) - ID(qd, vd, ad) + tau_d(t)]

Inverse dynamics is affine in each uncertain parameter of the box
(:class:`Uncertainty`): each link's mass factor (center of mass and rotational inertia about it
held, which is how :func:`supertwist.uncertainty.perturb` scales masses), each link's
rotational inertia factor, a point payload's mass, each joint's rotor inertia (armature:
``ID += a_j qdd_j``), and the friction torques ``-b_k v_k - c_k tanh(v_k / v_smooth)`` are
affine in ``b_k`` and ``c_k``. With each parameter ``x_c`` in a range ``[lo_c, hi_c]`` about the
nominal model and its column ``D_c = d d / d x_c`` (:mod:`.box`), every plant in the box has
``d = sum_c x_c D_c + M0^-1 tau_d``, so the worst case over the box is exact, per joint j and
time t, and attained at a corner (:func:`.box.envelope`):

.. code-block:: text

    |d_j(t)|  <= max(sum_c max(lo_c D_cj, hi_c D_cj), -sum_c min(lo_c D_cj, hi_c D_cj))
                 + sum_k |M0^-1|_jk tau_max_k
    |d_j'(t)| <= the same with each column replaced by its time derivative, and the last term by
                 sum_k |d/dt M0^-1|_jk tau_max_k + |M0^-1|_jk taudot_max_k

(time derivatives by central differences along the trajectory, which is smooth; with
symmetric ranges ``lo_c = -hi_c`` the first term is ``sum_c hi_c |D_cj|``). The friction
columns enter ``|d'|`` only with ``friction_rate`` (their derivative, ``c / v_smooth |a|`` at a
speed reversal, is a short spike that a fixed gain covering it pays for over the whole run).

The control acts through the true plant: ``tau = M0 u + ...`` gives ``q'' = M^-1 M0 u + ...``,
so the super-twisting term and the observer's compensation reach the arm scaled by the
eigenvalues of ``M^-1 M0``. Each model column's inertia change ``dM_c`` is positive
semi-definite, so the heaviest plant of the box (every model parameter at ``hi_c``) has the
smallest of them, exactly:

.. code-block:: text

    b_min = 1 / (1 + max_t lambda_max(M0^-1 sum_c hi_c dM_c))

and, as Levant's gain conditions under a control-gain uncertainty ``[b_min, b_max]`` ask, the
bounds are divided by it. When the controller blends its reference from the measured start
over ``blend_time`` (:mod:`supertwist.control.reference`), the bounds are also taken along the
blended reference from each corner of the declared start offset (:mod:`.bounds`): the
reaching phase. The margin covers what the bounds leave out: the centre-of-mass shifts of a
``relative`` perturbation and the discretisation:

.. code-block:: text

    C_j = max(margin * max_t |d_j'(t)| / b_min, min_bound)     (per joint)
    L   = max(margin * max_j max_t |d_j'(t)| / b_min, min_bound) (one for all joints)

The surface constant ``beta`` comes from the trajectory's speed scale: on the surface ``s = 0``
the error obeys ``e' = -(beta |e|)^(q/p) sign(e)`` and reaches 0 from ``e_ref`` in
``t_s = e_ref^(1 - q/p) / ((1 - q/p) beta^(q/p))``. We ask ``t_s = 1 / omega`` with ``omega``
the trajectory's fastest angular frequency ``max_j max|qd_j''| / max|qd_j'|`` (from the limits
of a source that declares them, such as online setpoints, else from the samples) and ``e_ref``
the largest initial offset (at least 0.01 rad), i.e.

.. code-block:: text

    beta = (omega e_ref^(1 - q/p) / (1 - q/p))^(p/q)
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ...errors import ConfigError
from .bounds import blend_phases, phase_bounds, worst_over_phases
from .bounds import offset_corners as bounds_offset_corners
from .box import Column, box_columns, corner, friction_columns, sample_columns

if TYPE_CHECKING:
    from ...robot import Robot

__all__ = [
    "MARGIN",
    "SAMPLING_TOLERANCE",
    "DerivedGains",
    "SampleFn",
    "Uncertainty",
    "box_torque",
    "derive_gains",
    "largest_period",
    "sampling_error",
    "surface_beta",
    "torque_over_box",
]

#: the default of ``[gains] margin``: the factor on the derived bounds
MARGIN = 1.5

#: the default of ``[gains] sampling_tolerance``: the largest sampling error estimate
#: (:func:`sampling_error`) that ``"auto"`` gains accept [rad]
SAMPLING_TOLERANCE = 1e-2

#: a trajectory's ``sample(ts) -> (Q, V, A)``
SampleFn = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]


@dataclass(frozen=True)
class Uncertainty:
    """What the designer knows about the true plant and the disturbance: the box.

    The ranges are about the nominal model (the robot the controller uses); a range given
    overrides the symmetric magnitude of the same quantity.

    Attributes:
        mass_uncertainty: each link's mass lies in ``[1 - eps, 1 + eps]`` times nominal (>= 0).
        inertia_uncertainty: each link's rotational inertia about its center of mass lies in
            ``[1 - eps, 1 + eps]`` times nominal (>= 0).
        payload: a point mass in ``[0, payload]`` [kg] at the tool frame may be attached.
        torque_bound: ``|tau_d_j| <= torque_bound_j`` [N m], shape (n,).
        torque_rate_bound: ``|tau_d_j'| <= torque_rate_bound_j`` [N m/s], shape (n,).
        mass_range: each link's mass factor in ``[lo, hi]`` (``0 < lo <= hi``).
        inertia_range: each link's rotational-inertia factor in ``[lo, hi]``.
        payload_range: the payload's mass in ``[lo, hi]`` [kg].
        armature: each joint's rotor inertia in ``[lo, hi]`` [kg m^2], shape (n, 2) (None:
            the nominal model's, exactly).
        viscous: each joint's viscous friction in ``[0, viscous_k]`` [N m s/rad], shape (n,).
        coulomb: each joint's Coulomb friction in ``[0, coulomb_k]`` [N m], shape (n,).
        v_smooth: the Coulomb friction's ``tanh(v / v_smooth)`` speed scale [rad/s], > 0.
        q0_offset: the largest start offset ``|q0 - qd(0)|`` per joint [rad], shape (n,)
            (the reaching phase, with a reference blend).
    """

    mass_uncertainty: float = 0.0
    inertia_uncertainty: float = 0.0
    payload: float = 0.0
    torque_bound: np.ndarray | None = None
    torque_rate_bound: np.ndarray | None = None
    mass_range: tuple[float, float] | None = None
    inertia_range: tuple[float, float] | None = None
    payload_range: tuple[float, float] | None = None
    armature: np.ndarray | None = None
    viscous: np.ndarray | None = None
    coulomb: np.ndarray | None = None
    v_smooth: float = 1e-2
    q0_offset: np.ndarray | None = None

    def __post_init__(self) -> None:
        for name in ("mass_uncertainty", "inertia_uncertainty", "payload"):
            val = getattr(self, name)
            if not (np.isfinite(val) and val >= 0):
                raise ConfigError(f"uncertainty: {name} must be finite and >= 0, got {val}")
        for name, one in (("mass_range", True), ("inertia_range", True), ("payload_range", False)):
            r = getattr(self, name)
            if r is None:
                continue
            lo, hi = (float(x) for x in r)
            ok = np.isfinite([lo, hi]).all() and lo <= hi and (lo > 0 if one
                                                                  else lo >= 0)  # fmt: skip
            if not ok:
                need = "0 < lo <= hi" if one else "0 <= lo <= hi"
                raise ConfigError(f"uncertainty: {name} must be [lo, hi] with {need}, got {r}")
        if not (np.isfinite(self.v_smooth) and self.v_smooth > 0):
            raise ConfigError(f"uncertainty: v_smooth must be > 0 [rad/s], got {self.v_smooth}")

    def ranges(self) -> tuple[tuple[float, float], tuple[float, float], tuple[float, float]]:
        """``(mass, inertia, payload)`` ranges, from the range or the symmetric magnitude."""
        m = self.mass_range or (1.0 - self.mass_uncertainty, 1.0 + self.mass_uncertainty)
        i = self.inertia_range or (1.0 - self.inertia_uncertainty, 1.0 + self.inertia_uncertainty)
        p = self.payload_range or (0.0, self.payload)
        return (float(m[0]), float(m[1])), (float(i[0]), float(i[1])), (float(p[0]), float(p[1]))

    def columns(self, robot: Robot) -> list[Column]:
        """The box's columns (:mod:`.box`): model columns, then friction columns."""
        n = robot.dof
        m, i, p = self.ranges()
        arm = None if self.armature is None else np.asarray(self.armature, dtype=float)
        cols = box_columns(robot, m, i, p, arm)
        zero = np.zeros(n)
        vis = zero if self.viscous is None else np.broadcast_to(self.viscous, (n,))
        cou = zero if self.coulomb is None else np.broadcast_to(self.coulomb, (n,))
        return cols + friction_columns(np.asarray(vis, float), np.asarray(cou, float))

    def disturbance(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """``(torque_bound, torque_rate_bound)`` as arrays (n,) (zeros when absent)."""
        tb, rb = self.torque_bound, self.torque_rate_bound
        return (
            np.zeros(n) if tb is None else np.broadcast_to(np.asarray(tb, float), (n,)),
            np.zeros(n) if rb is None else np.broadcast_to(np.asarray(rb, float), (n,)),
        )


@dataclass
class DerivedGains:
    """The result of :func:`derive_gains`.

    Attributes:
        C: STC bound per joint [rad/s^3] (gains ``k1 = 1.5 sqrt(C)``, ``k2 = 1.1 C``).
        L: observer bound [rad/s^3] (one for all joints: the observer's gains are scalars).
        beta: surface constant [rad^(p/q - 1) s^(-p/q)] (None when not asked for).
        d_max: bound on ``|d|`` over the box along the references, per joint [rad/s^2].
        d_dot_max: bound on ``|d'|`` over the box along the references, per joint [rad/s^3].
        minv_norm_max: max over the samples of the spectral norm ||M0^-1|| [1/(kg m^2)].
        input_gain_min: b_min, the smallest eigenvalue of M^-1 M0 over the samples and the
            uncertainty box: the plant's response to a commanded acceleration is scaled by
            M^-1 M0, so the STC and the observer see their gains shrink by up to this factor.
        margin: the factor on the bounds.
        samples: number of trajectory samples.
        corners: where each joint's bound binds: for ``"d"`` and ``"d_dot"`` one record per
            joint (phase, time [s], start offset of a blend, the box's corner).
    """

    C: np.ndarray
    L: float
    d_max: np.ndarray
    d_dot_max: np.ndarray
    minv_norm_max: float
    input_gain_min: float
    margin: float
    samples: int
    beta: float | None = None
    extra: dict[str, Any] = field(default_factory=dict)
    corners: dict[str, Any] = field(default_factory=dict)

    @property
    def safety(self) -> float:
        """The margin under its former name."""
        return self.margin

    def to_config(self) -> dict[str, Any]:
        """The ``[gains.derived]`` table written to a resolved scenario (informational)."""
        out: dict[str, Any] = {
            "C": [float(x) for x in self.C],
            "L": float(self.L),
            "d_max": [float(x) for x in self.d_max],
            "d_dot_max": [float(x) for x in self.d_dot_max],
            "minv_norm_max": float(self.minv_norm_max),
            "input_gain_min": float(self.input_gain_min),
        }
        if self.beta is not None:
            out["beta"] = float(self.beta)
        out.update(self.extra)
        return out


def derive_gains(
    robot: Robot,
    trajectory: SampleFn | Any,
    duration: float,
    uncertainty: Uncertainty,
    *,
    margin: float | None = None,
    samples: int = 1000,
    min_bound: float = 1.0,
    friction_rate: bool = False,
    blend_time: float = 0.0,
    offset_corners: str = "patterns",
    safety: float | None = None,
) -> DerivedGains:
    """Bounds of the lumped disturbance over the box, and the gains C and L from them.

    See the module docstring for the derivation.

    Args:
        robot: the nominal model M0, C0, G0 (what the controller and the observer use),
            with its nominal rotor inertia.
        trajectory: a :class:`~supertwist.sim.trajectories.Trajectory` (anything with
            ``sample(ts) -> (Q, V, A)``) or such a function.
        duration: time span to sample [s], > 0.
        uncertainty: the box: parameter ranges and disturbance bounds.
        margin: factor on the bounds (>= 1; default :data:`MARGIN`).
        samples: number of sample times on ``[0, duration]`` (>= 10).
        min_bound: floor of C and L [rad/s^3], > 0 (a perfectly known plant still needs gains).
        friction_rate: count the friction's derivative in ``|d'|`` (it is always in ``|d|``).
        blend_time: the controller's reference blend from the measured start [s]; > 0 adds
            the blends from the corners of ``uncertainty.q0_offset`` (a function, not a
            trajectory, has no blend).
        offset_corners: ``"patterns"`` or ``"all"`` (:func:`.bounds.offset_corners`).
        safety: the former name of ``margin`` (used when ``margin`` is not given).

    Returns:
        The :class:`DerivedGains`.

    Raises:
        ConfigError: invalid arguments.
    """
    chosen = margin if margin is not None else safety
    margin = float(MARGIN if chosen is None else chosen)
    _check_arguments(duration, margin, samples, min_bound)
    sample: SampleFn = trajectory.sample if hasattr(trajectory, "sample") else trajectory
    n = robot.dof
    tau_max, rate_max = uncertainty.disturbance(n)
    cols = uncertainty.columns(robot)
    kw: dict[str, Any] = {"v_smooth": uncertainty.v_smooth, "tau_max": tau_max,
                          "rate_max": rate_max, "friction_rate": bool(friction_rate)}  # fmt: skip
    phases = [phase_bounds(robot, cols, sample, np.linspace(0.0, float(duration), samples),
                           **kw)]  # fmt: skip
    T = float(blend_time)
    span = min(T, float(duration))  # (a blend longer than the run: its part in the run)
    off = uncertainty.q0_offset
    if T > 0 and off is not None and np.any(np.asarray(off) > 0) and hasattr(trajectory, "sample"):
        offsets = bounds_offset_corners(np.broadcast_to(off, (n,)), offset_corners)
        phases += blend_phases(robot, cols, trajectory, offsets, T,
                               int(np.ceil(samples * span / float(duration))), span=span,
                               **kw)  # fmt: skip
    worst = worst_over_phases(phases, cols, robot.armature)
    d_max, d_dot_max = worst["d_max"], worst["d_dot_max"]
    b_min = 1.0 / (1.0 + max(float(ph.growth.max()) for ph in phases))
    C = np.maximum(margin * d_dot_max / b_min, min_bound)
    L = float(max(margin * float(d_dot_max.max()) / b_min, min_bound))
    minv = phases[0].minv
    minv_norm = float(max(np.linalg.norm(minv[k], 2) for k in range(0, samples, 10)))
    return DerivedGains(
        C=C,
        L=L,
        d_max=d_max,
        d_dot_max=d_dot_max,
        minv_norm_max=minv_norm,
        input_gain_min=b_min,
        margin=margin,
        samples=samples,
        corners=worst["corners"],
    )


def _check_arguments(duration: float, margin: float, samples: int, min_bound: float) -> None:
    """ConfigError for an invalid argument of :func:`derive_gains`."""
    if not (np.isfinite(duration) and duration > 0):
        raise ConfigError(f"gains: duration must be > 0 [s], got {duration}")
    if not (np.isfinite(margin) and margin >= 1):
        raise ConfigError(f"gains: margin must be >= 1, got {margin}")
    if isinstance(samples, bool) or not isinstance(samples, int) or samples < 10:
        raise ConfigError(f"gains: samples must be an integer >= 10, got {samples!r}")
    if not (np.isfinite(min_bound) and min_bound > 0):
        raise ConfigError(f"gains: min_bound must be > 0 [rad/s^3], got {min_bound}")


def surface_beta(
    trajectory: SampleFn | Any,
    duration: float,
    p: int,
    q: int,
    e_ref: float,
    samples: int = 1000,
) -> float:
    """The surface constant beta from the trajectory's speed scale (module docstring).

    Args:
        trajectory: a trajectory (``sample(ts)``) or such a function.
        duration: time span to sample [s].
        p: surface exponent numerator (odd).
        q: surface exponent denominator (odd), 1 < p/q < 2.
        e_ref: the initial position offset to remove [rad], floored at 0.01 rad.
        samples: number of sample times.

    Returns:
        beta [rad^(p/q - 1) s^(-p/q)] such that the sliding phase from ``e_ref`` lasts
        ``1 / omega`` seconds (``omega = 1 rad/s`` for a trajectory at rest). ``omega`` is the
        largest ``max |qd''| / max |qd'|`` over the moving joints, from the samples, or from
        the limits of a source that declares them (``trajectory.bounds``, e.g. online
        setpoints: the samples of rest-to-rest motion of a nearly still joint would make it
        large, and beta with it).
    """
    limits = getattr(trajectory, "bounds", None)  # (a source with limits: SetpointBounds)
    if limits is not None and hasattr(limits, "acceleration"):
        vmax, amax = np.asarray(limits.velocity, float), np.asarray(limits.acceleration, float)
    else:
        sample: SampleFn = trajectory.sample if hasattr(trajectory, "sample") else trajectory
        _, V, A = sample(np.linspace(0.0, float(duration), samples))
        vmax, amax = np.abs(V).max(axis=0), np.abs(A).max(axis=0)
    moving = vmax > 1e-9
    omega = float((amax[moving] / vmax[moving]).max()) if moving.any() else 1.0
    omega = max(omega, 1e-3)
    r = q / p
    e = max(float(e_ref), 0.01)
    return float((omega * e ** (1.0 - r) / (1.0 - r)) ** (1.0 / r))


def sampling_error(C: Any, L: Any, h: float) -> np.ndarray:
    """The order of the error that sampling at period ``h`` adds, per joint [rad].

    ``1.1 max(C_j, L_j) h^2``: in one period the super-twisting integrator moves by
    ``k2 h = 1.1 C h`` and the observer's disturbance estimate by ``a3 h = 1.1 L h`` (standard
    gains); over the next period either moves the sliding variable, or the observer's
    velocity, by that times ``h``. This is the ``O(h^2)`` accuracy of a sampled second-order
    sliding mode (Levant 2003) with its constant set to 1: measured worst-joint rms errors are
    0.03 to 0.9 times it (docs/robot_stack.md).

    Args:
        C: the super-twisting bound per joint [rad/s^3] (``k2 / 1.1``).
        L: the observer bound, one or per joint [rad/s^3].
        h: the control period [s].
    """
    C = np.asarray(C, dtype=float)
    return 1.1 * np.maximum(C, np.broadcast_to(np.asarray(L, dtype=float), C.shape)) * h * h


def largest_period(C: Any, L: Any, tolerance: float) -> float:
    """The longest control period whose :func:`sampling_error` stays within ``tolerance`` [s]."""
    worst = float(np.max(sampling_error(C, L, 1.0)))
    return float(np.sqrt(tolerance / worst)) if worst > 0 else float("inf")


def box_torque(
    robot: Robot, uncertainty: Uncertainty, Q: np.ndarray, V: np.ndarray, A: np.ndarray
) -> np.ndarray:
    """The largest ``|tau|`` the trajectory needs over the uncertainty box, per sample [N m].

    :func:`torque_over_box`'s bound alone.
    """
    return torque_over_box(robot, uncertainty, Q, V, A)[0]


def torque_over_box(
    robot: Robot, uncertainty: Uncertainty, Q: np.ndarray, V: np.ndarray, A: np.ndarray
) -> tuple[np.ndarray, list[dict[str, Any]]]:
    """The largest ``|tau|`` along ``(Q, V, A)`` over the box, and the corner per joint.

    The torque the plant needs is ``ID0 + sum_c x_c T_c - tau_d``, affine in the box's
    parameters (``T_c = ID_c - ID0`` for a model column, ``v_k e_k`` and
    ``tanh(v_k / v_smooth) e_k`` for the friction), so its worst case is exact:
    ``max(ID0 + sum_c max(lo T, hi T), -ID0 - sum_c min(lo T, hi T)) + torque_bound``.

    Returns:
        ``(worst, corners)``: (N, n) [N m], and per joint the sample's time index and the
        box's corner where the largest value over the samples is reached.
    """
    n = robot.dof
    cols = uncertainty.columns(robot)
    Q, V, A = (np.ascontiguousarray(x, dtype=float) for x in (Q, V, A))
    T, _, _, tau0 = sample_columns(robot, cols, Q, V, A, uncertainty.v_smooth, torque=True)
    tau_max, _ = uncertainty.disturbance(n)
    if cols:
        lo = np.array([c.lo for c in cols])[None, :, None]
        hi = np.array([c.hi for c in cols])[None, :, None]
        up = tau0 + np.maximum(lo * T, hi * T).sum(axis=1)
        down = -tau0 - np.minimum(lo * T, hi * T).sum(axis=1)
    else:
        up, down = tau0, -tau0
    worst = np.maximum(up, down) + tau_max
    corners = []
    for j in range(n):
        k = int(np.argmax(worst[:, j]))
        box = corner(T[k, :, j], cols, bool(up[k, j] >= down[k, j]), n, robot.armature)
        corners.append({"sample": k, "box": box})
    return worst, corners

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

Inverse dynamics is affine in each link's mass (center of mass and rotational inertia about it
held, which is how :func:`supertwist.uncertainty.perturb` scales masses), in each link's
rotational inertia factor and in a point payload's mass. With the per-link regressor columns
``Y_i = ID(mass of link i doubled) - ID0`` (and ``R_i`` for the rotational inertia, ``P`` for a
1 kg payload at the tool), the true plant inside the uncertainty set is

.. code-block:: text

    ID = ID0 + sum_i (s_i - 1) Y_i + sum_i (r_i - 1) R_i + m_p P,
    |s_i - 1| <= mass_uncertainty,  |r_i - 1| <= inertia_uncertainty,  0 <= m_p <= payload

so the worst case over that box is a sum of absolute values, per joint j and time t:

.. code-block:: text

    |d_j(t)|  <= sum_i eps_m |(M0^-1 Y_i)_j| + sum_i eps_I |(M0^-1 R_i)_j| + m_p |(M0^-1 P)_j|
                 + sum_k |M0^-1|_jk tau_max_k
    |d_j'(t)| <= the same with each column replaced by its time derivative, and the last term by
                 sum_k |d/dt M0^-1|_jk tau_max_k + |M0^-1|_jk taudot_max_k

(time derivatives by central differences along the trajectory, which is smooth).

The control acts through the true plant: ``tau = M0 u + ...`` gives ``q'' = M^-1 M0 u + ...``,
so the super-twisting term and the observer's compensation reach the arm scaled by the
eigenvalues of ``M^-1 M0``. Each column's inertia change ``dM_c`` is positive semi-definite, so
the heaviest plant of the box (every magnitude at its maximum) has the smallest of them, exactly:

.. code-block:: text

    b_min = 1 / (1 + max_t lambda_max(M0^-1 sum_c mag_c dM_c))

and, as Levant's gain conditions under a control-gain uncertainty ``[b_min, b_max]`` ask, the
bounds are divided by it. The bounds are exact for the box on the trajectory; the transient
before the arm reaches it, the centre-of-mass shifts of a ``relative`` perturbation and the
discretisation are what the safety factor covers:

.. code-block:: text

    C_j = max(safety * max_t |d_j'(t)| / b_min, min_bound)     (per joint)
    L   = max(safety * max_j max_t |d_j'(t)| / b_min, min_bound) (one for all joints)

The surface constant ``beta`` comes from the trajectory's speed scale: on the surface ``s = 0``
the error obeys ``e' = -(beta |e|)^(q/p) sign(e)`` and reaches 0 from ``e_ref`` in
``t_s = e_ref^(1 - q/p) / ((1 - q/p) beta^(q/p))``. We ask ``t_s = 1 / omega`` with ``omega``
the trajectory's fastest angular frequency ``max_j max|qd_j''| / max|qd_j'|`` and ``e_ref`` the
largest initial offset (at least 0.01 rad), i.e.

.. code-block:: text

    beta = (omega e_ref^(1 - q/p) / (1 - q/p))^(p/q)
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from ...errors import ConfigError

if TYPE_CHECKING:
    from ...robot import Robot

__all__ = [
    "SAMPLING_TOLERANCE",
    "DerivedGains",
    "SampleFn",
    "Uncertainty",
    "box_torque",
    "derive_gains",
    "largest_period",
    "sampling_error",
    "surface_beta",
]

#: the default of ``[gains] sampling_tolerance``: the largest sampling error estimate
#: (:func:`sampling_error`) that ``"auto"`` gains accept [rad]
SAMPLING_TOLERANCE = 1e-2

#: a trajectory's ``sample(ts) -> (Q, V, A)``
SampleFn = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]


@dataclass(frozen=True)
class Uncertainty:
    """What the designer knows about the true plant and the disturbance.

    Attributes:
        mass_uncertainty: each link's mass lies in ``[1 - eps, 1 + eps]`` times nominal (>= 0).
        inertia_uncertainty: each link's rotational inertia about its center of mass lies in
            ``[1 - eps, 1 + eps]`` times nominal (>= 0).
        payload: a point mass in ``[0, payload]`` [kg] at the tool frame may be attached.
        torque_bound: ``|tau_d_j| <= torque_bound_j`` [N m], shape (n,).
        torque_rate_bound: ``|tau_d_j'| <= torque_rate_bound_j`` [N m/s], shape (n,).
    """

    mass_uncertainty: float = 0.0
    inertia_uncertainty: float = 0.0
    payload: float = 0.0
    torque_bound: np.ndarray | None = None
    torque_rate_bound: np.ndarray | None = None

    def __post_init__(self) -> None:
        for name in ("mass_uncertainty", "inertia_uncertainty", "payload"):
            val = getattr(self, name)
            if not (np.isfinite(val) and val >= 0):
                raise ConfigError(f"gains: {name} must be finite and >= 0, got {val}")


@dataclass
class DerivedGains:
    """The result of :func:`derive_gains`.

    Attributes:
        C: STC bound per joint [rad/s^3] (gains ``k1 = 1.5 sqrt(C)``, ``k2 = 1.1 C``).
        L: observer bound [rad/s^3] (one for all joints: the observer's gains are scalars).
        beta: surface constant [rad^(p/q - 1) s^(-p/q)] (None when not asked for).
        d_max: bound on |d| along the trajectory, per joint [rad/s^2].
        d_dot_max: bound on |d'| along the trajectory, per joint [rad/s^3].
        minv_norm_max: max over the samples of the spectral norm ||M0^-1|| [1/(kg m^2)].
        input_gain_min: b_min, the smallest eigenvalue of M^-1 M0 over the samples and the
            uncertainty box: the plant's response to a commanded acceleration is scaled by
            M^-1 M0, so the STC and the observer see their gains shrink by up to this factor.
        safety: the safety factor used.
        samples: number of trajectory samples.
    """

    C: np.ndarray
    L: float
    d_max: np.ndarray
    d_dot_max: np.ndarray
    minv_norm_max: float
    input_gain_min: float
    safety: float
    samples: int
    beta: float | None = None
    extra: dict[str, Any] = field(default_factory=dict)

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


def _model_with(model: pin.Model, joint: int, mass: float = 1.0, inertia: float = 1.0) -> pin.Model:
    m = pin.Model(model)
    Y = m.inertias[joint]
    m.inertias[joint] = pin.Inertia(Y.mass * mass, Y.lever.copy(), Y.inertia * inertia)
    return m


def _with_payload(robot: Robot, mass: float) -> pin.Model:
    m = pin.Model(robot.model)
    frame = m.frames[m.getFrameId(robot.tool_frame)]
    m.inertias[frame.parentJoint] += pin.Inertia(
        mass, frame.placement.translation.copy(), np.zeros((3, 3))
    )
    return m


def derive_gains(
    robot: Robot,
    trajectory: SampleFn | Any,
    duration: float,
    uncertainty: Uncertainty,
    *,
    safety: float = 1.5,
    samples: int = 1000,
    min_bound: float = 1.0,
) -> DerivedGains:
    """Bounds of the lumped disturbance along a trajectory, and the gains C and L from them.

    See the module docstring for the derivation.

    Args:
        robot: the nominal model M0, C0, G0 (what the controller and the observer use).
        trajectory: a :class:`~supertwist.sim.trajectories.Trajectory` (anything with
            ``sample(ts) -> (Q, V, A)``) or such a function.
        duration: time span to sample [s], > 0.
        uncertainty: the known perturbation magnitudes and disturbance bounds.
        safety: factor on the bounds (>= 1).
        samples: number of sample times on ``[0, duration]`` (>= 10).
        min_bound: floor of C and L [rad/s^3], > 0 (a perfectly known plant still needs gains).

    Returns:
        The :class:`DerivedGains`.

    Raises:
        ConfigError: invalid arguments.
    """
    _check_arguments(duration, safety, samples, min_bound)
    sample: SampleFn = trajectory.sample if hasattr(trajectory, "sample") else trajectory
    n = robot.dof
    u = uncertainty
    tau_max = np.zeros(n) if u.torque_bound is None else np.broadcast_to(u.torque_bound, (n,))
    rate_max = (
        np.zeros(n) if u.torque_rate_bound is None else np.broadcast_to(u.torque_rate_bound, (n,))
    )
    ts = np.linspace(0.0, float(duration), samples)
    Q, V, A = sample(ts)
    columns = _uncertainty_columns(robot, u)
    mags = np.array([c for c, _ in columns])
    D, Minv, growth = _sample_columns(robot, columns, Q, V, A, samples)
    h = ts[1] - ts[0]
    dD = np.gradient(D, h, axis=0)
    dMinv = np.gradient(Minv, h, axis=0)
    absM = np.abs(Minv)
    d_bound = np.einsum("c,kcj->kj", mags, np.abs(D)) + absM @ tau_max
    dd_bound = np.einsum("c,kcj->kj", mags, np.abs(dD)) + np.abs(dMinv) @ tau_max + absM @ rate_max
    d_max = d_bound.max(axis=0)
    d_dot_max = dd_bound.max(axis=0)
    b_min = 1.0 / (1.0 + float(growth.max()))
    C = np.maximum(safety * d_dot_max / b_min, min_bound)
    L = float(max(safety * float(d_dot_max.max()) / b_min, min_bound))
    minv_norm = float(max(np.linalg.norm(Minv[k], 2) for k in range(0, samples, 10)))
    return DerivedGains(
        C=C,
        L=L,
        d_max=d_max,
        d_dot_max=d_dot_max,
        minv_norm_max=minv_norm,
        input_gain_min=b_min,
        safety=float(safety),
        samples=samples,
    )


def _check_arguments(duration: float, safety: float, samples: int, min_bound: float) -> None:
    """ConfigError for an invalid argument of :func:`derive_gains`."""
    if not (np.isfinite(duration) and duration > 0):
        raise ConfigError(f"gains: duration must be > 0 [s], got {duration}")
    if not (np.isfinite(safety) and safety >= 1):
        raise ConfigError(f"gains: safety factor must be >= 1, got {safety}")
    if isinstance(samples, bool) or not isinstance(samples, int) or samples < 10:
        raise ConfigError(f"gains: samples must be an integer >= 10, got {samples!r}")
    if not (np.isfinite(min_bound) and min_bound > 0):
        raise ConfigError(f"gains: min_bound must be > 0 [rad/s^3], got {min_bound}")


def _uncertainty_columns(robot: Robot, u: Uncertainty) -> list[tuple[float, pin.Model]]:
    """The columns of the uncertainty: (magnitude, model); ID(model) - ID0 is the regressor."""
    n = robot.dof
    columns: list[tuple[float, pin.Model]] = []
    if u.mass_uncertainty > 0:
        columns += [
            (u.mass_uncertainty, _model_with(robot.model, j, mass=2.0)) for j in range(1, n + 1)
        ]
    if u.inertia_uncertainty > 0:
        columns += [
            (u.inertia_uncertainty, _model_with(robot.model, j, inertia=2.0))
            for j in range(1, n + 1)
        ]
    if u.payload > 0:
        columns.append((u.payload, _with_payload(robot, 1.0)))
    return columns


def _sample_columns(
    robot: Robot,
    columns: list[tuple[float, pin.Model]],
    Q: np.ndarray,
    V: np.ndarray,
    A: np.ndarray,
    samples: int,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The regressor columns, M0^-1 and the input-gain growth at each trajectory sample.

    Returns:
        ``(D, Minv, growth)``: ``D[k, c, j] = (M0^-1 Y_c)_j`` at sample k, ``Minv[k] = M0^-1``
        and ``growth[k] = lambda_max(M0^-1 dM)`` of the heaviest plant in the box.
    """
    n = robot.dof
    m0 = robot.model
    d0 = m0.createData()
    datas = [m.createData() for _, m in columns]
    D = np.zeros((samples, len(columns), n))
    Minv = np.zeros((samples, n, n))
    growth = np.zeros(samples)
    for k in range(samples):
        qp = robot.pinocchio_configuration(Q[k])
        tau0 = pin.rnea(m0, d0, qp, V[k], A[k])
        mi = pin.computeMinverse(m0, d0, qp)
        mi = np.triu(mi) + np.triu(mi, 1).T
        Minv[k] = mi
        M0 = pin.crba(m0, d0, qp)
        M0 = np.triu(M0) + np.triu(M0, 1).T
        dM = np.zeros((n, n))
        for c, ((mag, m), dc) in enumerate(zip(columns, datas, strict=True)):
            D[k, c] = mi @ (pin.rnea(m, dc, qp, V[k], A[k]) - tau0)
            Mc = pin.crba(m, dc, qp)
            dM += mag * (np.triu(Mc) + np.triu(Mc, 1).T - M0)
        if columns:
            Lc = np.linalg.cholesky(M0)
            X = np.linalg.solve(Lc, np.linalg.solve(Lc, dM).T)  # Lc^-1 dM Lc^-T
            growth[k] = max(float(np.linalg.eigvalsh(0.5 * (X + X.T)).max()), 0.0)
    return D, Minv, growth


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
        ``1 / omega`` seconds (``omega = 1 rad/s`` for a trajectory at rest).
    """
    sample: SampleFn = trajectory.sample if hasattr(trajectory, "sample") else trajectory
    _, V, A = sample(np.linspace(0.0, float(duration), samples))
    vmax = np.abs(V).max(axis=0)
    amax = np.abs(A).max(axis=0)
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

    ``|ID0| + sum_c mag_c |ID_c - ID0| + torque_bound``: inverse dynamics is affine in each
    column's magnitude (module docstring), so this is the exact worst case over the box of the
    plant's torque along ``(Q, V, A)``, with the disturbance at its bound.
    """
    n = robot.dof
    m0, d0 = robot.model, robot.model.createData()
    columns = [(mag, m, m.createData()) for mag, m in _uncertainty_columns(robot, uncertainty)]
    tb = uncertainty.torque_bound
    tau_max = np.zeros(n) if tb is None else np.broadcast_to(np.asarray(tb, dtype=float), (n,))
    out = np.zeros((Q.shape[0], n))
    for k in range(Q.shape[0]):
        qp = robot.pinocchio_configuration(Q[k])
        tau0 = pin.rnea(m0, d0, qp, V[k], A[k])
        worst = np.abs(tau0) + tau_max
        for mag, m, d in columns:
            worst += mag * np.abs(pin.rnea(m, d, qp, V[k], A[k]) - tau0)
        out[k] = worst
    return out

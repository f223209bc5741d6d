"""The uncertainty box as columns: every parameter the design covers, affine in the dynamics.

Each uncertain parameter ``x_c`` enters the lumped disturbance (docs/gains.md) affinely, with a
range ``[lo_c, hi_c]`` relative to the nominal model:

* a link's mass factor ``s_i`` (``x = s_i - 1``) and rotational-inertia factor ``r_i``: inverse
  dynamics is affine in each (centre of mass and the other link parameters held);
* the payload's mass at the tool (``x = m_p``, the nominal model has none);
* a joint's rotor inertia (``x = a_j - a0_j``, ``a0`` the nominal ``[robot] armature``):
  ``ID(q, v, a) += a_j a_j``, ``M += a_j e_j e_j^T``;
* a joint's viscous friction ``b_k`` and Coulomb friction ``c_k`` (``x`` in ``[0, b_k]``,
  ``[0, c_k]``): the plant's torque ``-b_k v_k - c_k tanh(v_k / v_smooth)``.

So along a reference ``(Q, V, A)``, with ``D_c = d d / d x_c`` at each sample (``-M0^-1 (ID_c -
ID0)`` for a model column, ``M0^-1 tau_c`` for a friction column), every plant in the box has
``d = sum_c x_c D_c`` and the exact worst case over the box, per joint and sample, is

.. code-block:: text

    max_box |d_j| = max(sum_c max(lo_c D_cj, hi_c D_cj), -sum_c min(lo_c D_cj, hi_c D_cj))

reached at a corner: ``x_c = hi_c`` where ``D_cj >= 0`` and ``lo_c`` elsewhere (or the
opposite, for the lower side). :func:`envelope` computes it and :func:`corner` names that
corner. The time derivative ``d'`` is affine in the same parameters, with ``dD_c / dt``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

if TYPE_CHECKING:
    from ...robot import Robot

__all__ = [
    "Column",
    "box_columns",
    "corner",
    "envelope",
    "friction_columns",
    "geometric_armature",
    "sample_columns",
]


@dataclass(frozen=True)
class Column:
    """One uncertain parameter of the box.

    Attributes:
        group: ``"mass"``, ``"inertia"``, ``"payload"``, ``"armature"``, ``"viscous"`` or
            ``"coulomb"``.
        joint: the link or joint index (0-based; 0 for the payload).
        lo: lower end of ``x`` (relative to the nominal model, in the parameter's unit).
        hi: upper end of ``x``.
        nominal: the nominal value the corner's value is reported from (``x + nominal``).
        model: the unit model (``x = 1``) of a model column; None for a friction column.
    """

    group: str
    joint: int
    lo: float
    hi: float
    nominal: float = 0.0
    model: pin.Model | None = None


def _model_with(model: pin.Model, joint: int, mass: float = 1.0, inertia: float = 1.0) -> pin.Model:
    m = pin.Model(model)
    Y = m.inertias[joint]
    m.inertias[joint] = pin.Inertia(Y.mass * mass, Y.lever.copy(), Y.inertia * inertia)
    return m


def payload_model(robot: Robot, mass: float) -> pin.Model:
    """The robot's model with a point mass ``mass`` [kg] at its tool frame."""
    m = pin.Model(robot.model)
    frame = m.frames[m.getFrameId(robot.tool_frame)]
    m.inertias[frame.parentJoint] += pin.Inertia(
        mass, frame.placement.translation.copy(), np.zeros((3, 3))
    )
    return m


def box_columns(
    robot: Robot,
    mass: tuple[float, float],
    inertia: tuple[float, float],
    payload: tuple[float, float],
    armature: np.ndarray | None,
) -> list[Column]:
    """The model columns of the box (those with a non-empty range).

    Args:
        robot: the nominal model (its ``armature`` is the nominal rotor inertia).
        mass: each link's mass factor range ``(lo, hi)``.
        inertia: each link's rotational-inertia factor range.
        payload: the payload's mass range [kg].
        armature: per joint ``(lo, hi)`` rotor inertia [kg m^2], shape (n, 2), or None.
    """
    n = robot.dof
    cols: list[Column] = []
    for group, (lo, hi) in (("mass", mass), ("inertia", inertia)):
        if lo != 1.0 or hi != 1.0:
            for j in range(n):
                unit = _model_with(robot.model, j + 1, **{group: 2.0})
                cols.append(Column(group, j, lo - 1.0, hi - 1.0, 1.0, unit))
    if payload[0] != 0.0 or payload[1] != 0.0:
        cols.append(Column("payload", 0, payload[0], payload[1], 0.0, payload_model(robot, 1.0)))
    if armature is not None:
        a0 = robot.armature
        for j in range(n):
            lo, hi = float(armature[j, 0]) - a0[j], float(armature[j, 1]) - a0[j]
            if lo == 0.0 and hi == 0.0:
                continue
            m = pin.Model(robot.model)
            a = a0.copy()
            a[j] += 1.0
            m.armature = a
            cols.append(Column("armature", j, lo, hi, float(a0[j]), m))
    return cols


def friction_columns(viscous: np.ndarray, coulomb: np.ndarray) -> list[Column]:
    """The friction columns: ``b_k`` in ``[0, viscous_k]``, ``c_k`` in ``[0, coulomb_k]``."""
    cols = [Column("viscous", k, 0.0, float(b)) for k, b in enumerate(viscous) if b > 0]
    return cols + [Column("coulomb", k, 0.0, float(c)) for k, c in enumerate(coulomb) if c > 0]


def sample_columns(
    robot: Robot, cols: list[Column], Q: np.ndarray, V: np.ndarray, A: np.ndarray,
    v_smooth: float, torque: bool = False,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """Each column's effect at each sample, ``M0^-1`` and the input-gain growth.

    Args:
        robot: the nominal model.
        cols: the columns (model and friction).
        Q: the reference's positions (N, n) [rad].
        V: its velocities (N, n) [rad/s].
        A: its accelerations (N, n) [rad/s^2].
        v_smooth: the Coulomb friction's tanh speed scale [rad/s].
        torque: give the columns' torque (``ID_c - ID0``, ``-tau_c``) instead of their effect
            on ``d``.

    Returns:
        ``(D, Minv, growth, tau0)``: ``D[k, c, j]`` (``d d_j / d x_c`` [rad/s^2 per unit], or
        the torque [N m per unit]), ``Minv[k] = M0^-1``, ``growth[k] = lambda_max(M0^-1 dM)``
        of the heaviest plant (every model column at ``hi``), ``tau0[k] = ID0``.
    """
    N, n = Q.shape
    m0 = robot.model
    d0 = m0.createData()
    model_cols = [(i, c, c.model.createData()) for i, c in enumerate(cols) if c.model is not None]
    D = np.zeros((N, len(cols), n))
    Minv = np.zeros((N, n, n))
    tau0s = np.zeros((N, n))
    growth = np.zeros(N)
    for k in range(N):
        qp = robot.pinocchio_configuration(Q[k])
        tau0 = pin.rnea(m0, d0, qp, V[k], A[k])
        tau0s[k] = tau0
        mi = pin.computeMinverse(m0, d0, qp)
        Minv[k] = np.triu(mi) + np.triu(mi, 1).T
        M0 = pin.crba(m0, d0, qp)
        M0 = np.triu(M0) + np.triu(M0, 1).T
        dM = np.zeros((n, n))
        for i, c, dc in model_cols:
            dtau = pin.rnea(c.model, dc, qp, V[k], A[k]) - tau0
            D[k, i] = dtau if torque else -Minv[k] @ dtau
            Mc = pin.crba(c.model, dc, qp)
            dM += c.hi * (np.triu(Mc) + np.triu(Mc, 1).T - M0)
        if model_cols:
            Lc = np.linalg.cholesky(M0)
            X = np.linalg.solve(Lc, np.linalg.solve(Lc, dM).T)  # Lc^-1 dM Lc^-T
            growth[k] = max(float(np.linalg.eigvalsh(0.5 * (X + X.T)).max()), 0.0)
    for i, c in enumerate(cols):
        if c.model is None:
            k = c.joint
            f = V[:, k] if c.group == "viscous" else np.tanh(V[:, k] / v_smooth)
            # the plant's torque -x f e_k: the drive needs x f more, and d moves by -x f M0^-1 e_k
            if torque:
                D[:, i, k] = f
            else:
                D[:, i] = -f[:, None] * Minv[:, :, k]
    return D, Minv, growth, tau0s


def envelope(D: np.ndarray, cols: list[Column]) -> tuple[np.ndarray, np.ndarray]:
    """The exact worst case of ``|sum_c x_c D_c|`` over the box, and its side, per sample.

    Args:
        D: ``(N, C, n)`` column effects.
        cols: the C columns (their ranges).

    Returns:
        ``(bound, upper)``, each (N, n): the worst ``|.|`` and whether the upper side (the
        positive one) attains it.
    """
    if not cols:
        z = np.zeros((D.shape[0], D.shape[2]))
        return z, np.ones_like(z, dtype=bool)
    lo = np.array([c.lo for c in cols])[None, :, None]
    hi = np.array([c.hi for c in cols])[None, :, None]
    up = np.maximum(lo * D, hi * D).sum(axis=1)
    down = -np.minimum(lo * D, hi * D).sum(axis=1)
    return np.maximum(up, down), up >= down


def corner(
    D_kj: np.ndarray, cols: list[Column], upper: bool, n: int, armature: np.ndarray | None = None
) -> dict[str, Any]:
    """The corner of the box that attains the envelope for one joint at one sample.

    Args:
        D_kj: the C column effects on that joint at that sample.
        cols: the columns.
        upper: the side that attains it (:func:`envelope`).
        n: joints.
        armature: the nominal rotor inertia (reported for the joints without a range).

    Returns:
        ``{group: values}`` in the parameters' own units: per-link factors (``mass``,
        ``inertia``), the payload [kg], per-joint ``armature`` [kg m^2], ``viscous``
        [N m s/rad], ``coulomb`` [N m]; a group that is not uncertain is left out.
    """
    out: dict[str, Any] = {}
    for c, dc in zip(cols, D_kj, strict=True):
        take_hi = (dc >= 0) == upper
        value = c.nominal + (c.hi if take_hi else c.lo)
        if c.group == "payload":
            out["payload"] = float(value)
            continue
        if c.group == "armature" and armature is not None:
            fills = [float(x) for x in armature]
        else:
            fills = [1.0 if c.group in ("mass", "inertia") else 0.0] * n
        out.setdefault(c.group, fills)[c.joint] = float(value)
    return out


def geometric_armature(robot: Robot, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """The nominal rotor inertia that centres each joint's inertia ratio over ``[lo, hi]``.

    Per joint, at the reference posture, with ``m = M_jj`` of the model without rotor
    inertia: ``(m + a0)^2 = (m + lo)(m + hi)``, i.e. ``a0 = sqrt((m + lo)(m + hi)) - m``. The
    ratio of the true joint inertia to the nominal one, ``(m + a) / (m + a0)`` for ``a`` in
    ``[lo, hi]``, then spans ``[1 / r, r]`` with ``r = sqrt((m + hi) / (m + lo))``: the input
    gain's range is centred on 1 on a log scale, without knowing the true value.

    Args:
        robot: the robot (its current ``armature`` is not counted in ``m``).
        lo: per joint, the lowest rotor inertia the box declares [kg m^2] (n,).
        hi: per joint, the highest [kg m^2] (n,).

    Returns:
        ``a0`` per joint [kg m^2], in ``[lo, hi]``.
    """
    bare = robot.with_armature(0.0)
    m = np.diag(bare.mass_matrix(bare.reference_posture))
    lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    return np.sqrt((m + lo) * (m + hi)) - m

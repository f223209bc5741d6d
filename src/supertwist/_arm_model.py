"""The Pinocchio model of a serial arm, from a validated URDF: joints to lock, reduced chain.

The steps of :func:`supertwist.load_robot` between the URDF text and the :class:`~supertwist.Robot`:
build the full kinematic tree (:func:`full_model`), choose the joints to lock
(:func:`joints_to_lock`: grippers, ``<mimic>`` joints, what is off the chain to a tip), check
that the rest is one chain (:func:`check_serial`), lock them at the reference configuration
(:func:`reference_configuration`, :func:`reduced_model`), and load the visual geometry on demand
(:func:`visual_loader`). Nothing here depends on :class:`~supertwist.Robot`.

Before any physics, the URDF is read a second time by an independent parser (yourdfpy,
:func:`second_reader`): each link's inertial parameters must be physically possible
(:func:`check_link_inertia`) and agree with what Pinocchio (urdfdom) built
(:func:`cross_check`), which catches an ``<inertial>`` that urdfdom dropped or read
differently; :func:`check_mass_matrix` then refuses a model whose ``M(q)`` is not positive
definite.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin

from . import _urdf
from ._grippers import Gripper, find_gripper, match_joints, tool_link
from ._second_reader import LinkInertia, second_reader
from .errors import MissingMeshWarning, URDFError

__all__ = [
    "LinkInertia",
    "LockPlan",
    "check_link_inertia",
    "check_mass_matrix",
    "check_serial",
    "cross_check",
    "full_model",
    "joint_kind",
    "joints_to_lock",
    "reduced_model",
    "reference_angles",
    "reference_configuration",
    "second_reader",
    "visual_loader",
]

FloatArray = np.ndarray


def check_link_inertia(name: str, inertial: LinkInertia, label: str) -> None:
    """Refuse physically impossible inertial parameters of link ``name``.

    The mass must be finite and > 0 where a non-zero inertia is given (mass 0 with inertia 0
    is a massless frame); the rotational inertia must be symmetric positive semi-definite
    (a point mass or a thin rod is the limit) and its principal moments must satisfy the
    triangle inequality ``I1 + I2 >= I3``.

    Raises:
        URDFError: naming the link and the values.
    """
    m, c, inertia = inertial
    vals = np.concatenate([[m], c, inertia.ravel()])
    if not np.all(np.isfinite(vals)):
        raise URDFError(f"link {name!r}: non-finite inertial values {vals.tolist()}", source=label)
    scale = max(1.0, float(np.abs(inertia).max()))
    tol = 1e-9 * scale
    if m < 0 or (m == 0 and np.abs(inertia).max() > 0):
        raise URDFError(
            f"link {name!r}: mass {m:g} kg with inertia diag {np.diag(inertia).tolist()}: a "
            "link with an inertia needs a mass > 0",
            source=label,
        )
    ev = np.linalg.eigvalsh(0.5 * (inertia + inertia.T))
    if ev[0] < -tol:
        raise URDFError(
            f"link {name!r}: the inertia is not positive definite (principal moments "
            f"{np.array2string(ev, precision=4)} kg m^2); check ixx..izz and their signs",
            source=label,
        )
    if ev[0] + ev[1] < ev[2] - tol:
        raise URDFError(
            f"link {name!r}: the principal moments {np.array2string(ev, precision=4)} kg m^2 "
            "break the triangle inequality I1 + I2 >= I3: no rigid body has them",
            source=label,
        )


def cross_check(full: pin.Model, links: Mapping[str, LinkInertia], label: str) -> None:
    """Each moving body's inertia as Pinocchio built it must equal the second reader's.

    Pinocchio merges the links fixed to a joint's body; the second reader's links are merged
    the same way (placed by the body frames of ``full``) and compared: mass, centre of mass
    and rotational inertia, to 1e-6 relative.

    Raises:
        URDFError: naming the links of the body and both values.
    """
    sums: dict[int, pin.Inertia] = {}
    names: dict[int, list[str]] = {}
    for f in full.frames:
        if f.type != pin.FrameType.BODY or f.name not in links or f.parentJoint == 0:
            continue
        m, c, inertia = links[f.name]
        ine = f.placement.act(pin.Inertia(m, c, inertia))
        j = f.parentJoint
        sums[j] = sums[j] + ine if j in sums else ine
        names.setdefault(j, []).append(f.name)
    for j in range(1, full.njoints):
        ours, theirs = sums.get(j, pin.Inertia.Zero()), full.inertias[j]
        for what, a, b in (
            ("mass [kg]", ours.mass, theirs.mass),
            ("centre of mass [m]", ours.lever, theirs.lever),
            ("inertia [kg m^2]", ours.inertia, theirs.inertia),
        ):
            a, b = np.asarray(a, float), np.asarray(b, float)
            if what.startswith("centre") and max(ours.mass, theirs.mass) <= 1e-12:
                continue  # a massless body has no centre of mass
            if not np.allclose(a, b, rtol=1e-6, atol=1e-9):
                raise URDFError(
                    f"link(s) {names.get(j, [])} of joint {full.names[j]!r}: {what} is "
                    f"{np.array2string(a, precision=6)} as the file reads, but Pinocchio "
                    f"(urdfdom) built {np.array2string(b, precision=6)}: urdfdom dropped or "
                    "misread an <inertial> (an unparsable number?); fix the <inertial>",
                    source=label,
                )


def check_mass_matrix(model: pin.Model, label: str) -> None:
    """Refuse a model whose joint-space inertia ``M(q)`` is not positive definite.

    Checked at the neutral configuration and one other; a joint that moves no mass (a chain
    of massless links) makes ``M`` singular.

    Raises:
        URDFError: naming the joint with the smallest diagonal entry.
    """
    data = model.createData()
    q0 = pin.neutral(model)
    for q in (q0, pin.integrate(model, q0, 0.37 * np.ones(model.nv))):
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        ev = np.linalg.eigvalsh(M)
        if not (np.all(np.isfinite(ev)) and ev[0] > 1e-12 * max(1.0, float(ev[-1]))):
            i = int(np.argmin(np.diag(M)))
            raise URDFError(
                f"the inertia matrix M(q) is not positive definite (eigenvalues "
                f"{np.array2string(ev, precision=3)}): joint {model.names[i + 1]!r} moves "
                f"M[{i},{i}] = {M[i, i]:.3g}; give the links it moves a mass and an inertia",
                source=label,
            )


def joint_kind(jm: Any) -> str:
    """``"continuous"``, ``"prismatic"`` or ``"revolute"`` for a 1-DOF joint model.

    Args:
        jm: a Pinocchio joint model.

    Returns:
        The kind, or Pinocchio's short name of any other joint model.
    """
    short = jm.shortname()
    if jm.nq == 2 and jm.nv == 1:  # RUBX/Y/Z and the unbounded revolute on any axis
        return "continuous"
    if short.startswith("JointModelP"):
        return "prismatic"
    if short.startswith("JointModelR"):
        return "revolute"
    return short


def full_model(src: _urdf.URDFSource, gravity: float) -> pin.Model:
    """The model of every joint of the URDF, with gravity ``gravity`` [m/s^2] along world -z.

    Raises:
        URDFError: Pinocchio cannot build the model, or it has multi-DOF joints.
    """
    try:
        full = pin.buildModelFromXML(src.xml)
    except (ValueError, RuntimeError) as exc:  # pragma: no cover - validate() catches the known
        raise URDFError(f"Pinocchio could not build the model ({exc})", source=src.label) from None
    if full.nq != full.nv + sum(
        1 for j in range(1, full.njoints) if joint_kind(full.joints[j]) == "continuous"
    ):
        raise URDFError(
            "the model has multi-DOF joints; only 1-DOF joints are supported", source=src.label
        )
    full.gravity.linear = np.array([0.0, 0.0, -float(gravity)])
    return full


@dataclass
class LockPlan:
    """The joints :func:`supertwist.load_robot` locks, why, and the tool frame it chooses.

    Attributes:
        locked: joint names, in locking order.
        reasons: joint name -> why it is locked (``"requested"``, ``"gripper"``, ``"mimic"``,
            ``"off the chain to the tip"``).
        tool_frame: the tool frame (``tip``, else the gripper's tool link), or None (then
            :class:`~supertwist.Robot` picks the frame at the end of the chain).
        gripper: the gripper found by structure (:func:`supertwist._grippers.find_gripper`).
    """

    locked: list[str]
    reasons: dict[str, str]
    tool_frame: str | None
    gripper: Gripper


def joints_to_lock(
    full: pin.Model,
    src: _urdf.URDFSource,
    info: _urdf.URDFInfo,
    lock_joints: Sequence[str] | None,
    tip: str | None,
) -> LockPlan:
    """The joints to lock, and the tool frame.

    The rule is that of :func:`supertwist.load_robot`: ``lock_joints`` (names or globs;
    default: the gripper found by structure, :mod:`supertwist._grippers`), then every
    ``<mimic>`` joint, then, with ``tip``, every joint off the chain from the base to that
    frame.

    Args:
        full: the full model (:func:`full_model`).
        src: the URDF source.
        info: what :func:`supertwist._urdf.validate` read from the URDF.
        lock_joints: explicit joint names or glob patterns (a single string is accepted), or
            None.
        tip: name of the frame at the end of the chain to keep, or None.

    Raises:
        URDFError: a name or pattern that matches no moving joint, an unknown frame.
    """
    names = [full.names[j] for j in range(1, full.njoints)]
    gripper = find_gripper(info)
    reasons: dict[str, str] = {}
    if lock_joints is None:
        reasons.update((nm, "gripper") for nm in gripper.joints if nm in names)
    else:
        patterns = [lock_joints] if isinstance(lock_joints, str) else list(lock_joints)
        matched, unmatched = match_joints(patterns, names)
        if unmatched:
            raise URDFError(
                f"cannot lock unknown joint(s) {unmatched}: no moving joint has that name or "
                f"matches that pattern (globs: *, ?, [..]); the moving joints are {names}",
                source=src.label,
            )
        reasons.update((nm, "requested") for nm in matched)
    for j in info.joints:
        if j.mimic is not None and j.name in names:
            reasons.setdefault(j.name, "mimic")
    locked_gripper = bool(gripper.joints) and all(
        nm in reasons for nm in gripper.joints if nm in names
    )
    tool = tip if tip is not None else (tool_link(info, gripper) if locked_gripper else None)
    if tip is None and src.entry is not None and src.entry.tool is not None:
        tool = src.entry.tool
    if tip is not None:
        for nm in _off_chain_joints(full, tip, list(reasons), src.label):
            reasons[nm] = "off the chain to the tip"
    return LockPlan(list(reasons), reasons, tool, gripper)


def _off_chain_joints(full: pin.Model, tip: str, locked: list[str], label: str) -> list[str]:
    """The joints not on the chain from the base to frame ``tip``, and not in ``locked``."""
    if not full.existFrame(tip):
        frames = sorted({f.name for f in full.frames if f.type == pin.FrameType.BODY})
        raise URDFError(f"tip frame {tip!r} does not exist; links are {frames}", source=label)
    jid = full.frames[full.getFrameId(tip)].parentJoint
    chain = set()
    while jid > 0:
        chain.add(jid)
        jid = full.parents[jid]
    return [
        full.names[j]
        for j in range(1, full.njoints)
        if j not in chain and full.names[j] not in locked
    ]


def check_serial(model: pin.Model, locked: set[int], label: str) -> None:
    """Raise URDFError when the joints left moving do not form one chain."""
    by_parent: dict[int, list[int]] = {}
    for j in range(1, model.njoints):
        if j in locked:
            continue
        p = model.parents[j]
        while p in locked:
            p = model.parents[p]
        by_parent.setdefault(p, []).append(j)
    for p, kids in by_parent.items():
        if len(kids) > 1:
            where = f"joint {model.names[p]!r}" if p > 0 else "the base link"
            leaves = [
                f.name
                for f in model.frames
                if f.type == pin.FrameType.BODY and f.parentJoint in kids
            ]
            kid_names = [model.names[k] for k in kids]
            raise URDFError(
                f"not a serial chain: the kinematic tree branches after {where} into joints "
                f"{kid_names}. Pass tip='<link name>' to keep the chain from the base to that link "
                f"(e.g. one of {leaves[:6]}) and lock the rest, or lock_joints=[...]",
                source=label,
            )


def reference_configuration(model: pin.Model, posture: dict[str, float]) -> FloatArray:
    """The Pinocchio configuration (nq,) of an SRDF posture, clipped into the joint limits.

    Args:
        model: the full model.
        posture: joint values by name (missing joints take Pinocchio's neutral value).

    Returns:
        The configuration at which locked joints are held.
    """
    q = pin.neutral(model)
    for j in range(1, model.njoints):
        jm = model.joints[j]
        name = model.names[j]
        if jm.nq == 2:
            th = posture.get(name, 0.0)
            q[jm.idx_q : jm.idx_q + 2] = [np.cos(th), np.sin(th)]
        else:
            lo, hi = model.lowerPositionLimit[jm.idx_q], model.upperPositionLimit[jm.idx_q]
            val = posture.get(name, q[jm.idx_q])
            if lo <= hi and not lo <= val <= hi and jm.shortname().startswith("JointModelR"):
                # an SRDF angle may be given modulo 2 pi (kinova): shift it into the limits
                shifted = val + 2 * np.pi * np.round((0.5 * (lo + hi) - val) / (2 * np.pi))
                if lo <= shifted <= hi:
                    val = shifted
            if lo <= hi:
                val = min(max(val, lo), hi)
            q[jm.idx_q] = val
    return q


def _rename_clashing_joints(model: pin.Model, joint_ids: Sequence[int]) -> None:
    """Rename locked joints that share their name with a link (so100's "gripper").

    ``buildReducedModel`` turns a locked joint into a fixed frame of the same name and fails when
    a body frame already has it. The locked joint disappears from the reduced model, so the
    new name never shows.
    """
    for jid in joint_ids:
        name = model.names[jid]
        clashes = [f for f in model.frames if f.name == name and f.type != pin.FrameType.JOINT]
        if clashes:
            new = f"{name}__locked_joint"
            for i, f in enumerate(model.frames):
                if f.name == name and f.type == pin.FrameType.JOINT:
                    f.name = new
                    model.frames[i] = f
            model.names[jid] = new


def reduced_model(
    full: pin.Model, locked_ids: Sequence[int], q_ref_full: FloatArray, name: str
) -> pin.Model:
    """The model with the joints ``locked_ids`` of ``full`` fixed at ``q_ref_full``.

    ``full`` itself (renamed ``name``) when nothing is locked; otherwise locked joints of
    ``full`` that clash with a link name are renamed in place.
    """
    _rename_clashing_joints(full, locked_ids)
    model = pin.buildReducedModel(full, locked_ids, q_ref_full) if locked_ids else full
    model.gravity.linear = full.gravity.linear.copy()
    model.name = name
    return model


def reference_angles(full: pin.Model, model: pin.Model, q_ref_full: FloatArray) -> list[float]:
    """The joint angles of ``q_ref_full`` for the joints that ``model`` keeps (unwrapped)."""
    kept = [full.getJointId(model.names[j]) for j in range(1, model.njoints)]
    ref = []
    for jid in kept:
        jm = full.joints[jid]
        if jm.nq == 2:
            ref.append(float(np.arctan2(q_ref_full[jm.idx_q + 1], q_ref_full[jm.idx_q])))
        else:
            ref.append(float(q_ref_full[jm.idx_q]))
    return ref


def visual_loader(
    src: _urdf.URDFSource,
    missing: Sequence[str],
    locked_ids: Sequence[int],
    q_ref_full: FloatArray,
    resolved: Mapping[str, str] | None = None,
) -> Callable[[], pin.GeometryModel | None]:
    """A function that builds the visual geometry of the reduced model (None if unavailable).

    Args:
        src: the URDF source.
        missing: the mesh URIs that are missing or refused (then there is no geometry).
        locked_ids: the locked joints of the full model.
        q_ref_full: the configuration they are locked at.
        resolved: mesh URI -> checked real path (:func:`supertwist._urdf.check_meshes`);
            Pinocchio is given these paths, so it resolves nothing itself.

    Returns:
        The loader; a Pinocchio failure gives a :class:`~supertwist.MissingMeshWarning` and None.
    """

    def load() -> pin.GeometryModel | None:
        if missing or "<visual" not in src.xml:
            return None
        xml = _urdf.with_mesh_paths(src.xml, dict(resolved)) if resolved else src.xml
        try:
            fm = pin.buildModelFromXML(src.xml)
            vis = pin.buildGeomFromUrdfString(
                fm, xml, pin.GeometryType.VISUAL, package_dirs=_urdf.package_dirs_for(src)
            )
        except (ValueError, RuntimeError) as exc:
            warnings.warn(
                f"{src.label}: visuals not loaded ({exc})", MissingMeshWarning, stacklevel=2
            )
            return None
        if locked_ids:
            _rename_clashing_joints(fm, locked_ids)
            _, (vis,) = pin.buildReducedModel(fm, [vis], locked_ids, q_ref_full)
        return vis

    return load

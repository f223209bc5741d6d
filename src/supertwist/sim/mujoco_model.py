"""A MuJoCo model of a scenario's true plant, from the robot's URDF or from a user's MJCF.

From the URDF, MuJoCo's own URDF compiler reads the file with its ``<visual>`` elements (and its
``<collision>`` elements, unless collisions are asked for) removed: dynamics need no meshes. It
fuses the fixed base into the world and keeps every moving joint, so the joints the robot locks
(grippers, mimic joints, joints off the chosen tip) are removed here and their links put where
the robot's Pinocchio model holds them. From an MJCF, its joints are matched to the robot's
by name (or through ``plant.mjcf_joints``), and its actuators, tendons, equality constraints,
keyframes and sensors are removed: the plant is driven by generalised forces only.

Then, in both cases, the ``[plant]`` keys act on the MuJoCo model's own link inertias through
the same arithmetic as the Pinocchio plant (:func:`supertwist._inertia.perturbed_model`: mass
and inertia scales, the seeded ``relative`` draw), a payload is added at the tool point, and
the joints get their rotor inertia (``dof_armature``), damping (``dof_damping``), Coulomb
friction (``dof_frictionloss``) and stops (limited joints whose ``solref`` is the stops' time
constant, :func:`~supertwist.sim.joint_model.stop_time_constant`, and damping ratio).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from .. import _urdf
from .._inertia import payload_mass_offset, perturbed_model
from ..errors import ConfigError
from .joint_model import STOP_DAMPING_RATIO, per_joint, stop_time_constant

if TYPE_CHECKING:
    from ..robot import Robot

__all__ = ["INTEGRATORS", "MujocoModel", "build_mujoco_model", "import_mujoco"]

#: the ``plant.integrator`` values, and MuJoCo's name of each
INTEGRATORS = {
    "RK4": "mjINT_RK4",
    "Euler": "mjINT_EULER",
    "implicit": "mjINT_IMPLICIT",
    "implicitfast": "mjINT_IMPLICITFAST",
}

_EXTRA = (
    "the MuJoCo plant needs the mujoco package (Python >= 3.11): pip install 'supertwist[mujoco]'"
)


def import_mujoco() -> Any:
    """The ``mujoco`` module, or a ConfigError that names the extra to install."""
    try:
        import mujoco
    except ImportError as exc:
        raise ConfigError(f"{_EXTRA} ({exc})") from None
    return mujoco


@dataclass
class MujocoModel:
    """A compiled MuJoCo model and where each of the robot's joints is in it.

    Attributes:
        model: the ``mujoco.MjModel``.
        qpos: index in ``qpos`` of each robot joint (robot order).
        dof: index in ``qvel`` / ``qfrc_applied`` of each robot joint.
        source: ``"urdf"`` or the MJCF's path.
        joint_names: the MuJoCo name of each robot joint.
    """

    model: Any
    qpos: np.ndarray
    dof: np.ndarray
    source: str
    joint_names: list[str]


@dataclass(frozen=True)
class MujocoOptions:
    """What :func:`build_mujoco_model` takes from the ``[plant]`` table (see its keys)."""

    timestep: float
    integrator: str = "RK4"
    mjcf: str | None = None
    mjcf_joints: tuple[str, ...] | None = None
    mjcf_lock: tuple[str, ...] = ()
    armature: Any = None
    damping: Any = None
    friction: Any = None
    stops: bool = True
    collisions: bool = False


def build_mujoco_model(
    robot: Robot,
    source: str,
    plant_table: dict[str, Any],
    opts: MujocoOptions,
    armature: np.ndarray,
) -> MujocoModel:
    """Compile the MuJoCo model of a scenario's true plant.

    Args:
        robot: the nominal robot (joint names, locked joints, tool frame, link frames).
        source: the ``[robot] source`` (robot name, URDF path or XML) the URDF is read from.
        plant_table: the ``[plant]`` table (``mass_scale``, ``inertia_scale``, ``payload``,
            ``relative``, ``seed``).
        opts: the MuJoCo keys.
        armature: the plant's rotor inertia [kg m^2] (n,), used when the model is built from
            the URDF or when ``plant.armature`` is given.

    Returns:
        The compiled model and the robot joints' addresses.

    Raises:
        ConfigError: mujoco missing, an MJCF that cannot be read or whose joints do not match
            the robot's (naming them), a model MuJoCo refuses.
    """
    mj = import_mujoco()
    if opts.mjcf is None:
        spec, names, locked = _urdf_spec(mj, robot, source, opts.collisions)
    else:
        spec, names, locked = _mjcf_spec(mj, robot, opts)
    _strip_spec(mj, spec, locked, opts, robot.model.gravity.linear)
    try:
        model = spec.compile()
    except ValueError as exc:
        where = "the URDF" if opts.mjcf is None else opts.mjcf
        raise ConfigError(f"MuJoCo cannot compile {where}: {exc}") from None
    ids = [mj.mj_name2id(model, mj.mjtObj.mjOBJ_JOINT, nm) for nm in names]
    built = MujocoModel(
        model=model,
        qpos=np.array([model.jnt_qposadr[i] for i in ids], dtype=int),
        dof=np.array([model.jnt_dofadr[i] for i in ids], dtype=int),
        source="urdf" if opts.mjcf is None else str(opts.mjcf),
        joint_names=names,
    )
    _set_inertias(mj, built, robot, plant_table)
    _set_joints(built, opts, armature)
    mj.mj_setConst(model, mj.MjData(model))
    return built


def _urdf_spec(
    mj: Any, robot: Robot, source: str, collisions: bool
) -> tuple[Any, list[str], list[str]]:
    """The spec of the URDF (visuals dropped) and the robot's and the locked joints' names."""
    src = _urdf.resolve_source(source)
    root = ET.fromstring(src.xml)
    for link in root.findall("link"):
        for tag in ("visual",) if collisions else ("visual", "collision"):
            for el in link.findall(tag):
                link.remove(el)
    xml = ET.tostring(root, encoding="unicode")
    if collisions:
        resolved, missing = _urdf.check_meshes(src, _urdf.validate(src))
        if missing:
            raise ConfigError(
                f"plant.collisions: {len(missing)} collision mesh(es) of {src.label} cannot be "
                f"loaded (first: {missing[0]}); set plant.collisions = false"
            )
        xml = _urdf.with_mesh_paths(xml, resolved)
    try:
        spec = mj.MjSpec.from_string(xml)
    except ValueError as exc:
        raise ConfigError(f"MuJoCo cannot read the URDF of {src.label}: {exc}") from None
    locked = [j.name for j in spec.joints if j.name in robot.locked_joints]
    _place_locked_links(spec, robot, locked)
    return spec, list(robot.joint_names), locked


def _place_locked_links(spec: Any, robot: Robot, locked: Sequence[str]) -> None:
    """Put the child link of each locked joint where the robot's model holds it."""
    model = robot.model
    data = model.createData()
    pin.framesForwardKinematics(model, data, robot.pinocchio_configuration(robot.reference_posture))
    for j in spec.joints:
        if j.name not in locked:
            continue
        body = j.parent
        parent = body.parent
        link = pin.FrameType.BODY
        if not (model.existFrame(body.name, link) and model.existFrame(parent.name, link)):
            continue  # (the world, or a link the model does not know: left at the joint's zero)
        here, there = model.getFrameId(parent.name, link), model.getFrameId(body.name, link)
        rel = data.oMf[here].actInv(data.oMf[there])
        body.pos = rel.translation
        body.quat = pin.Quaternion(rel.rotation).coeffs()[[3, 0, 1, 2]]


def _mjcf_spec(mj: Any, robot: Robot, opts: MujocoOptions) -> tuple[Any, list[str], list[str]]:
    """The spec of the MJCF, its joints matched to the robot's (a clear error otherwise)."""
    path = Path(str(opts.mjcf)).expanduser()
    if not path.is_file():
        raise ConfigError(f"plant.mjcf: {path} is not a file")
    try:
        spec = mj.MjSpec.from_file(str(path))
    except ValueError as exc:
        raise ConfigError(f"plant.mjcf: MuJoCo cannot read {path}: {exc}") from None
    n = robot.dof
    names = list(robot.joint_names) if opts.mjcf_joints is None else list(opts.mjcf_joints)
    if len(names) != n:
        raise ConfigError(
            f"plant.mjcf_joints names {len(names)} joints, the robot has {n} "
            f"({', '.join(robot.joint_names)}): give one MJCF joint name per robot joint, in order"
        )
    joints = {j.name: j for j in spec.joints}
    lock = [*opts.mjcf_lock, *(nm for nm in robot.locked_joints if nm in joints)]
    missing = [nm for nm in names if nm not in joints]
    extra = [nm for nm in joints if nm not in names and nm not in lock]
    unknown_lock = [nm for nm in opts.mjcf_lock if nm not in joints]
    if missing or extra or unknown_lock:
        raise ConfigError(_mismatch_message(path, names, missing, extra, unknown_lock))
    for nm in names:
        if joints[nm].type not in (mj.mjtJoint.mjJNT_HINGE, mj.mjtJoint.mjJNT_SLIDE):
            raise ConfigError(f"plant.mjcf: joint {nm!r} of {path} is not a hinge or slide joint")
    return spec, names, lock


def _mismatch_message(
    path: Path, names: list[str], missing: list[str], extra: list[str], unknown_lock: list[str]
) -> str:
    parts = []
    if missing:
        parts.append(f"missing joints {missing}")
    if extra:
        parts.append(f"extra joints {extra}")
    if unknown_lock:
        parts.append(f"plant.mjcf_lock names joints it does not have {unknown_lock}")
    return (
        f"plant.mjcf: the joints of {path} do not match the robot's ({'; '.join(parts)}). "
        f"The robot's joints are {names}: name the MJCF's joint for each, in that order, with "
        "plant.mjcf_joints = [...], and lock the MJCF's other joints with plant.mjcf_lock = [...]"
    )


def _strip_spec(
    mj: Any, spec: Any, locked: Sequence[str], opts: MujocoOptions, gravity: np.ndarray
) -> None:
    """Remove what a torque-driven plant does not have; set the options and the stops."""
    for group in ("actuators", "sensors", "keys", "equalities", "tendons", "excludes", "pairs"):
        for el in list(getattr(spec, group)):
            spec.delete(el)
    for j in list(spec.joints):
        if j.name in locked:
            spec.delete(j)
    if opts.mjcf is not None and not opts.collisions:
        for body in [spec.worldbody, *spec.bodies]:
            if body is spec.worldbody or body.explicitinertial:
                for g in list(body.geoms):
                    spec.delete(g)
        used = {g.meshname for g in spec.geoms}
        for group in ("meshes", "textures", "materials", "hfields"):
            for el in list(getattr(spec, group)):
                if group != "meshes" or el.name not in used:
                    spec.delete(el)
        for g in spec.geoms:
            g.material = ""
    spec.compiler.fusestatic = True
    spec.compiler.discardvisual = True
    spec.option.timestep = opts.timestep
    spec.option.integrator = getattr(mj.mjtIntegrator, INTEGRATORS[opts.integrator])
    spec.option.gravity = np.asarray(gravity, dtype=float)
    if not opts.collisions:
        spec.option.disableflags |= int(mj.mjtDisableBit.mjDSBL_CONTACT)
    tc = stop_time_constant(opts.timestep)
    for j in spec.joints:
        if not opts.stops:
            j.limited = mj.mjtLimited.mjLIMITED_FALSE
        j.solref_limit = [tc, STOP_DAMPING_RATIO]


def _body_inertia(mj: Any, m: Any, b: int) -> pin.Inertia:
    """Body b's inertia in its own frame."""
    flat = np.zeros(9)
    mj.mju_quat2Mat(flat, m.body_iquat[b])
    R = flat.reshape(3, 3)
    return pin.Inertia(
        float(m.body_mass[b]), m.body_ipos[b].copy(), R @ np.diag(m.body_inertia[b]) @ R.T
    )


def _write_inertia(mj: Any, m: Any, b: int, Y: pin.Inertia) -> None:
    """Write ``Y`` (in body b's frame) as body b's mass, center of mass and principal inertia."""
    vals, R = np.linalg.eigh(0.5 * (Y.inertia + Y.inertia.T))
    if np.linalg.det(R) < 0:
        R[:, 0] = -R[:, 0]
    quat = np.zeros(4)
    mj.mju_mat2Quat(quat, np.ascontiguousarray(R).reshape(-1))
    m.body_mass[b] = Y.mass
    m.body_ipos[b] = Y.lever
    m.body_iquat[b] = quat
    m.body_inertia[b] = np.maximum(vals, 0.0)


def _set_inertias(mj: Any, built: MujocoModel, robot: Robot, table: dict[str, Any]) -> None:
    """The ``[plant]`` perturbation of the MuJoCo model's own link inertias, and the payload."""
    m = built.model
    bodies = [int(m.jnt_bodyid[m.dof_jntid[d]]) for d in built.dof]
    if len(set(bodies)) != len(bodies):
        raise ConfigError(f"{built.source}: two of the robot's joints move one MuJoCo body")
    model = pin.Model(robot.model)
    for i, b in enumerate(bodies):
        model.inertias[i + 1] = _body_inertia(mj, m, b)
    out = perturbed_model(
        model,
        robot.joint_names,
        robot.tool_frame,
        mass_scale=table.get("mass_scale"),
        inertia_scale=table.get("inertia_scale"),
        relative=table.get("relative"),
        seed=table.get("seed"),
    )
    for i, b in enumerate(bodies):
        _write_inertia(mj, m, b, out.inertias[i + 1])
    payload = table.get("payload")
    if payload is not None:
        _add_payload(mj, built, robot, bodies, payload)


def _add_payload(
    mj: Any, built: MujocoModel, robot: Robot, bodies: list[int], payload: Any
) -> None:
    """A point mass at the robot's tool point (plus offset), fixed to the tool's link body."""
    mass, offset = payload_mass_offset(payload)
    model, data = robot.model, robot.model.createData()
    fid = model.getFrameId(robot.tool_frame)
    joint = model.frames[fid].parentJoint
    if joint == 0:
        return  # (the tool is on the fixed base)
    q_ref = robot.reference_posture
    pin.framesForwardKinematics(model, data, robot.pinocchio_configuration(q_ref))
    world = data.oMf[fid].act(offset)
    m = built.model
    d = mj.MjData(m)
    d.qpos[built.qpos] = q_ref
    mj.mj_kinematics(m, d)
    b = bodies[joint - 1]
    local = d.xmat[b].reshape(3, 3).T @ (world - d.xpos[b])
    Y = _body_inertia(mj, m, b) + pin.Inertia(mass, local, np.zeros((3, 3)))
    _write_inertia(mj, m, b, Y)


def _set_joints(built: MujocoModel, opts: MujocoOptions, armature: np.ndarray) -> None:
    """Rotor inertia, damping and Coulomb friction of the robot's joints."""
    m, n, dof = built.model, len(built.dof), built.dof
    urdf = opts.mjcf is None
    if urdf or opts.armature is not None:
        m.dof_armature[dof] = armature
    if urdf or opts.damping is not None:
        m.dof_damping[dof] = per_joint(
            0.0 if opts.damping is None else opts.damping, n, "plant.damping"
        )
    if urdf or opts.friction is not None:
        m.dof_frictionloss[dof] = per_joint(
            0.0 if opts.friction is None else opts.friction, n, "plant.friction"
        )

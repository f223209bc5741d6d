"""Serial-arm dynamics from a URDF, through Pinocchio.

:func:`load_robot` turns a robot name, a URDF file or a URDF XML string into a :class:`Robot`,
whose methods take joint angles (one per degree of freedom, continuous joints unwrapped) and
return the terms of ``M(q) q'' + C(q, q') q' + G(q) = tau`` computed by Pinocchio's CRBA, RNEA
and ABA.
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
import pinocchio as pin

from . import _urdf
from ._arm_model import (
    check_link_inertia,
    check_mass_matrix,
    check_serial,
    cross_check,
    full_model,
    joints_to_lock,
    reduced_model,
    reference_angles,
    reference_configuration,
    second_reader,
    visual_loader,
)
from ._arm_model import joint_kind as _joint_kind
from ._grippers import chain_end_frame
from ._inertia import perturbed_model
from ._inertia import with_armature as _model_with_armature
from .errors import ConfigError, MissingMeshWarning, URDFError
from .robots import RobotOrigin, srdf_posture

__all__ = ["Robot", "load_robot"]

FloatArray = np.ndarray


class Robot:
    """A fixed-base serial arm: dynamics on joint angles.

    Every method is a pure function of its arguments (the internal Pinocchio ``Data`` is a
    scratch buffer; results are returned as fresh arrays). One instance is not thread-safe:
    use :meth:`copy` per thread.

    Coordinates: ``q`` has shape ``(dof,)``, one angle [rad] or position [m] per joint in
    :attr:`joint_names` order. Continuous joints (stored by Pinocchio as cos/sin) take and give
    unwrapped angles: ``q`` and ``q + 2 pi`` give the same dynamics.
    """

    def __init__(
        self,
        model: pin.Model,
        *,
        name: str = "robot",
        reference_posture: Sequence[float] | np.ndarray | None = None,
        visual_loader: Callable[[], pin.GeometryModel | None] | None = None,
        tool_frame: str | None = None,
        locked_joints: Sequence[str] = (),
        lock_reasons: Mapping[str, str] | None = None,
        origin: RobotOrigin | None = None,
    ) -> None:
        for j in range(1, model.njoints):
            jm = model.joints[j]
            if jm.nv != 1 or _joint_kind(jm) not in ("revolute", "prismatic", "continuous"):
                raise URDFError(
                    f"joint {model.names[j]!r} ({jm.shortname()}) is not a 1-DOF revolute, "
                    "continuous or prismatic joint; supertwist controls fixed-base serial arms"
                )
        self._model = model
        self._data = model.createData()
        self.name = name
        self._visual_loader = visual_loader
        self._visual_model: pin.GeometryModel | None = None
        self._visual_loaded = False
        self.locked_joints: tuple[str, ...] = tuple(locked_joints)
        #: locked joint -> why (``"gripper"``, ``"mimic"``, ``"requested"``, ...)
        self.lock_reasons: dict[str, str] = dict(lock_reasons or {})
        #: where the robot came from (absolute path, ROS packages, xacro arguments), or None
        self.origin: RobotOrigin | None = origin
        kinds = [_joint_kind(model.joints[j]) for j in range(1, model.njoints)]
        self._kinds = tuple(kinds)
        idx_q = np.array([model.joints[j].idx_q for j in range(1, model.njoints)], dtype=int)
        cont = np.array([k == "continuous" for k in kinds], dtype=bool)
        self._cont = cont
        self._has_cont = bool(cont.any())
        self._plain_v = np.flatnonzero(~cont)
        self._plain_q = idx_q[~cont]
        self._cont_v = np.flatnonzero(cont)
        self._cos_q = idx_q[cont]
        self._sin_q = idx_q[cont] + 1
        n = model.nv
        lower = np.full(n, -np.inf)
        upper = np.full(n, np.inf)
        lower[self._plain_v] = model.lowerPositionLimit[self._plain_q]
        upper[self._plain_v] = model.upperPositionLimit[self._plain_q]
        self._position_limits = np.column_stack([lower, upper])
        vel = np.array(model.velocityLimit, dtype=float).copy()
        eff = np.array(model.effortLimit, dtype=float).copy()
        vel[~(vel > 0)] = np.inf  # URDF 0 means "not given"
        eff[~(eff > 0)] = np.inf
        self._velocity_limits = vel
        self._effort_limits = eff
        if reference_posture is None:
            ref = np.clip(np.zeros(n), lower, upper)
        else:
            ref = self._check(reference_posture, "reference_posture")
        self._reference_posture = ref
        self._tool_frame = tool_frame or chain_end_frame(model)
        if not model.existFrame(self._tool_frame):
            raise URDFError(f"tool frame {self._tool_frame!r} does not exist in the model")

    # ------------------------------------------------------------------ description
    @property
    def model(self) -> pin.Model:
        """The underlying :class:`pinocchio.Model` (treat as read-only)."""
        return self._model

    @property
    def dof(self) -> int:
        """Number of degrees of freedom n."""
        return int(self._model.nv)

    @property
    def joint_names(self) -> list[str]:
        """Names of the n actuated joints, base to tip."""
        return [self._model.names[j] for j in range(1, self._model.njoints)]

    @property
    def joint_types(self) -> list[str]:
        """``"revolute"``, ``"continuous"`` or ``"prismatic"`` per joint."""
        return list(self._kinds)

    @property
    def continuous_mask(self) -> FloatArray:
        """Boolean mask of the continuous joints, shape (n,)."""
        return self._cont.copy()

    @property
    def position_limits(self) -> FloatArray:
        """Joint position limits, shape (n, 2): ``[:, 0]`` lower, ``[:, 1]`` upper [rad or m].

        Continuous joints have ``(-inf, inf)``.
        """
        return self._position_limits.copy()

    @property
    def velocity_limits(self) -> FloatArray:
        """Joint speed limits, shape (n,) [rad/s or m/s]; ``inf`` where the URDF gives 0."""
        return self._velocity_limits.copy()

    @property
    def effort_limits(self) -> FloatArray:
        """Joint torque/force limits, shape (n,) [N m or N]; ``inf`` where the URDF gives 0."""
        return self._effort_limits.copy()

    @property
    def reference_posture(self) -> FloatArray:
        """A sensible posture, shape (n,): the SRDF reference of a named robot, else zeros."""
        return self._reference_posture.copy()

    @property
    def tool_frame(self) -> str:
        """Name of the frame at the end of the chain (payload and end-effector path)."""
        return self._tool_frame

    @property
    def armature(self) -> FloatArray:
        """Rotor inertia of each joint [kg m^2] (``model.armature``; 0 unless declared)."""
        return np.array(self._model.armature, dtype=float)

    @property
    def total_mass(self) -> float:
        """Mass of the moving links [kg]."""
        return float(sum(self._model.inertias[j].mass for j in range(1, self._model.njoints)))

    @property
    def visual_model(self) -> pin.GeometryModel | None:
        """Visual geometry (meshes), loaded on first use; None when unavailable."""
        if not self._visual_loaded:
            self._visual_loaded = True
            if self._visual_loader is not None:
                self._visual_model = self._visual_loader()
        return self._visual_model

    def __repr__(self) -> str:
        return f"Robot({self.name!r}, dof={self.dof}, joints={self.joint_names})"

    def __getstate__(self) -> dict[str, Any]:
        """Pickle the dynamics; the visual geometry is not sent (it loads lazily, from files).

        A robot unpickled in another process has the same model, limits and joint map; its
        :attr:`visual_model` is the one loaded before pickling, or None.
        """
        state = self.__dict__.copy()
        state["_visual_loader"] = None
        state["_visual_loaded"] = True
        state["_visual_model"] = None
        state.pop("_data", None)
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._data = self._model.createData()

    # ------------------------------------------------------------------ coordinates
    def _check(self, x: Any, what: str, n: int | None = None) -> FloatArray:
        n = self.dof if n is None else n
        arr = np.asarray(x, dtype=float)
        if arr.shape != (n,):
            hint = ""
            if self._has_cont and arr.shape == (self._model.nq,):
                hint = (
                    f": this looks like a Pinocchio configuration (model.nq = {self._model.nq}: "
                    "each continuous joint is stored as cos, sin); pass joint angles, or "
                    "convert with robot.config_to_q(q_pin)"
                )
            raise ConfigError(
                f"{what} must have shape ({n},), one value per joint of {self.name} "
                f"({', '.join(self.joint_names)}); got shape {arr.shape}{hint}"
            )
        if not np.all(np.isfinite(arr)):
            bad = [self.joint_names[i] for i in np.flatnonzero(~np.isfinite(arr))]
            raise ConfigError(f"{what} has non-finite values at joints {bad}: {arr}")
        return arr

    def q_to_config(self, q: Any) -> FloatArray:
        """Joint angles (n,) -> the Pinocchio configuration (``model.nq``,) for raw Pinocchio calls.

        With continuous joints ``robot.model.nq > robot.dof`` (Pinocchio stores each as cos,
        sin), so ``pin.crba(robot.model, data, q)`` needs ``robot.q_to_config(q)``, not ``q``;
        velocities and torques keep one entry per joint (``model.nv == robot.dof``).
        """
        return self.to_pinocchio(q)

    def config_to_q(self, q_pin: Any, near: Any = None) -> FloatArray:
        """Pinocchio configuration (``model.nq``,) -> joint angles (n,): :meth:`from_pinocchio`."""
        return self.from_pinocchio(q_pin, near)

    def to_pinocchio(self, q: Any) -> FloatArray:
        """Joint angles (n,) -> Pinocchio configuration (nq,) (cos/sin for continuous joints)."""
        q = self._check(q, "q")
        return self._to_pin(q)

    @property
    def has_continuous_joints(self) -> bool:
        """True when some joint is continuous (its Pinocchio configuration is cos/sin)."""
        return self._has_cont

    def pinocchio_configuration(self, q: FloatArray) -> FloatArray:
        """:meth:`to_pinocchio` without input checks, for hot loops (q: float64 (n,))."""
        return self._to_pin(q)

    def _to_pin(self, q: FloatArray) -> FloatArray:
        if not self._has_cont:
            return q
        out = np.empty(self._model.nq)
        out[self._plain_q] = q[self._plain_v]
        th = q[self._cont_v]
        out[self._cos_q] = np.cos(th)
        out[self._sin_q] = np.sin(th)
        return out

    def from_pinocchio(self, q_pin: Any, near: Any = None) -> FloatArray:
        """Pinocchio configuration (nq,) -> joint angles (n,).

        Args:
            q_pin: configuration, shape (nq,).
            near: optional angles (n,); continuous joints are unwrapped to the nearest
                equivalent of ``near`` (else to (-pi, pi]).
        """
        q_pin = np.asarray(q_pin, dtype=float)
        if q_pin.shape != (self._model.nq,):
            raise ConfigError(f"q_pin must have shape ({self._model.nq},), got {q_pin.shape}")
        out = np.empty(self.dof)
        out[self._plain_v] = q_pin[self._plain_q]
        th = np.arctan2(q_pin[self._sin_q], q_pin[self._cos_q])
        if near is not None:
            ref = self._check(near, "near")[self._cont_v]
            th = ref + np.remainder(th - ref + np.pi, 2 * np.pi) - np.pi
        out[self._cont_v] = th
        return out

    # ------------------------------------------------------------------ dynamics
    def mass_matrix(self, q: Any) -> FloatArray:
        """Joint-space inertia matrix M(q), shape (n, n), full and symmetric (CRBA)."""
        qp = self._to_pin(self._check(q, "q"))
        M = pin.crba(self._model, self._data, qp)
        return np.array(np.triu(M) + np.triu(M, 1).T)

    def coriolis_matrix(self, q: Any, v: Any) -> FloatArray:
        """Coriolis matrix C(q, v), shape (n, n): Christoffel form, M' - 2C skew-symmetric."""
        qp = self._to_pin(self._check(q, "q"))
        return np.array(pin.computeCoriolisMatrix(self._model, self._data, qp, self._check(v, "v")))

    def gravity_vector(self, q: Any) -> FloatArray:
        """Generalized gravity G(q), shape (n,) [N m]."""
        qp = self._to_pin(self._check(q, "q"))
        return np.array(pin.computeGeneralizedGravity(self._model, self._data, qp))

    def bias_forces(self, q: Any, v: Any) -> FloatArray:
        """C(q, v) v + G(q), shape (n,)."""
        qp = self._to_pin(self._check(q, "q"))
        return np.array(pin.nonLinearEffects(self._model, self._data, qp, self._check(v, "v")))

    def inverse_dynamics(self, q: Any, v: Any, a: Any) -> FloatArray:
        """Torque M a + C v + G for (q, v, a) (RNEA), shape (n,)."""
        qp = self._to_pin(self._check(q, "q"))
        return np.array(
            pin.rnea(self._model, self._data, qp, self._check(v, "v"), self._check(a, "a"))
        )

    def forward_dynamics(self, q: Any, v: Any, tau: Any) -> FloatArray:
        """Acceleration M^-1 (tau - C v - G) (ABA), shape (n,)."""
        qp = self._to_pin(self._check(q, "q"))
        return np.array(
            pin.aba(self._model, self._data, qp, self._check(v, "v"), self._check(tau, "tau"))
        )

    def frame_position(self, q: Any, frame: str | None = None) -> FloatArray:
        """World position (3,) [m] of ``frame`` (default: the tool frame) at ``q``."""
        fid = self._model.getFrameId(frame or self._tool_frame)
        if fid >= self._model.nframes:
            raise ConfigError(f"unknown frame {frame!r}")
        qp = self._to_pin(self._check(q, "q"))
        pin.framesForwardKinematics(self._model, self._data, qp)
        return np.array(self._data.oMf[fid].translation)

    # ------------------------------------------------------------------ variants
    def copy(self) -> Robot:
        """An independent Robot (own model and data) with the same parameters."""
        return self.with_model(pin.Model(self._model), name=self.name)

    def with_model(self, model: pin.Model, *, name: str | None = None) -> Robot:
        """A Robot with the same metadata over another model of the same structure."""
        r = Robot(
            model,
            name=name or self.name,
            reference_posture=self._reference_posture,
            visual_loader=self._visual_loader,
            tool_frame=self._tool_frame,
            locked_joints=self.locked_joints,
            lock_reasons=self.lock_reasons,
            origin=self.origin,
        )
        return r

    def with_armature(self, armature: float | Sequence[float] | Mapping[str, float]) -> Robot:
        """A new Robot whose joints carry the rotor inertia ``armature`` [kg m^2].

        URDFs have no field for the rotor inertia reflected through a gearbox (the motor's
        rotor inertia times the gear ratio squared); this sets it: ``M(q)`` becomes
        ``M0(q) + diag(armature)`` in every method (Pinocchio's CRBA, RNEA and ABA).

        Args:
            armature: one value for every joint, one per joint, or ``{joint_name: value}``
                (joints left out get 0); each >= 0 [kg m^2]. It replaces the current one.

        Raises:
            ConfigError: a negative or non-finite value, another length, an unknown joint.
        """
        model = _model_with_armature(self._model, self.joint_names, armature)
        return self.with_model(model, name=self.name)

    def perturbed(
        self,
        mass_scale: float | Sequence[float] | Mapping[str, float] | None = None,
        inertia_scale: float | Sequence[float] | Mapping[str, float] | None = None,
        payload: float | tuple[float, Sequence[float]] | None = None,
        relative: float | None = None,
        seed: int | None = None,
    ) -> Robot:
        """A new, independent Robot with altered inertial parameters (to serve as a true plant).

        See :func:`supertwist.uncertainty.perturb` for the meaning of each argument.
        """
        model = perturbed_model(
            self._model,
            self.joint_names,
            self._tool_frame,
            mass_scale=mass_scale,
            inertia_scale=inertia_scale,
            payload=payload,
            relative=relative,
            seed=seed,
        )
        return self.with_model(model, name=f"{self.name} (perturbed)")


def load_robot(
    source: str | os.PathLike[str],
    lock_joints: Sequence[str] | None = None,
    gravity: float = 9.81,
    *,
    tip: str | None = None,
    mesh_roots: Sequence[str | os.PathLike[str]] = (),
    package_dirs: Sequence[str | os.PathLike[str]] = (),
    xacro_args: Mapping[str, Any] | None = None,
    armature: float | Sequence[float] | Mapping[str, float] | None = None,
) -> Robot:
    """Load a fixed-base serial arm.

    Args:
        source: an example-robot-data name (see :func:`supertwist.available_robots`), a path to
            a ``.urdf`` or ``.xacro`` file, or a URDF XML string.
        lock_joints: joints to lock at the reference posture: names or glob patterns
            (``"*finger*"``), each matching a joint. ``None``: the gripper found by structure
            (:mod:`supertwist._grippers`). An explicit list replaces that rule; ``<mimic>``
            joints are always locked (they are no independent degrees of freedom).
        gravity: magnitude of gravity [m/s^2] along world -z.
        tip: name of a frame (link); keeps the chain from the base to that frame, locks every
            other joint, and makes it the tool frame. This is how to take a serial arm out of
            a tree. Default tool: the flange side of a locked gripper (a frame named like a
            tool, else the flange link), else the frame at the end of the chain.
        mesh_roots: extra folders meshes may come from. A mesh must resolve inside the
            URDF's folder, a ROS package it uses, ``package_dirs``, example-robot-data or
            ``$SUPERTWIST_MESH_ROOTS``, and be a regular file of at most 64 MiB; others are
            not loaded (a :class:`~supertwist.MissingMeshWarning` names the roots).
        package_dirs: folders searched first for the ROS packages of ``package://`` URIs and
            of a xacro's ``$(find pkg)``; then the folders above the file (the nearest
            ``package.xml`` naming the package), ``$ROS_PACKAGE_PATH`` and
            ``$AMENT_PREFIX_PATH`` (:mod:`supertwist.robots.packages`).
        xacro_args: arguments of a xacro file (``<xacro:arg>``), e.g. ``{"prefix": "L_"}``;
            needs the ``xacro`` extra.
        armature: rotor inertia per joint [kg m^2] (:meth:`Robot.with_armature`); None: 0.

    Returns:
        The Robot (missing meshes only warn: dynamics do not need them).

    Raises:
        URDFError: an unreadable or invalid URDF or xacro, impossible inertial parameters or
            ones Pinocchio read differently from a second reader (naming the link and value),
            a singular inertia matrix, a tree that is not serial (naming the branching joint),
            a floating base, unknown joint or frame names.
        UnknownRobotError: a name that is neither built in nor a file.
    """
    if not (np.isfinite(gravity) and gravity >= 0):
        raise ConfigError(f"gravity must be a finite magnitude >= 0 [m/s^2], got {gravity}")
    src = _urdf.resolve_source(source, package_dirs, xacro_args)
    info = _urdf.validate(src)
    links = second_reader(src)
    for link_name, inertial in links.items():
        check_link_inertia(link_name, inertial, src.label)
    full = full_model(src, gravity)
    cross_check(full, links, src.label)
    plan = joints_to_lock(full, src, info, lock_joints, tip)
    locked_ids = [full.getJointId(nm) for nm in plan.locked]
    check_serial(full, set(locked_ids), src.label)
    if len(locked_ids) == full.njoints - 1:
        raise URDFError("every joint is locked: nothing is left to control", source=src.label)

    posture = srdf_posture(src.entry)
    q_ref_full = reference_configuration(full, posture)
    model = reduced_model(full, locked_ids, q_ref_full, info.name)
    ref = reference_angles(full, model, q_ref_full)
    check_mass_matrix(model, src.label)
    resolved, missing = _checked_meshes(src, info, mesh_roots)
    name = src.entry.name if src.entry is not None else info.name
    origin = RobotOrigin(
        src.entry.name if src.entry is not None else str(src.path or src.label),
        {k: str(v) for k, v in src.search.found.items()},
        src.xacro_args,
    )
    robot = Robot(model, name=name, reference_posture=ref, tool_frame=plan.tool_frame,
                  visual_loader=visual_loader(src, missing, locked_ids, q_ref_full, resolved),
                  locked_joints=plan.locked, lock_reasons=plan.reasons, origin=origin)  # fmt: skip
    return robot if armature is None else robot.with_armature(armature)


def _checked_meshes(
    src: _urdf.URDFSource, info: _urdf.URDFInfo, mesh_roots: Sequence[str | os.PathLike[str]]
) -> tuple[dict[str, str], list[str]]:
    """The meshes that may be loaded; a MissingMeshWarning for the others (naming the roots)."""
    resolved, missing = _urdf.check_meshes(src, info, mesh_roots)
    if missing:
        warnings.warn(
            f"{src.label}: {len(missing)} mesh file(s) not found or refused (first: "
            f"{missing[0]}); dynamics are unaffected, the 3D view will use primitive shapes",
            MissingMeshWarning,
            stacklevel=3,
        )
    return resolved, missing

"""Perturbed plants: the "true" robot that differs from the nominal model.

Link ``i`` is the body moved by joint ``i`` together with everything rigidly fixed to it (after
locking, Pinocchio merges those inertias).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from .errors import ConfigError

if TYPE_CHECKING:
    from .robot import Robot

__all__ = ["perturb"]

Scale = float | Sequence[float] | Mapping[str, float] | None


def _per_joint(robot: Robot, value: Scale, what: str) -> np.ndarray:
    n = robot.dof
    if value is None:
        return np.ones(n)
    if isinstance(value, Mapping):
        unknown = [k for k in value if k not in robot.joint_names]
        if unknown:
            raise ConfigError(
                f"{what}: unknown joint(s) {unknown}; keys are joint names {robot.joint_names}"
            )
        out = np.ones(n)
        for k, s in value.items():
            out[robot.joint_names.index(k)] = float(s)
    else:
        arr = np.asarray(value, dtype=float)
        if arr.ndim == 0:
            out = np.full(n, float(arr))
        elif arr.shape == (n,):
            out = arr.copy()
        else:
            raise ConfigError(
                f"{what} must be a number, one value per joint ({n}) or a mapping joint name -> "
                f"value; got shape {arr.shape}"
            )
    if not np.all(np.isfinite(out)) or np.any(out <= 0):
        raise ConfigError(f"{what} must be finite and > 0 (a factor), got {out}")
    return out


def perturb(
    robot: Robot,
    *,
    mass_scale: Scale = None,
    inertia_scale: Scale = None,
    payload: float | tuple[float, Sequence[float]] | None = None,
    relative: float | None = None,
    seed: int | None = None,
) -> Robot:
    """Return a new, independent Robot whose inertial parameters differ from ``robot``'s.

    The steps are applied in this order, each keeping every link physically valid (mass > 0,
    rotational inertia positive semi-definite and satisfying the triangle inequality):

    Args:
        robot: the nominal robot (left unchanged).
        mass_scale: factor on each link's mass, center of mass and rotational inertia about it
            unchanged. A number (all links), a sequence of n factors, or {joint_name: factor}.
        inertia_scale: factor on each link's rotational inertia about its center of mass.
        payload: a point mass at the tool frame: ``m`` [kg], or ``(m, offset)`` with an offset
            [m] (3,) in the tool frame.
        relative: a random relative perturbation r in [0, 1): every link's mass is multiplied by
            1 + U(-r, r), each center-of-mass coordinate by 1 + U(-r, r), and the rotational
            inertia by 1 + U(-r, r) after a random rotation of its principal axes by at most r rad.
        seed: seed of the random draw (``relative``); the same seed gives the same plant.

    Returns:
        The perturbed robot.
    """
    ms = _per_joint(robot, mass_scale, "mass_scale")
    is_ = _per_joint(robot, inertia_scale, "inertia_scale")
    model = pin.Model(robot.model)
    for i in range(robot.dof):
        j = i + 1
        Y = model.inertias[j]
        model.inertias[j] = pin.Inertia(Y.mass * ms[i], Y.lever.copy(), Y.inertia * is_[i])
    if relative is not None:
        r = float(relative)
        if not (0.0 <= r < 1.0):
            raise ConfigError(f"relative must be in [0, 1), got {relative}")
        rng = np.random.default_rng(seed)
        for j in range(1, model.njoints):
            Y = model.inertias[j]
            mass = Y.mass * (1.0 + rng.uniform(-r, r))
            lever = Y.lever * (1.0 + rng.uniform(-r, r, size=3))
            axis = rng.normal(size=3)
            axis *= rng.uniform(0.0, r) / max(float(np.linalg.norm(axis)), 1e-12)
            R = pin.exp3(axis)
            inertia = (1.0 + rng.uniform(-r, r)) * (R @ Y.inertia @ R.T)
            model.inertias[j] = pin.Inertia(mass, lever, 0.5 * (inertia + inertia.T))
    if payload is not None:
        if isinstance(payload, tuple | list):
            mass, offset = float(payload[0]), np.asarray(payload[1], dtype=float)
        else:
            mass, offset = float(payload), np.zeros(3)
        if not np.isfinite(mass) or mass < 0 or offset.shape != (3,):
            raise ConfigError(
                f"payload must be a mass >= 0 [kg] or (mass, (x, y, z)), got {payload}"
            )
        frame = model.frames[model.getFrameId(robot.tool_frame)]
        where = frame.placement.act(offset)
        model.inertias[frame.parentJoint] += pin.Inertia(mass, where, np.zeros((3, 3)))
    return robot.with_model(model, name=f"{robot.name} (perturbed)")

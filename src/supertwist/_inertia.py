"""Altered inertial parameters of a Pinocchio model: the arithmetic behind perturbed plants.

This module works on a :class:`pinocchio.Model` and the names of its joints only; it knows
nothing of :class:`~supertwist.Robot`, so that :meth:`Robot.perturbed
<supertwist.Robot.perturbed>` and :func:`supertwist.uncertainty.perturb` can both use it without
an import cycle. Link ``i`` is the body moved by joint ``i`` together with everything rigidly
fixed to it.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import pinocchio as pin

from .errors import ConfigError

__all__ = ["Scale", "armature_values", "payload_mass_offset", "perturbed_model", "with_armature"]

#: a factor for every link, one per joint, or {joint_name: factor}; None means 1
Scale = float | Sequence[float] | Mapping[str, float] | None


def _per_joint(
    joint_names: Sequence[str], value: Scale, what: str, fill: float = 1.0, positive: bool = True
) -> np.ndarray:
    names = list(joint_names)
    n = len(names)
    if value is None:
        return np.full(n, fill)
    if isinstance(value, Mapping):
        unknown = [k for k in value if k not in names]
        if unknown:
            raise ConfigError(f"{what}: unknown joint(s) {unknown}; keys are joint names {names}")
        out = np.full(n, fill)
        for k, s in value.items():
            out[names.index(k)] = float(s)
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
    if not np.all(np.isfinite(out)) or np.any(out <= 0 if positive else out < 0):
        kind = "> 0 (a factor)" if positive else ">= 0"
        raise ConfigError(f"{what} must be finite and {kind}, got {out}")
    return out


def armature_values(joint_names: Sequence[str], armature: Scale, what: str) -> np.ndarray:
    """Rotor inertia per joint [kg m^2] from a number, one per joint or ``{joint: value}``.

    Joints a mapping leaves out get 0.

    Raises:
        ConfigError: a negative or non-finite value, another length, an unknown joint name.
    """
    return _per_joint(joint_names, armature, what, fill=0.0, positive=False)


def with_armature(
    model: pin.Model, joint_names: Sequence[str], armature: Scale, what: str = "armature"
) -> pin.Model:
    """A copy of ``model`` whose rotor inertia (``model.armature``) is ``armature`` [kg m^2].

    Pinocchio adds ``model.armature`` to the diagonal of the joint-space inertia in CRBA and
    honours it in RNEA and ABA: ``M(q)`` becomes ``M0(q) + diag(armature)``.
    """
    out = pin.Model(model)
    out.armature = armature_values(joint_names, armature, what)
    return out


def _randomize(model: pin.Model, relative: float, seed: int | None) -> None:
    """Draw the ``relative`` perturbation of every link of ``model`` in place."""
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


def payload_mass_offset(
    payload: float | tuple[float, Sequence[float]],
) -> tuple[float, np.ndarray]:
    """``(mass [kg], offset [m] (3,))`` of a payload given as ``m`` or ``(m, offset)``.

    Raises:
        ConfigError: not a mass >= 0, or an offset that is not 3 numbers.
    """
    if isinstance(payload, tuple | list):
        mass, offset = float(payload[0]), np.asarray(payload[1], dtype=float)
    else:
        mass, offset = float(payload), np.zeros(3)
    if not np.isfinite(mass) or mass < 0 or offset.shape != (3,):
        raise ConfigError(f"payload must be a mass >= 0 [kg] or (mass, (x, y, z)), got {payload}")
    return mass, offset


def _add_payload(
    model: pin.Model, tool_frame: str, payload: float | tuple[float, Sequence[float]]
) -> None:
    """Attach a point mass at ``tool_frame`` (plus an optional offset) to ``model`` in place."""
    mass, offset = payload_mass_offset(payload)
    frame = model.frames[model.getFrameId(tool_frame)]
    where = frame.placement.act(offset)
    model.inertias[frame.parentJoint] += pin.Inertia(mass, where, np.zeros((3, 3)))


def perturbed_model(
    model: pin.Model,
    joint_names: Sequence[str],
    tool_frame: str,
    *,
    mass_scale: Scale = None,
    inertia_scale: Scale = None,
    payload: float | tuple[float, Sequence[float]] | None = None,
    relative: float | None = None,
    seed: int | None = None,
) -> pin.Model:
    """A copy of ``model`` with altered inertial parameters (``model`` is left unchanged).

    The arguments after ``tool_frame`` are those of :func:`supertwist.uncertainty.perturb`,
    applied in the same order (scales, random perturbation, payload).

    Args:
        model: the nominal model, one 1-DOF joint per link.
        joint_names: the names of the model's moving joints, base to tip (keys of a mapping
            scale).
        tool_frame: the frame at which ``payload`` is attached.
        mass_scale: factor on each link's mass.
        inertia_scale: factor on each link's rotational inertia about its center of mass.
        payload: ``m`` [kg] or ``(m, offset)`` with an offset [m] (3,) in the tool frame.
        relative: a random relative perturbation in [0, 1).
        seed: seed of the random draw.

    Returns:
        The perturbed model.

    Raises:
        ConfigError: an invalid factor, ``relative`` or payload.
    """
    ms = _per_joint(joint_names, mass_scale, "mass_scale")
    is_ = _per_joint(joint_names, inertia_scale, "inertia_scale")
    out = pin.Model(model)
    for i in range(len(ms)):
        j = i + 1
        Y = out.inertias[j]
        out.inertias[j] = pin.Inertia(Y.mass * ms[i], Y.lever.copy(), Y.inertia * is_[i])
    if relative is not None:
        _randomize(out, relative, seed)
    if payload is not None:
        _add_payload(out, tool_frame, payload)
    return out

"""The URDF's joint friction as a plant disturbance: ``[[disturbances]] type = "urdf-friction"``.

A URDF's ``<dynamics damping="..." friction="..."/>`` gives each joint a viscous coefficient
[N m s/rad] and a Coulomb torque [N m]; Pinocchio reads them into ``model.damping`` and
``model.friction`` and the forward dynamics ignores them. This term makes them the plant's
nominal friction, scaled, plus any added friction:

.. code-block:: toml

    [[disturbances]]
    type = "urdf-friction"
    source = "panda"         # the robot whose URDF holds the values (as [robot] source)
    scale = 1.0              # factor on the URDF values, >= 0
    viscous = 0.0            # added viscous coefficient [N m s/rad], number or one per joint
    coulomb = 0.0            # added Coulomb torque [N m], number or one per joint

The torque is ``-(b v + c tanh(v / v_smooth))`` with ``b = scale damping + viscous`` and
``c = scale friction + coulomb`` (:class:`~supertwist.sim.Friction`). Like ``"auto"`` gains, the
term is resolved when the scenario is built: the resolved configuration (``scenario.toml``)
holds a plain ``friction`` term with these ``b`` and ``c``, so derived gains account for it and
the file reruns without reading the URDF again.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..errors import ConfigError, MissingMeshWarning
from ..params import STR, Param, Spec, list_of, num
from ..robot import load_robot
from .disturbances import DISTURBANCES, Friction

__all__ = ["URDFFriction", "urdf_friction_values"]


def urdf_friction_values(
    source: str, lock_joints: Sequence[str] | None = None, n: int | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """The ``(damping, friction)`` of each actuated joint of a URDF, from Pinocchio's model.

    Args:
        source: robot name, URDF path or URDF XML (as ``[robot] source``).
        lock_joints: joints locked as in ``[robot] lock_joints`` (None: the default rule).
        n: expected number of joints (checked when given).

    Returns:
        ``(damping [N m s/rad], friction [N m])``, each of shape (n,).

    Raises:
        ConfigError: the robot has another number of joints than ``n``.
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MissingMeshWarning)
        robot = load_robot(source, lock_joints=lock_joints)
    damping = np.array(robot.model.damping, dtype=float)
    friction = np.array(robot.model.friction, dtype=float)
    if n is not None and damping.shape != (n,):
        raise ConfigError(
            f"urdf-friction: {source!r} has {damping.shape[0]} joints, the scenario {n}"
        )
    return damping, friction


@DISTURBANCES.register("urdf-friction", "the URDF's <dynamics damping friction>, scaled, + added")
class URDFFriction(Friction):
    """Joint friction from the URDF's ``<dynamics>`` values, scaled, plus added friction.

    Args:
        n: number of joints.
        source: robot name, URDF path or URDF XML whose ``<dynamics>`` values are read.
        lock_joints: as ``[robot] lock_joints`` (None: the default rule).
        scale: factor on the URDF values, >= 0.
        viscous: added viscous coefficient [N m s/rad], >= 0 (number or one per joint).
        coulomb: added Coulomb torque [N m], >= 0 (number or one per joint).
        v_smooth: Coulomb smoothing velocity [rad/s], > 0.
    """

    spec = Spec(
        Param("source", STR, "robot name, URDF path or URDF XML whose <dynamics> are read"),
        Param("lock_joints", STR | list_of(STR), "as [robot] lock_joints (not set: the default "
              "rule)", "", None),
        Param("scale", num(0), "factor on the URDF's values", "", 1.0),
        *Friction.spec.params,
    )  # fmt: skip

    def __init__(
        self,
        n: int,
        source: str,
        lock_joints: Sequence[str] | None = None,
        scale: float = 1.0,
        viscous: Any = 0.0,
        coulomb: Any = 0.0,
        v_smooth: float = 1e-3,
    ) -> None:
        if not (np.isfinite(scale) and scale >= 0):
            raise ConfigError(f"urdf-friction scale must be finite and >= 0, got {scale}")
        damping, friction = urdf_friction_values(str(source), lock_joints, n)
        added = Friction(n, viscous, coulomb, v_smooth)
        super().__init__(
            n, scale * damping + added.viscous, scale * friction + added.coulomb, v_smooth
        )
        self.source = str(source)

    def to_config(self) -> dict[str, Any]:
        """The resolved table: a plain ``friction`` term with the URDF's values read in."""
        return Friction.to_config(self) | {"type": "friction"}

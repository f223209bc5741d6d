"""The plant engines and the ``[plant]`` keys that choose and shape them.

``engine = "pinocchio"`` (the default) is :class:`~supertwist.sim.plant.Plant`: Pinocchio's
ABA integrated by RK4 at ``control_period / plant_substeps``. ``engine = "mujoco"`` is
:class:`~supertwist.sim.mujoco_plant.MujocoPlant`, built from the robot's URDF or from
``mjcf = PATH``. The keys besides the perturbation (``mass_scale``, ``inertia_scale``,
``payload``, ``relative``, ``seed``), all optional:

.. code-block:: toml

    [plant]
    engine = "mujoco"          # or "pinocchio"
    armature = 0.1             # rotor inertia [kg m^2], number or one per joint
    damping = 1.0              # viscous damping [N m s/rad], number or one per joint
    friction = 0.0             # Coulomb friction [N m], number or one per joint
    stops = true               # the URDF (or MJCF) position limits act as stops
    actuator_bandwidth = 300   # first-order torque lag [Hz] (absent: none)
    actuator_delay = 1         # delay of whole control periods (0: none)
    # MuJoCo only
    timestep = 1e-4            # MuJoCo step [s] (default control_period / plant_substeps)
    integrator = "RK4"         # or "implicitfast", "implicit", "Euler"
    collisions = false         # contacts (the URDF's collision geometry, or the MJCF's)
    mjcf = "vendor/panda.xml"  # the plant from an MJCF instead of the URDF
    mjcf_joints = ["joint1", "joint2"]   # the MJCF's joint of each robot joint (default: same)
    mjcf_lock = ["finger_joint1"]        # the MJCF's joints to remove (fixed at their zero)

For the URDF (either engine), ``armature`` replaces the model's rotor inertia and ``damping``
and ``friction`` default to 0 (as the URDF's ``<dynamics>`` values are ignored by the dynamics:
the ``urdf-friction`` disturbance is how to use them). For an MJCF, each of the three replaces
the MJCF's own values when given and leaves them otherwise.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from ..errors import ConfigError
from .joint_model import Actuator, JointModel, per_joint
from .mujoco_model import INTEGRATORS, MujocoOptions, build_mujoco_model
from .plant import Plant

if TYPE_CHECKING:
    from ..robot import Robot
    from .mujoco_plant import MujocoPlant
    from .spec import SimSpec

__all__ = [
    "ENGINES",
    "MUJOCO_KEYS",
    "PLANT_ENGINE_KEYS",
    "PlantOptions",
    "make_plant",
    "plant_options",
    "resolve_plant_table",
    "with_armature",
]

#: the plant engines
ENGINES = ("pinocchio", "mujoco")
#: the keys only the MuJoCo engine reads
MUJOCO_KEYS = ("timestep", "integrator", "collisions", "mjcf", "mjcf_joints", "mjcf_lock")
#: the ``[plant]`` keys of this module (besides the perturbation's)
PLANT_ENGINE_KEYS = (
    "engine", "armature", "damping", "friction", "stops", "actuator_bandwidth",
    "actuator_delay", *MUJOCO_KEYS,
)  # fmt: skip


@dataclass(frozen=True)
class PlantOptions:
    """The engine keys of a ``[plant]`` table, checked (see the module's keys)."""

    engine: str = "pinocchio"
    armature: Any = None
    damping: Any = None
    friction: Any = None
    stops: bool = True
    actuator_bandwidth: float | None = None
    actuator_delay: int = 0
    timestep: float | None = None
    integrator: str = "RK4"
    collisions: bool = False
    mjcf: str | None = None
    mjcf_joints: tuple[str, ...] | None = None
    mjcf_lock: tuple[str, ...] = ()

    def mujoco(self, timestep: float) -> MujocoOptions:
        """The MuJoCo build options, at ``timestep`` [s] unless the table gives one."""
        return MujocoOptions(
            timestep=self.timestep or timestep,
            integrator=self.integrator,
            mjcf=self.mjcf,
            mjcf_joints=self.mjcf_joints,
            mjcf_lock=self.mjcf_lock,
            armature=self.armature,
            damping=self.damping,
            friction=self.friction,
            stops=self.stops,
            collisions=self.collisions,
        )


def plant_options(table: dict[str, Any]) -> PlantOptions:
    """The engine keys of a ``[plant]`` table (types are the schema's), their combination checked.

    Raises:
        ConfigError: an unknown engine or integrator, a MuJoCo key with the Pinocchio engine,
            an actuator value out of range.
    """
    engine = str(table.get("engine", "pinocchio"))
    if engine not in ENGINES:
        raise ConfigError(f"plant.engine must be one of {list(ENGINES)}, got {engine!r}")
    if engine != "mujoco":
        given = [k for k in MUJOCO_KEYS if k in table]
        if given:
            raise ConfigError(
                f"plant.{given[0]} applies to the MuJoCo engine only: "
                'add plant.engine = "mujoco" (or remove the key)'
            )
    integrator = str(table.get("integrator", "RK4"))
    if integrator not in INTEGRATORS:
        raise ConfigError(
            f"plant.integrator must be one of {list(INTEGRATORS)}, got {integrator!r}"
        )
    bw = table.get("actuator_bandwidth")
    delay = table.get("actuator_delay", 0)
    Actuator(1, bandwidth=bw, delay=delay)  # (checks the values)
    ts = table.get("timestep")
    if ts is not None and not (np.isfinite(ts) and ts > 0):
        raise ConfigError(f"plant.timestep must be > 0 [s], got {ts!r}")
    joints, lock = table.get("mjcf_joints"), table.get("mjcf_lock", ())
    return PlantOptions(
        engine=engine,
        armature=table.get("armature"),
        damping=table.get("damping"),
        friction=table.get("friction"),
        stops=bool(table.get("stops", True)),
        actuator_bandwidth=None if bw is None else float(bw),
        actuator_delay=int(delay),
        timestep=None if ts is None else float(ts),
        integrator=integrator,
        collisions=bool(table.get("collisions", False)),
        mjcf=None if table.get("mjcf") is None else str(table["mjcf"]),
        mjcf_joints=None if joints is None else tuple(str(x) for x in joints),
        mjcf_lock=tuple(str(x) for x in ([lock] if isinstance(lock, str) else lock)),
    )


def with_armature(plant: Robot, table: dict[str, Any]) -> Robot:
    """``plant`` with ``plant.armature`` as its model's rotor inertia (the same robot if absent).

    Raises:
        ConfigError: not a number >= 0 or one per joint.
    """
    if table.get("armature") is None:
        return plant
    model = pin.Model(plant.model)
    model.armature = per_joint(table["armature"], plant.dof, "plant.armature")
    return plant.with_model(model, name=plant.name)


def resolve_plant_table(table: dict[str, Any], robot: Robot, source: str) -> dict[str, Any]:
    """The ``[plant]`` table as a scenario records it: checked, ``engine`` named, paths absolute.

    With the MuJoCo engine the model is compiled once here, so that an MJCF whose joints do not
    match the robot's, or a missing ``mujoco`` package, fail before anything runs.

    Args:
        table: the ``[plant]`` table.
        robot: the nominal robot.
        source: the ``[robot] source``.

    Raises:
        ConfigError: see :func:`plant_options` and
            :func:`~supertwist.sim.mujoco_model.build_mujoco_model`.
    """
    opts = plant_options(table)
    n = robot.dof
    for key in ("damping", "friction"):
        if table.get(key) is not None:
            per_joint(table[key], n, f"plant.{key}")
    out = dict(table)
    out["engine"] = opts.engine
    if opts.mjcf is not None:
        out["mjcf"] = str(Path(opts.mjcf).expanduser().resolve())
    if opts.engine == "mujoco":
        arm = with_armature(robot, table).model.armature
        build_mujoco_model(robot, source, out, plant_options(out).mujoco(1e-3), arm)
    return out


def make_plant(scenario: SimSpec) -> Plant | MujocoPlant:
    """The plant engine of a run, in the state it starts from.

    Args:
        scenario: what runs (its ``plant_config``, true plant robot, disturbance, timing).

    Returns:
        A :class:`~supertwist.sim.plant.Plant` or a
        :class:`~supertwist.sim.mujoco_plant.MujocoPlant`, at (q0, v0).
    """
    sc = scenario
    table = dict(getattr(sc, "plant_config", None) or {})
    opts = plant_options(table)
    robot, sub = sc.plant, int(sc.plant_substeps)
    n = robot.dof
    act = None
    if opts.actuator_bandwidth is not None or opts.actuator_delay > 0 or opts.engine == "mujoco":
        act = Actuator(
            n, sub, opts.actuator_bandwidth, opts.actuator_delay, limits=robot.effort_limits
        )
    plant: Plant | MujocoPlant
    if opts.engine == "pinocchio":
        joints = JointModel(robot, opts.damping or 0.0, opts.friction or 0.0, opts.stops)
        plant = Plant(robot, sc.disturbance, joints=joints, actuator=act)
    else:
        from .mujoco_plant import MujocoPlant

        h = float(sc.control_period) / sub
        spec = sc.robot_spec
        built = build_mujoco_model(
            sc.robot, str(spec["source"]), table, opts.mujoco(h), robot.model.armature
        )
        plant = MujocoPlant(built, robot, sc.disturbance, actuator=act)
    plant.set_state(np.asarray(sc.q0, dtype=float), np.asarray(sc.v0, dtype=float))
    return plant

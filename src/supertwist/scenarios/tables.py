"""The fixed tables of a scenario file, declared once: top level, robot, plant, initial.

The component tables (``[observer]``, ``[surface]``, ``[controller]``, ``[trajectory]``,
``[[disturbances]]``) are declared by their components' own specs, ``[sensor]`` by
:class:`~supertwist.sim.sensor.Sensor`, ``[gains]`` by
:data:`~supertwist.control.gains.auto.GAINS_SPEC` and ``[uncertainty]`` by
:data:`~supertwist.control.gains.table.UNCERTAINTY_SPEC`.
"""

from __future__ import annotations

from ..params import (
    BOOL,
    STR,
    TABLE,
    Param,
    Spec,
    Type,
    integer,
    list_of,
    literal,
    num,
)

__all__ = ["INITIAL", "PLANT", "ROBOT", "SCENARIO"]

_TABLES = Type("a list of tables", lambda v: isinstance(v, list) and all(isinstance(x, dict)
                                                                        for x in v))  # fmt: skip
_ANY_STR = Type("a string", lambda v: isinstance(v, str))

#: the top level of a scenario file
SCENARIO = Spec(
    Param("name", _ANY_STR, "the scenario's name (default: the file's stem)", "", None),
    Param("description", _ANY_STR, "one line", "", ""),
    Param("duration", num(0, open_lo=True), "run length", "s", 10.0),
    Param("control_period", num(0, open_lo=True), "controller and observer period", "s", 1e-4),
    Param("plant_substeps", integer(1), "RK4 steps of the plant per control period", "", 1),
    Param("controller_type", STR, "the registered controller that runs", "", "ntstc"),
    Param("record_every", integer(1), "record one control period in this many", "", 1),
    Param("blend_time", num(0), "the reference starts at the first measurement and blends "
          "into the trajectory over this time (0: the trajectory from the start)", "s", 1.0),
    *(Param(t, TABLE, f"the [{t}] table", "", None) for t in (
        "robot", "plant", "initial", "trajectory", "sensor", "observer", "surface",
        "controller", "gains", "uncertainty")),
    Param("disturbances", TABLE | _TABLES, "the [[disturbances]] terms, summed", "", None),
    doc="Keys outside any table; the tables themselves follow.",
)  # fmt: skip

_SCALE = num(0, open_lo=True)
_PER_JOINT_SCALE = (
    _SCALE
    | list_of(_SCALE)
    | Type(
        "a table {joint = factor > 0}",
        lambda v: isinstance(v, dict) and all(_SCALE.accept(x) for x in v.values()),
    )
)
_PAYLOAD = num(0) | Type(
    "[mass >= 0, [x, y, z]]",
    lambda v: (
        isinstance(v, list)
        and len(v) == 2
        and num(0).accept(v[0])
        and list_of(num(), 3).accept(v[1])
    ),
)

_ARMATURE = (
    num(0)
    | list_of(num(0))
    | literal("auto")
    | Type(
        "a table {joint = value >= 0}",
        lambda v: isinstance(v, dict) and all(num(0).accept(x) for x in v.values()),
    )
)

#: ``[robot]``: the nominal model
ROBOT = Spec(
    Param("source", STR, "robot name, .urdf path or URDF XML"),
    Param("gravity", num(0), "gravity along -z", "m/s^2", 9.81),
    Param("lock_joints", STR | list_of(STR), "joints locked at the reference posture (not set: "
          "the default rule: gripper and mimic joints)", "", None),
    Param("tip", STR, "the chain ends at this link (not set: the URDF's serial chain)", "",
          None),
    Param("package_dirs", STR | list_of(STR), "folders searched for ROS packages (package:// "
          "and $(find pkg)), before the package.xml above the file, ROS_PACKAGE_PATH and "
          "AMENT_PREFIX_PATH", "", None),
    Param("xacro_args", Type("a table {name = string, number or boolean}",
                             lambda v: isinstance(v, dict) and all(
                                 isinstance(x, str | int | float) for x in v.values())),
          "arguments of a .xacro source", "", None),
    Param("armature", _ARMATURE, "rotor inertia of each joint in the nominal model (URDFs have "
          "none): a number, one per joint, {joint = value}, or 'auto': the geometric centre of "
          "[uncertainty] armature (docs/gains.md)", "kg m^2", None),
    doc="The nominal model: what the controller and the observer know. Paths are taken "
    "from the scenario file's folder.",
)  # fmt: skip

#: ``[plant]``: the true plant, the nominal robot perturbed
PLANT = Spec(
    Param("mass_scale", _PER_JOINT_SCALE, "factor on each moving link's mass", "", None),
    Param("inertia_scale", _PER_JOINT_SCALE, "factor on each moving link's rotational inertia",
          "", None),
    Param("payload", _PAYLOAD, "a point mass at the tool: mass, or [mass, [x, y, z]] in the "
          "tool frame", "kg", None),
    Param("relative", num(0, 1), "random relative perturbation of every link's mass and "
          "inertia, uniform in +-relative", "", None),
    Param("seed", integer(0), "seed of the random perturbation", "", None),
    Param("engine", literal("pinocchio", "mujoco"), "the plant engine (docs/sim2sim.md)", "",
          "pinocchio"),
    Param("armature", num(0), "rotor inertia of each joint in the plant", "kg m^2", None,
          per_joint=True),
    Param("damping", num(0), "viscous joint damping in the plant", "N m s/rad", None,
          per_joint=True),
    Param("friction", num(0), "Coulomb joint friction in the plant", "N m", None,
          per_joint=True),
    Param("stops", BOOL, "the position limits act as stops", "", True),
    Param("actuator_bandwidth", num(0, open_lo=True), "first-order torque lag (not set: none)",
          "Hz", None),
    Param("actuator_delay", integer(0), "delay of the torque, whole control periods", "", 0),
    Param("timestep", num(0, open_lo=True), "MuJoCo's step (not set: the plant substep)", "s",
          None),
    Param("integrator", literal("RK4", "implicitfast", "implicit", "Euler"),
          "MuJoCo's integrator", "", "RK4"),
    Param("collisions", BOOL, "MuJoCo contacts (the collision geometry)", "", False),
    Param("mjcf", STR, "the MuJoCo plant from this MJCF file instead of the URDF", "", None),
    Param("mjcf_joints", list_of(STR), "the MJCF's joint of each robot joint (not set: the same "
          "names)", "", None),
    Param("mjcf_lock", list_of(STR), "the MJCF's joints to remove (fixed at their zero)", "",
          None),
    doc="The true plant: the nominal robot perturbed, in one of two engines (docs/sim2sim.md). "
    "The MuJoCo keys (timestep to mjcf_lock) need engine = 'mujoco'.",
)  # fmt: skip

#: ``[initial]``: the initial state
INITIAL = Spec(
    Param("q0", literal("reference", "trajectory") | list_of(num()), "initial positions: a "
          "list, 'reference' (the robot's posture) or 'trajectory' (qd(0))", "rad",
          "reference"),
    Param("v0", literal("trajectory") | list_of(num()), "initial velocities: a list or "
          "'trajectory' (qd'(0)); not set: 0", "rad/s", None),
    Param("q0_offset", num(), "added to q0", "rad", None, per_joint=True),
    doc="The initial state of the plant.",
)  # fmt: skip

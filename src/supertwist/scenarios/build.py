"""Building a :class:`Scenario` from a configuration: robot, plant, trajectory, controller.

:func:`build_scenario` checks the tables of a configuration (:mod:`supertwist.scenarios.config`),
loads the nominal robot and the perturbed plant, builds the trajectory, the disturbance, the
sensor and the controller (deriving ``"auto"`` gains), and records the fully resolved
configuration.
"""

from __future__ import annotations

import copy
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import tomli_w

from ..control.base import Controller
from ..control.gains import needs_auto, resolve_auto_gains
from ..control.gains.box import geometric_armature
from ..control.registry import CONTROLLERS, controller_spec, make_controller
from ..control.surfaces import SURFACES
from ..errors import ConfigError, MissingMeshWarning
from ..observers import OBSERVERS
from ..robot import Robot, load_robot
from ..robots import robot_entry
from ..sim.disturbances import DisturbanceFn, disturbance_from_config
from ..sim.plants import resolve_plant_table, with_armature
from ..sim.result import available_memory
from ..sim.sensor import Sensor
from ..sim.spec import SimSpec
from ..sim.trajectories import Trajectory, trajectory_from_config
from .config import load_config
from .schema import validate_config
from .tables import SCENARIO

__all__ = ["Scenario", "build_scenario", "load_scenario", "memory_estimate"]

#: bytes per recorded period and joint: 12 signals of float64, recorded and copied into the result
BYTES_PER_RECORD = 12 * 8 * 2
#: bytes per simulated period, recorded or not: the time grid and its Python list
BYTES_PER_PERIOD = 8 + 8 + 24
#: environment variable: the memory a run may use [bytes] (default: what the system has free)
MAX_MEMORY_ENV = "SUPERTWIST_MAX_MEMORY"  # read by supertwist.sim.result.available_memory


def memory_estimate(periods: int, dof: int, record_every: int = 1) -> int:
    """The memory :func:`~supertwist.simulate` allocates for a run [bytes].

    Args:
        periods: control periods (``duration / control_period``).
        dof: joints.
        record_every: record one period in K.

    Returns:
        The estimate: the record buffer and the result's copy of it, plus the time grid.
    """
    rows = periods // max(record_every, 1) + 2
    return rows * dof * BYTES_PER_RECORD + (periods + 1) * BYTES_PER_PERIOD


def check_memory(periods: int, dof: int, record_every: int) -> None:
    """Raise ConfigError, before anything is allocated, when a run would not fit in memory."""
    need, have = memory_estimate(periods, dof, record_every), available_memory()
    budget = 0.8 * have
    if need <= budget:
        return
    fixed = (periods + 1) * BYTES_PER_PERIOD
    hint = "shorten duration or raise control_period"
    if fixed < 0.5 * budget:
        k = int(np.ceil(periods * dof * BYTES_PER_RECORD / (0.5 * budget - fixed)))
        hint += f", or record one period in K: record_every = {k} (run --record-every {k})"
    raise ConfigError(
        f"the run needs about {need / 2**30:.3g} GiB ({periods} periods x {dof} joints, "
        f"record_every = {record_every}), more than the {budget / 2**30:.3g} GiB it may use "
        f"(80% of the available memory, or ${MAX_MEMORY_ENV}); {hint}"
    )


@dataclass(kw_only=True)
class Scenario(SimSpec):
    """A closed-loop run built from a scenario configuration (a TOML file or a built-in name).

    A :class:`~supertwist.sim.spec.SimSpec` (what :func:`~supertwist.simulate` runs) with the
    configuration it was built from.

    Attributes:
        config: the fully resolved configuration (what ``scenario.toml`` holds).
        robot, plant, trajectory, disturbance, sensor, q0, v0, duration, control_period,
            plant_substeps, controller, robot_spec, record_every: see
            :class:`~supertwist.sim.spec.SimSpec`.
    """

    config: dict[str, Any]
    trajectory: Trajectory
    disturbance: DisturbanceFn
    sensor: Sensor
    controller: Controller

    def make_controller(self, name: str | None = None, **tables: dict[str, Any]) -> Controller:
        """A fresh controller of this scenario (or of another registered type ``name``).

        Args:
            name: controller type (default the scenario's ``controller_type``).
            **tables: replacement ``observer``/``surface``/``controller`` tables.
        """
        cfg = copy.deepcopy(self.config)
        cfg.update(tables)
        return make_controller(
            name or cfg.get("controller_type", "ntstc"), self.robot, self.control_period, cfg
        )

    def to_toml(self) -> str:
        """The resolved configuration as TOML (rerunnable with ``supertwist run FILE``)."""
        return tomli_w.dumps(tomlable(self.config))


def tomlable(x: Any) -> Any:
    if isinstance(x, dict):
        return {k: tomlable(v) for k, v in x.items() if v is not None}
    if isinstance(x, list | tuple):
        return [tomlable(v) for v in x]
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, np.generic):
        return x.item()
    return x


def load_scenario(
    name_or_toml: str | Path, overrides: dict[str, Any] | list[str] | None = None
) -> Scenario:
    """Build a scenario from a built-in name (``paper``, ``paper-tuned``, ...) or a TOML file.

    Args:
        name_or_toml: built-in name (see :func:`~supertwist.scenarios.builtin_scenarios`) or
            path to a ``.toml``.
        overrides: nested dict or ``["table.key=value", ...]`` applied on top.

    Returns:
        The built :class:`Scenario`; ``scenario.config`` is the resolved configuration.

    Raises:
        ConfigError: unknown name, invalid TOML, unknown keys, invalid values.
    """
    cfg, label = load_config(name_or_toml, overrides)
    return build_scenario(cfg, label)


def build_scenario(
    cfg: dict[str, Any], label: str = "<scenario>", robot_cache: dict[Any, Robot] | None = None
) -> Scenario:
    """Build a scenario from a configuration dict (the TOML tables).

    Every key is checked against the schema (:mod:`supertwist.scenarios.schema`) first, and
    the memory the run needs against what is available, before anything is allocated.

    ``robot_cache``, a dict, keeps the nominal robot (keyed by the ``[robot]`` table) for later
    builds: a sweep builds many scenarios of one robot.

    Raises:
        ConfigError: a wrong type, a quoted boolean, an unknown key, a value out of range
            (:class:`~supertwist.scenarios.schema.SchemaError` names the key), a run that would
            not fit in memory.
    """
    cfg = copy.deepcopy(cfg)
    validate_config(cfg)
    robot, spec = _nominal_robot(cfg, label, robot_cache)
    n = robot.dof
    plant, plant_cfg = _plant(robot, cfg)
    init = dict(cfg.get("initial", {}))
    if "trajectory" not in cfg:
        raise ConfigError(f"{label}: [trajectory] is missing")
    traj = trajectory_from_config(cfg["trajectory"], n)
    q0, v0 = _initial_state(init, traj, robot)
    dist = disturbance_from_config(_as_list(cfg.get("disturbances", [])), n)
    sensor = Sensor(**cfg.get("sensor", {}))
    duration, dt, sub = _timing(cfg)
    record_every = int(cfg.get("record_every", 1))
    check_memory(int(round(duration / dt)), n, record_every)
    ctype = cfg.get("controller_type", "ntstc")
    # the controller's reference blend, which the "auto" gains follow
    blend = cfg["blend_time"] = float(cfg.get("blend_time", SCENARIO["blend_time"].default))
    if needs_auto(cfg):
        cfg = resolve_auto_gains(
            cfg, robot, traj, duration, q0, [t.to_config() for t in dist.terms], dt
        )
    controller = make_controller(ctype, robot, dt, cfg)
    resolved = {
        "name": cfg.get("name", Path(label).stem),
        "description": cfg.get("description", ""),
        "duration": duration,
        "control_period": dt,
        "plant_substeps": sub,
        "controller_type": ctype,
        "blend_time": blend,
        "robot": {k: v for k, v in spec.items() if v is not None},
        "plant": plant_cfg,
        "initial": {"q0": q0.tolist(), "v0": v0.tolist()},
        "trajectory": traj.to_config(),
        "disturbances": [t.to_config() for t in dist.terms],
        "sensor": sensor.to_config(),
        **resolved_components(cfg),
    }
    for table in ("gains", "uncertainty"):
        if table in cfg:
            resolved[table] = cfg[table]
    if record_every != 1:
        resolved["record_every"] = record_every
    return Scenario(
        name=str(resolved["name"]),
        config=resolved,
        robot=robot,
        plant=plant,
        trajectory=traj,
        disturbance=dist,
        sensor=sensor,
        q0=q0,
        v0=v0,
        duration=duration,
        control_period=dt,
        plant_substeps=sub,
        controller=controller,
        robot_spec=resolved["robot"],
        record_every=record_every,
        plant_config=plant_cfg,
    )


def _as_list(terms: Any) -> list[Any]:
    """``[[disturbances]]``: one table or a list of them."""
    return [terms] if isinstance(terms, dict) else list(terms)


def _nominal_robot(
    cfg: dict[str, Any], label: str, cache: dict[Any, Robot] | None = None
) -> tuple[Robot, dict[str, Any]]:
    """The nominal robot of the ``[robot]`` table, and that table with its defaults."""
    robot_cfg = dict(cfg.get("robot", {}))
    if "source" not in robot_cfg:
        raise ConfigError(f"{label}: [robot] needs source = <robot name or URDF path>")
    spec: dict[str, Any] = {
        "source": str(robot_cfg["source"]),
        "gravity": float(robot_cfg.get("gravity", 9.81)),
        "lock_joints": robot_cfg.get("lock_joints"),
        "tip": robot_cfg.get("tip"),
        "package_dirs": robot_cfg.get("package_dirs"),
        "xacro_args": robot_cfg.get("xacro_args"),
        "armature": None,
    }
    if isinstance(spec["package_dirs"], str):
        spec["package_dirs"] = [spec["package_dirs"]]
    lock, dirs, xargs = spec["lock_joints"], spec["package_dirs"], spec["xacro_args"]
    key = (
        spec["source"], spec["gravity"], None if lock is None else tuple(lock), spec["tip"],
        tuple(dirs or ()), tuple(sorted((xargs or {}).items())),
    )  # fmt: skip
    robot = cache.get(key) if cache is not None else None
    if robot is None:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", MissingMeshWarning)
            robot = load_robot(
                spec["source"],
                lock_joints=spec["lock_joints"],
                gravity=spec["gravity"],
                tip=spec["tip"],
                package_dirs=dirs or (),
                xacro_args=xargs,
            )
        if cache is not None:
            cache[key] = robot
    if robot_cfg.get("armature") is not None:
        arm = _nominal_armature(robot_cfg["armature"], robot, cfg)
        robot = robot.with_armature(arm)
        spec["armature"] = [float(x) for x in robot.armature]
    origin = robot.origin
    is_file = robot_entry(spec["source"]) is None and not spec["source"].lstrip().startswith("<")
    if origin is not None and is_file:
        # a file: record its absolute path and the package folders used (loads from anywhere)
        spec["source"] = origin.source
        spec["package_dirs"] = list(dict.fromkeys([*(dirs or ()), *origin.package_dirs])) or None
    return robot, spec


def _nominal_armature(value: Any, robot: Robot, cfg: dict[str, Any]) -> Any:
    """``[robot] armature``: as given, or ``"auto"``: the geometric centre of the box's range."""
    if value != "auto":
        return value
    box = (cfg.get("uncertainty") or {}).get("armature")
    if box is None:
        raise ConfigError(
            "robot.armature = 'auto' takes the nominal rotor inertia from the range "
            "[uncertainty] armature = [lo, hi] [kg m^2], which is not set: declare the range, "
            "or give robot.armature as numbers"
        )
    pairs = np.broadcast_to(np.asarray(box, dtype=float), (robot.dof, 2))
    return geometric_armature(robot, pairs[:, 0], pairs[:, 1])


def _plant(robot: Robot, cfg: dict[str, Any]) -> tuple[Robot, dict[str, Any]]:
    """The true plant: ``robot`` perturbed as the ``[plant]`` table says; and that table."""
    plant_cfg = dict(cfg.get("plant", {}))
    plant_cfg = resolve_plant_table(plant_cfg, robot, str(cfg["robot"]["source"]))
    payload = plant_cfg.get("payload")
    if isinstance(payload, list):
        payload = (float(payload[0]), payload[1])
    plant = robot.perturbed(
        mass_scale=plant_cfg.get("mass_scale"),
        inertia_scale=plant_cfg.get("inertia_scale"),
        payload=payload,
        relative=plant_cfg.get("relative"),
        seed=plant_cfg.get("seed"),
    )
    return with_armature(plant, plant_cfg), plant_cfg


def _initial_state(
    init: dict[str, Any], traj: Trajectory, robot: Robot
) -> tuple[np.ndarray, np.ndarray]:
    """``(q0, v0)`` from the ``[initial]`` table (``"reference"``, ``"trajectory"``, offset)."""
    n = robot.dof
    q0_raw = init.get("q0", "reference")
    v0_raw = init.get("v0", np.zeros(n))
    qd0, vd0, _ = traj(0.0)
    if q0_raw == "reference":
        q0 = robot.reference_posture
    elif q0_raw == "trajectory":
        q0 = qd0
    elif isinstance(q0_raw, str):
        raise ConfigError(f"initial.q0 must be a list, 'reference' or 'trajectory', got {q0_raw!r}")
    else:
        q0 = np.asarray(q0_raw, dtype=float)
    if isinstance(v0_raw, str):
        if v0_raw != "trajectory":
            raise ConfigError(f"initial.v0 must be a list or 'trajectory', got {v0_raw!r}")
        v0 = vd0
    else:
        v0 = np.asarray(v0_raw, dtype=float)
    for what, x in (("initial.q0", q0), ("initial.v0", v0)):
        if x.shape != (n,) or not np.all(np.isfinite(x)):
            raise ConfigError(f"{what} must be {n} finite values for {robot.name}, got {x}")
    if "q0_offset" in init:
        off = np.asarray(init["q0_offset"], dtype=float)
        if off.shape not in ((), (n,)) or not np.all(np.isfinite(off)):
            raise ConfigError(
                f"initial.q0_offset must be a number or {n} finite values [rad], got {off}"
            )
        q0 = q0 + off
    return q0, v0


def _timing(cfg: dict[str, Any]) -> tuple[float, float, int]:
    """``(duration, control_period, plant_substeps)``, checked."""
    duration = float(cfg.get("duration", 10.0))
    dt = float(cfg.get("control_period", 1e-4))
    sub = cfg.get("plant_substeps", 1)
    if not (np.isfinite(duration) and duration > 0):
        raise ConfigError(f"duration must be > 0 [s], got {duration}")
    if not (np.isfinite(dt) and 0 < dt <= duration):
        raise ConfigError(f"control_period must be in (0, duration] [s], got {dt}")
    if isinstance(sub, bool) or not isinstance(sub, int) or sub < 1:
        raise ConfigError(f"plant_substeps must be an integer >= 1, got {sub}")
    return duration, dt, sub


def resolved_components(cfg: dict[str, Any]) -> dict[str, Any]:
    """The ``[observer]``, ``[surface]`` and ``[controller]`` tables with every default written.

    What a user did not write is what the components' specs default to; the resolved
    ``scenario.toml`` says it (``[surface] p = 5, q = 3`` when no surface was given).
    ``[controller.<name>]`` sub-tables are kept as given.
    """
    out: dict[str, Any] = {}
    for table, registry, default in (("observer", OBSERVERS, "hosm"),
                                     ("surface", SURFACES, "nonsingular-terminal")):  # fmt: skip
        tab = dict(cfg.get(table, {}))
        kind = tab.pop("type", default)
        spec = registry.get(kind).spec
        out[table] = {"type": kind, **_defaults(spec), **tab}
    ctrl = dict(cfg.get("controller", {}))
    cspec = controller_spec(cfg.get("controller_type", "ntstc"))
    subs = {k: v for k, v in ctrl.items() if isinstance(v, dict) and k in CONTROLLERS}
    own = {k: v for k, v in ctrl.items() if k not in subs}
    out["controller"] = {**(_defaults(cspec) if cspec is not None else {}), **own, **subs}
    return out


def _defaults(spec: Any) -> dict[str, Any]:
    return {k: v for k, v in spec.defaults().items() if v is not None}

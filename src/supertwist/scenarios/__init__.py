"""Scenarios: everything one closed-loop run needs, from a TOML file or a built-in name.

A scenario file has these tables (every key optional except ``[robot] source``; the defaults are
the paper's values)::

    name = "paper"                  duration = 10.0   control_period = 1e-4   plant_substeps = 1
    controller_type = "ntstc"
    [robot]        source = "paper_2dof"  gravity = 9.8  lock_joints = [..]  tip = ".."
    [plant]        mass_scale = 1.2  inertia_scale = ..  payload = 0.5  relative = 0.1  seed = 0
    [initial]      q0 = [0.3, 0.7]  v0 = [0, 0]  q0_offset = 0.05
                   (q0 may be "reference": the robot's posture, or "trajectory": qd(0); v0 may be
                   "trajectory": qd'(0); q0_offset [rad] is added to q0, scalar or per joint)
    [trajectory]   type = "sinusoid" ...  (see supertwist.sim.trajectories)
    [[disturbances]] type = "sinusoid" | "constant" | "friction" ...
    [sensor]       noise_std = 0  resolution = 0  seed = 0
    [observer]     type = "hosm"  L = 10  gains = "standard"
    [surface]      type = "nonsingular-terminal"  p = 5  q = 3  beta = 2.5
    [controller]   C = 5  compensation = true  saturate = true   (C may be a list, one per joint)
    [gains]        safety = 2  samples = 1000  mass_uncertainty = ..  payload = ..

``L = "auto"``, ``C = "auto"`` and ``beta = "auto"`` are derived from the model at build time
(:mod:`supertwist.control.gains`); the resolved configuration holds the numbers and
``[gains] derived`` the bounds they come from.

``--set table.key=value`` overrides any key (the value is parsed as TOML).
"""

from __future__ import annotations

import copy
import sys
import warnings
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import tomli_w

from ..control.base import Controller
from ..control.gains import needs_auto, resolve_auto_gains
from ..control.registry import make_controller
from ..errors import ConfigError, MissingMeshWarning
from ..robot import Robot, load_robot
from ..sim.disturbances import DisturbanceFn, disturbance_from_config
from ..sim.sensor import Sensor
from ..sim.trajectories import Trajectory, trajectory_from_config

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

__all__ = ["Scenario", "builtin_scenarios", "load_scenario", "parse_overrides"]

_TOP = {
    "name",
    "description",
    "duration",
    "control_period",
    "plant_substeps",
    "controller_type",
    "robot",
    "plant",
    "initial",
    "trajectory",
    "disturbances",
    "sensor",
    "observer",
    "surface",
    "controller",
    "gains",
}
_ROBOT = {"source", "gravity", "lock_joints", "tip"}
_PLANT = {"mass_scale", "inertia_scale", "payload", "relative", "seed"}
_INITIAL = {"q0", "v0", "q0_offset"}


def builtin_scenarios() -> list[str]:
    """Names of the scenarios shipped with the package."""
    files = resources.files("supertwist.scenarios")
    return sorted(p.name[: -len(".toml")] for p in files.iterdir() if p.name.endswith(".toml"))


@dataclass
class Scenario:
    """A closed-loop run, built: models, trajectory, disturbance, sensor, controller.

    Attributes:
        name: scenario name.
        config: the fully resolved configuration (what ``scenario.toml`` holds).
        robot: nominal model, used by the controller and the observer.
        plant: the true (perturbed) plant.
        trajectory: ``trajectory(t) -> (qd, vd, ad)``.
        disturbance: ``disturbance(t, q, v) -> tau_d`` [N m]; any callable may replace it.
        sensor: the position sensor model.
        q0: initial joint positions [rad].
        v0: initial joint velocities [rad/s].
        duration: run length [s].
        control_period: controller and observer period [s].
        plant_substeps: RK4 steps of the plant per control period.
        controller: the controller (with its observer) that :func:`~supertwist.simulate` runs.
    """

    name: str
    config: dict[str, Any]
    robot: Robot
    plant: Robot
    trajectory: Trajectory
    disturbance: DisturbanceFn
    sensor: Sensor
    q0: np.ndarray
    v0: np.ndarray
    duration: float
    control_period: float
    plant_substeps: int
    controller: Controller
    robot_spec: dict[str, Any] = field(default_factory=dict)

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
        return tomli_w.dumps(_tomlable(self.config))


def _tomlable(x: Any) -> Any:
    if isinstance(x, dict):
        return {k: _tomlable(v) for k, v in x.items() if v is not None}
    if isinstance(x, list | tuple):
        return [_tomlable(v) for v in x]
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, np.generic):
        return x.item()
    return x


def parse_overrides(items: list[str]) -> dict[str, Any]:
    """``["surface.p=7", "duration=2"]`` -> nested dict (values parsed as TOML, else strings)."""
    out: dict[str, Any] = {}
    for item in items:
        if "=" not in item:
            raise ConfigError(f"--set expects key=value (e.g. surface.p=7), got {item!r}")
        key, raw = item.split("=", 1)
        key = key.strip()
        try:
            value = tomllib.loads(f"v = {raw}")["v"]
        except tomllib.TOMLDecodeError:
            value = raw
        node = out
        parts = key.split(".")
        for part in parts[:-1]:
            node = node.setdefault(part, {})
        node[parts[-1]] = value
    return out


def _merge(base: dict[str, Any], over: dict[str, Any]) -> dict[str, Any]:
    out = copy.deepcopy(base)
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = _merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def _read(name_or_path: str | Path) -> tuple[dict[str, Any], str]:
    text: str
    p = Path(name_or_path)
    if isinstance(name_or_path, str) and name_or_path in builtin_scenarios():
        text = (resources.files("supertwist.scenarios") / f"{name_or_path}.toml").read_text()
        label = name_or_path
    elif p.suffix == ".toml" or p.exists():
        if not p.is_file():
            raise ConfigError(f"scenario file {p} not found")
        text = p.read_text()
        label = str(p)
    else:
        raise ConfigError(
            f"unknown scenario {name_or_path!r}: not a built-in name "
            f"({', '.join(builtin_scenarios())}) and not a .toml file"
        )
    try:
        return tomllib.loads(text), label
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{label}: invalid TOML: {exc}") from None


def _check_keys(table: Any, valid: set[str], where: str) -> dict[str, Any]:
    if not isinstance(table, dict):
        raise ConfigError(f"[{where}] must be a table, got {table!r}")
    unknown = sorted(set(table) - valid)
    if unknown:
        raise ConfigError(f"[{where}] has unknown keys {unknown}; valid keys: {sorted(valid)}")
    return table


def load_scenario(
    name_or_toml: str | Path, overrides: dict[str, Any] | list[str] | None = None
) -> Scenario:
    """Build a scenario from a built-in name (``paper``, ``paper-tuned``, ...) or a TOML file.

    Args:
        name_or_toml: built-in name (see :func:`builtin_scenarios`) or path to a ``.toml``.
        overrides: nested dict or ``["table.key=value", ...]`` applied on top.

    Returns:
        The built :class:`Scenario`; ``scenario.config`` is the resolved configuration.

    Raises:
        ConfigError: unknown name, invalid TOML, unknown keys, invalid values.
    """
    cfg, label = _read(name_or_toml)
    if overrides:
        over = parse_overrides(overrides) if isinstance(overrides, list) else overrides
        cfg = _merge(cfg, over)
    return build_scenario(cfg, label)


def build_scenario(cfg: dict[str, Any], label: str = "<scenario>") -> Scenario:
    """Build a scenario from a configuration dict (the TOML tables)."""
    cfg = copy.deepcopy(cfg)
    _check_keys(cfg, _TOP, "scenario")
    robot_cfg = _check_keys(cfg.get("robot", {}), _ROBOT, "robot")
    if "source" not in robot_cfg:
        raise ConfigError(f"{label}: [robot] needs source = <robot name or URDF path>")
    spec: dict[str, Any] = {
        "source": str(robot_cfg["source"]),
        "gravity": float(robot_cfg.get("gravity", 9.81)),
        "lock_joints": robot_cfg.get("lock_joints"),
        "tip": robot_cfg.get("tip"),
    }
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MissingMeshWarning)
        robot = load_robot(
            spec["source"],
            lock_joints=spec["lock_joints"],
            gravity=spec["gravity"],
            tip=spec["tip"],
        )
    n = robot.dof
    plant_cfg = _check_keys(cfg.get("plant", {}), _PLANT, "plant")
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
    init = _check_keys(cfg.get("initial", {}), _INITIAL, "initial")
    if "trajectory" not in cfg:
        raise ConfigError(f"{label}: [trajectory] is missing")
    traj = trajectory_from_config(cfg["trajectory"], n)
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
    dist_cfg = cfg.get("disturbances", [])
    if isinstance(dist_cfg, dict):
        dist_cfg = [dist_cfg]
    dist = disturbance_from_config(dist_cfg, n)
    sensor_cfg = _check_keys(cfg.get("sensor", {}), {"noise_std", "resolution", "seed"}, "sensor")
    sensor = Sensor(**sensor_cfg)
    duration = float(cfg.get("duration", 10.0))
    dt = float(cfg.get("control_period", 1e-4))
    sub = cfg.get("plant_substeps", 1)
    if not (np.isfinite(duration) and duration > 0):
        raise ConfigError(f"duration must be > 0 [s], got {duration}")
    if not (np.isfinite(dt) and 0 < dt <= duration):
        raise ConfigError(f"control_period must be in (0, duration] [s], got {dt}")
    if isinstance(sub, bool) or not isinstance(sub, int) or sub < 1:
        raise ConfigError(f"plant_substeps must be an integer >= 1, got {sub}")
    ctype = cfg.get("controller_type", "ntstc")
    if needs_auto(cfg):
        cfg = resolve_auto_gains(
            cfg, robot, traj, duration, q0, [t.to_config() for t in dist.terms]
        )
    controller = make_controller(ctype, robot, dt, cfg)
    resolved = {
        "name": cfg.get("name", Path(label).stem),
        "description": cfg.get("description", ""),
        "duration": duration,
        "control_period": dt,
        "plant_substeps": sub,
        "controller_type": ctype,
        "robot": {k: v for k, v in spec.items() if v is not None},
        "plant": plant_cfg,
        "initial": {"q0": q0.tolist(), "v0": v0.tolist()},
        "trajectory": traj.to_config(),
        "disturbances": [t.to_config() for t in dist.terms],
        "sensor": sensor.to_config(),
        "observer": cfg.get("observer", {}),
        "surface": cfg.get("surface", {}),
        "controller": cfg.get("controller", {}),
    }
    if "gains" in cfg:
        resolved["gains"] = cfg["gains"]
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
    )

"""A ros2_control-shaped effort controller: the scenario's controller behind the lifecycle.

Lifecycle (as ``controller_interface::ControllerInterface``): ``on_configure(params)`` builds
the scenario and its controller from the parameters (a dict, or :func:`load_parameters` of a
YAML file written like a ros2_control controller's); the controller manager then loans the
interfaces (:meth:`EffortController.assign_interfaces`); ``on_activate`` resets the controller
at the measured positions; ``update(time, period)`` runs one control period; ``on_deactivate``
writes zero effort and stops.

Time: ``period`` may jitter (a controller manager's loop does). The controller keeps its own
clock of periods: each update is the next period, and a ``period`` of about two or more
control periods counts as the missed ones (``round(period / dt)``). So jitter changes nothing
in the torques, and a missed cycle is caught up as the controller does for a missed sample.

The reference: ``reference: scenario`` (the scenario's trajectory, its clock restarted at 0 at
each activation) or ``reference: online`` (:class:`~supertwist.sim.online.OnlineSetpoints`
from the measured posture at activation, at rest until goals arrive through
:meth:`EffortController.push_trajectory`; ``limits`` then gives its velocity, acceleration and
jerk limits).
"""

from __future__ import annotations

import enum
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ConfigError, SupertwistError
from .interfaces import CommandInterface, StateInterface

__all__ = ["CallbackReturn", "EffortController", "ReturnType", "load_parameters"]

#: the parameters :meth:`EffortController.on_configure` reads
PARAMETERS = {"joints", "scenario", "set", "reference", "limits", "state_interface",
              "command_interface"}  # fmt: skip


class CallbackReturn(enum.Enum):
    """A lifecycle transition's result (``rclcpp_lifecycle``'s CallbackReturn)."""

    SUCCESS = "success"
    FAILURE = "failure"
    ERROR = "error"


class ReturnType(enum.Enum):
    """An update's result (``controller_interface::return_type``)."""

    OK = "ok"
    ERROR = "error"


def load_parameters(path: str | Path, controller: str) -> dict[str, Any]:
    """The ``ros__parameters`` of ``controller`` in a ros2_control-style YAML file.

    Raises:
        ConfigError: no such file, not YAML, or no ``controller: ros__parameters:`` in it.
    """
    try:
        import yaml
    except ImportError:  # pragma: no cover - the extra is in dev
        raise ConfigError("YAML parameters need pyyaml: pip install 'supertwist[ros2]'") from None
    p = Path(path)
    try:
        doc = yaml.safe_load(p.read_text(encoding="utf-8"))
    except OSError as exc:
        raise ConfigError(f"parameters file {p}: {exc.strerror}") from None
    except yaml.YAMLError as exc:
        raise ConfigError(f"parameters file {p} is not valid YAML: {exc}") from None
    node = doc.get(controller, doc.get(f"/{controller}")) if isinstance(doc, dict) else None
    params = node.get("ros__parameters") if isinstance(node, dict) else None
    if not isinstance(params, dict):
        raise ConfigError(
            f"parameters file {p} has no '{controller}: ros__parameters:' table; "
            f"top-level keys: {sorted(doc) if isinstance(doc, dict) else '(none)'}"
        )
    return params


class EffortController:
    """The scenario's position-only controller as a ros2_control effort controller.

    Attributes:
        joints: the joint names, in the order of the interfaces.
        controller: the supertwist controller (after ``on_configure``).
        scenario: the built scenario (after ``on_configure``).
        error: the message of the last failed transition or update ("" if none).
        reference: the ``(qd, qd', qd'')`` of the last update [rad, rad/s, rad/s^2] (robot
            joint order), or None.
        state: ``"unconfigured"``, ``"inactive"`` or ``"active"``.
    """

    def __init__(self) -> None:
        self.joints: list[str] = []
        self.controller: Any = None
        self.scenario: Any = None
        self.error = ""
        self.state = "unconfigured"
        self.reference: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        self._states: list[StateInterface] = []
        self._commands: list[CommandInterface] = []
        self._order = np.zeros(0, dtype=int)
        self._reference = "scenario"
        self._limits: Any = None
        self._source: Any = None
        self._k = 0
        self._y = np.zeros(0)

    # ------------------------------------------------------------------ lifecycle
    def on_configure(self, params: Mapping[str, Any]) -> CallbackReturn:
        """Build the scenario and its controller from the parameters (module docstring).

        Parameters: ``joints`` (list), ``scenario`` (a built-in name or a TOML path), ``set``
        (``["table.key=value", ...]``), ``reference`` (``scenario`` or ``online``), ``limits``
        (``{max_velocity, max_acceleration, max_jerk}``, for ``online``),
        ``state_interface`` (``position``) and ``command_interface`` (``effort``).

        Returns:
            SUCCESS, or FAILURE with the reason in :attr:`error`.
        """
        try:
            self._configure(params)
        except SupertwistError as exc:
            self.error = str(exc)
            return CallbackReturn.FAILURE
        self.state, self.error = "inactive", ""
        return CallbackReturn.SUCCESS

    def _configure(self, params: Mapping[str, Any]) -> None:
        from ..scenarios import load_scenario

        if not isinstance(params, Mapping):
            raise ConfigError("on_configure needs the controller's parameters as a mapping")
        unknown = sorted(set(params) - PARAMETERS)
        if unknown:
            raise ConfigError(f"unknown parameters {unknown}; known: {sorted(PARAMETERS)}")
        for key, want in (("state_interface", "position"), ("command_interface", "effort")):
            if params.get(key, want) != want:
                raise ConfigError(f"{key} must be {want!r}, got {params[key]!r}")
        if "scenario" not in params or "joints" not in params:
            raise ConfigError("parameters 'scenario' and 'joints' are required")
        overrides = params.get("set") or []
        if not isinstance(overrides, Sequence) or isinstance(overrides, str):
            raise ConfigError("parameter 'set' must be a list of 'table.key=value' strings")
        sc = load_scenario(str(params["scenario"]), list(overrides))
        joints = [str(j) for j in params["joints"]]
        names = list(sc.robot.joint_names)
        if sorted(joints) != sorted(names) or len(set(joints)) != len(joints):
            raise ConfigError(
                f"joints {joints} are not the robot's joints {names} (each once, any order)"
            )
        ref = params.get("reference", "scenario")
        if ref not in ("scenario", "online"):
            raise ConfigError(f"reference must be 'scenario' or 'online', got {ref!r}")
        limits = None
        if ref == "online":
            from ..sim.online import MotionLimits

            lim = params.get("limits")
            if not isinstance(lim, Mapping) or set(lim) != {
                "max_velocity", "max_acceleration", "max_jerk"
            }:  # fmt: skip
                raise ConfigError(
                    "reference 'online' needs limits: {max_velocity, max_acceleration, max_jerk}"
                )
            limits = MotionLimits.of(
                lim["max_velocity"], lim["max_acceleration"], lim["max_jerk"], len(names)
            )
        self.scenario, self.controller = sc, sc.make_controller()
        self.joints, self._reference, self._limits = joints, ref, limits
        self._order = np.array([joints.index(j) for j in names])  # robot joint i <- interface
        self._y = np.zeros(len(names))

    def state_interface_configuration(self) -> list[str]:
        """The state interfaces this controller needs: ``<joint>/position``."""
        return [f"{j}/position" for j in self.joints]

    def command_interface_configuration(self) -> list[str]:
        """The command interfaces it writes: ``<joint>/effort``."""
        return [f"{j}/effort" for j in self.joints]

    def assign_interfaces(
        self, command_interfaces: Sequence[CommandInterface], state_interfaces: Sequence[Any]
    ) -> None:
        """Take the loaned interfaces (the controller manager's call before activation).

        Raises:
            ConfigError: an interface missing or extra, in names.
        """
        for want, got, what in (
            (self.command_interface_configuration(), command_interfaces, "command"),
            (self.state_interface_configuration(), state_interfaces, "state"),
        ):
            names = [h.get_name() for h in got]
            if sorted(names) != sorted(want):
                raise ConfigError(f"{what} interfaces {names} are not the configured {want}")
        by_name = {h.get_name(): h for h in state_interfaces}
        self._states = [by_name[n] for n in self.state_interface_configuration()]
        cmd = {h.get_name(): h for h in command_interfaces}
        self._commands = [cmd[n] for n in self.command_interface_configuration()]

    def release_interfaces(self) -> None:
        """Give the interfaces back."""
        self._states, self._commands = [], []

    def on_activate(self) -> CallbackReturn:
        """Reset the controller at the measured positions (they must be finite)."""
        if self.state != "inactive" or not self._states:
            self.error = "on_activate needs a configured controller with its interfaces assigned"
            return CallbackReturn.ERROR
        y = self._read()
        if not np.isfinite(y).all():
            self.error = f"the position state interfaces are not finite at activation: {y}"
            return CallbackReturn.FAILURE
        self.controller.reset(0.0, y)
        self._k = -1
        if self._reference == "online":
            from ..sim.online import OnlineSetpoints

            self._source = OnlineSetpoints(y, self.controller.dt, self._limits)
        self.state, self.error = "active", ""
        return CallbackReturn.SUCCESS

    def on_deactivate(self) -> CallbackReturn:
        """Write zero effort and stop (the next activation starts afresh)."""
        for h in self._commands:
            h.set_value(0.0)
        self.state = "inactive" if self.state == "active" else self.state
        return CallbackReturn.SUCCESS

    # ------------------------------------------------------------------ the loop
    def update(self, time: float, period: float) -> ReturnType:
        """One control period: positions from the state interfaces, efforts to the commands.

        Args:
            time: the controller manager's time [s] (unused: the controller keeps its own
                clock of periods; module docstring).
            period: the time since the last update [s]; about k control periods (k >= 2)
                counts as k - 1 missed ones.

        Returns:
            OK; ERROR (commands unchanged, the reason in :attr:`error`) when not active or the
            controller refused the sample.
        """
        if self.state != "active":
            self.error = "update called while the controller is not active"
            return ReturnType.ERROR
        dt = self.controller.dt
        steps = 1 if self._k < 0 else max(1, round(float(period) / dt))
        k = self._k + steps
        t = k * dt
        try:
            qd, vd, ad = self._ref(t, steps if self._k >= 0 else 1)
            tau = self.controller.update(t, self._read(), qd, vd, ad)
        except SupertwistError as exc:
            self.error = str(exc)
            return ReturnType.ERROR
        self._k = k
        self.reference = (qd, vd, ad)
        for i, j in enumerate(self._order):
            self._commands[j].set_value(tau[i])
        return ReturnType.OK

    def push_trajectory(self, msg: Any) -> None:
        """New goals for ``reference: online`` (a JointTrajectory-like message, joints by name).

        ``msg`` has ``joint_names`` (optional; default the configured order) and ``points``
        with ``positions`` (and optionally ``velocities``) in that order.

        Raises:
            ConfigError: not active with an online reference, or unknown joint names.
        """
        if self._source is None or self.state != "active":
            raise ConfigError("push_trajectory needs an active controller with reference 'online'")
        names = _field(msg, "joint_names") or self.joints
        if sorted(names) != sorted(self.joints):
            raise ConfigError(f"trajectory joints {list(names)} are not {self.joints}")
        robot_names = list(self.scenario.robot.joint_names)
        idx = [list(names).index(j) for j in robot_names]
        points = []
        for p in _field(msg, "points") or []:
            pos = np.asarray(_field(p, "positions"), dtype=float)[idx]
            vel = _field(p, "velocities")
            v = None if vel is None or len(vel) == 0 else np.asarray(vel, dtype=float)[idx]
            points.append({"positions": pos, "velocities": v})
        self._source.push_message({"points": points})

    def _ref(self, t: float, steps: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        if self._source is None:
            return self.scenario.trajectory(t)  # type: ignore[no-any-return]
        for _ in range(steps - 1):
            self._source.step()
        return self._source.step()  # type: ignore[no-any-return]

    def _read(self) -> np.ndarray:
        y = self._y
        for i, j in enumerate(self._order):
            y[i] = self._states[j].get_value()
        return y.copy()


def _field(obj: Any, key: str) -> Any:
    return obj.get(key) if isinstance(obj, Mapping) else getattr(obj, key, None)

"""A run as an MCAP file of ROS 2 messages, which Foxglove and PlotJuggler open without ROS.

One message per recorded period on each topic, stamped (header and log time) with the run's
time ``t`` (from 0 s):

* ``/supertwist/measured`` (``sensor_msgs/msg/JointState``): position = q_meas;
* ``/supertwist/estimated`` (JointState): position = q_hat, velocity = v_hat;
* ``/supertwist/true`` (JointState): position = q, velocity = v (the simulated plant);
* ``/supertwist/effort_command`` (JointState): effort = tau;
* ``/supertwist/reference`` (``trajectory_msgs/msg/JointTrajectoryPoint``): positions = q_des,
  velocities = v_des, accelerations = a_des;
* ``/supertwist/health`` (``diagnostic_msgs/msg/DiagnosticArray``): one status per joint.

The health: with a :class:`~supertwist.sim.health_log.HealthLog` of the run
(``supertwist run --mcap`` records one), each joint's status has the level OK, WARN (a check
flagged) or ERROR (in fault), the flags' names as its message, and the values
``innovation [rad]`` and ``fault_periods``; without one, the values the result holds:
``abs(q_meas - q_hat) [rad]`` and the sliding variable ``s [rad]``, level OK, and ERROR on
the last message when the run stopped early (``meta["failure"]``).

The message definitions (the ``.msg`` text with its dependencies, as ROS 2 bags store it) are
in this module: no ROS installation is needed to write or read the file.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..control.health.checks import Health
from ..errors import ConfigError
from .health_log import HealthLog

__all__ = ["MESSAGE_DEFINITIONS", "TOPICS", "write_mcap"]

_SEP = "=" * 80 + "\n"
_TIME = "MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n"
_HEADER = "MSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n"

#: the ROS 2 message definitions, each with its dependencies appended
MESSAGE_DEFINITIONS: dict[str, str] = {
    "sensor_msgs/msg/JointState": (
        "std_msgs/Header header\n\nstring[] name\nfloat64[] position\nfloat64[] velocity\n"
        "float64[] effort\n" + _SEP + _HEADER + _SEP + _TIME
    ),
    "trajectory_msgs/msg/JointTrajectoryPoint": (
        "float64[] positions\nfloat64[] velocities\nfloat64[] accelerations\nfloat64[] effort\n"
        "builtin_interfaces/Duration time_from_start\n"
        + _SEP
        + "MSG: builtin_interfaces/Duration\nint32 sec\nuint32 nanosec\n"
    ),
    "diagnostic_msgs/msg/DiagnosticArray": (
        "std_msgs/Header header\nDiagnosticStatus[] status\n"
        + _SEP
        + "MSG: diagnostic_msgs/DiagnosticStatus\nbyte OK=0\nbyte WARN=1\nbyte ERROR=2\n"
        "byte STALE=3\nbyte level\nstring name\nstring message\nstring hardware_id\n"
        "KeyValue[] values\n"
        + _SEP
        + "MSG: diagnostic_msgs/KeyValue\nstring key\nstring value\n"
        + _SEP
        + _HEADER
        + _SEP
        + _TIME
    ),
}

#: topic -> message type
TOPICS: dict[str, str] = {
    "/supertwist/measured": "sensor_msgs/msg/JointState",
    "/supertwist/estimated": "sensor_msgs/msg/JointState",
    "/supertwist/true": "sensor_msgs/msg/JointState",
    "/supertwist/effort_command": "sensor_msgs/msg/JointState",
    "/supertwist/reference": "trajectory_msgs/msg/JointTrajectoryPoint",
    "/supertwist/health": "diagnostic_msgs/msg/DiagnosticArray",
}

_OK, _WARN, _ERROR = 0, 1, 2


def _mcap() -> Any:
    try:
        from mcap_ros2.writer import Writer
    except ImportError:  # pragma: no cover - the extra is in dev
        raise ConfigError(
            "MCAP logs need mcap and mcap-ros2-support: pip install 'supertwist[mcap]'"
        ) from None
    return Writer


def _stamp(t: float) -> dict[str, int]:
    ns = int(round(t * 1e9))
    return {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}


def _joint_state(t: float, names: list[str], **fields: np.ndarray) -> dict[str, Any]:
    msg: dict[str, Any] = {"header": {"stamp": _stamp(t), "frame_id": ""}, "name": names}
    for key in ("position", "velocity", "effort"):
        msg[key] = fields[key].tolist() if key in fields else []
    return msg


def _health(r: Any, k: int, log: HealthLog | None, last: bool) -> dict[str, Any]:
    names = r.joint_names
    status = []
    report = None
    if log is not None:
        innov, count = log.innovation[k], log.fault_periods[k]
        report = Health.from_rows(innov, 0 * innov, log.flags[k], count, log.fault_after, "none")
    for j, name in enumerate(names):
        if log is None:
            level = _ERROR if last and "failure" in r.meta else _OK
            msg = str(r.meta.get("failure", "")) if level else ""
            gap = float(abs(r.q_meas[k, j] - r.q_hat[k, j]))
            values = [
                {"key": "abs(q_meas - q_hat) [rad]", "value": repr(gap)},
                {"key": "s [rad]", "value": repr(float(r.s[k, j]))},
            ]
        else:
            assert report is not None
            count = int(log.fault_periods[k, j])
            flags = report.flags[j]
            level = _ERROR if j in report.faulty_joints else (_WARN if flags else _OK)
            msg = ", ".join(flags)
            values = [
                {"key": "innovation [rad]", "value": repr(float(log.innovation[k, j]))},
                {"key": "fault_periods", "value": str(count)},
            ]
        status.append(
            {"level": level, "name": f"supertwist/{name}", "message": msg,
             "hardware_id": name, "values": values}
        )  # fmt: skip
    return {"header": {"stamp": _stamp(float(r.t[k])), "frame_id": ""}, "status": status}


def write_mcap(result: Any, fh: Any, health: HealthLog | None = None) -> None:
    """Write ``result`` as MCAP of ROS 2 messages (module docstring) into a binary file.

    :meth:`SimResult.to_mcap <supertwist.SimResult.to_mcap>` writes a path with it, atomically.

    Raises:
        ConfigError: the extra is missing, or ``health`` does not have one row per recorded
            period.
    """
    Writer = _mcap()
    r, N = result, len(result.t)
    if health is not None and health.innovation.shape != r.q.shape:
        raise ConfigError(f"the health log has {health.innovation.shape} rows; the run {r.q.shape}")
    w = Writer(fh)
    schemas = {k: w.register_msgdef(k, text) for k, text in MESSAGE_DEFINITIONS.items()}
    names = r.joint_names
    for k in range(N):
        t = float(r.t[k])
        ns = int(round(t * 1e9))
        msgs = {
            "/supertwist/measured": _joint_state(t, names, position=r.q_meas[k]),
            "/supertwist/estimated": _joint_state(
                t, names, position=r.q_hat[k], velocity=r.v_hat[k]
            ),
            "/supertwist/true": _joint_state(t, names, position=r.q[k], velocity=r.v[k]),
            "/supertwist/effort_command": _joint_state(t, names, effort=r.tau[k]),
            "/supertwist/reference": {
                "positions": r.q_des[k].tolist(),
                "velocities": r.v_des[k].tolist(),
                "accelerations": r.a_des[k].tolist(),
                "effort": [],
                "time_from_start": _stamp(t),
            },
            "/supertwist/health": _health(r, k, health, k == N - 1),
        }
        for topic, msg in msgs.items():
            w.write_message(topic, schemas[TOPICS[topic]], msg, log_time=ns, publish_time=ns)
    w.finish()

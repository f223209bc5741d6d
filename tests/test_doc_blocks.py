"""Every Python block of README.md and docs/robot_stack.md runs, in order, against a robot.

The blocks of one file run in one namespace, top to bottom, as a reader would paste them. The
names they leave to the reader's own stack (``read_encoders``, ``send_torques``, ``running``,
``log``, a driver's joint order, a ROS message's stamp) are given a stand-in here: a simulated
arm (the scenario's true plant, stepped by RK4 with the torque held over the period), so a
block that calls them really closes the loop. A block that fails names its file and line.
"""

from __future__ import annotations

import logging
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import supertwist as st
from supertwist.robots import chain_urdf
from supertwist.sim.spec import SimSpec

ROOT = Path(__file__).resolve().parents[1]
FILES = {"README.md": "paper", "docs/robot_stack.md": "panda"}


def python_blocks(path: Path) -> list[tuple[int, str]]:
    """(first line, source) of each ```python block."""
    text = path.read_text()
    return [
        (text[: m.start()].count("\n") + 2, m.group(1))
        for m in re.finditer(r"^```python\n(.*?)^```", text, re.S | re.M)
    ]


class Arm:
    """The reader's robot: the scenario's true plant, one RK4 step per ``send_torques``."""

    def __init__(self, scenario: str) -> None:
        sc = st.load_scenario(scenario)
        self.plant, self.dt = sc.plant, sc.control_period
        self.q, self.v = sc.q0.copy(), sc.v0.copy()
        self.sent: list[np.ndarray] = []

    def read_encoders(self) -> np.ndarray:
        return self.q.copy()

    def send_torques(self, tau: Any) -> None:
        tau = np.asarray(tau, dtype=float)
        assert tau.shape == self.q.shape and np.all(np.isfinite(tau))
        self.sent.append(tau)
        f, h, q, v = self.plant.forward_dynamics, self.dt, self.q, self.v
        k1q, k1v = v, f(q, v, tau)
        k2q, k2v = v + h / 2 * k1v, f(q + h / 2 * k1q, v + h / 2 * k1v, tau)
        k3q, k3v = v + h / 2 * k2v, f(q + h / 2 * k2q, v + h / 2 * k2v, tau)
        k4q, k4v = v + h * k3v, f(q + h * k3q, v + h * k3v, tau)
        self.q = q + h / 6 * (k1q + 2 * k2q + 2 * k3q + k4q)
        self.v = v + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)


class Countdown:
    """``while running:`` for ``n`` iterations."""

    def __init__(self, n: int) -> None:
        self.n = n

    def __bool__(self) -> bool:
        self.n -= 1
        return self.n >= 0


def world(scenario: str) -> tuple[dict[str, Any], Arm]:
    arm = Arm(scenario)
    names = list(st.load_scenario(scenario).robot.joint_names)
    driver_names = names[::-1]  # a driver that lists its joints in another order
    ns: dict[str, Any] = {
        "read_encoders": arm.read_encoders,
        "send_torques": arm.send_torques,
        "publish_efforts": arm.send_torques,
        "running": Countdown(20),
        "log": logging.getLogger("robot"),
        "driver_names": driver_names,
        "driver_positions": np.array([arm.q[names.index(n)] for n in driver_names]),
        "stamp_seconds": lambda stamp: stamp.sec + 1e-9 * stamp.nanosec,
        # a goal and a JointTrajectory-like message, as a stack's callbacks receive them
        "goal": arm.q + 0.05,
        "msg": {"points": [{"positions": (arm.q + 0.1).tolist()}]},
    }
    return ns, arm


def run_blocks(rel: str, ns: dict[str, Any]) -> None:
    for line, code in python_blocks(ROOT / rel):
        try:
            exec(compile(code, f"{rel}:{line}", "exec"), ns)
        except Exception as exc:
            pytest.fail(f"the block at {rel}:{line} fails: {type(exc).__name__}: {exc}")


def test_every_file_has_python_blocks():
    for rel in FILES:
        assert len(python_blocks(ROOT / rel)) >= 2, rel


def test_readme_blocks_run_and_close_the_loop():
    ns, arm = world("paper")
    run_blocks("README.md", ns)
    assert len(arm.sent) == 1000  # the loop's 1000 periods reached the robot
    assert ns["ctrl"].health.status == "ok"
    q_hat = ns["q_hat"]
    np.testing.assert_allclose(q_hat, arm.q, atol=1e-4)  # the observer follows the arm
    assert isinstance(ns["ctrl"], st.NTSTController)  # the "any robot" block ran last


def test_readme_any_robot_controller_tracks_a_plant_inside_its_box():
    """The "build one for any robot" block's controller, on a plant it was not built on (link
    masses +-20 % alternating, the 0.5 kg payload, a 0.05 rad start offset: the box's corner),
    tracks its trajectory."""
    ns, _ = world("paper")
    run_blocks("README.md", ns)
    robot, traj, ctrl = ns["robot"], ns["traj"], ns["ctrl"]
    plant = robot.perturbed(mass_scale=[1.2, 0.8] * 3 + [1.2], payload=0.5)
    spec = SimSpec(name="readme-any-robot", robot=robot, plant=plant, trajectory=traj,
                   disturbance=lambda t, q, v: np.zeros(robot.dof), sensor=st.Sensor(),
                   q0=traj(0.0)[0] + 0.05, v0=np.zeros(robot.dof), duration=3.0,
                   control_period=1e-3, controller=ctrl)  # fmt: skip
    r = st.simulate(spec)
    assert max(st.compute_metrics(r).rms_error) < 1e-4
    assert ctrl.health.status != "fault"


def test_design_controller_refuses_gains_the_period_cannot_carry():
    robot = st.load_robot("panda")
    traj = st.Sinusoid(amplitude=0.3, frequency=1.0, offset=robot.reference_posture)
    box = st.Uncertainty(mass_uncertainty=0.3, payload=2.0)
    with pytest.raises(st.ConfigError, match="largest usable period"):
        st.design_controller(robot, 0.02, traj, box, duration=2.0)


def test_robot_stack_blocks_run(tmp_path, monkeypatch):
    (tmp_path / "my_arm.urdf").write_text(chain_urdf(3))
    monkeypatch.chdir(tmp_path)  # the ROS node sketch loads "my_arm.urdf"
    ns, arm = world("panda")
    run_blocks("docs/robot_stack.md", ns)
    assert len(arm.sent) == 20
    np.testing.assert_array_equal(ns["y"], ns["driver_positions"][ns["idx"]])
    assert list(np.asarray(ns["driver_names"])[ns["idx"]]) == ns["robot"].joint_names

    # (the ROS 2 node lives in examples/ros2/ and needs ROS; its adapter is tested without it
    # in tests/test_ros2_adapter.py)

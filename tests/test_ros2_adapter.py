"""The ros2_control-shaped adapter with fake interfaces: the same torques as update, bit for bit."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

import supertwist as st
from supertwist.errors import ConfigError
from supertwist.ros2 import (
    CallbackReturn,
    CommandInterface,
    EffortController,
    ReturnType,
    StateInterface,
    load_parameters,
)

ROOT = Path(__file__).resolve().parent.parent
PARAMS = ROOT / "examples" / "ros2" / "supertwist_controller.yaml"
STEPS = 1500


@pytest.fixture(scope="module")
def recorded():
    sc = st.load_scenario("panda-enc16", [f"duration={STEPS * 1e-3}"])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return sc, st.simulate(sc)


def make(params, joints):
    ctrl = EffortController()
    assert ctrl.on_configure(params) is CallbackReturn.SUCCESS, ctrl.error
    states = [StateInterface(j, "position") for j in joints]
    cmds = [CommandInterface(j, "effort", 0.0) for j in joints]
    ctrl.assign_interfaces(cmds, states)
    return ctrl, states, cmds


def drive(ctrl, states, cmds, perm, Y, rng, k0=0):
    """Write each measurement, update with a jittered period, read the efforts (robot order)."""
    out = []
    time = 10.0
    for k in range(k0, Y.shape[0]):
        for i, j in enumerate(perm):
            states[j].value = Y[k, i]
        period = rng.uniform(0.9e-3, 1.1e-3)
        time += period
        assert ctrl.update(time, period) is ReturnType.OK, ctrl.error
        out.append([cmds[j].get_value() for j in perm])
    return np.array(out)


def direct(sc, Y, k0=0):
    """The same measurements through update at t = k dt from a reset at the first one."""
    ctrl = sc.make_controller()
    ctrl.reset(0.0, Y[k0])
    dt = sc.control_period
    return np.array(
        [ctrl.update((k - k0) * dt, Y[k], *sc.trajectory((k - k0) * dt)) for k in range(k0, len(Y))]
    )


def test_parameters_file_is_a_ros2_control_controller_file():
    p = load_parameters(PARAMS, "supertwist_controller")
    assert p["scenario"] == "panda-enc16" and len(p["joints"]) == 7
    with pytest.raises(ConfigError, match="no 'nope: ros__parameters:'"):
        load_parameters(PARAMS, "nope")


def test_adapter_gives_update_torques_bit_for_bit_with_jitter_and_restarts(recorded):
    sc, r = recorded
    joints = list(sc.robot.joint_names)
    shuffled = joints[::-1]  # the interfaces in another order than the robot's
    ctrl, states, cmds = make({**load_parameters(PARAMS, "supertwist_controller"),
                               "joints": shuffled}, shuffled)  # fmt: skip
    perm = [shuffled.index(j) for j in joints]
    Y = r.q_meas
    for i, j in enumerate(perm):
        states[j].value = Y[0, i]
    assert ctrl.on_activate() is CallbackReturn.SUCCESS
    rng = np.random.default_rng(0)
    half = STEPS // 2
    a = drive(ctrl, states, cmds, perm, Y[:half], rng)
    assert np.array_equal(a, direct(ctrl.scenario, Y[:half]))  # bit for bit
    # the period jittered: every update was one period, none skipped
    assert ctrl.on_deactivate() is CallbackReturn.SUCCESS
    assert all(c.get_value() == 0.0 for c in cmds) and ctrl.state == "inactive"
    assert ctrl.update(11.0, 1e-3) is ReturnType.ERROR and "not active" in ctrl.error
    # restart later, elsewhere on the recording: a fresh start at the measurement there
    for i, j in enumerate(perm):
        states[j].value = Y[half, i]
    assert ctrl.on_activate() is CallbackReturn.SUCCESS
    b = drive(ctrl, states, cmds, perm, Y, rng, k0=half)
    assert np.array_equal(b, direct(ctrl.scenario, Y, k0=half))
    assert np.isfinite(b).all() and np.abs(b).max() > 0


def test_a_missed_cycle_is_caught_up_as_update_does(recorded):
    sc, r = recorded
    joints = list(sc.robot.joint_names)
    ctrl, states, cmds = make({"scenario": "panda-enc16", "joints": joints}, joints)
    Y = r.q_meas
    for i in range(7):
        states[i].value = Y[0, i]
    ctrl.on_activate()
    sc = ctrl.scenario
    ref = sc.make_controller()
    ref.reset(0.0, Y[0])
    dt = sc.control_period
    for k in (0, 1, 2, 4, 5):  # sample 3 missed: the manager's period is 2 ms once
        for i in range(7):
            states[i].value = Y[k, i]
        ctrl.update(0.0, 2.02e-3 if k == 4 else 1.01e-3)
        want = ref.update(k * dt, Y[k], *sc.trajectory(k * dt))
        assert np.array_equal([c.get_value() for c in cmds], want)


def test_online_reference_follows_pushed_goals(recorded):
    sc, r = recorded
    joints = list(sc.robot.joint_names)
    lim = {"max_velocity": 0.6, "max_acceleration": 1.5, "max_jerk": 5.0}
    ctrl, states, cmds = make(
        {"scenario": "panda-enc16", "joints": joints, "reference": "online", "limits": lim}, joints
    )
    y0 = r.q_meas[0]
    for i in range(7):
        states[i].value = y0[i]
    ctrl.on_activate()
    ctrl.push_trajectory({"joint_names": joints[::-1], "points": [{"positions": (y0 + 0.1)[::-1]}]})
    for _ in range(3000):
        assert ctrl.update(0.0, 1e-3) is ReturnType.OK
    # the controller's reference reached the goal (its last qd is the goal, at rest)
    qd, vd, _ = ctrl.reference
    np.testing.assert_allclose(qd, y0 + 0.1, atol=1e-9)
    assert np.abs(vd).max() < 1e-12


def test_configuration_errors_fail_the_transition_with_a_reason():
    ctrl = EffortController()
    assert ctrl.on_configure({"scenario": "panda-enc16"}) is CallbackReturn.FAILURE
    assert "required" in ctrl.error
    bad = {"scenario": "panda-enc16", "joints": ["a", "b"]}
    assert (
        ctrl.on_configure(bad) is CallbackReturn.FAILURE and "not the robot's joints" in ctrl.error
    )
    assert ctrl.on_configure({**bad, "speed": 1}) is CallbackReturn.FAILURE
    assert "unknown parameters ['speed']" in ctrl.error
    assert ctrl.on_activate() is CallbackReturn.ERROR


def test_ros2_node_example_says_it_needs_ros_when_there_is_none():
    import importlib.util
    import subprocess
    import sys

    if importlib.util.find_spec("rclpy") is not None:  # pragma: no cover - a ROS 2 machine
        pytest.skip("rclpy is installed here: the guard is not reached")
    node = ROOT / "examples" / "ros2" / "supertwist_effort_node.py"
    proc = subprocess.run([sys.executable, str(node)], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert "needs a ROS 2 installation" in proc.stderr

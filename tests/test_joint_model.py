"""The plant's joints on the Pinocchio engine: rotor inertia, damping, friction, stops, actuator."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

import supertwist as st
from supertwist.sim.joint_model import (
    STOP_TIME_CONSTANT,
    Actuator,
    JointModel,
    LimitLog,
    stop_time_constant,
)
from supertwist.sim.plants import make_plant, plant_options
from supertwist.sim.rk4 import TAU

from .conftest import PAPER_URDF

#: the paper arm driven into joint 2's upper stop (pi): the reference passes it at 0.70 s
INTO_STOP = [
    "duration=1.2",
    'trajectory={type="quintic", q_start=[0.3, 0.7], q_goal=[0.3, 3.6], duration=1.0}',
]


def _zero(t, q, v):
    return np.zeros_like(q)


def test_armature_is_added_to_the_plant_mass_matrix_and_honoured_by_aba():
    sc = st.load_scenario("paper", ["plant.armature=[0.1, 0.3]"])
    q = np.array([0.2, -0.4])
    m_nom = st.load_scenario("paper").plant.mass_matrix(q)
    assert np.allclose(sc.plant.mass_matrix(q) - m_nom, np.diag([0.1, 0.3]), atol=1e-12)
    tau, v = np.array([3.0, -1.0]), np.array([0.5, 0.2])
    a = sc.plant.forward_dynamics(q, v, tau)
    assert np.allclose(sc.plant.mass_matrix(q) @ a + sc.plant.bias_forces(q, v), tau, atol=1e-10)
    assert sc.config["plant"]["armature"] == [0.1, 0.3]


def test_damping_and_friction_act_as_joint_torques_in_the_plant():
    """One RK4 step from rest-free state agrees with ABA on tau - b v - c tanh(v / v_s)."""
    robot = st.load_robot(PAPER_URDF, gravity=9.8)
    b, c = np.array([1.0, 2.0]), np.array([0.5, 0.0])
    joints = JointModel(robot, b, c, stops=False)
    plant = st.Plant(robot, _zero, joints=joints)
    q, v, tau = np.array([0.1, 0.2]), np.array([0.4, -0.3]), np.array([2.0, 1.0])

    def acc(t, qq, vv):
        return robot.forward_dynamics(qq, vv, tau - b * vv - c * np.tanh(vv / 1e-2))

    plant.set_state(q, v)
    plant.hold(tau)
    assert plant.step(0.0, 1e-3)
    q1, v1 = st.sim.rk4_step(acc, 0.0, q, v, 1e-3)
    assert np.allclose(plant.q, q1, atol=1e-14) and np.allclose(plant.v, v1, atol=1e-12)


def check_stop_run(sc):
    """The paper arm of INTO_STOP on ``sc``'s engine: stopped at pi, finite, reported."""
    r = st.simulate(sc)
    hi = sc.plant.position_limits[1, 1]
    assert np.isfinite(r.q).all() and np.isfinite(r.v).all()
    (ev,) = st.compute_metrics(r).limit
    t_ref = r.t[np.argmax(r.q_des[:, 1] > hi)]
    assert ev["joint"] == "joint2" and ev["side"] == "upper" and ev["position"] == hi
    assert t_ref - 0.05 <= ev["time"] <= t_ref + 0.01
    assert 0 < ev["max_overshoot"] == pytest.approx(r.q[:, 1].max() - hi, abs=1e-3)
    assert ev["max_overshoot"] < 0.01  # a stiff stop: millimetres of penetration
    assert r.q[:, 1].max() < hi + 0.01  # (the reference goes to 3.6 rad)
    assert r.meta["limit"] == [ev]
    return r


def test_the_stop_holds_the_joint_and_the_run_reports_it():
    check_stop_run(st.load_scenario("paper", INTO_STOP))


def test_without_stops_the_same_run_goes_through_the_limit():
    sc = st.load_scenario("paper", [*INTO_STOP, "plant.stops=false"])
    r = st.simulate(sc)
    assert r.q[:, 1].max() > 3.5 and r.meta["limit"] == []


def test_stop_constants_are_the_documented_ones():
    robot = st.load_robot(PAPER_URDF, gravity=9.8)
    j = JointModel(robot)
    plant = st.Plant(robot, _zero, joints=j)
    q = np.array([0.3, 2.0])
    plant.set_state(q, np.zeros(2))
    inertia = plant.effective_inertia()
    assert np.allclose(inertia, 1 / np.diag(np.linalg.inv(robot.mass_matrix(q))))
    for h, tc in ((1e-4, STOP_TIME_CONSTANT), (5e-3, 1e-2)):
        assert stop_time_constant(h) == tc
        k, d = j.stop_constants(h, inertia)
        assert np.allclose(k, inertia / tc**2) and np.allclose(d, 2 * inertia / tc)
    # only beyond the limit, and only pushing back
    j.stop_constants(1e-4, inertia)
    lo, hi = robot.position_limits[:, 0], robot.position_limits[:, 1]
    tau = np.zeros(2)
    assert np.array_equal(j.torque(tau, np.zeros(2), np.ones(2)), np.zeros(2))
    out = j.torque(tau, hi + 1e-3, np.zeros(2)).copy()
    assert np.allclose(out, -j.k * 1e-3) and (out < 0).all()
    assert (j.torque(tau, lo - 1e-3, np.zeros(2)) > 0).all()
    assert np.array_equal(j.torque(tau, hi + 1e-6, np.full(2, -10.0)), np.zeros(2))  # leaving


def test_limit_log_keeps_first_contact_and_deepest_overshoot():
    log = LimitLog(["a", "b"], np.array([-1.0, -1.0]), np.array([1.0, 1.0]))
    assert not log.update(0.1, np.array([0.0, 0.5]))
    assert log.update(0.2, np.array([1.01, 0.0]))
    log.update(0.3, np.array([1.05, -1.2]))
    log.update(0.4, np.array([1.02, 0.0]))
    a, b = log.report()
    assert (a["joint"], a["side"], a["time"]) == ("a", "upper", 0.2)
    assert a["max_overshoot"] == pytest.approx(0.05)
    assert (b["joint"], b["side"], b["time"]) == ("b", "lower", 0.3)


def _drive(act, commands, sub=1, h=1e-3):
    W = np.zeros((16, 1))
    out = []
    for u in commands:
        W[TAU] = u
        for _ in range(sub):
            act.apply(W, h)
            out.append(W[TAU, 0])
    return np.array(out)


def test_actuator_delay_is_whole_periods_and_starts_at_the_first_command():
    cmd = np.arange(1.0, 9.0)
    got = _drive(Actuator(1, substeps=2, delay=2), cmd, sub=2)
    want = np.repeat(np.concatenate([[1.0, 1.0], cmd[:-2]]), 2)
    assert np.array_equal(got, want)


def test_actuator_lag_is_the_exact_first_order_response_mean_per_step():
    f, h = 100.0, 1e-3
    act = Actuator(1, bandwidth=f)
    got = _drive(act, [0.0] + [1.0] * 20, h=h)[1:]
    w = 2 * math.pi * f
    t0 = h * np.arange(20)
    want = 1 - (np.exp(-w * t0) - np.exp(-w * (t0 + h))) / (w * h)  # mean of 1 - e^{-wt}
    assert np.allclose(got, want, atol=1e-14)
    assert act.a[0] == pytest.approx(1 - math.exp(-w * 20 * h), abs=1e-14)


def test_actuator_clips_at_the_effort_limits():
    got = _drive(Actuator(1, limits=[2.0]), [5.0, -7.0, 1.0])
    assert np.array_equal(got, [2.0, -2.0, 1.0])


def test_actuator_options_are_checked():
    with pytest.raises(st.ConfigError, match="actuator_bandwidth"):
        st.load_scenario("paper", ["plant.actuator_bandwidth=0"])
    with pytest.raises(st.ConfigError, match="actuator_delay"):
        st.load_scenario("paper", ["plant.actuator_delay=-1"])
    with pytest.raises(st.ConfigError, match="actuator_delay"):
        st.load_scenario("paper", ["plant.actuator_delay=1.5"])


def test_a_delayed_plant_applies_the_command_one_period_late():
    sc = st.load_scenario("paper", ["duration=0.01", "plant.actuator_delay=1"])
    plant = make_plant(sc)
    ref = st.Plant(sc.plant, sc.disturbance)
    ref.set_state(np.asarray(sc.q0), np.asarray(sc.v0))
    rng = np.random.default_rng(0)
    cmds = rng.normal(size=(20, 2))
    dist = np.zeros((3, 2))
    for k in range(20):
        plant.hold(cmds[k], dist)
        ref.hold(cmds[max(k - 1, 0)], dist)
        assert plant.step(k * 1e-4, 1e-4) and ref.step(k * 1e-4, 1e-4)
    assert np.array_equal(plant.q, ref.q) and np.array_equal(plant.v, ref.v)


def test_engine_keys_are_checked():
    with pytest.raises(st.ConfigError, match=r"plant.engine.*'pinocchio' or 'mujoco'"):
        st.load_scenario("paper", ['plant.engine="bullet"'])
    with pytest.raises(st.ConfigError, match="MuJoCo engine only.*plant.engine"):
        st.load_scenario("paper", ['plant.mjcf="x.xml"'])
    with pytest.raises(st.ConfigError, match="MuJoCo engine only"):
        st.load_scenario("paper", ["plant.timestep=1e-5"])
    with pytest.raises(st.ConfigError, match="plant.damping"):
        st.load_scenario("paper", ["plant.damping=[1, 2, 3]"])
    with pytest.raises(st.ConfigError, match="plant.armature"):
        st.load_scenario("paper", ["plant.armature=-1"])
    assert plant_options({}).engine == "pinocchio"
    sc = st.load_scenario("paper")
    assert sc.config["plant"]["engine"] == "pinocchio"


def test_a_plant_with_rotor_inertia_pickles():
    import pickle

    sc = st.load_scenario("paper", ["plant.armature=0.2", "plant.damping=0.5"])
    p = make_plant(sc)
    p2 = pickle.loads(pickle.dumps(p))
    assert np.array_equal(p2.joints.b, p.joints.b)
    assert np.array_equal(p2.robot.model.armature, np.full(2, 0.2))
    assert isinstance(p2.robot.model, pin.Model)


def test_builtin_trajectories_stay_within_the_stops_unless_the_scenario_turns_them_off():
    from supertwist.scenarios import builtin_scenarios
    from supertwist.scenarios.config import load_config
    from supertwist.sim.trajectories import trajectory_from_config

    from .conftest import cached_robot

    off = []
    for name in builtin_scenarios():
        cfg, _ = load_config(name)
        robot = cached_robot(cfg["robot"]["source"])
        lo, hi = robot.position_limits.T
        traj = trajectory_from_config(cfg["trajectory"], robot.dof)
        qd = traj.sample(np.linspace(0.0, float(cfg.get("duration", 10.0)), 2001))[0]
        inside = bool(((qd >= lo) & (qd <= hi)).all())
        if not cfg.get("plant", {}).get("stops", True):
            off.append(name)
            assert not inside, f"{name}: its trajectory is inside the stops: turn them on"
        else:
            assert inside, f"{name}: the trajectory leaves the joint limits"
    assert off == ["so100-enc16", "z1-enc16"]

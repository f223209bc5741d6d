"""n-DOF arms from inline URDFs: prismatic, continuous and fixed joints, chains out of trees.

Closed-loop runs are short (1-3 s) at a coarse period (1e-3 s) with gains derived from the model
(``"auto"``), so the module stays fast.
"""

from __future__ import annotations

import math
import sys
import warnings
from typing import Any

import numpy as np
import pytest

import supertwist as st
from supertwist.control.gains import Uncertainty, derive_gains
from supertwist.robots import chain_urdf
from supertwist.scenarios import build_scenario
from supertwist.sim import Sinusoid, check_limits

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

HALF_PI = math.pi / 2


def _config(source: str, traj: dict[str, Any], duration: float, **extra: Any) -> dict[str, Any]:
    n = len(traj["amplitude"])
    cfg: dict[str, Any] = {
        "name": "inline",
        "duration": duration,
        "control_period": 1e-3,
        "robot": {"source": source, "gravity": 9.81},
        "plant": {"mass_scale": [1.2 if i % 2 == 0 else 0.8 for i in range(n)], "payload": 0.2},
        "initial": {"q0": "trajectory", "q0_offset": 0.03, "v0": [0.0] * n},
        "trajectory": {"type": "sinusoid", **traj},
        "disturbances": [
            {"type": "sinusoid", "amplitude": [1.0] * n, "frequency": [2.0] * n, "phase": 0.0}
        ],
        "observer": {"L": "auto"},
        "surface": {"p": 5, "q": 3, "beta": "auto"},
        "controller": {"C": "auto"},
    }
    cfg.update(extra)
    return cfg


def _second_half_rms(res: st.SimResult) -> np.ndarray:
    half = res.t >= 0.5 * res.t[-1]
    return np.sqrt(np.mean(res.error[half] ** 2, axis=0))


# ---------------------------------------------------------------------------- prismatic
def test_prismatic_chain_tracks_in_closed_loop() -> None:
    # pitch, telescoping (along the link, against gravity), pitch
    xml = chain_urdf(["revolute", "prismatic", "revolute"], axes=["y", "z", "y"])
    traj = {
        "amplitude": [0.5, 0.1, 0.5],  # [rad], [m], [rad]
        "frequency": [1.5, 2.0, 2.5],
        "phase": [HALF_PI] * 3,
        "offset": [0.0, 0.0, 0.3],
    }
    sc = build_scenario(_config(xml, traj, 2.0))
    assert sc.robot.joint_types == ["revolute", "prismatic", "revolute"]
    check_limits(sc.trajectory, sc.robot, sc.duration)
    res = st.simulate(sc)
    e = np.abs(res.error)
    assert np.all(e[0] == pytest.approx(0.03))
    assert np.all(_second_half_rms(res) < 5e-3)
    assert np.all(e[-500:].max(axis=0) < 0.3 * e[0])  # the last 0.5 s: well below the offset
    assert np.all(np.abs(res.tau) <= sc.robot.effort_limits)


# ---------------------------------------------------------------------------- continuous
def _wrapped(x: np.ndarray) -> np.ndarray:
    return np.angle(np.exp(1j * x))


def test_continuous_joint_crossing_pi_has_no_jump() -> None:
    xml = chain_urdf(["continuous", "revolute"], axes=["y", "y"])
    traj = {
        "amplitude": [0.6, 0.4],
        "frequency": [3.0, 1.5],
        "phase": [HALF_PI, HALF_PI],
        "offset": [math.pi, 0.5],  # joint 1 swings across +-pi (at t = 0.52, 1.57, 2.62 s)
    }
    sc = build_scenario(_config(xml, traj, 3.0))
    assert sc.robot.joint_types == ["continuous", "revolute"]
    res = st.simulate(sc)
    q1 = res.q[:, 0]
    cross = np.flatnonzero(np.abs(np.diff(_wrapped(q1))) > math.pi)  # the wrapped angle jumps
    cross = cross[(cross > 60) & (cross < len(q1) - 60)]
    assert cross.size >= 3, "the trajectory should cross +-pi several times"
    e = res.error
    for k in cross:
        near = slice(k - 2, k + 3)  # the steps across the crossing
        ring = np.r_[k - 50 : k - 5, k + 6 : k + 51]  # their neighbours
        for sig in (e, res.tau, res.v_hat):
            step = np.abs(np.diff(sig, axis=0))
            assert np.all(step[near].max(axis=0) <= 3.0 * step[ring].max(axis=0) + 1e-12)
    assert np.all(_second_half_rms(res) < 5e-3)


def test_continuous_joint_is_invariant_under_a_full_turn() -> None:
    xml = chain_urdf(["continuous", "revolute"], axes=["y", "y"])
    runs = []
    for offset in (math.pi, math.pi - 2 * math.pi):
        traj = {
            "amplitude": [0.6, 0.4],
            "frequency": [2.0, 1.5],
            "phase": [HALF_PI, HALF_PI],
            "offset": [offset, 0.5],
        }
        runs.append(st.simulate(build_scenario(_config(xml, traj, 1.0))))
    a, b = runs
    np.testing.assert_allclose(a.q[:, 0] - b.q[:, 0], 2 * math.pi, atol=1e-6)
    np.testing.assert_allclose(a.tau, b.tau, atol=1e-6 * np.abs(a.tau).max())


# ---------------------------------------------------------------------------- fixed joints
_INERTIA = '<inertia ixx="{i}" ixy="0" ixz="0" iyy="{i}" iyz="0" izz="{z}"/>'


def _link(name: str, mass: float, com: float, i: float, z: float) -> str:
    return (
        f'<link name="{name}"><inertial><origin xyz="0 0 {com}"/><mass value="{mass}"/>'
        f"{_INERTIA.format(i=i, z=z)}</inertial></link>"
    )


def _joint(name: str, kind: str, parent: str, child: str, z: float, axis: str = "0 1 0") -> str:
    lim = '<limit lower="-2.8" upper="2.8" effort="100" velocity="5"/>' if kind != "fixed" else ""
    ax = f'<axis xyz="{axis}"/>' if kind != "fixed" else ""
    return (
        f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="0 0 {z}"/>{ax}{lim}</joint>'
    )


def _arm_with_fixed_link() -> str:
    """j1 -> link1 -(fixed, 0.3 m)-> link1b -> j2 -> link2 -(fixed)-> tool."""
    return "\n".join(
        [
            '<robot name="fixed_arm"><link name="base"/>',
            _joint("j1", "revolute", "base", "link1", 0.1),
            _link("link1", 1.0, 0.15, 0.01, 0.001),
            _joint("bracket", "fixed", "link1", "link1b", 0.3),
            _link("link1b", 0.5, 0.0, 0.002, 0.0005),
            _joint("j2", "revolute", "link1b", "link2", 0.0),
            _link("link2", 0.8, 0.2, 0.008, 0.001),
            _joint("tool_joint", "fixed", "link2", "tool", 0.4),
            '<link name="tool"/></robot>',
        ]
    )


def _arm_merged() -> str:
    """The same arm with link1b merged into link1 by hand (parallel-axis theorem)."""
    m1, c1, m2, c2 = 1.0, 0.15, 0.5, 0.3
    m = m1 + m2
    c = (m1 * c1 + m2 * c2) / m  # 0.2 m
    ixx = 0.01 + 0.002 + m1 * (c1 - c) ** 2 + m2 * (c2 - c) ** 2
    return "\n".join(
        [
            '<robot name="merged_arm"><link name="base"/>',
            _joint("j1", "revolute", "base", "link1", 0.1),
            _link("link1", m, c, ixx, 0.0015),
            _joint("j2", "revolute", "link1", "link2", 0.3),
            _link("link2", 0.8, 0.2, 0.008, 0.001),
            _joint("tool_joint", "fixed", "link2", "tool", 0.4),
            '<link name="tool"/></robot>',
        ]
    )


def test_fixed_joints_merge_links() -> None:
    arm = st.load_robot(_arm_with_fixed_link())
    ref = st.load_robot(_arm_merged())
    assert arm.joint_names == ["j1", "j2"]
    assert arm.total_mass == pytest.approx(2.3)
    rng = np.random.default_rng(0)
    for _ in range(20):
        q, v, a = rng.uniform(-2, 2, (3, 2))
        np.testing.assert_allclose(arm.mass_matrix(q), ref.mass_matrix(q), atol=1e-12)
        np.testing.assert_allclose(
            arm.inverse_dynamics(q, v, a), ref.inverse_dynamics(q, v, a), atol=1e-12
        )
    np.testing.assert_allclose(
        arm.frame_position([0.3, -0.4]), ref.frame_position([0.3, -0.4]), atol=1e-12
    )


def test_fixed_joints_between_moving_ones_track_in_closed_loop() -> None:
    xml = chain_urdf(["revolute", "fixed", "revolute", "fixed", "revolute"], axes=["y"] * 5)
    traj = {
        "amplitude": [0.4, 0.4, 0.4],
        "frequency": [1.5, 2.0, 2.5],
        "phase": [HALF_PI] * 3,
        "offset": [0.0, 0.3, -0.3],
    }
    sc = build_scenario(_config(xml, traj, 2.0))
    assert sc.robot.joint_names == ["j1", "j3", "j5"]
    res = st.simulate(sc)
    assert np.all(_second_half_rms(res) < 5e-3)


# ---------------------------------------------------------------------------- trees
def _tree(fixed_branch: bool = False) -> str:
    """base -> j1 -> link1, which carries arm A (j2a, j3a -> tip_a) and branch B (j2b -> tip_b)."""
    kind_b = "fixed" if fixed_branch else "revolute"
    return "\n".join(
        [
            '<robot name="tree"><link name="base"/>',
            _joint("j1", "revolute", "base", "link1", 0.1, "0 0 1"),
            _link("link1", 2.0, 0.1, 0.02, 0.01),
            _joint("j2a", "revolute", "link1", "link2a", 0.2),
            _link("link2a", 1.0, 0.15, 0.01, 0.001),
            _joint("j3a", "revolute", "link2a", "link3a", 0.3),
            _link("link3a", 0.6, 0.12, 0.005, 0.0005),
            _joint("tip_a_joint", "fixed", "link3a", "tip_a", 0.25),
            '<link name="tip_a"/>',
            _joint("j2b", kind_b, "link1", "link2b", 0.2, "1 0 0"),
            _link("link2b", 0.7, 0.1, 0.004, 0.0004),
            _joint("tip_b_joint", "fixed", "link2b", "tip_b", 0.2),
            '<link name="tip_b"/></robot>',
        ]
    )


def test_tree_needs_a_tip() -> None:
    with pytest.raises(st.URDFError, match="tip="):
        st.load_robot(_tree())


def test_chain_extracted_from_a_tree_with_tip() -> None:
    arm = st.load_robot(_tree(), tip="tip_a")
    assert arm.joint_names == ["j1", "j2a", "j3a"]
    assert arm.tool_frame == "tip_a"
    assert arm.total_mass == pytest.approx(4.3)  # branch B rides on link 1, locked at 0
    # the same as the tree with branch B's joint made fixed
    ref = st.load_robot(_tree(fixed_branch=True))
    rng = np.random.default_rng(1)
    for _ in range(20):
        q, v, a = rng.uniform(-2, 2, (3, 3))
        np.testing.assert_allclose(
            arm.inverse_dynamics(q, v, a), ref.inverse_dynamics(q, v, a), atol=1e-12
        )
    other = st.load_robot(_tree(), tip="tip_b")
    assert other.joint_names == ["j1", "j2b"]


def test_chain_from_a_tree_tracks_in_closed_loop() -> None:
    traj = {
        "amplitude": [0.4, 0.4, 0.4],
        "frequency": [1.5, 2.0, 2.5],
        "phase": [HALF_PI] * 3,
        "offset": [0.0, 0.3, -0.3],
    }
    cfg = _config(_tree(), traj, 2.0)
    cfg["robot"]["tip"] = "tip_a"
    sc = build_scenario(cfg)
    res = st.simulate(sc)
    assert np.all(_second_half_rms(res) < 5e-3)


# ---------------------------------------------------------------------------- gains
def test_derived_bound_covers_the_true_disturbance_along_the_trajectory() -> None:
    """The true d(t) = M0^-1 (ID0 - ID + tau_d) of plants inside the box stays under d_max."""
    robot = st.load_robot(chain_urdf(["revolute", "prismatic", "revolute"], axes=["y", "z", "y"]))
    traj = Sinusoid([0.5, 0.1, 0.5], [1.5, 2.0, 2.5], phase=HALF_PI, offset=[0, 0, 0.3])
    tau_max = np.array([1.0, 2.0, 0.5])
    unc = Uncertainty(
        mass_uncertainty=0.2,
        payload=0.3,
        torque_bound=tau_max,
        torque_rate_bound=2.0 * tau_max,
    )
    g = derive_gains(robot, traj, 3.0, unc, margin=1.0, samples=300)
    rng = np.random.default_rng(2)
    ts = np.linspace(0, 3, 300)
    Q, V, A = traj.sample(ts)
    for _ in range(5):
        plant = robot.perturbed(
            mass_scale=rng.choice([0.8, 1.2], size=3), payload=float(rng.uniform(0, 0.3))
        )
        phase = rng.uniform(0, 2 * np.pi, 3)
        d = np.array(
            [
                np.linalg.solve(
                    robot.mass_matrix(q),
                    robot.inverse_dynamics(q, v, a)
                    - plant.inverse_dynamics(q, v, a)
                    + tau_max * np.sin(2.0 * t + phase),
                )
                for t, q, v, a in zip(ts, Q, V, A, strict=True)
            ]
        )
        assert np.all(np.abs(d).max(axis=0) <= g.d_max * (1 + 1e-9))
        d_dot = np.gradient(d, ts, axis=0)
        assert np.all(np.abs(d_dot).max(axis=0) <= g.d_dot_max * 1.02)
    assert 0 < g.input_gain_min < 1
    assert np.all(g.C >= g.d_dot_max / g.input_gain_min - 1e-9)


def test_auto_gains_are_written_to_the_resolved_scenario() -> None:
    sc = st.load_scenario("panda", {"duration": 0.01})
    cfg = sc.config
    assert isinstance(cfg["observer"]["L"], float)
    assert len(cfg["controller"]["C"]) == 7
    assert cfg["surface"]["beta"] > 0
    derived = cfg["gains"]["derived"]
    assert derived["L"] == cfg["observer"]["L"]
    # the resolved TOML reruns to the same controller
    again = build_scenario(tomllib.loads(sc.to_toml()))
    np.testing.assert_allclose(again.controller.stc.k2, sc.controller.stc.k2)
    assert again.controller.observer.a3 == sc.controller.observer.a3


@pytest.mark.parametrize("name", ["panda", "ur5", "kinova", "z1"])
def test_builtin_ndof_trajectories_respect_the_limits(name: str) -> None:
    sc = st.load_scenario(name, {"duration": 5.0})
    check_limits(sc.trajectory, sc.robot, sc.duration, margin=0.05)
    assert np.all(np.abs(sc.q0 - sc.trajectory(0.0)[0]) > 0)  # starts off the trajectory


def test_auto_gains_know_the_control_period() -> None:
    """Beyond the largest usable period the derivation raises, naming it; within, it builds."""
    import re

    with pytest.raises(st.ConfigError, match="largest usable period") as ei:
        st.load_scenario("panda", {"duration": 0.01, "control_period": 0.01})
    h_max = float(re.search(r"largest usable period is ([0-9.e-]+) s", str(ei.value)).group(1))
    assert 1e-3 < h_max < 1e-2
    sc = st.load_scenario("panda", {"duration": 0.01, "control_period": 0.95 * h_max})
    derived = sc.config["gains"]["derived"]
    assert max(derived["sampling_error"]) <= 0.01
    assert derived["largest_period"] == pytest.approx(h_max, rel=1e-2)
    with pytest.raises(st.ConfigError, match="largest usable period"):
        st.load_scenario("panda", {"duration": 0.01, "control_period": 1.05 * h_max})
    # a looser tolerance is the designer's call
    st.load_scenario(
        "panda", {"duration": 0.01, "control_period": 0.01, "gains": {"sampling_tolerance": 0.1}}
    )


def test_the_period_check_refuses_gains_that_fail_at_that_period() -> None:
    """so100 at 1 kHz with 2 % of its effort limits as disturbance (10^4 rad/s^2 on the wrist).

    The derivation refuses it; forced (a looser tolerance), the run tracks 10x worse than the
    shipped scenario, whose disturbance is capped at 5 rad/s^2 (both without the start blend,
    which would hide the loss of control from the 0.05 rad offset).
    """
    eff = st.load_robot("so100").effort_limits
    dist = {"type": "sinusoid", "amplitude": (0.02 * eff).tolist(),
            "frequency": [2.0, 2.3, 2.6, 2.9, 3.2], "phase": [0.0] * 5}  # fmt: skip
    over = {"disturbances": [dist], "blend_time": 0.0}
    with pytest.raises(st.ConfigError, match=r"not valid at control_period = 0.001 s"):
        st.load_scenario("so100-enc16", over)
    forced = st.load_scenario("so100-enc16", {**over, "gains": {"sampling_tolerance": 10.0}})
    assert max(forced.config["gains"]["derived"]["sampling_error"]) > 0.1
    with warnings.catch_warnings():  # (it may run away, or stay within 1 rad: both fail)
        warnings.simplefilter("ignore", st.RunawayWarning)
        assert max(st.compute_metrics(st.simulate(forced)).rms_error) > 1e-2

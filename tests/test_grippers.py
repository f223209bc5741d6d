"""Grippers and tools on any URDF: found by structure, lock globs, tip, continuous joints."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import supertwist as st
from supertwist.cli import main
from supertwist.robots import chain_urdf

from .test_ros_packages import URDF

ARM = [f"joint_{i}" for i in range(1, 7)]
GRIPPER = [
    "finger_joint",
    "right_outer_knuckle_joint",
    "left_inner_knuckle_joint",
    "right_inner_knuckle_joint",
    "left_inner_finger_joint",
    "right_inner_finger_joint",
]


@pytest.fixture(scope="module")
def arm() -> st.Robot:
    return st.load_robot(str(URDF))


def test_robotiq_style_gripper_default_chain_is_the_arm(arm):
    assert arm.joint_names == ARM
    assert sorted(arm.locked_joints) == sorted(GRIPPER)
    assert set(arm.lock_reasons.values()) == {"gripper"}
    assert arm.tool_frame == "flange"  # not a finger pad
    full = pin.buildModelFromUrdf(str(URDF))
    assert full.nq == 12  # what a plain Pinocchio load gives: arm + every gripper joint


def test_the_tool_is_the_flange_at_the_reference_posture(arm):
    q = arm.reference_posture
    flange = arm.frame_position(q, "flange")
    np.testing.assert_allclose(arm.frame_position(q), flange)
    # upright: the joint offsets 0.1 + 0.2 + 0.35 + 0.3 + 0.1 + 0.1 m and the flange 0.05 m
    np.testing.assert_allclose(flange, [0.0, 0.0, 1.2], atol=1e-12)


def test_an_explicit_lock_list_with_globs(arm):
    r = st.load_robot(str(URDF), lock_joints=["finger_joint", "*knuckle*", "*finger_joint"])
    assert r.joint_names == ARM and sorted(r.locked_joints) == sorted(GRIPPER)
    assert r.lock_reasons["finger_joint"] == "requested"
    assert r.lock_reasons["right_inner_finger_joint"] == "requested"
    r5 = st.load_robot(str(URDF), lock_joints=["joint_6", "finger_joint"])
    assert r5.joint_names == ARM[:5]
    # mimic joints are locked even when the list does not name them
    assert r5.lock_reasons["right_outer_knuckle_joint"] == "mimic"


def test_a_pattern_that_matches_nothing_lists_the_joints():
    with pytest.raises(
        st.URDFError, match=r"cannot lock unknown joint\(s\) \['\*wrist\*'\].*joint_1"
    ):
        st.load_robot(str(URDF), lock_joints=["*wrist*"])


def test_a_tip_inside_the_gripper(arm):
    r = st.load_robot(str(URDF), tip="left_inner_finger_pad", lock_joints=["*knuckle*"])
    assert r.tool_frame == "left_inner_finger_pad"
    assert r.joint_names == [*ARM, "finger_joint"]  # the chain to the pad: finger_joint moves
    assert r.lock_reasons["left_inner_finger_joint"] == "mimic"


def test_check_model_lock_and_tip(capsys):
    code = main(["check-model", str(URDF), "--lock", "joint_6,*finger*,*knuckle*", "--tip",
                 "link_5", "--samples", "5"])  # fmt: skip
    out = capsys.readouterr().out
    assert code == 0
    assert "dof        5" in out and "tool frame link_5" in out
    assert "locked     joint_6, finger_joint" in out and "(requested)" in out
    code = main(["check-model", str(URDF), "--samples", "5"])
    out = capsys.readouterr().out
    assert code == 0 and "dof        6" in out and "tool frame flange" in out
    assert f"locked     {', '.join(GRIPPER)} (gripper)" in out
    assert main(["check-model", str(URDF), "--lock", "nope*"]) == 2
    assert "cannot lock unknown joint(s) ['nope*']" in capsys.readouterr().err


def test_no_gripper_on_a_plain_chain():
    r = st.load_robot(chain_urdf(4))
    assert r.locked_joints == () and r.tool_frame == "tool"


def test_a_branch_without_gripper_signs_is_still_a_tree():
    """Two arms on one base are no gripper: the serial check asks for a tip."""
    xml = chain_urdf(2).replace(
        "</robot>",
        '<joint name="other" type="revolute"><parent link="link0"/><child link="o1"/>'
        '<origin xyz="0.2 0 0"/><axis xyz="0 0 1"/>'
        '<limit lower="-1" upper="1" effort="10" velocity="1"/></joint>'
        '<link name="o1"><inertial><mass value="1"/>'
        '<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>'
        "</robot>",
    )
    with pytest.raises(st.URDFError, match="not a serial chain"):
        st.load_robot(xml)
    assert st.load_robot(xml, tip="tool").joint_names == ["j1", "j2"]


def test_bundled_grippers_are_unchanged():
    panda = st.load_robot("panda")
    assert panda.locked_joints == ("panda_finger_joint1", "panda_finger_joint2")
    assert panda.tool_frame == "panda_hand_tcp"
    assert st.load_robot("ur5").locked_joints == ()


def test_mimic_of_a_joint_that_does_not_exist():
    xml = chain_urdf(3).replace(
        '<child link="link3"/>', '<child link="link3"/><mimic joint="j9" multiplier="1"/>'
    )
    with pytest.raises(
        st.URDFError, match=r"'j3': <mimic joint=...> names 'j9', which is no moving"
    ):
        st.load_robot(xml)
    selfref = chain_urdf(2).replace(
        '<child link="link2"/>', '<child link="link2"/><mimic joint="j2"/>'
    )
    with pytest.raises(st.URDFError, match="names itself"):
        st.load_robot(selfref)


def test_continuous_joints_configuration_conversion():
    r = st.load_robot(chain_urdf(["revolute", "continuous", "revolute", "continuous"]))
    assert r.model.nq == 6 and r.dof == 4
    q = np.array([0.3, 2.9, -0.4, -3.0])
    cfg = r.q_to_config(q)
    assert cfg.shape == (r.model.nq,)
    np.testing.assert_allclose(r.config_to_q(cfg), q, atol=1e-15)
    np.testing.assert_allclose(
        r.config_to_q(cfg, near=q + 2 * np.pi), q + [0, 2 * np.pi, 0, 2 * np.pi]
    )
    # raw Pinocchio on robot.model takes the configuration, and agrees with the Robot method
    data = r.model.createData()
    M = pin.crba(r.model, data, cfg)
    np.testing.assert_allclose(np.triu(M) + np.triu(M, 1).T, r.mass_matrix(q), atol=1e-14)
    with pytest.raises(st.ConfigError, match=r"looks like a Pinocchio configuration.*config_to_q"):
        r.mass_matrix(cfg)

"""Bad URDF input: each gets a URDFError that names the problem (and the line where known)."""

from __future__ import annotations

import numpy as np
import pytest

import supertwist as st
from supertwist.robots import chain_urdf

TREE = """<robot name="tree">
  <link name="base"/><link name="a"/><link name="b"/><link name="c"/>
  <joint name="j0" type="revolute"><parent link="base"/><child link="a"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
  <joint name="left" type="revolute"><parent link="a"/><child link="b"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
  <joint name="right" type="revolute"><parent link="a"/><child link="c"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
</robot>"""


def _with_inertia(xml: str) -> str:
    inertial = (
        '<inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" '
        'izz="0.1"/></inertial>'
    )
    for name in "abc":
        xml = xml.replace(f'<link name="{name}"/>', f'<link name="{name}">{inertial}</link>')
    return xml


def test_malformed_xml_carries_reason_and_line():
    xml = '<robot name="x">\n  <link name="a">\n</robot>'
    with pytest.raises(st.URDFError, match=r"line 3.*malformed XML: mismatched tag") as ei:
        st.load_robot(xml)
    assert ei.value.line == 3


def test_missing_file(tmp_path):
    with pytest.raises(st.URDFError, match="file not found"):
        st.load_robot(str(tmp_path / "nope.urdf"))


def test_unknown_robot_name_lists_valid_names():
    with pytest.raises(st.UnknownRobotError, match="unknown robot 'pandaa'.*panda.*ur5") as ei:
        st.load_robot("pandaa")
    assert "kinova" in ei.value.valid


def test_tree_names_the_branching_joint_and_offers_tip():
    with pytest.raises(st.URDFError, match=r"branches after joint 'j0'.*\['left', 'right'\].*tip="):
        st.load_robot(_with_inertia(TREE))


def test_tip_extracts_a_chain_from_a_tree():
    r = st.load_robot(_with_inertia(TREE), tip="c")
    assert r.joint_names == ["j0", "right"]
    assert r.locked_joints == ("left",)
    assert r.tool_frame == "c"


def test_unknown_tip_frame():
    with pytest.raises(st.URDFError, match="tip frame 'zz' does not exist"):
        st.load_robot(_with_inertia(TREE), tip="zz")


def test_floating_base():
    xml = chain_urdf(2).replace(
        'type="fixed"><parent link="base"/>', 'type="floating"><parent link="base"/>', 1
    )
    with pytest.raises(st.URDFError, match=r"joint 'mount' is of type 'floating'.*fixed-base"):
        st.load_robot(xml)


def test_revolute_without_limit_names_joint_and_line():
    xml = chain_urdf(3).replace(
        '<limit lower="-2.8" upper="2.8" effort="200" velocity="10"/></joint>', "</joint>", 1
    )
    with pytest.raises(st.URDFError, match=r"line \d+: revolute joint 'j1' has no <limit>"):
        st.load_robot(xml)


def test_undefined_link():
    xml = chain_urdf(2).replace('<child link="link2"/>', '<child link="ghost"/>')
    with pytest.raises(st.URDFError, match="child link 'ghost', which is not defined"):
        st.load_robot(xml)


def test_missing_meshes_warn_but_dynamics_work(tmp_path):
    xml = chain_urdf(2).replace(
        '<geometry><cylinder radius="0.03" length="0.3"/></geometry>',
        '<geometry><mesh filename="package://nowhere/meshes/link.stl"/></geometry>',
        1,
    )
    path = tmp_path / "arm.urdf"
    path.write_text(xml)
    with pytest.warns(st.MissingMeshWarning, match=r"1 mesh file\(s\) not found.*nowhere"):
        r = st.load_robot(path)
    assert r.dof == 2
    assert np.all(np.isfinite(r.mass_matrix(np.zeros(2))))
    assert r.visual_model is None


def test_lock_unknown_joint_lists_the_joints(panda):
    with pytest.raises(
        st.URDFError, match=r"cannot lock unknown joint\(s\) \['elbow'\].*panda_joint1"
    ):
        st.load_robot("panda", lock_joints=["elbow"])


def test_lock_joint_reduces_dof():
    r = st.load_robot(chain_urdf(4), lock_joints=["j2"])
    assert r.joint_names == ["j1", "j3", "j4"]


def test_wrong_length_q(paper_robot):
    with pytest.raises(st.ConfigError, match=r"q must have shape \(2,\).*got shape \(3,\)"):
        paper_robot.gravity_vector([0.0, 0.0, 0.0])


def test_bad_gravity():
    with pytest.raises(st.ConfigError, match="gravity"):
        st.load_robot(chain_urdf(2), gravity=float("nan"))


def test_not_a_robot_root():
    with pytest.raises(st.URDFError, match="root element is <sdf>"):
        st.load_robot("<sdf version='1.6'></sdf>")

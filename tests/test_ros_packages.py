"""A vendor-style ROS package: package.xml, a URDF six folders deep, meshes, a xacro.

The tree is tests/data/ros_ws/src/st_test_description: the arm's URDF and xacro sit six folders
below the package root (robots/vendor/gen3/v1/6dof/urdf/); the xacro takes arguments (prefix,
gripper), includes a macro through $(find st_test_description) and another by a relative path,
and its base mesh is a $(find) path while the other meshes are package:// URIs.
arm_with_gripper.urdf is the same robot (gripper:=true) written out by hand.
"""

from __future__ import annotations

import os
import shutil
import warnings
from pathlib import Path

import numpy as np
import pytest

import supertwist as st

PKG = Path(__file__).resolve().parent / "data" / "ros_ws" / "src" / "st_test_description"
DEEP = PKG / "robots" / "vendor" / "gen3" / "v1" / "6dof" / "urdf"
XACRO = DEEP / "arm.urdf.xacro"
URDF = DEEP / "arm_with_gripper.urdf"

pytest.importorskip("xacro")


@pytest.fixture(autouse=True)
def _no_ros_env(monkeypatch):
    for var in ("ROS_PACKAGE_PATH", "AMENT_PREFIX_PATH", "SUPERTWIST_MESH_ROOTS"):
        monkeypatch.delenv(var, raising=False)


def _load(source, **kw):
    """load_robot, its visual model, and the MissingMeshWarning messages."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        r = st.load_robot(source, **kw)
        vis = r.visual_model
    msgs = [str(w.message) for w in caught if issubclass(w.category, st.MissingMeshWarning)]
    return r, vis, msgs


def _outside_copy(tmp_path: Path) -> Path:
    """The URDF copied to a folder that is in no package: package:// must be found elsewhere."""
    d = tmp_path / "elsewhere"
    d.mkdir()
    return Path(shutil.copy(URDF, d / "arm.urdf"))


def test_the_tree_is_six_folders_deep():
    assert len(URDF.parent.relative_to(PKG).parts) == 6
    assert st.robots.package_name(PKG) == "st_test_description"


def test_urdf_six_folders_deep_loads_with_no_flag():
    r, vis, msgs = _load(str(URDF))
    assert msgs == [] and vis is not None
    assert len(vis.geometryObjects) == 14  # base, 6 links, 7 gripper links (locked, kept)
    assert r.origin.packages == {"st_test_description": str(PKG)}
    assert r.origin.source == str(URDF)


def test_outside_any_package_the_mesh_package_is_not_found(tmp_path):
    _, vis, msgs = _load(str(_outside_copy(tmp_path)))
    assert vis is None
    assert "package 'st_test_description' not found" in msgs[0]
    assert "ROS_PACKAGE_PATH (not set)" in msgs[0] and "AMENT_PREFIX_PATH (not set)" in msgs[0]


def test_found_through_ros_package_path(tmp_path, monkeypatch):
    path = _outside_copy(tmp_path)
    monkeypatch.setenv(
        "ROS_PACKAGE_PATH", os.pathsep.join([str(tmp_path / "none"), str(PKG.parent)])
    )
    r, vis, msgs = _load(str(path))
    assert msgs == [] and vis is not None
    assert r.origin.packages["st_test_description"] == str(PKG)


def test_found_through_ament_prefix_path(tmp_path, monkeypatch):
    path = _outside_copy(tmp_path)
    prefix = tmp_path / "install"
    (prefix / "share").mkdir(parents=True)
    os.symlink(PKG, prefix / "share" / "st_test_description")
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(prefix))
    r, vis, msgs = _load(str(path))
    assert msgs == [] and vis is not None
    assert r.origin.packages["st_test_description"] == str(PKG)  # the real path


@pytest.mark.parametrize("which", ["parent", "package", "workspace"])
def test_found_through_package_dirs(tmp_path, which):
    path = _outside_copy(tmp_path)
    d = {"parent": PKG.parent, "package": PKG, "workspace": PKG.parent.parent}[which]
    r, vis, msgs = _load(str(path), package_dirs=[d])
    assert msgs == [] and vis is not None
    assert r.origin.packages["st_test_description"] == str(PKG)


def test_the_crawl_skips_ignored_folders(tmp_path, monkeypatch):
    path = _outside_copy(tmp_path)
    ws = tmp_path / "ws"
    shutil.copytree(PKG, ws / "ignored" / "st_test_description")
    (ws / "ignored" / "CATKIN_IGNORE").touch()
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(ws))
    _, vis, msgs = _load(str(path))
    assert vis is None and "not found" in msgs[0]


def test_a_mesh_outside_the_roots_is_refused_naming_the_roots(tmp_path):
    ws = tmp_path / "ws"
    pkg = Path(shutil.copytree(PKG, ws / "st_test_description"))
    secret = ws / "secret.stl"
    shutil.copy(PKG / "meshes" / "box.stl", secret)
    urdf = pkg / URDF.relative_to(PKG)
    urdf.write_text(
        urdf.read_text().replace(
            "package://st_test_description/meshes/box.stl",
            "package://st_test_description/../secret.stl",
            1,
        )
    )
    r, vis, msgs = _load(str(urdf))
    assert vis is None and r.dof == 6
    assert f"resolves to {secret}, outside the URDF's folder and package roots" in msgs[0]
    assert f"the roots: {urdf.parent}, {pkg}" in msgs[0]
    # declaring the folder as a root lets it in
    _, vis, msgs = _load(str(urdf), mesh_roots=[ws])
    assert msgs == [] and vis is not None


def _same_model(a: st.Robot, b: st.Robot) -> None:
    assert a.joint_names == b.joint_names and a.dof == b.dof
    np.testing.assert_array_equal(a.position_limits, b.position_limits)
    np.testing.assert_array_equal(a.effort_limits, b.effort_limits)
    assert a.tool_frame == b.tool_frame and a.locked_joints == b.locked_joints
    rng = np.random.default_rng(0)
    for _ in range(5):
        q, v = rng.uniform(-2, 2, a.dof), rng.uniform(-1, 1, a.dof)
        np.testing.assert_allclose(a.mass_matrix(q), b.mass_matrix(q), rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(a.bias_forces(q, v), b.bias_forces(q, v), rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(a.frame_position(q), b.frame_position(q), atol=1e-14)
    assert sorted(f.name for f in a.model.frames) == sorted(f.name for f in b.model.frames)


def test_the_xacro_gives_the_same_model_as_the_expanded_urdf(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # relative includes are the file's, not the current folder's
    expanded, _, _ = _load(str(URDF))
    xr, vis, msgs = _load(str(XACRO), xacro_args={"gripper": True})
    _same_model(expanded, xr)
    assert msgs == [] and len(vis.geometryObjects) == 14
    assert xr.origin.xacro_args == {"gripper": True}
    assert xr.origin.packages == {"st_test_description": str(PKG)}


def test_xacro_arguments_change_the_model():
    bare = st.load_robot(XACRO)  # gripper:=false by default: no gripper, nothing locked
    assert bare.locked_joints == () and bare.tool_frame == "flange"
    pre = st.load_robot(str(XACRO), xacro_args={"prefix": "left_", "gripper": "false"})
    assert pre.joint_names == [f"left_joint_{i}" for i in range(1, 7)]
    assert pre.tool_frame == "left_flange"
    q = np.linspace(-1, 1, 6)
    np.testing.assert_allclose(pre.mass_matrix(q), bare.mass_matrix(q), rtol=1e-12)


def test_xacro_find_of_a_missing_package_names_the_roots(tmp_path):
    x = tmp_path / "broken.urdf.xacro"
    x.write_text(
        '<robot name="b" xmlns:xacro="http://www.ros.org/wiki/xacro">'
        '<xacro:include filename="$(find no_such_pkg)/urdf/x.xacro"/><link name="a"/></robot>'
    )
    with pytest.raises(st.URDFError) as err:
        st.load_robot(str(x), package_dirs=[PKG.parent])
    msg = str(err.value)
    assert "$(find no_such_pkg): package 'no_such_pkg' not found" in msg
    assert f"package_dirs {PKG.parent}" in msg and "ROS_PACKAGE_PATH (not set)" in msg


def test_xacro_errors_are_urdf_errors(tmp_path):
    x = tmp_path / "bad.xacro"
    x.write_text(
        '<robot name="b" xmlns:xacro="http://www.ros.org/wiki/xacro"><xacro:nope/></robot>'
    )
    with pytest.raises(st.URDFError, match="xacro failed"):
        st.load_robot(str(x))
    with pytest.raises(st.URDFError, match=r"xacro_args\['prefix'\].*string, a number or a bool"):
        st.load_robot(str(XACRO), xacro_args={"prefix": [1, 2]})
    with pytest.raises(st.URDFError, match="not a xacro file"):
        st.load_robot(str(URDF), xacro_args={"prefix": "a"})


def test_check_model_reads_the_xacro(capsys):
    from supertwist.cli import main

    code = main(["check-model", str(XACRO), "--xacro-arg", "gripper=true", "--samples", "5"])
    out = capsys.readouterr().out
    assert code == 0
    assert "locked     finger_joint, right_outer_knuckle_joint" in out and "(gripper)" in out
    assert "tool frame flange" in out
    assert f"package    st_test_description: {PKG}" in out

"""A scenario file in another folder, with relative paths: runs and views from any directory."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

import supertwist as st
from supertwist.cli import main

from .test_ros_packages import PKG, URDF

SCENARIO = """
name = "vendor-arm"
duration = 0.3
control_period = 0.001
[robot]
source = "{source}"
{extra}
[initial]
q0 = "trajectory"
[trajectory]
type = "sinusoid"
amplitude = [0.1, 0.1, 0.1, 0.1, 0.1, 0.1]
frequency = [0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
offset = [0.0, 0.3, -0.3, 0.0, 0.2, 0.0]
[observer]
L = 200.0
[controller]
C = 20.0
"""


@pytest.fixture(autouse=True)
def _no_ros_env(monkeypatch):
    for var in ("ROS_PACKAGE_PATH", "AMENT_PREFIX_PATH", "SUPERTWIST_MESH_ROOTS"):
        monkeypatch.delenv(var, raising=False)


@pytest.fixture
def project(tmp_path) -> Path:
    """project/robots/<the package>, project/scenarios/arm.toml (paths relative to it)."""
    pkg = Path(shutil.copytree(PKG, tmp_path / "project" / "robots" / PKG.name))
    (tmp_path / "project" / "scenarios").mkdir()
    rel = Path("..") / "robots" / PKG.name / URDF.relative_to(PKG)
    toml = tmp_path / "project" / "scenarios" / "arm.toml"
    toml.write_text(SCENARIO.format(source=rel.as_posix(), extra=""))
    assert (toml.parent / rel).resolve() == (pkg / URDF.relative_to(PKG)).resolve()
    for d in ("cwd1", "cwd2", "cwd3"):
        (tmp_path / d).mkdir()
    return toml


def test_relative_robot_path_is_the_files(project, monkeypatch, capsys):
    tmp = project.parents[2]
    monkeypatch.chdir(tmp / "cwd1")
    out = tmp / "out"
    assert main(["run", str(project), "--out", str(out), "--no-figures", "--quiet"]) == 0
    printed = capsys.readouterr().out
    assert "tool frame flange" in printed and "(gripper)" in printed
    meta = json.loads((out / "meta.json").read_text())
    real = (project.parent / "../robots" / PKG.name / URDF.relative_to(PKG)).resolve()
    assert meta["robot"]["source"] == str(real)
    assert meta["robot"]["package_dirs"] == [str(real.parents[6])]  # the package, found above
    resolved = st.load_scenario(out / "scenario.toml").config["robot"]
    assert resolved["source"] == str(real)

    # view and rerun from two other folders
    monkeypatch.chdir(tmp / "cwd2")
    robot = st.SimResult.load(out).load_robot()
    assert robot.joint_names == [f"joint_{i}" for i in range(1, 7)]
    assert main(["view", str(out), "--html", "page.html"]) == 0
    assert (tmp / "cwd2" / "page.html").stat().st_size > 100_000
    monkeypatch.chdir(tmp / "cwd3")
    assert (
        main(["run", str(out / "scenario.toml"), "--out", "again", "--no-figures", "--quiet"]) == 0
    )
    first = json.loads((out / "metrics.json").read_text())["rms_error"]
    assert json.loads((tmp / "cwd3" / "again" / "metrics.json").read_text())["rms_error"] == first


def test_relative_package_dirs_are_the_files(project, monkeypatch):
    """A URDF outside its package, whose package:// meshes come from package_dirs."""
    tmp = project.parents[2]
    shutil.copy(URDF, project.parent / "arm.urdf")
    project.write_text(SCENARIO.format(source="arm.urdf", extra='package_dirs = ["../robots"]'))
    monkeypatch.chdir(tmp / "cwd1")
    sc = st.load_scenario(project)
    assert sc.robot_spec["source"] == str((project.parent / "arm.urdf").resolve())
    assert sc.robot_spec["package_dirs"][0] == str(tmp / "project" / "robots")
    assert sc.robot.visual_model is not None  # the meshes were found through package_dirs


def test_run_lock_and_tip_flags(project, monkeypatch, capsys):
    monkeypatch.chdir(project.parents[2] / "cwd1")
    code = main(["run", str(project), "--out", "o", "--no-figures", "--quiet",
                 "--lock", "*finger*,*knuckle*", "--tip", "flange"])  # fmt: skip
    printed = capsys.readouterr().out
    assert code == 0
    assert "(requested)" in printed and "tool frame flange" in printed
    spec = json.loads(Path("o/meta.json").read_text())["robot"]
    assert spec["lock_joints"] == ["*finger*", "*knuckle*"] and spec["tip"] == "flange"
    assert main(["run", str(project), "--out", "o", "--lock", "nothing*"]) == 2
    assert "cannot lock unknown joint(s) ['nothing*']" in capsys.readouterr().err


def test_a_xacro_in_a_scenario(project, monkeypatch):
    pytest.importorskip("xacro")
    rel = (Path("..") / "robots" / PKG.name / URDF.relative_to(PKG)).with_name("arm.urdf.xacro")
    project.write_text(
        SCENARIO.format(source=rel.as_posix(), extra="xacro_args = {gripper = true}")
    )
    monkeypatch.chdir(project.parents[2] / "cwd1")
    sc = st.load_scenario(project)
    assert sc.robot.tool_frame == "flange" and "finger_joint" in sc.robot.lock_reasons
    assert sc.robot_spec["xacro_args"] == {"gripper": True}
    assert (
        sc.robot_spec["source"].endswith("arm.urdf.xacro")
        and Path(sc.robot_spec["source"]).is_absolute()
    )
    again = st.load_scenario(project, ['robot.xacro_args.prefix="l_"'])
    assert again.robot.joint_names[0] == "l_joint_1"

"""Registry of the robots shipped by the ``example-robot-data`` package.

We depend on ``example-robot-data`` (the package that ships the robot files) rather than on
``example-robot-data-loaders``: the loaders pin an older release of the data, and all we need
from them is a path table, kept here. Nothing is fetched from the network.
"""

from __future__ import annotations

import re
import sys
from dataclasses import dataclass
from pathlib import Path

__all__ = [
    "ENTRIES",
    "GRIPPER_PATTERN",
    "RobotEntry",
    "available_robots",
    "entry_urdf_path",
    "paper_urdf_path",
    "robot_entry",
    "robots_root",
    "share_dir",
]

#: Names of gripper joints and links: one piece of the evidence for a gripper (see
#: :mod:`supertwist._grippers`).
GRIPPER_PATTERN = re.compile(r"finger|gripper|jaw|knuckle|claw", re.IGNORECASE)


@dataclass(frozen=True)
class RobotEntry:
    """Where the files of one example-robot-data robot live (relative to ``robots/``)."""

    name: str
    urdf: str
    srdf: str | None = None
    description: str = ""
    #: the tool frame, where the structural default (the flange) is not the one the bundled
    #: scenarios were measured with
    tool: str | None = None


ENTRIES = [
    RobotEntry(
        "panda",
        "panda_description/urdf/panda.urdf",
        "panda_description/srdf/panda.srdf",
        "Franka Emika Panda, 7 DOF (+2 finger joints, locked)",
    ),
    RobotEntry(
        "ur3",
        "ur_description/urdf/ur3_robot.urdf",
        "ur_description/srdf/ur5.srdf",
        "Universal Robots UR3, 6 DOF",
    ),
    RobotEntry(
        "ur5",
        "ur_description/urdf/ur5_robot.urdf",
        "ur_description/srdf/ur5.srdf",
        "Universal Robots UR5, 6 DOF",
    ),
    RobotEntry(
        "ur10",
        "ur_description/urdf/ur10_robot.urdf",
        "ur_description/srdf/ur5.srdf",
        "Universal Robots UR10, 6 DOF",
    ),
    RobotEntry(
        "kinova",
        "kinova_description/robots/kinova.urdf",
        "kinova_description/srdf/kinova.srdf",
        "Kinova Jaco2 j2s6s200, 6 DOF, three continuous joints",
    ),
    RobotEntry(
        "z1",
        "z1_description/urdf/z1.urdf",
        "z1_description/srdf/z1.srdf",
        "Unitree Z1, 6 DOF (+gripper joint, locked)",
        tool="gripperMover",
    ),
    RobotEntry(
        "xarm7",
        "xarm_description/urdf/xarm7.urdf",
        "xarm_description/srdf/xarm7.srdf",
        "UFactory xArm7, 7 DOF",
    ),
    RobotEntry(
        "so100",
        "so_arm_description/urdf/so100.urdf",
        None,
        "SO-ARM100, 5 DOF (+gripper joint, locked)",
        tool="jaw",
    ),
    RobotEntry(
        "paper_2dof", "", None, "the source paper's 2-DOF arm (urdf/paper_2dof.urdf; gravity=9.8)"
    ),
    RobotEntry(
        "double_pendulum",
        "double_pendulum_description/urdf/double_pendulum.urdf",
        None,
        "planar double pendulum, 2 DOF",
    ),
]
_BY_NAME = {e.name: e for e in ENTRIES}


def share_dir() -> Path:
    """The ``share/`` folder that holds ``example-robot-data/`` (package:// root)."""
    for base in [Path(sys.prefix), *map(Path, sys.path)]:
        for cand in (
            base / "cmeel.prefix" / "share",
            base / "share",
            base
            / "lib"
            / f"python{sys.version_info[0]}.{sys.version_info[1]}"
            / "site-packages"
            / "cmeel.prefix"
            / "share",
        ):
            if (cand / "example-robot-data" / "robots").is_dir():
                return cand
    raise FileNotFoundError(
        "the example-robot-data files were not found: install them with "
        "`pip install example-robot-data`"
    )


def robots_root() -> Path:
    """The ``robots/`` folder of example-robot-data."""
    return share_dir() / "example-robot-data" / "robots"


def available_robots() -> list[str]:
    """Names accepted by :func:`supertwist.load_robot`, sorted."""
    return sorted(_BY_NAME)


def paper_urdf_path() -> Path:
    """Path of the paper's 2-DOF arm URDF shipped with the package."""
    return Path(__file__).resolve().parent.parent / "data" / "paper_2dof.urdf"


def entry_urdf_path(entry: RobotEntry) -> Path:
    """The URDF file of a registry entry."""
    if entry.name == "paper_2dof":
        return paper_urdf_path()
    return robots_root() / entry.urdf


def robot_entry(name: str) -> RobotEntry | None:
    """The registry entry of ``name``, or None."""
    return _BY_NAME.get(name)

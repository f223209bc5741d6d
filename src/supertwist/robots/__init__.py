"""Robot description files: the bundled robot table, ROS packages, xacro, safe file reading.

* :mod:`.table`: the robots of the ``example-robot-data`` package, by name;
* :mod:`.packages`: ROS package resolution (``package://``, ``$(find)``) and confined meshes;
* :mod:`.xacro`: xacro files expanded to URDF without a ROS install;
* :mod:`.origin`: where a loaded robot came from (absolute paths, packages used);
* :mod:`.files`: reading a description file (regular files below a size cap);
* :mod:`.srdf`: the SRDF reference posture of a named robot;
* :mod:`.chains`: generated serial chains (tests, examples, benchmarks).
"""

from .chains import chain_urdf
from .files import read_regular_file
from .origin import RobotOrigin
from .packages import PackageSearch, package_name, resolve_mesh
from .srdf import srdf_posture
from .table import (
    ENTRIES,
    GRIPPER_PATTERN,
    RobotEntry,
    available_robots,
    entry_urdf_path,
    paper_urdf_path,
    robot_entry,
    robots_root,
    share_dir,
)
from .xacro import XacroError, expand_xacro, is_xacro

__all__ = [
    "ENTRIES",
    "GRIPPER_PATTERN",
    "PackageSearch",
    "RobotEntry",
    "RobotOrigin",
    "XacroError",
    "available_robots",
    "chain_urdf",
    "entry_urdf_path",
    "expand_xacro",
    "is_xacro",
    "package_name",
    "paper_urdf_path",
    "read_regular_file",
    "resolve_mesh",
    "robot_entry",
    "robots_root",
    "share_dir",
    "srdf_posture",
]

"""Where a loaded robot came from, in absolute terms: enough to load it again from any folder."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

__all__ = ["RobotOrigin"]


@dataclass(frozen=True)
class RobotOrigin:
    """The resolved source of a :class:`~supertwist.Robot`.

    Attributes:
        source: the robot's name, the real (absolute) path of its URDF or xacro file, or
            ``"<URDF string>"``.
        packages: ROS package name -> the real path of the folder it was found in (for
            ``package://`` meshes and a xacro's ``$(find)``).
        xacro_args: the arguments a xacro file was expanded with.
    """

    source: str
    packages: dict[str, str] = field(default_factory=dict)
    xacro_args: dict[str, Any] = field(default_factory=dict)

    @property
    def package_dirs(self) -> list[str]:
        """The package folders, as ``package_dirs`` for :func:`~supertwist.load_robot`."""
        return sorted(set(self.packages.values()))

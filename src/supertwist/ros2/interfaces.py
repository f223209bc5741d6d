"""Hardware interfaces shaped like ros2_control's loaned state and command interfaces.

A controller manager loans a controller one handle per ``<joint>/<interface>`` it asked for
(``hardware_interface::LoanedStateInterface`` / ``LoanedCommandInterface``). These are the same
handles in plain Python: a value and its name. The controller reads the position state
interfaces and writes the effort command interfaces; a loop (a test, the rclpy node of
examples/ros2/, a simulator) writes the states and reads the commands.
"""

from __future__ import annotations

import math

__all__ = ["CommandInterface", "StateInterface"]


class StateInterface:
    """A read-only handle ``<prefix>/<interface>`` (e.g. ``panda_joint1/position``).

    Args:
        prefix: the joint's name.
        interface: the interface's name (``position``, ``velocity``, ...).
        value: the initial value (NaN: not read yet).
    """

    def __init__(self, prefix: str, interface: str, value: float = math.nan) -> None:
        self.prefix = prefix
        self.interface = interface
        self.value = float(value)

    def get_name(self) -> str:
        """``<prefix>/<interface>``."""
        return f"{self.prefix}/{self.interface}"

    def get_prefix_name(self) -> str:
        """The joint's name."""
        return self.prefix

    def get_interface_name(self) -> str:
        """The interface's name."""
        return self.interface

    def get_value(self) -> float:
        """The current value (SI units: rad, rad/s, N m)."""
        return self.value

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.get_name()!r}, {self.value!r})"


class CommandInterface(StateInterface):
    """A writable handle ``<prefix>/<interface>`` (e.g. ``panda_joint1/effort``)."""

    def set_value(self, value: float) -> bool:
        """Write the command; True (ros2_control's handles return whether it was written)."""
        self.value = float(value)
        return True

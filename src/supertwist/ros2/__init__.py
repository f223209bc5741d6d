"""The controller in a ros2_control-shaped stack: lifecycle, loaned interfaces, YAML parameters.

:class:`EffortController` has the lifecycle of a ``controller_interface::ControllerInterface``
(``on_configure``, ``on_activate``, ``on_deactivate``, ``update(time, period)``) and reads the
position state interfaces and writes the effort command interfaces it is loaned
(:mod:`supertwist.ros2.interfaces`). Nothing here imports ROS: examples/ros2/ has an rclpy node
built on it, which needs a ROS 2 installation.
"""

from .controller import CallbackReturn, EffortController, ReturnType, load_parameters
from .interfaces import CommandInterface, StateInterface

__all__ = [
    "CallbackReturn",
    "CommandInterface",
    "EffortController",
    "ReturnType",
    "StateInterface",
    "load_parameters",
]

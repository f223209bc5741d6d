"""A ROS 2 node: /joint_states in, efforts out, through supertwist's ros2_control-shaped adapter.

It cannot run without a ROS 2 installation (rclpy, sensor_msgs, std_msgs, trajectory_msgs come
from ROS, not from PyPI); supertwist itself needs none. Topics:

* subscribes ``/joint_states`` (sensor_msgs/JointState, from the joint_state_broadcaster): the
  positions [rad] by joint name;
* publishes ``/effort_controller/commands`` (std_msgs/Float64MultiArray) [N m], in the order of
  the effort controller's ``joints``: what an ``effort_controllers/JointGroupEffortController``
  (a ``forward_command_controller``) forwards to the hardware's effort command interfaces;
* subscribes ``~/trajectory`` (trajectory_msgs/JointTrajectory) with ``reference: online``.

A timer runs :meth:`supertwist.ros2.EffortController.update` at the scenario's control rate.
An executor's timer in Python jitters by tens to hundreds of microseconds, and a topic hop
adds latency: for a hard 1 kHz loop run the controller inside the controller manager instead
(docs/robot_stack.md). Run: ``ros2 launch examples/ros2/supertwist.launch.py``, or
``python3 supertwist_effort_node.py --params supertwist_controller.yaml``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

try:
    import rclpy
    from rclpy.node import Node
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64MultiArray
    from trajectory_msgs.msg import JointTrajectory
except ImportError:  # no ROS 2 here: say so and stop
    rclpy = None
    Node = object  # type: ignore[assignment,misc]

from supertwist.ros2 import (
    CallbackReturn,
    CommandInterface,
    EffortController,
    ReturnType,
    StateInterface,
    load_parameters,
)

HERE = Path(__file__).resolve().parent


class SupertwistEffortNode(Node):  # type: ignore[misc,valid-type]
    """The adapter with its interfaces filled from /joint_states and sent as a command."""

    def __init__(self, params: dict) -> None:
        super().__init__("supertwist_controller")
        self.ctrl = EffortController()
        if self.ctrl.on_configure(params) is not CallbackReturn.SUCCESS:
            raise SystemExit(f"supertwist: on_configure failed: {self.ctrl.error}")
        joints = self.ctrl.joints
        self.states = {j: StateInterface(j, "position") for j in joints}  # [rad]
        self.cmds = [CommandInterface(j, "effort", 0.0) for j in joints]  # [N m]
        self.ctrl.assign_interfaces(self.cmds, list(self.states.values()))
        self.dt = float(self.ctrl.controller.dt)  # [s]
        self.pub = self.create_publisher(Float64MultiArray, "/effort_controller/commands", 1)
        self.create_subscription(JointState, "/joint_states", self.on_joint_state, 1)
        self.create_subscription(JointTrajectory, "~/trajectory", self.on_trajectory, 1)
        self.last = None
        self.timer = self.create_timer(self.dt, self.on_timer)

    def on_joint_state(self, msg: JointState) -> None:
        for name, q in zip(msg.name, msg.position, strict=False):
            if name in self.states:
                self.states[name].value = q

    def on_trajectory(self, msg: JointTrajectory) -> None:
        self.ctrl.push_trajectory(msg)

    def on_timer(self) -> None:
        now = self.get_clock().now().nanoseconds * 1e-9  # [s]
        if self.ctrl.state != "active":
            if self.ctrl.on_activate() is not CallbackReturn.SUCCESS:
                return  # (no joint state yet)
            self.last = now
        period = self.dt if self.last is None else now - self.last
        self.last = now
        if self.ctrl.update(now, period) is not ReturnType.OK:
            self.get_logger().error(f"update: {self.ctrl.error}")
            return
        self.pub.publish(Float64MultiArray(data=[c.get_value() for c in self.cmds]))

    def destroy_node(self) -> None:
        self.ctrl.on_deactivate()  # zero effort
        self.pub.publish(Float64MultiArray(data=[0.0] * len(self.cmds)))
        super().destroy_node()


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--params", default=str(HERE / "supertwist_controller.yaml"))
    ap.add_argument("--controller", default="supertwist_controller")
    args, ros_args = ap.parse_known_args(argv)
    if rclpy is None:
        print(
            "supertwist_effort_node: needs a ROS 2 installation (rclpy, sensor_msgs, std_msgs, "
            "trajectory_msgs); source it (e.g. /opt/ros/jazzy/setup.bash) and run again",
            file=sys.stderr,
        )
        return 2
    params = load_parameters(args.params, args.controller)
    rclpy.init(args=ros_args)
    node = SupertwistEffortNode(params)
    try:
        rclpy.spin(node)
    except KeyboardInterrupt:
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())

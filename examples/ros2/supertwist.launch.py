"""ROS 2 launch file: the supertwist effort node beside a ros2_control stack (needs ROS 2).

Starts the node of supertwist_effort_node.py with the parameters file of this folder. The
controller manager (your robot's hardware interface or a simulator's) must run the
joint_state_broadcaster and the effort_controller of supertwist_controller.yaml; start them as
your robot's bringup does (e.g. ``ros2 control load_controller --set-state active
effort_controller``).

    ros2 launch examples/ros2/supertwist.launch.py
"""

from pathlib import Path

try:
    from launch import LaunchDescription
    from launch.actions import ExecuteProcess
except ImportError as exc:  # no ROS 2 here
    raise SystemExit("supertwist.launch.py needs a ROS 2 installation (ros2 launch)") from exc

HERE = Path(__file__).resolve().parent


def generate_launch_description() -> "LaunchDescription":
    node = HERE / "supertwist_effort_node.py"
    params = HERE / "supertwist_controller.yaml"
    return LaunchDescription(
        [
            ExecuteProcess(
                cmd=["python3", str(node), "--params", str(params)],
                output="screen",
                name="supertwist_controller",
            )
        ]
    )

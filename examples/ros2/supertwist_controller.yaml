# Parameters in the form of a ros2_control controller's (controller_manager's YAML file).
# The controller manager runs the hardware at update_rate; the supertwist node
# (supertwist_effort_node.py) reads /joint_states and writes the efforts that an
# effort_controllers/JointGroupEffortController (a forward_command_controller) forwards.
controller_manager:
  ros__parameters:
    update_rate: 1000  # [Hz]: the scenario's control period must match (panda-enc16: 1 ms)
    joint_state_broadcaster:
      type: joint_state_broadcaster/JointStateBroadcaster
    effort_controller:
      type: effort_controllers/JointGroupEffortController

effort_controller:
  ros__parameters:
    joints: [panda_joint1, panda_joint2, panda_joint3, panda_joint4, panda_joint5, panda_joint6,
             panda_joint7]

supertwist_controller:
  ros__parameters:
    # a built-in scenario name or a TOML file: the model, the gains, the control period
    scenario: panda-enc16
    # overrides, as for `supertwist run --set`
    set: []
    joints: [panda_joint1, panda_joint2, panda_joint3, panda_joint4, panda_joint5, panda_joint6,
             panda_joint7]
    state_interface: position
    command_interface: effort
    # "scenario": the scenario's trajectory (its clock restarts at each activation);
    # "online": goals from a trajectory_msgs/JointTrajectory topic, jerk-limited by these limits
    reference: scenario
    limits: {max_velocity: 0.6, max_acceleration: 1.5, max_jerk: 5.0}

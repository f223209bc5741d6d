<?xml version="1.0"?>
<!-- A Robotiq 2F-85-style gripper: finger_joint drives five <mimic> joints (a tree, as in the
     vendor's URDF). -->
<robot xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:macro name="st_gripper_link" params="name mass">
    <link name="${name}">
      <inertial>
        <mass value="${mass}"/>
        <inertia ixx="${mass * 1e-4}" ixy="0" ixz="0" iyy="${mass * 1e-4}" iyz="0" izz="${mass * 1e-4}"/>
      </inertial>
      <visual>
        <geometry><mesh filename="package://st_test_description/meshes/box.stl" scale="0.02 0.02 0.04"/></geometry>
      </visual>
    </link>
  </xacro:macro>

  <xacro:macro name="st_knuckle" params="name parent child y multiplier">
    <joint name="${name}" type="revolute">
      <parent link="${parent}"/>
      <child link="${child}"/>
      <origin xyz="0 ${y} 0.05"/>
      <axis xyz="1 0 0"/>
      <limit lower="-0.8" upper="0.8" effort="5" velocity="2.0"/>
      <xacro:if value="${multiplier != 0}">
        <mimic joint="finger_joint" multiplier="${multiplier}" offset="0"/>
      </xacro:if>
    </joint>
  </xacro:macro>

  <xacro:macro name="st_gripper" params="parent">
    <joint name="robotiq_85_base_joint" type="fixed">
      <parent link="${parent}"/>
      <child link="robotiq_85_base_link"/>
    </joint>
    <xacro:st_gripper_link name="robotiq_85_base_link" mass="0.6"/>
    <xacro:st_knuckle name="finger_joint" parent="robotiq_85_base_link" child="left_outer_knuckle" y="0.03" multiplier="0"/>
    <xacro:st_gripper_link name="left_outer_knuckle" mass="0.03"/>
    <xacro:st_knuckle name="right_outer_knuckle_joint" parent="robotiq_85_base_link" child="right_outer_knuckle" y="-0.03" multiplier="1"/>
    <xacro:st_gripper_link name="right_outer_knuckle" mass="0.03"/>
    <xacro:st_knuckle name="left_inner_knuckle_joint" parent="robotiq_85_base_link" child="left_inner_knuckle" y="0.015" multiplier="1"/>
    <xacro:st_gripper_link name="left_inner_knuckle" mass="0.03"/>
    <xacro:st_knuckle name="right_inner_knuckle_joint" parent="robotiq_85_base_link" child="right_inner_knuckle" y="-0.015" multiplier="1"/>
    <xacro:st_gripper_link name="right_inner_knuckle" mass="0.03"/>
    <xacro:st_knuckle name="left_inner_finger_joint" parent="left_outer_knuckle" child="left_inner_finger" y="0" multiplier="-1"/>
    <xacro:st_gripper_link name="left_inner_finger" mass="0.02"/>
    <xacro:st_knuckle name="right_inner_finger_joint" parent="right_outer_knuckle" child="right_inner_finger" y="0" multiplier="-1"/>
    <xacro:st_gripper_link name="right_inner_finger" mass="0.02"/>
    <joint name="left_inner_finger_pad_joint" type="fixed">
      <parent link="left_inner_finger"/>
      <child link="left_inner_finger_pad"/>
      <origin xyz="0 0 0.04"/>
    </joint>
    <link name="left_inner_finger_pad"/>
    <joint name="right_inner_finger_pad_joint" type="fixed">
      <parent link="right_inner_finger"/>
      <child link="right_inner_finger_pad"/>
      <origin xyz="0 0 0.04"/>
    </joint>
    <link name="right_inner_finger_pad"/>
  </xacro:macro>
</robot>

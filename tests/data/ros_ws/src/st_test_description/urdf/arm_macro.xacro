<?xml version="1.0"?>
<!-- A 6-DOF arm: base_link, joint_1..joint_6, link_1..link_6 and a flange. -->
<robot xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:property name="pkg" value="st_test_description"/>
  <xacro:property name="r" value="0.04"/>

  <xacro:macro name="st_link" params="name length mass">
    <link name="${name}">
      <inertial>
        <origin xyz="0 0 ${length / 2}"/>
        <mass value="${mass}"/>
        <inertia ixx="${mass * (3 * r * r + length * length) / 12}" ixy="0" ixz="0"
                 iyy="${mass * (3 * r * r + length * length) / 12}" iyz="0"
                 izz="${mass * r * r / 2}"/>
      </inertial>
      <visual>
        <origin xyz="0 0 ${length / 2}"/>
        <geometry><mesh filename="package://${pkg}/meshes/box.stl" scale="0.08 0.08 ${length}"/></geometry>
      </visual>
    </link>
  </xacro:macro>

  <xacro:macro name="st_joint" params="prefix i parent axis z effort">
    <joint name="${prefix}joint_${i}" type="revolute">
      <parent link="${parent}"/>
      <child link="${prefix}link_${i}"/>
      <origin xyz="0 0 ${z}"/>
      <axis xyz="${axis}"/>
      <limit lower="-2.8" upper="2.8" effort="${effort}" velocity="2.0"/>
    </joint>
  </xacro:macro>

  <xacro:macro name="st_arm" params="prefix">
    <link name="${prefix}base_link">
      <inertial>
        <mass value="2.0"/>
        <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
      </inertial>
      <visual>
        <geometry><mesh filename="$(find st_test_description)/meshes/box.stl" scale="0.2 0.2 0.1"/></geometry>
      </visual>
    </link>
    <xacro:st_joint prefix="${prefix}" i="1" parent="${prefix}base_link" axis="0 0 1" z="0.1" effort="80"/>
    <xacro:st_link name="${prefix}link_1" length="0.2" mass="1.5"/>
    <xacro:st_joint prefix="${prefix}" i="2" parent="${prefix}link_1" axis="0 1 0" z="0.2" effort="80"/>
    <xacro:st_link name="${prefix}link_2" length="0.35" mass="1.2"/>
    <xacro:st_joint prefix="${prefix}" i="3" parent="${prefix}link_2" axis="0 1 0" z="0.35" effort="60"/>
    <xacro:st_link name="${prefix}link_3" length="0.3" mass="1.0"/>
    <xacro:st_joint prefix="${prefix}" i="4" parent="${prefix}link_3" axis="0 0 1" z="0.3" effort="20"/>
    <xacro:st_link name="${prefix}link_4" length="0.1" mass="0.6"/>
    <xacro:st_joint prefix="${prefix}" i="5" parent="${prefix}link_4" axis="0 1 0" z="0.1" effort="20"/>
    <xacro:st_link name="${prefix}link_5" length="0.1" mass="0.5"/>
    <xacro:st_joint prefix="${prefix}" i="6" parent="${prefix}link_5" axis="0 0 1" z="0.1" effort="10"/>
    <xacro:st_link name="${prefix}link_6" length="0.05" mass="0.3"/>
    <joint name="${prefix}flange_joint" type="fixed">
      <parent link="${prefix}link_6"/>
      <child link="${prefix}flange"/>
      <origin xyz="0 0 0.05"/>
    </joint>
    <link name="${prefix}flange"/>
  </xacro:macro>
</robot>

<?xml version="1.0"?>
<!-- The 2-DOF arm of Anushalalitha, Sharma, Sankar (eqs. 3-5), nominal parameters:
     m1 = m2 = 1 kg, r1 = r2 = 0.5 m, l1 = 1 m, J1 = J2 = 5 kg m^2 (about each link's center of mass).
     Links along +x, joint axes -y, gravity -z: q = 0 is the horizontal arm, positive angles raise it.
     The inertias about x and z do not enter the planar dynamics; they are set so each inertia is
     physically valid (triangle inequality). Link 2 is drawn 1 m long (the paper gives no l2). -->
<robot name="paper_2dof">
  <material name="steel"><color rgba="0.55 0.58 0.62 1"/></material>
  <material name="orange"><color rgba="0.95 0.5 0.1 1"/></material>
  <material name="dark"><color rgba="0.2 0.2 0.22 1"/></material>

  <link name="base_link">
    <visual>
      <origin xyz="0 0 -0.3" rpy="0 0 0"/>
      <geometry><box size="0.2 0.2 0.6"/></geometry>
      <material name="dark"/>
    </visual>
  </link>

  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.14159265" upper="3.14159265" effort="500" velocity="10"/>
  </joint>

  <link name="link1">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="5.0" ixy="0" ixz="0" iyy="5.0" iyz="0" izz="5.0"/>
    </inertial>
    <visual>
      <origin xyz="0.5 0 0" rpy="0 1.5707963268 0"/>
      <geometry><cylinder radius="0.04" length="1.0"/></geometry>
      <material name="steel"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963268 0 0"/>
      <geometry><cylinder radius="0.07" length="0.12"/></geometry>
      <material name="orange"/>
    </visual>
  </link>

  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="1.0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.14159265" upper="3.14159265" effort="500" velocity="10"/>
  </joint>

  <link name="link2">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="5.0" ixy="0" ixz="0" iyy="5.0" iyz="0" izz="5.0"/>
    </inertial>
    <visual>
      <origin xyz="0.5 0 0" rpy="0 1.5707963268 0"/>
      <geometry><cylinder radius="0.03" length="1.0"/></geometry>
      <material name="steel"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963268 0 0"/>
      <geometry><cylinder radius="0.06" length="0.1"/></geometry>
      <material name="orange"/>
    </visual>
  </link>

  <joint name="tool_joint" type="fixed">
    <parent link="link2"/>
    <child link="tool"/>
    <origin xyz="1.0 0 0" rpy="0 0 0"/>
  </joint>

  <link name="tool">
    <visual>
      <geometry><sphere radius="0.05"/></geometry>
      <material name="orange"/>
    </visual>
  </link>
</robot>

<?xml version="1.0"?>
<!--
  The two-link arm of the paper's simulation study (Eqs. 50-52): link lengths l1 = l2 = 1 m,
  a point mass of 1 kg at the distal end of each link, revolute joints about world z.
  The arm moves in the vertical x-y plane; gravity acts along -y (9.8 m/s^2). URDF cannot hold a
  gravity vector: vicontrol sets it from the scenario (robots/two_link_paper.yaml does so).
  Rotational inertia is 1e-6 kg m^2 (tiny but positive, so the inertia is positive definite).
  Effort limits of 200 N m: the static torque at joint 1 for 50 N at the 2 m reach is 100 N m,
  gravity at full stretch adds 29.4 N m (joint 2: 50 + 9.8 N m), so 200 N m leaves about 50 %
  margin; the paper gives no actuator. Velocity limits of 20 rad/s (the paper's runs reach
  18.4 rad/s at joint 2 where the path leaves the reach).
  Joint limits are +-2 pi: the paper's path goes round to the third quadrant (t = 8-14 s), where
  joint 1 passes -pi; the paper gives no joint limits.
-->
<robot name="two_link_paper">
  <material name="grey"><color rgba="0.6 0.6 0.65 1"/></material>
  <material name="orange"><color rgba="0.95 0.55 0.1 1"/></material>
  <link name="base">
    <visual>
      <geometry><cylinder radius="0.08" length="0.1"/></geometry>
      <material name="grey"/>
    </visual>
  </link>
  <link name="link1">
    <inertial>
      <origin xyz="1 0 0"/>
      <mass value="1"/>
      <inertia ixx="1e-6" iyy="1e-6" izz="1e-6" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual>
      <origin xyz="0.5 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.03" length="1.0"/></geometry>
      <material name="orange"/>
    </visual>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="1 0 0"/>
      <mass value="1"/>
      <inertia ixx="1e-6" iyy="1e-6" izz="1e-6" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0.5 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.025" length="1.0"/></geometry>
      <material name="orange"/>
    </visual>
  </link>
  <link name="ee">
    <visual>
      <geometry><sphere radius="0.04"/></geometry>
      <material name="grey"/>
    </visual>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2832" upper="6.2832" effort="200" velocity="20"/>
  </joint>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="1 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2832" upper="6.2832" effort="200" velocity="20"/>
  </joint>
  <joint name="ee_joint" type="fixed">
    <parent link="link2"/>
    <child link="ee"/>
    <origin xyz="1 0 0"/>
  </joint>
</robot>

<?xml version="1.0"?>
<!-- The RRP robot of chapter 3 (URDF example), completed with plausible inertial parameters.
     Its DHM table is robots/rrp.yaml; tests check that both give the same forward model. -->
<robot name="RRP">
  <link name="base_link">
    <visual>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.1"/></geometry>
    </visual>
  </link>
  <link name="link_1">
    <inertial>
      <origin xyz="0.06 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0014" iyz="0" izz="0.0014"/>
    </inertial>
    <visual>
      <origin xyz="0.06 0 0" rpy="0 0 0"/>
      <geometry><box size="0.12 0.03 0.03"/></geometry>
      <material name="Cyan"><color rgba="0 1.0 1.0 1.0"/></material>
    </visual>
  </link>
  <link name="link_2">
    <inertial>
      <origin xyz="0.065 0 0" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.0003" ixy="0" ixz="0" iyy="0.0012" iyz="0" izz="0.0012"/>
    </inertial>
    <visual>
      <origin xyz="0.065 0 0" rpy="0 0 0"/>
      <geometry><box size="0.13 0.03 0.03"/></geometry>
    </visual>
  </link>
  <link name="link_3">
    <inertial>
      <origin xyz="0 0 -0.075" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.00057" ixy="0" ixz="0" iyy="0.00057" iyz="0" izz="0.00002"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.075" rpy="0 0 0"/>
      <geometry><cylinder radius="0.01" length="0.15"/></geometry>
    </visual>
  </link>
  <joint name="link1_to_base" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0 0 0.129" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="300" velocity="2.0" lower="-3.14" upper="3.14"/>
  </joint>
  <joint name="link2_to_link1" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0.120 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="300" velocity="2.0" lower="-3.14" upper="3.14"/>
  </joint>
  <joint name="link3_to_link2" type="prismatic">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0.130 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="300" velocity="0.2" lower="-0.150" upper="0"/>
  </joint>
</robot>

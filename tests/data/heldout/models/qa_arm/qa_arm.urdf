<?xml version="1.0"?>
<robot name="qa_arm">
  <link name="base_link">
    <inertial><origin xyz="0 0 0.1"/><mass value="4.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual><geometry><mesh filename="package://qa_arm/meshes/base.stl"/></geometry></visual>
    <collision><geometry><mesh filename="package://qa_arm/meshes/base.stl"/></geometry></collision>
  </link>
  <link name="turret">
    <inertial><origin xyz="0 0 0.1"/><mass value="2.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual><geometry><mesh filename="package://qa_arm/meshes/turret.stl"/></geometry></visual>
    <collision><geometry><mesh filename="package://qa_arm/meshes/turret.stl"/></geometry></collision>
  </link>
  <link name="upper_arm">
    <inertial><origin xyz="0 0 0.1"/><mass value="2.5"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual><geometry><mesh filename="package://qa_arm/meshes/upper.stl"/></geometry></visual>
    <collision><geometry><mesh filename="package://qa_arm/meshes/upper.stl"/></geometry></collision>
  </link>
  <link name="forearm">
    <inertial><origin xyz="0 0 0.1"/><mass value="1.5"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual><geometry><mesh filename="package://qa_arm/meshes/fore.stl"/></geometry></visual>
    <collision><geometry><mesh filename="package://qa_arm/meshes/fore.stl"/></geometry></collision>
  </link>
  <link name="wrist">
    <inertial><origin xyz="0 0 0.1"/><mass value="0.5"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual><geometry><mesh filename="package://qa_arm/meshes/wrist.stl"/></geometry></visual>
    <collision><geometry><mesh filename="package://qa_arm/meshes/wrist.stl"/></geometry></collision>
  </link>
  <link name="tool0"/>
  <joint name="j1_base_yaw" type="revolute"><parent link="base_link"/><child link="turret"/><origin xyz="0 0 0.2"/><axis xyz="0 0 1"/><limit lower="-2.967060" upper="2.967060" effort="50" velocity="2.0"/></joint>
  <joint name="j2_shoulder" type="revolute"><parent link="turret"/><child link="upper_arm"/><origin xyz="0 0 0.15"/><axis xyz="0 1 0"/><limit lower="-1.745329" upper="1.745329" effort="50" velocity="2.0"/></joint>
  <joint name="j3_elbow" type="revolute"><parent link="upper_arm"/><child link="forearm"/><origin xyz="0 0 0.45"/><axis xyz="0 1 0"/><limit lower="-2.443461" upper="2.443461" effort="50" velocity="2.5"/></joint>
  <joint name="j4_wrist" type="revolute"><parent link="forearm"/><child link="wrist"/><origin xyz="0 0 0.40"/><axis xyz="0 1 0"/><limit lower="-2.094395" upper="2.094395" effort="50" velocity="3.0"/></joint>
  <joint name="flange" type="fixed"><parent link="wrist"/><child link="tool0"/><origin xyz="0 0 0.08"/></joint>
</robot>

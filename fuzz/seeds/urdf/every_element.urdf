<?xml version="1.0"?>
<!-- Seed of the urdf fuzz target: every element pmp reads, in URDF 1.2 (joints without bounds). -->
<robot name="every_element" version="1.2">
  <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
  <link name="base">
    <inertial><origin xyz="0 0 0.05" rpy="0 0 0"/><mass value="2"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.02"/></inertial>
    <visual><geometry><box size="0.2 0.2 0.1"/></geometry><material name="grey"/></visual>
    <collision name="plate"><origin xyz="0 0 0.05"/><geometry><box size="0.2 0.2 0.1"/></geometry></collision>
  </link>
  <link name="upper">
    <inertial><mass value="1"/><inertia ixx="0.02" ixy="0.001" ixz="0" iyy="0.02" iyz="0" izz="0.001"/></inertial>
    <collision><origin xyz="0 0 0.2" rpy="0 0 0"/><geometry><capsule radius="0.04" length="0.3"/></geometry></collision>
  </link>
  <link name="lower">
    <collision><geometry><cylinder radius="0.03" length="0.25"/></geometry></collision>
  </link>
  <link name="slider">
    <collision><geometry><sphere radius="0.02"/></geometry></collision>
    <collision><geometry><mesh filename="meshes/slider.stl" scale="1 1 1"/></geometry></collision>
  </link>
  <link name="finger_a"/>
  <link name="finger_b"/>
  <link name="tip"/>
  <joint name="yaw" type="continuous">
    <parent link="base"/><child link="upper"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <joint name="pitch" type="revolute">
    <parent link="upper"/><child link="lower"/><origin xyz="0 0 0.4" rpy="0 1.5707963267948966 0"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="10" velocity="2"/>
    <safety_controller soft_lower_limit="-1.9" soft_upper_limit="1.9" k_position="10" k_velocity="1"/>
  </joint>
  <joint name="extend" type="prismatic">
    <parent link="lower"/><child link="slider"/><origin xyz="0.25 0 0"/><axis xyz="1 0 0"/>
    <limit effort="5"/>
  </joint>
  <joint name="grip_a" type="revolute">
    <parent link="slider"/><child link="finger_a"/><origin xyz="0 0.02 0"/><axis xyz="0 0 1"/>
    <limit lower="0" upper="0.5" effort="1" velocity="1"/>
  </joint>
  <joint name="grip_b" type="revolute">
    <parent link="slider"/><child link="finger_b"/><origin xyz="0 -0.02 0"/><axis xyz="0 0 1"/>
    <limit lower="-0.5" upper="0" effort="1" velocity="1"/>
    <mimic joint="grip_a" multiplier="-1" offset="0.01"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="finger_a"/><child link="tip"/><origin xyz="0.05 0 0" rpy="0.1 0.2 0.3"/>
  </joint>
</robot>

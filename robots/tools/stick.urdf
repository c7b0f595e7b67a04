<?xml version="1.0"?>
<!-- A 20 cm stick, 2 cm thick, 200 g, as a tool URDF: its root link is the end that is held
     (mounted on a flange by [[tools]] urdf = ...), its tip a link 20 cm out along z. pmp's own
     (public domain); crates/pmp-scenario/tests/tools.rs mounts it on the Panda. -->
<robot name="stick">
  <link name="stick_base">
    <inertial>
      <origin xyz="0 0 0.1"/>
      <mass value="0.2"/>
      <!-- A solid rod: m (3 r² + l²) / 12 across, m r² / 2 along. -->
      <inertia ixx="6.7167e-4" iyy="6.7167e-4" izz="1e-5" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.1"/>
      <geometry><cylinder radius="0.01" length="0.2"/></geometry>
    </collision>
  </link>
  <link name="stick_tip"/>
  <joint name="stick_tip_joint" type="fixed">
    <parent link="stick_base"/>
    <child link="stick_tip"/>
    <origin xyz="0 0 0.2"/>
  </joint>
</robot>

<robot name="mesh_scale_four_numbers">
  <link name="base">
    <collision>
      <geometry><box size="0.1 0.1 0.1"/></geometry>
    </collision>
  </link>
  <link name="arm">
    <collision>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
    <collision name="shell">
      <geometry><mesh filename="../../../pmp-collide/tests/fixtures/panda/link1.stl" scale="1 1 1 1"/></geometry>
    </collision>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="arm"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>

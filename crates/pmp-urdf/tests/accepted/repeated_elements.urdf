<robot name="repeated_elements">
  <link name="base">
    <collision>
      <geometry><box size="0.2 0.2 0.1"/><sphere radius="oops"/></geometry>
    </collision>
  </link>
  <link name="arm"/>
  <link name="forearm"/>
  <link name="tip"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="arm"/>
    <axis xyz="0 0 1"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="elbow" type="revolute">
    <origin xyz="1 0 0"/>
    <origin xyz="5 oops"/>
    <parent link="arm"/>
    <child link="forearm"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
    <limit lower="-3" upper="3"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="forearm"/>
    <child link="tip"/>
    <origin xyz="1 0 0"/>
  </joint>
</robot>

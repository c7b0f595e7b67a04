<robot name="r" version="1.1">
  <link name="a"/><link name="b"/>
  <joint name="j" type="fixed"><parent link="a"/><child link="b"/><origin xyz="0 0 0" quat_xyzw="0 0 0.7071067811865476 0.7071067811865476"/></joint>
</robot>

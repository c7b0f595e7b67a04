<robot name="r"><link name="a"><inertial><mass value="1"/><inertia ixx="0.02" ixy="0" ixz="9223372036854775807" iyy="0.02" iyz="0" izz="0.02"/></inertial></link></robot>

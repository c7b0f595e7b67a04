<?xml version="1.0"?>
<!--
  Franka Emika Panda, kinematics only, written from the manufacturer's published table:
  Franka Control Interface documentation, "Robot and interface specifications",
  section "Denavit-Hartenberg parameters" (https://frankaemika.github.io/docs/control_parameters.html),
  modified DH (Craig's convention), T_i = RotX(alpha_{i-1}) TransX(a_{i-1}) RotZ(theta_i) TransZ(d_i):

    joint   a (m)     d (m)   alpha (rad)
    1       0         0.333   0
    2       0         0       -pi/2
    3       0         0.316    pi/2
    4       0.0825    0        pi/2
    5      -0.0825    0.384   -pi/2
    6       0         0        pi/2
    7       0.088     0        pi/2
    flange  0         0.107    0

  Each joint origin is TransX(a) RotX(alpha) TransZ(d) = xyz (a, -d sin(alpha), d cos(alpha)),
  rpy (alpha, 0, 0), axis z; the flange panda_link8 is a fixed joint. Limits (rad) and effort /
  velocity limits: same page, "Limits for Panda" (q_min / q_max, tau_max, dq_max). At q = 0
  (outside joint 4's range, but a valid FK input) the flange is at (0.088, 0, 0.926) pointing down.

  Collision geometry (for obstacle and self-collision fields). The maker's documentation used
  above (FCI "Robot and interface specifications") gives no link diameters, so every shape is
  fitted to the collision meshes shipped with franka_ros (franka_description/meshes/collision/
  linkN.stl, as packaged in example-robot-data 6.0.0, robots/panda_description); franka_ros's
  link frames are the frames of this file (all joint origins compared equal). Each shape set
  encloses every vertex of its mesh and every point of a 4 mm grid on every mesh triangle with
  at least 4 mm to spare (radii rounded up to the mm); the bottom of panda_link0 stays on the
  mounting plane z = 0. urdfdom has no <capsule>, so a capsule from p0 to p1 is written as a
  cylinder on p0-p1 plus a sphere at each end; capsules of one link that share an end share
  one sphere (the largest radius). The meshes are convex hulls of the links, hence the fans of
  capsules. Shapes of neighbouring links overlap at the joints; no hand (the file ends at the
  flange panda_link8). All numbers are metres, in the frame of the link that holds them.

  Inertials (mass kg, centre of mass m and inertia kg m^2 about it, in the link frame): franka_ros's
  franka_description values as example-robot-data 6.0.0 carries them (robots/panda_description/urdf/
  panda.urdf), copied unchanged for panda_link0..panda_link7 after checking that every joint of this
  file (parent, child, origin, axis, limits) equals that file's. Its panda_link8 inertial is massless
  and is left out; its hand and fingers are not part of this file, so their 0.76 kg is not carried.
-->
<robot name="panda">
  <link name="panda_link0">
    <!-- box around link0.stl (x -0.154..0.072, y -0.095..0.095, z 0..0.140), grown 4 mm except below z = 0 -->
    <collision name="panda_link0_0"><origin xyz="-0.0415 0.0005 0.0725"/><geometry><box size="0.235 0.199 0.145"/></geometry></collision>
    <inertial><origin xyz="-0.041018 -0.00014 0.049974" rpy="0 0 0"/><mass value="0.629769"/><inertia ixx="0.00315" ixy="8.2904e-07" ixz="0.00015" iyy="0.00388" iyz="8.2299e-06" izz="0.004285"/></inertial>
  </link>
  <link name="panda_link1">
    <!-- link1.stl: a 110 mm wide column (radius 55 mm) from its flat bottom at z = -0.192 up to the joint-2 housing
         along y from (0 0 0) to (0 -0.075 0); three capsules fan from the bottom centre (0 0 -0.192) to
         y = 0, -0.0375, -0.075 on the housing axis, r 0.063 -->
    <collision name="panda_link1_0"><origin xyz="0 0 -0.096" rpy="0 0 0"/><geometry><cylinder radius="0.063" length="0.192"/></geometry></collision>
    <collision name="panda_link1_1"><origin xyz="0 -0.01875 -0.096" rpy="0.192884 0 0"/><geometry><cylinder radius="0.063" length="0.1956"/></geometry></collision>
    <collision name="panda_link1_2"><origin xyz="0 -0.0375 -0.096" rpy="0.372398 0 0"/><geometry><cylinder radius="0.063" length="0.2061"/></geometry></collision>
    <collision name="panda_link1_3"><origin xyz="0 0 -0.192"/><geometry><sphere radius="0.063"/></geometry></collision>
    <collision name="panda_link1_4"><origin xyz="0 0 0"/><geometry><sphere radius="0.063"/></geometry></collision>
    <collision name="panda_link1_5"><origin xyz="0 -0.0375 0"/><geometry><sphere radius="0.063"/></geometry></collision>
    <collision name="panda_link1_6"><origin xyz="0 -0.075 0"/><geometry><sphere radius="0.063"/></geometry></collision>
    <inertial><origin xyz="0.003875 0.002081 -0.04762" rpy="0 0 0"/><mass value="4.970684"/><inertia ixx="0.70337" ixy="-0.000139" ixz="0.006772" iyy="0.70661" iyz="0.019169" izz="0.009117"/></inertial>
  </link>
  <link name="panda_link2">
    <!-- link2.stl (link1's shape, turned): column from its flat end at y = -0.194 to the joint-2 housing
         along z from (0 0 0) to (0 0 0.075), radius 55 mm; capsules fan from (0 -0.194 0) to z = 0, 0.0375, 0.075, r 0.063 -->
    <collision name="panda_link2_0"><origin xyz="0 -0.097 0" rpy="-1.5707963267948966 0 0"/><geometry><cylinder radius="0.063" length="0.194"/></geometry></collision>
    <collision name="panda_link2_1"><origin xyz="0 -0.097 0.01875" rpy="-1.379852 0 0"/><geometry><cylinder radius="0.063" length="0.1976"/></geometry></collision>
    <collision name="panda_link2_2"><origin xyz="0 -0.097 0.0375" rpy="-1.201897 0 0"/><geometry><cylinder radius="0.063" length="0.208"/></geometry></collision>
    <collision name="panda_link2_3"><origin xyz="0 -0.194 0"/><geometry><sphere radius="0.063"/></geometry></collision>
    <collision name="panda_link2_4"><origin xyz="0 0 0"/><geometry><sphere radius="0.063"/></geometry></collision>
    <collision name="panda_link2_5"><origin xyz="0 0 0.0375"/><geometry><sphere radius="0.063"/></geometry></collision>
    <collision name="panda_link2_6"><origin xyz="0 0 0.075"/><geometry><sphere radius="0.063"/></geometry></collision>
    <inertial><origin xyz="-0.003141 -0.02872 0.003495" rpy="0 0 0"/><mass value="0.646926"/><inertia ixx="0.007962" ixy="-0.003925" ixz="0.010254" iyy="0.02811" iyz="0.000704" izz="0.025995"/></inertial>
  </link>
  <link name="panda_link3">
    <!-- link3.stl: column from its flat bottom at z = -0.121 (radius 55 mm) to the joint-4 housing around
         (0.0825 0 0) (a = 0.0825, FCI table) along y up to y = 0.056; capsules fan from (0 0 -0.121) to
         (0.0825 0|0.028|0.056 0), r 0.064 / 0.066 / 0.069, plus one to (0.02 0 -0.03) for the hull's inner corner, r 0.069 -->
    <collision name="panda_link3_0"><origin xyz="0.04125 0 -0.0605" rpy="0 0.598419 0"/><geometry><cylinder radius="0.064" length="0.1464"/></geometry></collision>
    <collision name="panda_link3_1"><origin xyz="0.04125 0.014 -0.0605" rpy="-0.227402 0.586338 -0.068915"/><geometry><cylinder radius="0.066" length="0.1491"/></geometry></collision>
    <collision name="panda_link3_2"><origin xyz="0.04125 0.028 -0.0605" rpy="-0.433455 0.554102 -0.125063"/><geometry><cylinder radius="0.069" length="0.1568"/></geometry></collision>
    <collision name="panda_link3_3"><origin xyz="0.01 0 -0.0755" rpy="0 0.216341 0"/><geometry><cylinder radius="0.069" length="0.0932"/></geometry></collision>
    <collision name="panda_link3_4"><origin xyz="0 0 -0.121"/><geometry><sphere radius="0.069"/></geometry></collision>
    <collision name="panda_link3_5"><origin xyz="0.0825 0 0"/><geometry><sphere radius="0.064"/></geometry></collision>
    <collision name="panda_link3_6"><origin xyz="0.0825 0.028 0"/><geometry><sphere radius="0.066"/></geometry></collision>
    <collision name="panda_link3_7"><origin xyz="0.0825 0.056 0"/><geometry><sphere radius="0.069"/></geometry></collision>
    <collision name="panda_link3_8"><origin xyz="0.02 0 -0.03"/><geometry><sphere radius="0.069"/></geometry></collision>
    <inertial><origin xyz="2.7518e-02 3.9252e-02 -6.6502e-02" rpy="0 0 0"/><mass value="3.228604"/><inertia ixx="0.037242" ixy="-0.004761" ixz="-0.011396" iyy="0.036155" iyz="-0.012805" izz="0.01083"/></inertial>
  </link>
  <link name="panda_link4">
    <!-- link4.stl: joint-4 housing along z from (0 0 0) to (0 0 0.056), radius 55 mm, to the flat end at
         y = 0.124 centred on the joint-5 axis x = -0.0825; capsules fan from (-0.0825 0.124 0) to
         (0 0 0|0.028|0.056), r 0.066 / 0.065 / 0.066, plus one to (-0.0825 0.03 0.02), r 0.067 -->
    <collision name="panda_link4_0"><origin xyz="-0.04125 0.062 0" rpy="1.570796 0.587072 0.587072"/><geometry><cylinder radius="0.066" length="0.1489"/></geometry></collision>
    <collision name="panda_link4_1"><origin xyz="-0.04125 0.062 0.014" rpy="1.348714 0.57566 0.464759"/><geometry><cylinder radius="0.065" length="0.1515"/></geometry></collision>
    <collision name="panda_link4_2"><origin xyz="-0.04125 0.062 0.028" rpy="1.146602 0.54508 0.35706"/><geometry><cylinder radius="0.066" length="0.1591"/></geometry></collision>
    <collision name="panda_link4_3"><origin xyz="-0.0825 0.077 0.01" rpy="1.361156 0 0"/><geometry><cylinder radius="0.067" length="0.0961"/></geometry></collision>
    <collision name="panda_link4_4"><origin xyz="-0.0825 0.124 0"/><geometry><sphere radius="0.067"/></geometry></collision>
    <collision name="panda_link4_5"><origin xyz="0 0 0"/><geometry><sphere radius="0.066"/></geometry></collision>
    <collision name="panda_link4_6"><origin xyz="0 0 0.028"/><geometry><sphere radius="0.065"/></geometry></collision>
    <collision name="panda_link4_7"><origin xyz="0 0 0.056"/><geometry><sphere radius="0.066"/></geometry></collision>
    <collision name="panda_link4_8"><origin xyz="-0.0825 0.03 0.02"/><geometry><sphere radius="0.067"/></geometry></collision>
    <inertial><origin xyz="-5.317e-02 1.04419e-01 2.7454e-02" rpy="0 0 0"/><mass value="3.587895"/><inertia ixx="0.025853" ixy="0.007796" ixz="-0.001332" iyy="0.019552" iyz="0.008641" izz="0.028323"/></inertial>
  </link>
  <link name="panda_link5">
    <!-- link5.stl (forearm): flat bottom at z = -0.265 (radius 55 mm) to the joint-6 housing along y
         (y 0.016..0.130, radius 50 mm) around the joint-6 axis; capsules fan from (0 0 -0.265) to
         (0 0.05|0.065|0.08 0), r 0.065 / 0.059 / 0.069 -->
    <collision name="panda_link5_0"><origin xyz="0 0.025 -0.1325" rpy="-0.186487 0 0"/><geometry><cylinder radius="0.065" length="0.2697"/></geometry></collision>
    <collision name="panda_link5_1"><origin xyz="0 0.0325 -0.1325" rpy="-0.240534 0 0"/><geometry><cylinder radius="0.059" length="0.2729"/></geometry></collision>
    <collision name="panda_link5_2"><origin xyz="0 0.04 -0.1325" rpy="-0.293187 0 0"/><geometry><cylinder radius="0.069" length="0.2768"/></geometry></collision>
    <collision name="panda_link5_3"><origin xyz="0 0 -0.265"/><geometry><sphere radius="0.069"/></geometry></collision>
    <collision name="panda_link5_4"><origin xyz="0 0.05 0"/><geometry><sphere radius="0.065"/></geometry></collision>
    <collision name="panda_link5_5"><origin xyz="0 0.065 0"/><geometry><sphere radius="0.059"/></geometry></collision>
    <collision name="panda_link5_6"><origin xyz="0 0.08 0"/><geometry><sphere radius="0.069"/></geometry></collision>
    <inertial><origin xyz="-1.1953e-02 4.1065e-02 -3.8437e-02" rpy="0 0 0"/><mass value="1.225946"/><inertia ixx="0.035549" ixy="-0.002117" ixz="-0.004037" iyy="0.029474" iyz="0.000229" izz="0.008627"/></inertial>
  </link>
  <link name="panda_link6">
    <!-- link6.stl: joint-6 housing around z (z -0.044..0.056) and joint-7 housing around the axis x = 0.088
         (a7 = 0.088, FCI table), y -0.051..0.082, radius 44 mm; capsules fan from (0 0 0.005) to
         (0.088 -0.007|0.0155|0.038 0), r 0.067 / 0.057 / 0.060 -->
    <collision name="panda_link6_0"><origin xyz="0.044 -0.0035 0.0025" rpy="2.191046 1.473352 2.10942"/><geometry><cylinder radius="0.067" length="0.0884"/></geometry></collision>
    <collision name="panda_link6_1"><origin xyz="0.044 0.00775 0.0025" rpy="-1.882838 1.387793 -1.703604"/><geometry><cylinder radius="0.057" length="0.0895"/></geometry></collision>
    <collision name="panda_link6_2"><origin xyz="0.044 0.019 0.0025" rpy="-1.701624 1.160032 -1.283218"/><geometry><cylinder radius="0.06" length="0.096"/></geometry></collision>
    <collision name="panda_link6_3"><origin xyz="0 0 0.005"/><geometry><sphere radius="0.067"/></geometry></collision>
    <collision name="panda_link6_4"><origin xyz="0.088 -0.007 0"/><geometry><sphere radius="0.067"/></geometry></collision>
    <collision name="panda_link6_5"><origin xyz="0.088 0.0155 0"/><geometry><sphere radius="0.057"/></geometry></collision>
    <collision name="panda_link6_6"><origin xyz="0.088 0.038 0"/><geometry><sphere radius="0.06"/></geometry></collision>
    <inertial><origin xyz="6.0149e-02 -1.4117e-02 -1.0517e-02" rpy="0 0 0"/><mass value="1.666555"/><inertia ixx="0.001964" ixy="0.000109" ixz="-0.001158" iyy="0.004354" iyz="0.000341" izz="0.005433"/></inertial>
  </link>
  <link name="panda_link7">
    <!-- link7.stl (flange, z 0.052..0.107, radius 44-48 mm): cylinder r 0.052 on z 0.048..0.111; the
         bump at +45 deg (out to 90 mm from the axis, z 0.077..0.096, hull faces down to the flange) as a
         capsule across it, (0.053 0.0177 0.0865)-(0.0177 0.053 0.0865) r 0.043; the small knob at -135 deg
         (54 mm from the axis) as a sphere r 0.024 -->
    <collision name="panda_link7_0"><origin xyz="0 0 0.0794" rpy="0 0 0"/><geometry><cylinder radius="0.052" length="0.064"/></geometry></collision>
    <collision name="panda_link7_1"><origin xyz="0.03536 0.03536 0.0865" rpy="-1.570796 -0.785398 0.785398"/><geometry><cylinder radius="0.043" length="0.05"/></geometry></collision>
    <collision name="panda_link7_2"><origin xyz="0.053 0.0177 0.0865"/><geometry><sphere radius="0.043"/></geometry></collision>
    <collision name="panda_link7_3"><origin xyz="0.0177 0.053 0.0865"/><geometry><sphere radius="0.043"/></geometry></collision>
    <collision name="panda_link7_4"><origin xyz="-0.032 -0.032 0.075"/><geometry><sphere radius="0.024"/></geometry></collision>
    <inertial><origin xyz="1.0517e-02 -4.252e-03 6.1597e-02" rpy="0 0 0"/><mass value="0.735522"/><inertia ixx="0.012516" ixy="-0.000428" ixz="-0.001196" iyy="0.010027" iyz="-0.000741" izz="0.004815"/></inertial>
  </link>
  <link name="panda_link8"/>
  <joint name="panda_joint1" type="revolute">
    <parent link="panda_link0"/>
    <child link="panda_link1"/>
    <origin xyz="0 0 0.333" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.175"/>
  </joint>
  <joint name="panda_joint2" type="revolute">
    <parent link="panda_link1"/>
    <child link="panda_link2"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7628" upper="1.7628" effort="87" velocity="2.175"/>
  </joint>
  <joint name="panda_joint3" type="revolute">
    <parent link="panda_link2"/>
    <child link="panda_link3"/>
    <origin xyz="0 -0.316 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.175"/>
  </joint>
  <joint name="panda_joint4" type="revolute">
    <parent link="panda_link3"/>
    <child link="panda_link4"/>
    <origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0718" upper="-0.0698" effort="87" velocity="2.175"/>
  </joint>
  <joint name="panda_joint5" type="revolute">
    <parent link="panda_link4"/>
    <child link="panda_link5"/>
    <origin xyz="-0.0825 0.384 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.61"/>
  </joint>
  <joint name="panda_joint6" type="revolute">
    <parent link="panda_link5"/>
    <child link="panda_link6"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.0175" upper="3.7525" effort="12" velocity="2.61"/>
  </joint>
  <joint name="panda_joint7" type="revolute">
    <parent link="panda_link6"/>
    <child link="panda_link7"/>
    <origin xyz="0.088 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.61"/>
  </joint>
  <joint name="panda_joint8" type="fixed">
    <parent link="panda_link7"/>
    <child link="panda_link8"/>
    <origin xyz="0 0 0.107" rpy="0 0 0"/>
  </joint>
</robot>

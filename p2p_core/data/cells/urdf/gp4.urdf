<?xml version="1.0"?>
<!--
  A GP4-like 6-axis arm with force-torque sensor and insert-and-twist brick tool, written by
  the p2p project from the published standard-DH numbers (docs/workcell.md,
  ../shared/reference/workcell.md). No vendor mesh is used: collision shapes are simple
  cylinders, boxes and spheres sized to the links.

  Standard DH, one row per joint (theta offset, d, a, alpha):
    J1  0      0       0      -pi/2
    J2  -pi/2  0       0.260  pi
    J3  0      0       0.015  -pi/2
    J4  0      -0.290  0      pi/2
    J5  0      0       0      -pi/2
    J6  0      -0.072  0      pi      (the flange)
  The DH base frame sits 0.33 m above the mounting plane (base_link).

  Conversion: link_i is DH frame i-1 turned by joint i. The origin of joint i+1 in link_i is
  Tz(d_i) Tx(a_i) Rx(alpha_i) Rz(theta0_{i+1}), so a joint value here is the DH theta minus its
  offset (the controller's joint reading). tests/robotics/test_robotics_urdf.py checks this
  file against the DH table.

  Tool: sensor cylinder 50.5 mm long, radius 58 mm, on the flange; a tool of two boxes (a
  30 mm column, then a 16 mm tip for the last 40 mm) to the tool centre point 0.183 m beyond
  the flange along the flange z axis (the tool axis).
  Joint limits (deg): J1 +-170, J2 -110..130, J3 -65..200, J4 +-200, J5 +-120, J6 +-450.
  Masses are rough (about 25 kg in all) so that a physics engine can load the file.
-->
<robot name="gp4">
  <link name="base_link">
    <inertial><origin xyz="0 0 0.1"/><mass value="8.0"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.05"/></inertial>
    <collision><origin xyz="0 0 0.1"/><geometry><cylinder radius="0.085" length="0.2"/></geometry></collision>
    <visual><origin xyz="0 0 0.1"/><geometry><cylinder radius="0.085" length="0.2"/></geometry></visual>
  </link>

  <joint name="joint_1" type="revolute">
    <parent link="base_link"/><child link="link_1"/>
    <origin xyz="0 0 0.33" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="100" velocity="4.5"/>
  </joint>
  <link name="link_1">
    <inertial><origin xyz="0 0 -0.03"/><mass value="5.0"/>
      <inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.03"/></inertial>
    <collision><origin xyz="0 0 -0.03"/><geometry><cylinder radius="0.08" length="0.2"/></geometry></collision>
    <visual><origin xyz="0 0 -0.03"/><geometry><cylinder radius="0.08" length="0.2"/></geometry></visual>
  </link>

  <joint name="joint_2" type="revolute">
    <parent link="link_1"/><child link="link_2"/>
    <!-- Rx(-pi/2) Rz(-pi/2) -->
    <origin xyz="0 0 0" rpy="-1.5707963267948966 -1.5707963267948966 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.9198621771937625" upper="2.2689280275926285" effort="100" velocity="4.5"/>
  </joint>
  <link name="link_2">
    <inertial><origin xyz="0.13 0 0"/><mass value="4.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.03"/></inertial>
    <collision><origin xyz="0.13 0 0"/><geometry><box size="0.34 0.08 0.10"/></geometry></collision>
    <visual><origin xyz="0.13 0 0"/><geometry><box size="0.34 0.08 0.10"/></geometry></visual>
  </link>

  <joint name="joint_3" type="revolute">
    <parent link="link_2"/><child link="link_3"/>
    <!-- Tx(0.260) Rx(pi) -->
    <origin xyz="0.26 0 0" rpy="3.141592653589793 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.1344640137963142" upper="3.490658503988659" effort="80" velocity="5.2"/>
  </joint>
  <link name="link_3">
    <inertial><origin xyz="0.0075 0 0"/><mass value="3.0"/>
      <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.005"/></inertial>
    <collision><origin xyz="0.0075 0 0"/><geometry><box size="0.11 0.09 0.10"/></geometry></collision>
    <visual><origin xyz="0.0075 0 0"/><geometry><box size="0.11 0.09 0.10"/></geometry></visual>
  </link>

  <joint name="joint_4" type="revolute">
    <parent link="link_3"/><child link="link_4"/>
    <!-- Tx(0.015) Rx(-pi/2) -->
    <origin xyz="0.015 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.490658503988659" upper="3.490658503988659" effort="20" velocity="7.0"/>
  </joint>
  <link name="link_4">
    <inertial><origin xyz="0 0 -0.15"/><mass value="2.5"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.002"/></inertial>
    <collision><origin xyz="0 0 -0.15"/><geometry><cylinder radius="0.045" length="0.2"/></geometry></collision>
    <visual><origin xyz="0 0 -0.15"/><geometry><cylinder radius="0.045" length="0.2"/></geometry></visual>
  </link>

  <joint name="joint_5" type="revolute">
    <parent link="link_4"/><child link="link_5"/>
    <!-- Tz(-0.290) Rx(pi/2) -->
    <origin xyz="0 0 -0.29" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="20" velocity="7.0"/>
  </joint>
  <link name="link_5">
    <inertial><origin xyz="0 0 0"/><mass value="1.0"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision><origin xyz="0 0 0"/><geometry><sphere radius="0.045"/></geometry></collision>
    <visual><origin xyz="0 0 0"/><geometry><sphere radius="0.045"/></geometry></visual>
  </link>

  <joint name="joint_6" type="revolute">
    <parent link="link_5"/><child link="link_6"/>
    <!-- Rx(-pi/2) -->
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-7.853981633974483" upper="7.853981633974483" effort="10" velocity="10.5"/>
  </joint>
  <link name="link_6">
    <inertial><origin xyz="0 0 -0.045"/><mass value="0.3"/>
      <inertia ixx="0.0003" ixy="0" ixz="0" iyy="0.0003" iyz="0" izz="0.0002"/></inertial>
    <collision><origin xyz="0 0 -0.045"/><geometry><cylinder radius="0.035" length="0.05"/></geometry></collision>
    <visual><origin xyz="0 0 -0.045"/><geometry><cylinder radius="0.035" length="0.05"/></geometry></visual>
  </link>

  <!-- Tz(-0.072) Rx(pi): the flange, z out of the arm along the tool axis -->
  <joint name="flange_joint" type="fixed">
    <parent link="link_6"/><child link="flange"/>
    <origin xyz="0 0 -0.072" rpy="3.141592653589793 0 0"/>
  </joint>
  <link name="flange">
    <inertial><origin xyz="0 0 0"/><mass value="0.01"/>
      <inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
  </link>

  <joint name="fts_joint" type="fixed">
    <parent link="flange"/><child link="fts"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="fts">
    <inertial><origin xyz="0 0 0.02525"/><mass value="0.3"/>
      <inertia ixx="0.0003" ixy="0" ixz="0" iyy="0.0003" iyz="0" izz="0.0005"/></inertial>
    <collision><origin xyz="0 0 0.02525"/><geometry><cylinder radius="0.058" length="0.0505"/></geometry></collision>
    <visual><origin xyz="0 0 0.02525"/><geometry><cylinder radius="0.058" length="0.0505"/></geometry></visual>
  </link>

  <joint name="tool_joint" type="fixed">
    <parent link="fts"/><child link="tool"/>
    <origin xyz="0 0 0.0505" rpy="0 0 0"/>
  </joint>
  <link name="tool">
    <inertial><origin xyz="0 0 0.06625"/><mass value="0.2"/>
      <inertia ixx="0.0003" ixy="0" ixz="0" iyy="0.0003" iyz="0" izz="0.00003"/></inertial>
    <!-- a 30 mm column from the sensor, then a 16 mm tip (two studs, reaching the press edge
         one stud off the axis) for the last 40 mm, which goes down between the bricks -->
    <collision><origin xyz="0 0 0.04625"/><geometry><box size="0.03 0.03 0.0925"/></geometry></collision>
    <collision><origin xyz="0 0 0.1125"/><geometry><box size="0.016 0.016 0.04"/></geometry></collision>
    <visual><origin xyz="0 0 0.04625"/><geometry><box size="0.03 0.03 0.0925"/></geometry></visual>
    <visual><origin xyz="0 0 0.1125"/><geometry><box size="0.016 0.016 0.04"/></geometry></visual>
  </link>

  <!-- the tool centre point: 0.183 m beyond the flange -->
  <joint name="tcp_joint" type="fixed">
    <parent link="tool"/><child link="tcp"/>
    <origin xyz="0 0 0.1325" rpy="0 0 0"/>
  </joint>
  <link name="tcp">
    <inertial><origin xyz="0 0 0"/><mass value="0.001"/>
      <inertia ixx="1e-7" ixy="0" ixz="0" iyy="1e-7" iyz="0" izz="1e-7"/></inertial>
  </link>
</robot>

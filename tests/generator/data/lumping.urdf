<?xml version="1.0"?>
<!-- Hand-computable lumping (tests/generator/urdf_test.cpp works the numbers out):
       stand  --fixed-->  carrier  --fixed "bolt" (z 0.5, yaw 90 deg)-->  block
       block  --revolute "hinge" (x 0.2, axis y)-->  lever
       lever  --revolute "flap_hinge" (z 0.2, roll 90 deg, side branch)-->  flap
       lever  --fixed "tcp_joint" (z 0.3)-->  tcp (massless, no inertial)
     `stand` is above the root `carrier` and must be ignored. -->
<robot name="lumping">
  <link name="stand">
    <inertial>
      <mass value="5"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>
    </inertial>
  </link>
  <joint name="stand_joint" type="fixed">
    <parent link="stand"/>
    <child link="carrier"/>
  </joint>
  <link name="carrier">
    <inertial>
      <mass value="2"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.3"/>
    </inertial>
  </link>
  <joint name="bolt" type="fixed">
    <origin xyz="0 0 0.5" rpy="0 0 1.5707963267948966"/>
    <parent link="carrier"/>
    <child link="block"/>
  </joint>
  <link name="block">
    <inertial>
      <origin xyz="0.1 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.03"/>
    </inertial>
  </link>
  <joint name="hinge" type="revolute">
    <origin xyz="0.2 0 0"/>
    <parent link="block"/>
    <child link="lever"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="2"/>
  </joint>
  <link name="lever">
    <inertial>
      <origin xyz="0 0 0.1"/>
      <mass value="0.5"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <joint name="flap_hinge" type="revolute">
    <origin xyz="0 0 0.2" rpy="1.5707963267948966 0 0"/>
    <parent link="lever"/>
    <child link="flap"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <link name="flap">
    <inertial>
      <mass value="0.25"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.003"/>
    </inertial>
  </link>
  <joint name="tcp_joint" type="fixed">
    <origin xyz="0 0 0.3"/>
    <parent link="lever"/>
    <child link="tcp"/>
  </joint>
  <link name="tcp"/>
</robot>

<?xml version="1.0"?>
<!-- A hexarotor carrying a 7-joint arm in one URDF, for the derivative and regressor tests
     (tests/generator/dynamics_derivatives_test.cpp, seven_joint_arm.yaml): joint origins with
     rpy, a non-unit non-coordinate axis (0 0.6 0.8), off-diagonal inertias. -->
<robot name="seven_joint_arm">
  <link name="body">
    <inertial>
      <origin xyz="0.005 -0.002 0.01" rpy="0 0 0"/>
      <mass value="2.5"/>
      <inertia ixx="0.04" ixy="0.0002" ixz="-0.0004" iyy="0.045" iyz="0.0001" izz="0.08"/>
    </inertial>
  </link>
  <joint name="shoulder_yaw" type="revolute">
    <origin xyz="0 0 -0.06" rpy="0 0 0"/>
    <parent link="body"/>
    <child link="link1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="20" velocity="3"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0.0 0.0 -0.05" rpy="0.1 -0.2 0.05"/>
      <mass value="1.2"/>
      <inertia ixx="0.004" ixy="0.00001" ixz="-0.00002" iyy="0.004" iyz="0.00001" izz="0.003"/>
    </inertial>
  </link>
  <joint name="shoulder_pitch" type="revolute">
    <origin xyz="0 0 -0.08" rpy="1.5707963267948966 0 0"/>
    <parent link="link1"/>
    <child link="link2"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="20" velocity="3"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.12 0.0 0.0" rpy="0.1 -0.2 0.05"/>
      <mass value="1.0"/>
      <inertia ixx="0.002" ixy="0.00001" ixz="-0.00002" iyy="0.006" iyz="0.00001" izz="0.006"/>
    </inertial>
  </link>
  <joint name="upper_roll" type="revolute">
    <origin xyz="0.2 0 0" rpy="0 1.5707963267948966 0"/>
    <parent link="link2"/>
    <child link="link3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="20" velocity="3"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0.0 0.01 0.08" rpy="0.1 -0.2 0.05"/>
      <mass value="0.8"/>
      <inertia ixx="0.004" ixy="0.00001" ixz="-0.00002" iyy="0.004" iyz="0.00001" izz="0.001"/>
    </inertial>
  </link>
  <joint name="elbow" type="revolute">
    <origin xyz="0 0 0.15" rpy="0 0 0.3"/>
    <parent link="link3"/>
    <child link="link4"/>
    <axis xyz="0 0.6 0.8"/>
    <limit lower="-2.5" upper="2.5" effort="20" velocity="3"/>
  </joint>
  <link name="link4">
    <inertial>
      <origin xyz="0.1 0.0 0.01" rpy="0.1 -0.2 0.05"/>
      <mass value="0.6"/>
      <inertia ixx="0.001" ixy="0.00001" ixz="-0.00002" iyy="0.003" iyz="0.00001" izz="0.003"/>
    </inertial>
  </link>
  <joint name="forearm_roll" type="revolute">
    <origin xyz="0.18 0 0" rpy="0 0 0"/>
    <parent link="link4"/>
    <child link="link5"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.5" upper="2.5" effort="20" velocity="3"/>
  </joint>
  <link name="link5">
    <inertial>
      <origin xyz="0.05 0.0 0.0" rpy="0.1 -0.2 0.05"/>
      <mass value="0.4"/>
      <inertia ixx="0.0005" ixy="0.00001" ixz="-0.00002" iyy="0.001" iyz="0.00001" izz="0.001"/>
    </inertial>
  </link>
  <joint name="wrist_pitch" type="revolute">
    <origin xyz="0.08 0 0" rpy="0.2 0 0"/>
    <parent link="link5"/>
    <child link="link6"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="20" velocity="3"/>
  </joint>
  <link name="link6">
    <inertial>
      <origin xyz="0.04 0.005 0.0" rpy="0.1 -0.2 0.05"/>
      <mass value="0.3"/>
      <inertia ixx="0.0003" ixy="0.00001" ixz="-0.00002" iyy="0.0005" iyz="0.00001" izz="0.0005"/>
    </inertial>
  </link>
  <joint name="wrist_roll" type="revolute">
    <origin xyz="0.06 0 0" rpy="0 0 0"/>
    <parent link="link6"/>
    <child link="link7"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.5" upper="2.5" effort="20" velocity="3"/>
  </joint>
  <link name="link7">
    <inertial>
      <origin xyz="0.03 0.0 0.0" rpy="0.1 -0.2 0.05"/>
      <mass value="0.2"/>
      <inertia ixx="0.0002" ixy="0.00001" ixz="-0.00002" iyy="0.0003" iyz="0.00001" izz="0.0003"/>
    </inertial>
  </link>
  <joint name="tool_joint" type="fixed">
    <origin xyz="0.05 0 0" rpy="0 0 0"/>
    <parent link="link7"/>
    <child link="tool"/>
  </joint>
  <link name="tool"/>
</robot>

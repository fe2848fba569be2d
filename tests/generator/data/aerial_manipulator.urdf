<?xml version="1.0"?>
<!-- A whole aerial manipulator in one URDF, written to exercise what real files contain:
     the root link `body` is the multirotor, with four rotors and two dummy frames fixed to it;
     a massless mount (rpy origin) carries a 3-joint arm with a non-unit y axis, a non-z axis
     (3 4 0 -> 0.6 0.8 0) and a continuous elbow; a fixed tool is the tip; a finger on a
     revolute (mimic) joint with a fixed fingertip hangs off the forearm as a side branch.
     Meshes, materials, a transmission and gazebo tags are there to be ignored.
     Used by tests/generator/urdf_test.cpp and aerial_manipulator.yaml. -->
<robot name="aerial_manipulator" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <material name="grey">
    <color rgba="0.5 0.5 0.5 1"/>
  </material>
  <gazebo>
    <plugin filename="libgazebo_ros_control.so" name="gazebo_ros_control"/>
  </gazebo>

  <link name="body">
    <visual>
      <geometry><mesh filename="package://aerial/meshes/body.dae" scale="1 1 1"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <geometry><box size="0.3 0.3 0.08"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0.01 0 0.02" rpy="0 0 0.1"/>
      <mass value="1.2"/>
      <inertia ixx="0.011" ixy="0.0001" ixz="-0.0002" iyy="0.012" iyz="0.00005" izz="0.021"/>
    </inertial>
  </link>

  <!-- Rotors, rigidly fixed: lumped into the body. -->
  <joint name="rotor_fl_joint" type="fixed">
    <origin xyz="0.16 0.16 0.03" rpy="0 0 0.7853981633974483"/>
    <parent link="body"/>
    <child link="rotor_fl"/>
  </joint>
  <link name="rotor_fl">
    <inertial>
      <mass value="0.03"/>
      <inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1.9e-5"/>
    </inertial>
  </link>
  <joint name="rotor_fr_joint" type="fixed">
    <origin xyz="0.16 -0.16 0.03" rpy="0 0 -0.7853981633974483"/>
    <parent link="body"/>
    <child link="rotor_fr"/>
  </joint>
  <link name="rotor_fr">
    <inertial>
      <mass value="0.03"/>
      <inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1.9e-5"/>
    </inertial>
  </link>
  <joint name="rotor_rl_joint" type="fixed">
    <origin xyz="-0.16 0.16 0.03" rpy="0 0 2.356194490192345"/>
    <parent link="body"/>
    <child link="rotor_rl"/>
  </joint>
  <link name="rotor_rl">
    <inertial>
      <mass value="0.03"/>
      <inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1.9e-5"/>
    </inertial>
  </link>
  <joint name="rotor_rr_joint" type="fixed">
    <origin xyz="-0.16 -0.16 0.03" rpy="0 0 -2.356194490192345"/>
    <parent link="body"/>
    <child link="rotor_rr"/>
  </joint>
  <link name="rotor_rr">
    <inertial>
      <mass value="0.03"/>
      <inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1.9e-5"/>
    </inertial>
  </link>

  <!-- Dummy frames: no <inertial> at all. -->
  <joint name="imu_joint" type="fixed">
    <origin xyz="0 0 0.01"/>
    <parent link="body"/>
    <child link="imu_link"/>
  </joint>
  <link name="imu_link"/>
  <joint name="camera_joint" type="fixed">
    <origin xyz="0.1 0 -0.05" rpy="0 3.141592653589793 0"/>
    <parent link="body"/>
    <child link="camera_link"/>
  </joint>
  <link name="camera_link">
    <visual><geometry><mesh filename="package://aerial/meshes/camera.stl"/></geometry></visual>
  </link>

  <!-- The arm mount: a massless, zero-inertia dummy, rotated so that the arm hangs down. -->
  <joint name="mount_joint" type="fixed">
    <origin xyz="0 0 -0.05" rpy="3.141592653589793 0 0"/>
    <parent link="body"/>
    <child link="arm_mount"/>
  </joint>
  <link name="arm_mount">
    <inertial>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>

  <joint name="shoulder_yaw" type="revolute">
    <origin xyz="0 0 0.02" rpy="0 0 0"/>
    <parent link="arm_mount"/>
    <child link="shoulder"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="2.8" effort="5" velocity="3"/>
    <dynamics damping="0.1" friction="0.0"/>
  </joint>
  <link name="shoulder">
    <inertial>
      <origin xyz="0.002 0.001 0.015" rpy="0.1 0.2 0.3"/>
      <mass value="0.1"/>
      <inertia ixx="4e-5" ixy="1e-6" ixz="-2e-6" iyy="4.2e-5" iyz="1e-6" izz="3e-5"/>
    </inertial>
  </link>

  <joint name="shoulder_pitch" type="revolute">
    <origin xyz="0 0 0.03" rpy="1.5707963267948966 0 0"/>
    <parent link="shoulder"/>
    <child link="upper_arm"/>
    <axis xyz="0 3 0"/>
    <limit lower="-2.6" upper="1.0" effort="5" velocity="3"/>
    <safety_controller soft_lower_limit="-2.5" soft_upper_limit="0.9" k_velocity="10"/>
  </joint>
  <link name="upper_arm">
    <visual><geometry><cylinder length="0.15" radius="0.015"/></geometry></visual>
    <inertial>
      <origin xyz="0.003 0.002 0.075"/>
      <mass value="0.15"/>
      <inertia ixx="2.9e-4" ixy="1e-6" ixz="4e-6" iyy="2.85e-4" iyz="-3e-6" izz="1.8e-5"/>
    </inertial>
  </link>

  <joint name="elbow" type="continuous">
    <origin xyz="0 0 0.15"/>
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <axis xyz="3 4 0"/>
    <limit effort="2" velocity="4"/>
  </joint>
  <link name="forearm">
    <inertial>
      <origin xyz="0.001 -0.002 0.06"/>
      <mass value="0.08"/>
      <inertia ixx="1.0e-4" ixy="0" ixz="1e-6" iyy="1.0e-4" iyz="0" izz="6e-6"/>
    </inertial>
  </link>

  <!-- The tool, fixed to the forearm: the tip link. -->
  <joint name="tool_joint" type="fixed">
    <origin xyz="0 0 0.12" rpy="0 0 1.5707963267948966"/>
    <parent link="forearm"/>
    <child link="tool"/>
  </joint>
  <link name="tool">
    <inertial>
      <origin xyz="0 0 0.01"/>
      <mass value="0.02"/>
      <inertia ixx="2e-6" ixy="0" ixz="0" iyy="2e-6" iyz="0" izz="1e-6"/>
    </inertial>
  </link>

  <!-- A side branch: a finger on a revolute (mimic) joint, with a fixed fingertip. -->
  <joint name="finger_joint" type="revolute">
    <origin xyz="0.01 0 0.1"/>
    <parent link="forearm"/>
    <child link="finger"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.8" effort="1" velocity="1"/>
    <mimic joint="elbow" multiplier="1" offset="0"/>
  </joint>
  <link name="finger">
    <inertial>
      <origin xyz="0 0 0.01"/>
      <mass value="0.01"/>
      <inertia ixx="4e-7" ixy="0" ixz="0" iyy="4e-7" iyz="0" izz="1e-7"/>
    </inertial>
  </link>
  <joint name="fingertip_joint" type="fixed">
    <origin xyz="0 0 0.02"/>
    <parent link="finger"/>
    <child link="fingertip"/>
  </joint>
  <link name="fingertip">
    <inertial>
      <mass value="0.005"/>
      <inertia ixx="1e-7" ixy="0" ixz="0" iyy="1e-7" iyz="0" izz="1e-7"/>
    </inertial>
  </link>

  <transmission name="shoulder_yaw_trans">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="shoulder_yaw">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="shoulder_yaw_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <gazebo reference="shoulder">
    <material>Gazebo/Grey</material>
  </gazebo>
</robot>

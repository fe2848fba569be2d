# A 7-joint arm on a hexarotor, the whole system in one URDF (seven_joint_arm.urdf); every
# other key takes its default. Used by tests/generator/dynamics_derivatives_test.cpp.
name: seven_joint_arm
urdf: seven_joint_arm.urdf
base_link: body
tip_link: tool

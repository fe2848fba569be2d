# A heavy-lift quadrotor carrying the Unitree Z1 arm, imported from its URDF (the file sits in
# shared/ beside the checkout). The URDF's link00 (the arm's base) is lumped into the body;
# its gripper (gripperStator, fixed, and gripperMover, frozen at q = 0) into link06.
# Units: kg, m, rad, kg m^2. Note: the Z1 weighs about 5.2 kg, more than this body.
name: z1_quad
gravity: 9.81

body:
  mass: 3.0
  com: [0.003, 0.001, 0.01]
  inertia: {ixx: 0.045, iyy: 0.048, izz: 0.085, ixy: 1.0e-4, ixz: -3.0e-4, iyz: 5.0e-5}

camera: {xyz: [0.15, 0, -0.08], rpy: [0, pi, 0]}

arm:
  # 5 cm below the body, rolled by pi: the Z1's z axis points down and the arm hangs below.
  mount: {xyz: [0, 0, -0.05], rpy: [pi, 0, 0]}
  urdf: ../../shared/models/unitree_z1.urdf
  root_link: link00
  tip_link: link06

# Between the gripper's jaws, 15 cm along link06's x axis (the tool axis).
end_effector: {xyz: [0.15, 0, 0]}

# A 10 cm square held across the tool axis.
part_points:
  - [0, 0.05, 0.05]
  - [0, -0.05, 0.05]
  - [0, -0.05, -0.05]
  - [0, 0.05, -0.05]

payload: {mass: 0.0, xyz: [0, 0, 0]}

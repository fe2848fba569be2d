# A hexacopter carrying the Unitree Z1 arm, imported from its URDF (in shared/ beside the
# checkout, as for models/z1_quad.yaml). Units: kg, m, rad, kg m^2.
name: my_arm
gravity: 9.81

body:
  mass: 6.0
  com: [0.0, 0.0, 0.02]
  inertia: {ixx: 0.12, iyy: 0.12, izz: 0.21, ixy: 0, ixz: 0, iyz: 0}

camera: {xyz: [0.2, 0, -0.1], rpy: [0, pi, 0]}

arm:
  mount: {xyz: [0, 0, -0.08], rpy: [pi, 0, 0]}   # hanging below the body
  urdf: ../../../shared/models/unitree_z1.urdf
  root_link: link00
  tip_link: link06

end_effector: {xyz: [0.15, 0, 0]}
part_points:
  - [0, 0.05, 0.05]
  - [0, -0.05, 0.05]
  - [0, -0.05, -0.05]
  - [0, 0.05, -0.05]

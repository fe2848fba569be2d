# The URDF arm form on lumping.urdf: the root link `carrier` (with `block` fixed to it) is
# lumped into the body through the mount (tests/generator/description_test.cpp).
name: lumping_arm
body:
  mass: 1.0
  inertia: {ixx: 0.01, iyy: 0.01, izz: 0.02}
arm:
  mount: {xyz: [0, 0, -0.1], rpy: [pi, 0, 0]}
  urdf: lumping.urdf
  root_link: carrier
  tip_link: tcp
end_effector: {xyz: [0, 0, 0.05]}

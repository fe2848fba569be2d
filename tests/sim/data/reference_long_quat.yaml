# A plant for the link-length error test (tests/sim/model_error_test.cpp): models/reference.yaml
# with the upper arm 2% longer (q3's origin 0.15 -> 0.153 m) and the forearm too (q4's origin
# 0.13 -> 0.1326 m), on the quaternion base. Everything below the next line is reference.yaml's
# text but for those two lines and the name (the test checks that).
# ---
# The built-in reference model: the paper's aerial manipulator, a quadrotor with a 5-joint
# anthropomorphic arm hanging below it. The paper gives no numbers beyond what its results
# imply; these are chosen to match them (docs/description.md, "The reference model"):
#   - total mass 2.04 kg (body 1.55 kg + arm 0.49 kg): hover thrust 2.04 * 9.81 = 20.0 N,
#     inside the 16-27 N band of the paper's Fig. 5;
#   - last link 1.5 g, so that the 150 g object of the robustness run is "100 times the
#     last link";
#   - q1 yaw about the arm's first axis, q2 shoulder pitch, q3 elbow pitch, q4 wrist pitch,
#     q5 wrist roll; pitch limits [-150, 60] deg contain the [-140, 40] deg of Fig. 5;
#   - reach 0.39 m from the mount to the end effector;
#   - inertias about the CoM with small products of inertia and CoMs off the joint axes, so
#     that no term of the model is trivially zero.
# Units: kg, m, rad, kg m^2, rad/s, N m. Angles may be written with pi.
name: reference_long_quat
base: quaternion
gravity: 9.81

# The quadrotor: frame, battery, four motors and propellers, electronics. Body axes x
# forward, z up; the CoM sits slightly off the geometric centre.
body:
  mass: 1.55
  com: [0.002, -0.001, 0.004]
  inertia: {ixx: 0.0150, iyy: 0.0155, izz: 0.0280, ixy: 2.0e-5, ixz: -1.5e-4, iyz: 3.0e-5}

# The downward camera, 10 cm ahead of and 5 cm below the body origin: sRu = diag(-1, 1, -1).
camera: {xyz: [0.1, 0, -0.05], rpy: [0, pi, 0]}

arm:
  # The arm's root frame 5 cm below the body, rolled by pi so that its z axis points down:
  # at q = 0 the arm hangs straight down along that axis.
  mount: {xyz: [0, 0, -0.05], rpy: [pi, 0, 0]}
  joints:
    # q1, shoulder yaw about the arm's axis. Link 1: the shoulder motor housing
    # (cylinder r 2.5 cm, h 4 cm).
    - name: q1
      type: revolute
      origin: {xyz: [0, 0, 0]}
      axis: [0, 0, 1]
      limit: {lower: -8*pi/9, upper: 8*pi/9, velocity: 3.0, effort: 2.0}   # +-160 deg
      link:
        name: link1
        inertial:
          origin: {xyz: [0.003, -0.002, 0.02]}
          mass: 0.20
          inertia: {ixx: 5.8e-5, iyy: 5.7e-5, izz: 6.25e-5, ixy: 1.0e-6, ixz: -2.0e-6, iyz: 1.5e-6}
    # q2, shoulder pitch, 4 cm below q1. Link 2: the upper arm, 15 cm (rod r 1.5 cm).
    - name: q2
      type: revolute
      origin: {xyz: [0, 0, 0.04]}
      axis: [0, 1, 0]
      limit: {lower: -5*pi/6, upper: pi/3, velocity: 3.0, effort: 2.0}     # [-150, 60] deg
      link:
        name: link2
        inertial:
          origin: {xyz: [0.004, 0.002, 0.075]}
          mass: 0.15
          inertia: {ixx: 2.9e-4, iyy: 2.85e-4, izz: 1.8e-5, ixy: 1.0e-6, ixz: 4.0e-6, iyz: -3.0e-6}
    # q3, elbow pitch at the end of the upper arm. Link 3: the forearm, 13 cm (rod r 1.2 cm).
    - name: q3
      type: revolute
      origin: {xyz: [0, 0, 0.153]}
      axis: [0, 1, 0]
      limit: {lower: -5*pi/6, upper: pi/3, velocity: 3.0, effort: 1.5}     # [-150, 60] deg
      link:
        name: link3
        inertial:
          origin: {xyz: [0.002, -0.003, 0.065]}
          mass: 0.10
          inertia: {ixx: 1.45e-4, iyy: 1.42e-4, izz: 8.0e-6, ixy: -5.0e-7, ixz: 2.0e-6, iyz: 1.0e-6}
    # q4, wrist pitch at the end of the forearm. Link 4: the wrist, 5 cm (r 1.2 cm).
    - name: q4
      type: revolute
      origin: {xyz: [0, 0, 0.1326]}
      axis: [0, 1, 0]
      limit: {lower: -5*pi/6, upper: pi/3, velocity: 3.0, effort: 0.8}     # [-150, 60] deg
      link:
        name: link4
        inertial:
          origin: {xyz: [0.001, 0.002, 0.025]}
          mass: 0.0385
          inertia: {ixx: 9.4e-6, iyy: 9.2e-6, izz: 2.8e-6, ixy: 1.0e-7, ixz: -2.0e-7, iyz: 1.0e-7}
    # q5, wrist roll about the arm's axis. Link 5, the last link: a 1.5 g tool flange
    # (disc r 1 cm, 4 mm thick).
    - name: q5
      type: revolute
      origin: {xyz: [0, 0, 0.05]}
      axis: [0, 0, 1]
      limit: {lower: -8*pi/9, upper: 8*pi/9, velocity: 3.0, effort: 0.3}   # +-160 deg
      link:
        name: link5
        inertial:
          origin: {xyz: [0.0005, -0.0005, 0.008]}
          mass: 0.0015
          inertia: {ixx: 4.0e-8, iyy: 3.9e-8, izz: 7.5e-8, ixy: 2.0e-10, ixz: -1.0e-10, iyz: 1.0e-10}

# The end effector: the flange face, 2 cm beyond q5 along the arm's axis.
end_effector: {xyz: [0, 0, 0.02], rpy: [0, 0, 0]}

# The carried part: the 4 corners of a 20 cm square in the end effector's xy plane, centred on
# it; the same shape as the paper's target.
part_points:
  - [0.1, 0.1, 0]
  - [-0.1, 0.1, 0]
  - [-0.1, -0.1, 0]
  - [0.1, -0.1, 0]

# The payload slot at the end effector; its mass is a run-time parameter (the robustness run
# sets it to 0.15 kg).
payload: {mass: 0.0, xyz: [0, 0, 0]}

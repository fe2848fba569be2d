# A two-joint inline arm whose every converted number can be checked by hand
# (tests/generator/description_test.cpp).
name: two_link
gravity: 9.8
body:
  mass: 1.0
  com: [0.01, 0, 0]
  inertia: {ixx: 0.01, iyy: 0.012, izz: 0.02, ixy: 0.0001}
camera: {xyz: [0.1, 0, -0.05]}        # rpy takes its default [0, pi, 0]
arm:
  mount: {xyz: [0, 0, -0.1], rpy: [pi, 0, 0]}
  joints:
    - name: q1
      type: revolute
      origin: {xyz: [0, 0, 0.02]}
      axis: [0, 0, 2]                 # normalised to [0, 0, 1]
      limit: {lower: -pi/2, upper: pi/2, velocity: 2, effort: 1}
      link:
        name: link1
        inertial:
          origin: {xyz: [0.1, 0, 0], rpy: [0, 0, pi/2]}
          mass: 0.2
          inertia: {ixx: 0.001, iyy: 0.002, izz: 0.003}
    - name: q2
      type: continuous
      origin: {xyz: [0.2, 0, 0], rpy: [pi/2, 0, 0]}
      axis: [0, 1, 0]
      link: {name: link2}             # no inertial: a massless link
end_effector: {xyz: [0.1, 0, 0]}
part_points: [[0.1, 0, 0], [0, 0.1, 0], [0, 0, 0.1]]
payload: {mass: 0.15, xyz: [0.01, 0, 0]}

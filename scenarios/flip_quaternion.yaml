# A flip: the reference model turns once head over heels about its pitch axis, an attitude the
# Euler-angle plant cannot reach (B is singular at pitch = +-90 deg). The plant integrates the
# model's quaternion twin (plant: {base: quaternion}: generated/reference_quat, RK4 with the
# quaternion renormalised, summary.json's plant.quaternion_drift); the paper's controller and
# the sensors keep their Euler angles.
#
# The paper's controller hovers until flip.start. Then feed-forward inputs a multirotor can
# produce take over: thrust along the body's z axis (half the hover thrust) and a body torque
# about y, +tau for duration/2 then -tau for duration/2, with tau = 2 pi turns I_yy / (T/2)^2
# from the pitch inertia of B, each on top of g's torque; then `recovery` seconds of a tilt PD
# on the body torques. The arm is held by joint PD torques with gravity compensation. Then the
# paper's controller takes over again (reset on the measurement) and stops the fall. During the
# manoeuvre the log's u, Gamma and tau columns are the manoeuvre's inputs; attitude is the ZYX
# view of R_WB (roll and yaw jump by pi where pitch passes +-90 deg), q_WB the plant's state.
name: flip_quaternion
description: "A flip about the pitch axis on the quaternion plant: hover, open-loop torque doublet, tilt recovery, the paper's controller again"
model: reference
duration: 6
seed: 1

rates: {control: 1000, camera: 25, plant_substeps: 1}

plant: {base: quaternion}                 # integrates reference_quat

controller:
  gains: {preset: paper_velocity_control}
  min_thrust: 0.1

initial:
  position: [0, 0, 10]
  attitude: [0, 0, 0]
  q: [0, -0.8, 1.0, -0.6, 0]

references:                               # hover: zero velocity, yaw rate and joint rates
  v_x: {amplitude: 0}
  v_z: {amplitude: 0}

flip:
  start: 1                                # s
  duration: 0.6                           # s: the torque doublet, one turn
  thrust: 0.5                             # of the hover thrust, during the doublet
  turns: 1
  recovery: 0.5                           # s of the tilt PD before the controller resumes
  attitude_kp: 40                         # 1/s^2 (times I_yy)
  attitude_kd: 12                         # 1/s

# The doublet's peak pitch rate is 2 pi turns / (T/2) = 21 rad/s.
limits: {max_angular_rate: 40}

metrics: {transient: 4, tolerance: 0.02}

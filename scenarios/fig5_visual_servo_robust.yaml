# The paper's Fig. 5: the visual servo of Fig. 4 under the paper's measurement noise and a
# roughly 30% model error (section V.B). White Gaussian noise on every measurement the
# controllers use:
#   IMU attitude 2 deg, IMU angular rate 5 deg/s, translational velocity 5 cm/s,
#   image coordinates "1 cm", image depth 5 cm.
# The paper does not give the unit of its image coordinates. We read "1 cm" as 1 cm on the
# normalised image plane at unit distance, i.e. a standard deviation of 0.01 in normalised
# coordinates, which is 2.5 px with this camera's 250 px focal length (docs/visual-servo.md).
# The controller's dynamic parameters are each off by 30% (sim/model_error.hpp). The paper also
# states kinematic parameter errors: here the camera mounting the controllers believe is off by
# 2 mm per axis and 0.2 deg about each axis, and each joint's zero by 0.1 deg (alternating
# signs), the residuals of a hand-eye calibration and an encoder zeroing
# (docs/visual-servo.md, "Kinematic model error"). The link lengths are the description's.
name: fig5_visual_servo_robust
description: "Paper Fig. 5: visual servo from about 5 m with the paper's noise and 30% model error"
model: reference
duration: 55
seed: 5

rates: {control: 1000, camera: 25, plant_substeps: 1}

controller:
  gains: {preset: paper_visual_servo}
  min_thrust: 0.1

initial:
  position: [-1.0, 0.8, 4.6]      # 4.8 m from the target; the target starts in the part of the image where the part is
  attitude: [0, 0, 0]
  q: [0, -0.8, 0.9, -0.3, 0]

noise:
  attitude: 2*pi/180          # rad
  angular_velocity: 5*pi/180  # rad/s
  velocity: 0.05              # m/s

model_error:
  fraction: 0.3
  kinematic:
    camera_position: [0.002, -0.002, 0.002]             # m, body frame
    camera_rpy: [0.2*pi/180, -0.2*pi/180, 0.2*pi/180]   # rad
    joint_offsets: [0.1*pi/180, -0.1*pi/180, 0.1*pi/180, -0.1*pi/180, 0.1*pi/180]  # rad

visual_servo:
  target:
    square: {center: [0, 0, 0], side: 0.2, tilt: pi/6, yaw: 0}
  camera: {fx: 250, fy: 250, width: 640, height: 480, min_depth: 0.05}
  noise: {image: 0.01, depth: 0.05}
  gain: {law: paper, lambda_max: 1, lambda_min: 0.01, beta: 0.1}
  weights: {error_half: 0.3, floor: 0.02, limit_margin: 5*pi/180}
  compensation_depth: 0.45
  warmup: 5                   # s of pose hold on odometry before the servo starts
  position_anchor: 10         # 1/s: joint rates + 10 (q_ref - q), q_ref the integral of the servo's (not the paper; 0: off)
  bounds: {max_speed: 1.0, max_yaw_rate: 0.5}
  success: {tolerance: 0.02, final_window: 5}

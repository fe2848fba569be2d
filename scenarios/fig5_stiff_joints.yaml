# Fig. 5 (scenarios/fig5_visual_servo_robust.yaml) with one change: the inner loop's integral
# gain on the joint rates, alpha_r, is 100 instead of the paper's 10 (K_r and every other gain
# are the paper's visual-servo gains). This is not a paper experiment: it tests the diagnosis
# of the Fig. 5 campaign (docs/visual-servo.md), that the joints' soft integral action lets the
# arm sag under the 30% model error faster than the servo corrects it. It runs the paper's law
# (no joint position anchor, which Fig. 5 adds).
name: fig5_stiff_joints
description: "Fig. 5 with the joints' integral gain alpha_r raised from 10 to 100 (a diagnosis of the campaign, not the paper)"
model: reference
duration: 55
seed: 5

rates: {control: 1000, camera: 25, plant_substeps: 1}

controller:
  gains: {preset: paper_visual_servo, alpha_r: [1, 1, 1, 100, 100, 100, 100, 100]}
  min_thrust: 0.1

initial:
  position: [-1.0, 0.8, 4.6]      # 4.8 m from the target; the target starts in the part of the image where the part is
  attitude: [0, 0, 0]
  q: [0, -0.8, 0.9, -0.3, 0]

noise:
  attitude: 2*pi/180          # rad
  angular_velocity: 5*pi/180  # rad/s
  velocity: 0.05              # m/s

model_error: {fraction: 0.3}

visual_servo:
  target:
    square: {center: [0, 0, 0], side: 0.2, tilt: pi/6, yaw: 0}
  camera: {fx: 250, fy: 250, width: 640, height: 480, min_depth: 0.05}
  noise: {image: 0.01, depth: 0.05}
  gain: {law: paper, lambda_max: 1, lambda_min: 0.01, beta: 0.1}
  weights: {error_half: 0.3, floor: 0.02, limit_margin: 5*pi/180}
  compensation_depth: 0.45
  warmup: 5                   # s of pose hold on odometry before the servo starts
  position_anchor: 0          # off: the diagnosis is of the paper's law, joints on q_dot* only
  bounds: {max_speed: 1.0, max_yaw_rate: 0.5}
  success: {tolerance: 0.02, final_window: 5}

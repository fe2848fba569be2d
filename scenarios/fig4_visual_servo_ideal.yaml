# The paper's Fig. 4: image-based visual servo, ideal case (section V.B). The aerial
# manipulator starts about 5 m from a target of four points, a 20 cm square tilted 30 deg from
# the horizontal, and has to place the part it carries (the reference model's 20 cm square at
# the end effector) on it. The servo (runtime/visual_servo.hpp) updates the references of the
# low-level controller at the camera's 25 Hz; the controller and the plant run at 1 kHz with
# the paper's visual-servo gains. No noise, no model error.
name: fig4_visual_servo_ideal
description: "Paper Fig. 4: visual servo from about 5 m, ideal (no noise, exact model)"
model: reference
duration: 50
seed: 4

rates: {control: 1000, camera: 25, plant_substeps: 1}

controller:
  gains: {preset: paper_visual_servo}
  min_thrust: 0.1

initial:
  position: [-1.0, 0.8, 4.6]      # 4.8 m from the target; the target starts in the part of the image where the part is
  attitude: [0, 0, 0]
  q: [0, -0.8, 0.9, -0.3, 0]

visual_servo:
  target:
    square: {center: [0, 0, 0], side: 0.2, tilt: pi/6, yaw: 0}
  camera: {fx: 250, fy: 250, width: 640, height: 480, min_depth: 0.05}
  gain: {law: paper, lambda_max: 1, lambda_min: 0.01, beta: 0.1}
  weights: {error_half: 0.3, floor: 0.02, limit_margin: 5*pi/180}
  compensation_depth: 0.45        # m: the gyro term of (30) in full below it (docs/visual-servo.md)
  position_anchor: 10             # 1/s: joint rates + 10 (q_ref - q), q_ref the integral of the servo's (not the paper; 0: off)
  bounds: {max_speed: 1.0, max_yaw_rate: 0.5}
  success: {tolerance: 0.001, final_window: 5}

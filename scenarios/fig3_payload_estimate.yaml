# The paper's Fig. 3 (scenarios/fig3_velocity_robust.yaml: 30% model error, 150 g grasped at
# t = 9 s, the controller not told) under the paper's sensor noise (as Fig. 5: IMU attitude
# 2 deg, gyro 5 deg/s, velocity 5 cm/s), with the payload estimator running: the grasped mass
# online at 1 kHz by recursive least squares on the regressor's payload column, logged as
# payload_est and plotted in payload.png. Its model is the plant's payload-free description
# (`model: plant`; an `ars identify` identification.json may stand in for it). With `use: true`
# the controller's model takes the estimate as its payload mass (docs/identification.md
# measures what that does to the v_z dip and the recovery).
name: fig3_payload_estimate
description: "Fig. 3 with the paper's noise and the online payload estimator"
model: reference
duration: 50
seed: 3

rates: {control: 1000, camera: 25, plant_substeps: 1}

controller:
  gains: {preset: paper_velocity_control}
  min_thrust: 0.1

initial:
  position: [0, 0, 2]
  attitude: [0, 0, 0]
  q: [0, -0.8, 1.0, -0.6, 0]

references:
  v_x: {amplitude: 0.5, period: 25}
  v_y: {amplitude: 0.4, period: 25, phase: pi}
  v_z: {amplitude: 0.5, period: 40}
  omega_z: {amplitude: 0.2, period: 25}
  q_dot:
    - {amplitude: 0.3, period: 20}
    - {amplitude: 0.2, period: 20}
    - {amplitude: 0.25, period: 20, phase: pi}
    - {amplitude: 0.25, period: 20, phase: pi}
    - {amplitude: 0.3, period: 20}

noise:
  attitude: 2*pi/180          # rad
  angular_velocity: 5*pi/180  # rad/s
  velocity: 0.05              # m/s

model_error: {fraction: 0.3}

events:
  - {time: 9, payload_mass: 0.15}   # kg, at the end effector

payload_estimator:
  model: plant
  cutoff: 5          # Hz, the state-variable filter
  memory: 0.2        # s, forgetting factor lambda = exp(-dt / memory)
  variance_time: 1   # s, the rows' residual variances (the weights), measured before the grasp
  use: false

metrics: {transient: 2, tolerance: 0.02, recovery_limit: 3, thrust_window: 4, thrust_lag: 40}

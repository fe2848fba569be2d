# An excitation run for identification (ars identify): every channel the velocity controller
# tracks follows a sinusoid of its own period (mutually incommensurate, 2.3 to 7.1 s), so the
# base and every joint move at once and the base regressor's columns become independent. The
# paper's sensor noise (as Fig. 5: IMU attitude 2 deg, gyro 5 deg/s, velocity 5 cm/s) plus
# encoder noise, and the controller's model off by 30%: identification reads what the sensors
# measured and the input u_bar applied, never the controller's model.
#   build/bin/ars sim scenarios/identification_excitation.yaml --out results/excitation
#   build/bin/ars identify results/excitation/log.csv --out results/identify
name: identification_excitation
description: "Excitation for identification: incommensurate sinusoids on every channel, the paper's noise"
model: reference
duration: 60
seed: 11

rates: {control: 1000, camera: 25, plant_substeps: 1}

controller:
  gains: {preset: paper_velocity_control}
  min_thrust: 0.1

initial:
  position: [0, 0, 2]
  attitude: [0, 0, 0]
  q: [0, -0.8, 1.0, -0.6, 0]

references:
  v_x: {amplitude: 0.6, period: 3.1}
  v_y: {amplitude: 0.5, period: 2.7, phase: pi/3}
  v_z: {amplitude: 0.4, period: 3.3}
  omega_z: {amplitude: 0.6, period: 2.1}
  q_dot:                                            # rad/s; q moves by up to A T / pi from q0
    - {amplitude: 1.2, period: 3.1}                 # q1 0 .. 1.18 rad
    - {amplitude: 0.8, period: 3.7, phase: pi/2}    # q2 -0.8 +-0.47 rad
    - {amplitude: 1.0, period: 2.9, phase: pi}      # q3 1.0 .. 0.08 rad
    - {amplitude: 1.0, period: 4.1, phase: pi/2}    # q4 -0.6 +-0.65 rad
    - {amplitude: 2.0, period: 2.3}                 # q5 0 .. 1.46 rad

noise:
  attitude: 2*pi/180          # rad
  angular_velocity: 5*pi/180  # rad/s
  velocity: 0.05              # m/s
  joint_angle: 0.002          # rad
  joint_rate: 0.02            # rad/s

model_error: {fraction: 0.3}

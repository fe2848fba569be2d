# The paper's Fig. 2: velocity control in the ideal case (section V.A). No model error, no
# noise, no payload: the controller's model is the plant's. Sinusoidal references for the
# translational velocity bv*, the yaw rate bw_z* and the five joint rates q_dot*, sampled at the
# camera rate (25 Hz) and held, as a visual servo would send them.
#
# Why these frequencies. The paper's controller assumes d/dt bv* = 0 at the control rate; for a
# sinusoid of angular frequency w the outer loop (k1 = 3, alpha1 = 5, k2 = 10, alpha2 = 5) then
# lags by |E(jw)| times the amplitude,
#   E(s) = s (D2 + k1) / (D1 D2 + k1^2),  D1 = s + k1 + alpha1/s,  D2 = s + k2 + alpha2/s,
# and the yaw-rate loop (K_r = 10, alpha_r = 5) by s^2 / (s^2 + 10 s + 5) (docs/closed-loop.md):
# 1.5% and 1.1% of the amplitude at a 25 s period, 0.6% for v_z at 40 s. The references are
# held at the camera rate, so each 40 ms they step by A w 0.04 s: 1.3% of A at a 20 s period
# (2.5% at 10 s, which alone would break a 2% band on the joint rates). Slow, smooth references,
# as the paper's high-level servo produces; amplitudes of a brisk but ordinary flight.
name: fig2_velocity_ideal
description: "Paper Fig. 2: sinusoidal bv*, omega_z*, q_dot* tracked with the paper's velocity-control gains, ideal model"
model: reference
duration: 50
seed: 1

rates: {control: 1000, camera: 25, plant_substeps: 1}

controller:
  gains: {preset: paper_velocity_control}   # k1 3, alpha1 5, k2 10, alpha2 5, K_r, alpha_r of V.A
  min_thrust: 0.1

initial:
  position: [0, 0, 2]
  attitude: [0, 0, 0]
  q: [0, -0.8, 1.0, -0.6, 0]                # elbow bent, inside every joint limit

# offset + amplitude sin(2 pi t / period + phase); amplitudes are the 2% criteria's scale.
references:
  v_x: {amplitude: 0.5, period: 25}                 # m/s, in W
  v_y: {amplitude: 0.4, period: 25, phase: pi}      # m/s, in W (opposite sign to v_x)
  v_z: {amplitude: 0.5, period: 40}                 # m/s, in W
  omega_z: {amplitude: 0.2, period: 25}             # rad/s, about W's z axis
  q_dot:                                            # rad/s; q sweeps A T / pi from q0
    - {amplitude: 0.3, period: 20}                  # q1 0 .. 1.91 rad
    - {amplitude: 0.2, period: 20}                  # q2 -0.8 .. 0.47 rad
    - {amplitude: 0.25, period: 20, phase: pi}      # q3 1.0 .. -0.59 rad
    - {amplitude: 0.25, period: 20, phase: pi}      # q4 -0.6 .. -2.19 rad
    - {amplitude: 0.3, period: 20}                  # q5 0 .. 1.91 rad

metrics: {transient: 2, tolerance: 0.02}

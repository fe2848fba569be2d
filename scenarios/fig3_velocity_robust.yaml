# The paper's Fig. 3: velocity control under model error and a grasp (section V.A). The
# controller's parameters are off by 30% (every body's mass, centre of mass and inertia about
# the centre of mass scaled by 1 +- 0.3, signs drawn from the seed; sim/model_error.hpp), and at
# t = 9 s a 150 g object (100 times the 1.5 g last link) attaches at the end effector of the
# plant only: the controller is not told. Same references as Fig. 2. Run it with --no-integral
# to see what the integral terms (alpha1, alpha2, alpha_r) do.
name: fig3_velocity_robust
description: "Paper Fig. 3: 30% model error, 150 g attached at the end effector at t = 9 s (plant only)"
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
  q_dot:                                            # rad/s; q sweeps A T / pi from q0
    - {amplitude: 0.3, period: 20}                  # q1 0 .. 1.91 rad
    - {amplitude: 0.2, period: 20}                  # q2 -0.8 .. 0.47 rad
    - {amplitude: 0.25, period: 20, phase: pi}      # q3 1.0 .. -0.59 rad
    - {amplitude: 0.25, period: 20, phase: pi}      # q4 -0.6 .. -2.19 rad
    - {amplitude: 0.3, period: 20}                  # q5 0 .. 1.91 rad

model_error: {fraction: 0.3}

events:
  - {time: 9, payload_mass: 0.15}   # kg, at the end effector

# Recovered = |error| back within 2% of the channel's amplitude; the thrust is averaged over
# [5, 9) s and over the same window one reference period (25 s) later, [30, 34) s, so that
# the sinusoids are at the same phase in both.
metrics: {transient: 2, tolerance: 0.02, recovery_limit: 3, thrust_window: 4, thrust_lag: 40}

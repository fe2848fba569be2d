# Gain tuning on the paper's Fig. 5 scenario (the visual servo from about 5 m with the paper's
# measurement noise, 30% dynamic model error and the camera/joint-zero kinematic error): Ipopt
# varies the visual servo's adaptive gain (lambda_max = the paper's lambda_M, beta), the design
# of W (error_half, floor) and the joint position anchor's gain, on 12 noise and model-error
# seeds, and ends with a check on 100 fresh seeds. docs/tuning.md ("The visual-servo job")
# explains the cost and each choice.
#
#   build/bin/ars tune jobs/tune_fig5.yaml --out results/tune_fig5
name: tune_fig5
description: "Fig. 5 (noise, 30% model error): the visual servo's gains, W and the joint anchor"

scenarios: [../scenarios/fig5_visual_servo_robust.yaml]

# Each seed draws the model error (sim/model_error.hpp) and every noise realisation (IMU,
# velocity, image, depth); every candidate sees the same draws (common random numbers).
# Seeds 1..50 are those of `ars reproduce`'s campaign; the job uses none of them.
training: {seeds: {first: 101, count: 12}}
held_out: {seeds: [201, 202, 203, 204]}

# J_run = (RMS 3D error over the last 5 s / 2 cm)^2 + 0.1 (T_1cm + T_1mm) / T_servo, the mean
# over the seeds (sim/tune/visual_cost.hpp).
cost:
  aggregate: mean
  visual: {rms_weight: 1, time_weight: 0.1, levels: [0.01, 0.001], softness: 0.1}

# option: [lower, upper]; the starting point is the scenario's values. lambda_min is left out:
# lambda = max(lambda_min, lambda_max tanh(beta / ||e||)) is above it from the start (at 5 m,
# lambda_max beta / ||e|| = 0.025 > 0.01), so the cost does not depend on it.
vary:
  lambda_max: [0.2, 5]
  beta: [0.02, 1]
  error_half: [0.05, 2]
  floor: [0.005, 0.2]
  position_anchor: [1, 50]

# The check after tuning: 100 fresh seeds (never trained on or held out), the default options
# (the scenario's) and the tuned ones side by side. A failure: the criterion fig5.positioned not
# met (RMS 3D error over the last 5 s >= 2 cm), a divergence, or a physical limit broken.
validation:
  seeds: {first: 3000, count: 100}
  max_rotor_saturation: 0

# One simulation at a time (the 15-min budget is for one core). Ipopt stops after 5 iterations:
# in the timed run (benchmarks/RESULTS.md, "Gain tuning: the visual servo") iterations 6 and 7
# changed nothing (the line search backtracked 38 times at the finite differences' noise floor)
# and took 573 of the job's 942 s; the cost and the objective are deterministic, so the first 5
# iterations are the same here. max_wall_time is a safety net: past it no point is evaluated,
# also inside a line search (docs/tuning.md, "The wall-time limit").
# Forward differences with a step of 0.05 in log(option) (5%): see docs/tuning.md on why the
# step is this large.
ipopt: {max_iter: 5, tol: 1e-4, acceptable_tol: 1e-2, acceptable_iter: 3,
        acceptable_obj_change_tol: 1e-3, plateau_iter: 4, plateau_tol: 1e-3, print_level: 5,
        max_wall_time: 540}
gradient: {scheme: forward, step: 0.05, threads: 1}

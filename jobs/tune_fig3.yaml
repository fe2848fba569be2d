# Gain tuning on the paper's Fig. 3 scenario (30% model error, 150 g grasped at t = 9 s): Ipopt
# varies the outer-loop gains and two scales of the joint-rate loops' K_r and alpha_r, under the
# stability bound (38) with a 10% margin, the inner loop's sampled stability and time-domain
# specifications, trained on 32 model-error draws and judged on eight held-out seeds and a
# validation on 100 fresh ones it never sees, at the scenario's full 50 s. docs/tuning.md
# explains each key.
#
#   build/bin/ars-tune jobs/tune_fig3.yaml --out results/tune_fig3
name: tune_fig3
description: "Fig. 3 (30% model error, 150 g grasp): outer gains and joint-rate loops tuned under (38)"

scenarios: [../scenarios/fig3_velocity_robust.yaml]

# The seeds draw the model error's signs (sim/model_error.hpp): each is another wrong model.
# Training: 32 consecutive draws, every candidate on the same ones (common random numbers), the
# cost their mean. Training runs stop at 16 s: the grasp at 9 s and 7 s of recovery after it,
# where the tracking error that dominates J is, and the joint sweep near 14-15 s where the
# rotors' demand peaks (docs/tuning.md, "Training duration"). Held out: eight seeds the tuning
# never sees, at the full 50 s.
training: {seeds: {first: 11, count: 32}, duration: 16}
held_out: {seeds: [101, 102, 103, 104, 105, 106, 107, 108]}
cost: {transient: 2, aggregate: mean}

# Time-domain specifications, constraints on every training run (smooth KS envelopes of the
# samples, docs/tuning.md): the v_z dip at the grasp below half the amplitude, v_z back within
# 2% of its amplitude within 3 s (the scenario's metrics), every joint below 90% of its velocity
# limit and 0.02 rad inside its stops (sharpness 1000: the KS envelope over 2.6 million samples
# exceeds their maximum by at most log(N)/1000 = 0.015), every rotor's demand within 10-90% of
# its maximum thrust. The start (below) meets all five.
specs:
  - {kind: overshoot, channel: v_z, limit: 0.5}
  - {kind: recovery, channel: v_z}
  - {kind: joint_velocity, margin: 0.1}
  - {kind: joint_position, margin: 0.02, sharpness: 1000}
  - {kind: rotor_thrust, margin: 0.1}

# Ipopt starts from earlier runs' gains (the file says which); every comparison is against the
# scenario's gains (the paper's). Without this key it starts from the paper's.
initial: tune_fig3_warm.yaml

# gain: [lower, upper]; the joints' K_r and alpha_r as two scales (factors on the start's values,
# their ratios kept): six variables, a gradient of 13 batches of central differences.
vary:
  k1: [0.5, 30]
  alpha1: [0.1, 100]
  k2: [1, 100]
  alpha2: [0.1, 100]
  # The joint-rate loops, eta_tilde_dot = -K_r eta_tilde - alpha_r sigma_r with the model's
  # inertia, sampled at dt = 1 ms: their stability under the scenario's 30% model error is the
  # constraint inner_stability below (the sampled map's spectral radius at the error's worst
  # vertices over the workspace), not a hand bound: the worst vertex makes the model's
  # inertia about 2.1x the plant's in one direction, where K_r = 1000 is already unstable.
  K_r[3:7]: [0.25, 4]
  alpha_r[3:7]: [0.1, 3]

stability:
  margin: 0.1            # each form of (38) must hold as value <= 0.9
  samples: 4096          # uniform draws in the joint box, on top of the grid
  seed: 1
  attitudes: [[0, 0, 0]] # the paper's derivation is at hover
  # payload_masses: default 0 and the scenario's grasped 0.15 kg

# The inner loop at the control rate: rho <= 1 with the model's gain M scaled by 1.1, on the
# 4 worst (configuration, model-error vertex) cases for each probe gain set (the start, the
# bounds' two corners, the warm start, and 4 random scales in the box: 32 cases), and after
# each solve the search again at its result: up to 3 solves (cutting-plane rounds), 120 s of
# max_wall_time kept for the rounds after the first. With 20 random probes (96 cases) the start
# broke a case at rho 1.015, and Ipopt spent the budget on that boundary without converging
# (docs/tuning.md, "Results of the shipped job"); the scales' two dimensions need fewer probes.
inner_stability: {margin: 0.1, cases: 4, rounds: 3, probes: 4, reserve: 120}

# The check after tuning: 100 fresh seeds (never trained on or held out), at the scenario's
# conditions and with a 0.25 kg grasp, a 20% model error, and sensor noise; the start and the
# tuned gains side by side in report.md. A failure: a divergence, or a physical limit broken
# (joint position, velocity, effort; any rotor saturation).
validation:
  seeds: {first: 1000, count: 100}
  conditions:
    - {name: "payload 0.25 kg", payload_mass: 0.25}
    - {name: "20% model error", model_error: 0.2}
    - name: "sensor noise"
      noise: {attitude: 0.005, angular_velocity: 0.01, velocity: 0.01, joint_angle: 0.001,
              joint_rate: 0.01}

# Ends at Ipopt's tolerance or its acceptable level (the NLP error below acceptable_tol for 2
# iterations in a row), or at max_iter; max_wall_time is the guard of the 15-min budget, every
# round included (the rest of the job, the validation's 806 runs of 50 s above all, took 300 s
# on one core in the timed run of 2026-12-17).
# Ipopt's own bound_push and mu_init: a start within 1e-6 of a bound (mu_init 1e-4, bound_push
# 1e-6) made its barrier multipliers explode (dual infeasibility 1e3 after 2 iterations); the
# scales start at 1, far inside their bounds.
# acceptable_tol 0.1: far above the gradient's error. With this problem the gradient check at the
# result measured forward and central differences apart by at most 1.1e-3 in Ipopt's scaling
# (2026-12-17, under load), and central differences are the finer of the two (tested against
# Richardson's extrapolation): docs/tuning.md, "Results of the shipped job".
ipopt: {max_iter: 40, tol: 1e-4, acceptable_tol: 0.1, acceptable_iter: 2, print_level: 5,
        max_wall_time: 540}
# Central differences: 13 training batches of 32 runs per gradient; two threads (the machine's
# two cores). check: the gradient at the result by forward against central differences in the
# report (13 more batches).
gradient: {scheme: central, step: 1e-3, threads: 2, check: true}

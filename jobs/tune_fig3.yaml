# Gain tuning on the paper's Fig. 3 scenario (30% model error, 150 g grasped at t = 9 s): Ipopt
# varies the outer-loop gains and the joint-rate loops' diagonals of K_r and alpha_r, under the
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
# samples, docs/tuning.md): the v_z dip at the grasp below half the amplitude, every joint below
# 90% of its velocity limit. (A recovery within 2% in 3 s, a 0.02 rad joint-stop margin and a
# rotor-demand margin are specifications too, but the initial gains break them on some of these
# 32 draws and Ipopt made no progress on them within the time budget: docs/tuning.md.)
specs:
  - {kind: overshoot, channel: v_z, limit: 0.5}
  - {kind: joint_velocity, margin: 0.1}

# Ipopt starts from an earlier, longer run's gains (the file says which); every comparison is
# against the scenario's gains (the paper's). Without this key it starts from the paper's.
initial: tune_fig3_initial.yaml

# gain: [lower, upper].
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
  K_r[3]: [100, 3000]
  K_r[4]: [100, 3000]
  K_r[5]: [100, 3000]
  K_r[6]: [100, 3000]
  K_r[7]: [100, 3000]
  alpha_r[3]: [10, 100000]
  alpha_r[4]: [10, 100000]
  alpha_r[5]: [10, 100000]
  alpha_r[6]: [10, 100000]
  alpha_r[7]: [10, 100000]

stability:
  margin: 0.1            # each form of (38) must hold as value <= 0.9
  samples: 4096          # uniform draws in the joint box, on top of the grid
  seed: 1
  attitudes: [[0, 0, 0]] # the paper's derivation is at hover
  # payload_masses: default 0 and the scenario's grasped 0.15 kg

# The inner loop at the control rate: rho <= 1 with the model's gain M scaled by 1.1, on the
# 4 worst (configuration, model-error vertex) cases for each probe gain set (the start, the
# bounds' two corners, the warm start, and 20 random sets in the box: 96 cases, about 11 s),
# and after each solve the search again at its result: up to 3 solves (cutting-plane rounds),
# 120 s of max_wall_time kept for the rounds after the first.
inner_stability: {margin: 0.1, cases: 4, rounds: 3, probes: 20, reserve: 120}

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
# round included (last session's measured run, 762 s in all on one core with 450 s here, stopped
# on it after 10 iterations, not converged).
# Ipopt's own bound_push and mu_init: a start within 1e-6 of a bound (mu_init 1e-4, bound_push
# 1e-6) made its barrier multipliers explode (dual infeasibility 1e3 after 2 iterations).
# acceptable_tol 0.1: the gradient check (report, "Optimiser") measured forward differences off
# by up to 6.5e-2 (alpha1) of the central ones at the result, in Ipopt's scaling (2026-12-17,
# docs/tuning.md): a smaller NLP error is below the gradient's own error.
ipopt: {max_iter: 30, tol: 1e-4, acceptable_tol: 0.1, acceptable_iter: 2, print_level: 5,
        max_wall_time: 420}
# Forward differences: 15 training batches of 32 runs per gradient (central: 29); one thread,
# one core (the 15-min target is on one core while another job runs on the other). check: the
# gradient at the result by forward against central differences in the report (29 more batches).
gradient: {scheme: forward, step: 1e-3, threads: 1, check: true}

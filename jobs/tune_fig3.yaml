# Gain tuning on the paper's Fig. 3 scenario (30% model error, 150 g grasped at t = 9 s): Ipopt
# varies the outer-loop gains and the joint-rate loops' diagonals of K_r and alpha_r, under the
# stability bound (38) with a 10% margin, trained on four model-error seeds and judged on eight
# held-out seeds it never sees, at the scenario's full 50 s. docs/tuning.md explains each key.
#
#   build/bin/ars-tune jobs/tune_fig3.yaml --out results/tune_fig3
name: tune_fig3
description: "Fig. 3 (30% model error, 150 g grasp): outer gains and joint-rate loops tuned under (38)"

scenarios: [../scenarios/fig3_velocity_robust.yaml]

# The seeds draw the model error's signs (sim/model_error.hpp): each is another wrong model.
# Training: two ordinary draws (11, 13) and the two extreme draws for the distal links, where
# the tuning stiffens the loops: 354 (every factor of links 3-5 at +30%: the model's inertia
# there up to 2.2x the truth, the adversarial case for the sampled joint loops) and 281 (every
# factor of links 1-5 at -30%). Training runs stop at 20 s: the grasp at 9 s and 11 s of
# recovery, one full period of the joint-rate references (20 s), 0.8 and 0.5 of the velocity
# ones (25 s, 40 s) (docs/tuning.md, "Training duration"). Held out: eight seeds the tuning
# never sees, at the full 50 s.
training: {seeds: [11, 13, 354, 281], duration: 20}
held_out: {seeds: [101, 102, 103, 104, 105, 106, 107, 108]}
cost: {transient: 2}

# gain: [lower, upper]; the starting point is the scenario's gains (the paper's).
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
# 4 worst (configuration, model-error vertex) cases for each of three probe gain sets.
inner_stability: {margin: 0.1, cases: 4}

# The check after tuning: 100 fresh seeds (never trained on or held out), at the scenario's
# conditions and with a 0.25 kg grasp, a 20% model error, and sensor noise; the start and the
# tuned gains side by side in report.md.
validation:
  seeds: {first: 1000, count: 100}
  conditions:
    - {name: "payload 0.25 kg", payload_mass: 0.25}
    - {name: "20% model error", model_error: 0.2}
    - name: "sensor noise"
      noise: {attitude: 0.005, angular_velocity: 0.01, velocity: 0.01, joint_angle: 0.001,
              joint_rate: 0.01}

# Ends at Ipopt's tolerance, or when 3 iterations in a row change the cost by < 0.1% with the
# scaled NLP error below 1e-2, or when the best cost holding (38) improved by < 0.1% over 4
# iterations (the finite differences' plateau), or at 30 iterations, or between iterations
# after 420 s of wall time.
ipopt: {max_iter: 30, tol: 1e-4, acceptable_tol: 1e-2, acceptable_iter: 3,
        acceptable_obj_change_tol: 1e-3, plateau_iter: 4, plateau_tol: 1e-3, print_level: 5,
        max_wall_time: 420}
# Forward differences: 15 training batches of 4 runs per gradient (central: 29).
gradient: {scheme: forward, step: 1e-3, threads: 2}

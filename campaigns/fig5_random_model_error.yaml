# Fig. 5 as a study: 8 random draws of the model error and of a factor on every noise level,
# each over 5 seeds. A run passes when the RMS 3D error between the part's and the target's
# points over the last 5 s is below 2 cm (the scenario's own tolerance).
name: fig5_random_model_error
scenario: ../scenarios/fig5_visual_servo_robust.yaml
seeds: [1, 2, 3, 4, 5]
sweep:
  mode: random
  draws: 8
  seed: 1
  axes:
    - {key: model_error.fraction, uniform: [0, 0.4]}
    - {key: noise_scale, values: [0.5, 1, 2]}
criterion:
  - {metric: rms3d_final_m, below: 0.02}

# Fig. 3 as a study: the grasped mass and the model error swept as a grid, each point over 10
# seeds (noise and the signs of the model error drawn from each). A run passes when v_z is back
# within 2% of its amplitude within 3 s of the grasp and the worst channel tracks within 5%.
name: fig3_payload_model_error
scenario: ../scenarios/fig3_velocity_robust.yaml
seeds: {first: 1, last: 10}
sweep:
  mode: grid
  axes:
    - {key: "events[0].payload_mass", values: [0.05, 0.15, 0.3]}   # kg
    - {key: model_error.fraction, values: [0, 0.3]}
criterion:
  - {metric: event0_v_z_recovery_s, below: 3}
  - {metric: worst_rms_fraction, below: 0.05}

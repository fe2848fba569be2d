# Why the paper's c = 1 fails from 5 m (docs/visual-servo.md, "Why c = 1 fails here"): Fig. 4
# (ideal) started at several distances along the line from the target to the shipped start
# (-1.0, 0.8, 4.6), with the gyro term of (30) compensated in full (compensation_depth: 0, so
# c = 1) and, for comparison, depth-limited (0.45 m, the shipped c = min(1, 0.45 m / Z)).
# Every other setting is the shipped Fig. 4's. The linearised loop of the compensation has a
# gain of about c Z k1 (k1 + k2) / g, so with c = 1 it predicts a stable loop below a start
# depth of g / (k1 (k1 + k2)) = 0.89 m and an unstable one above. A run passes when the part
# is on the target (RMS 3D error over the last 5 s below 1 mm).
name: fig4_compensation_depth
scenario: ../scenarios/fig4_visual_servo_ideal.yaml
seeds: [4]
sweep:
  mode: grid
  axes:
    - key: initial.position
      values:
        - [-0.15, 0.12, 0.69]
        - [-0.18, 0.144, 0.828]
        - [-0.2, 0.16, 0.92]
        - [-0.22, 0.176, 1.012]
        - [-0.25, 0.2, 1.15]
        - [-0.3, 0.24, 1.38]
        - [-0.4, 0.32, 1.84]
        - [-0.6, 0.48, 2.76]
        - [-1.0, 0.8, 4.6]
    - {key: visual_servo.compensation_depth, values: [0, 0.45]}
criterion:
  - {metric: rms3d_final_m, below: 0.001}

# The reference model (models/reference.yaml) with the singularity-free floating base:
# xi = (x, y, z, qw, qx, qy, qz, q1..q5), nu = (v_W, omega_B, q_dot) (docs/description.md).
name: reference_quat
base: quaternion
extends: reference.yaml

# The Z1 model (models/z1_quad.yaml) with the singularity-free floating base.
name: z1_quad_quat
base: quaternion
extends: z1_quad.yaml

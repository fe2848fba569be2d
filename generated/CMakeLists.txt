# Committed kernels of the built-in reference model (never edited by hand: regenerate with
#   build/bin/ars-gen models/reference.yaml --out generated/reference
# A test fails when this copy is stale).
set(dir "${CMAKE_CURRENT_SOURCE_DIR}/reference")
ars_model_library(reference "${dir}" "${dir}/reference.c" "${dir}/reference.h" "${dir}/reference.hpp")

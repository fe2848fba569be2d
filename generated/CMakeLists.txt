# The kernel table's type, the same for every generated model (ars_kernels.h, emitted from the
# generator's kernel descriptor table; regenerate with build/bin/ars-gen --abi generated/abi).
# Generated models and the runtime both use it.
add_library(ars_kernels_abi INTERFACE)
add_library(ars::kernels_abi ALIAS ars_kernels_abi)
target_include_directories(ars_kernels_abi INTERFACE "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/abi>")

# Committed kernels of the built-in reference model (never edited by hand: regenerate with
#   build/bin/ars-gen models/reference.yaml --out generated/reference
# A test fails when this copy is stale).
set(dir "${CMAKE_CURRENT_SOURCE_DIR}/reference")
ars_model_library(reference "${dir}" "${dir}/reference.c" "${dir}/reference.h" "${dir}/reference.hpp")

# The same model on the quaternion base (models/reference_quat.yaml extends reference.yaml):
#   build/bin/ars-gen models/reference_quat.yaml --out generated/reference_quat
set(dir "${CMAKE_CURRENT_SOURCE_DIR}/reference_quat")
ars_model_library(reference_quat "${dir}" "${dir}/reference_quat.c" "${dir}/reference_quat.h"
                  "${dir}/reference_quat.hpp")

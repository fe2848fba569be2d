# The kernel table's type, the same for every generated model (ars_kernels.h, emitted from the
# generator's kernel descriptor table; regenerate with build/bin/ars-gen --abi generated/abi).
# Generated models and the runtime both use it.
add_library(ars_kernels_abi INTERFACE)
add_library(ars::kernels_abi ALIAS ars_kernels_abi)
target_include_directories(ars_kernels_abi INTERFACE "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/abi>")

# The committed models (generated/models.txt, the one list of them): the library
# ars::model_NAME of generated/NAME/NAME.{c,h,hpp}, never edited by hand (regenerate with
#   build/bin/ars-gen models/NAME.yaml --out generated/NAME
# a test fails when a copy is stale). reference is the paper's model; reference_quat the same
# model on the quaternion base (models/reference_quat.yaml extends reference.yaml).
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/models.txt")
file(STRINGS "${CMAKE_CURRENT_SOURCE_DIR}/models.txt" models REGEX "^[A-Za-z_][A-Za-z0-9_]*$")
foreach(name IN LISTS models)
  set(dir "${CMAKE_CURRENT_SOURCE_DIR}/${name}")
  ars_model_library(${name} "${dir}" "${dir}/${name}.c" "${dir}/${name}.h" "${dir}/${name}.hpp")
endforeach()
set(ARS_COMMITTED_MODELS ${models} PARENT_SCOPE)

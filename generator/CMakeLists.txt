# Stage 1-3 of the pipeline: description -> symbolic model -> emitted kernels.
add_library(ars_generator STATIC
  description/hash.cpp
  description/parameters.cpp
  description/validate.cpp
  description/yaml_loader.cpp
  description/urdf_loader.cpp
  description/mjcf_export.cpp
  symbolic/graph.cpp
  symbolic/derivatives.cpp
  symbolic/lagrangian.cpp
  symbolic/forward_dynamics.cpp
  symbolic/dynamics_derivatives.cpp
  symbolic/base_parameters.cpp
  symbolic/model_checks.cpp
  emit/c_emitter.cpp
  emit/kernels.cpp
  emit/step_kernels.cpp
  emit/manifest.cpp
  emit/generate.cpp
  emit/revision.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/ars_generator_revision.hpp)
add_library(ars::generator ALIAS ars_generator)
target_include_directories(ars_generator PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                           PRIVATE ${CMAKE_CURRENT_BINARY_DIR})

# The generator's revision (emit/revision.cpp): a hash of the sources of ars-gen, recomputed
# whenever one of them changes, named in every generated file's banner and manifest.
set(ars_revision_dirs generator io)
set(ars_revision_sources)
foreach(dir IN LISTS ars_revision_dirs)
  file(GLOB_RECURSE found CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/${dir}/*.cpp"
       "${PROJECT_SOURCE_DIR}/${dir}/*.hpp" "${PROJECT_SOURCE_DIR}/${dir}/*.h"
       "${PROJECT_SOURCE_DIR}/${dir}/CMakeLists.txt")
  list(APPEND ars_revision_sources ${found})
endforeach()
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/ars_generator_revision.hpp
  COMMAND ${CMAKE_COMMAND} -DTOP=${PROJECT_SOURCE_DIR} "-DDIRS=${ars_revision_dirs}"
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/ars_generator_revision.hpp
          -P ${PROJECT_SOURCE_DIR}/cmake/ArsSourceHash.cmake
  DEPENDS ${ars_revision_sources} ${PROJECT_SOURCE_DIR}/cmake/ArsSourceHash.cmake
  COMMENT "Hashing the generator's sources"
  VERBATIM)
target_compile_features(ars_generator PUBLIC cxx_std_20)
target_compile_definitions(ars_generator PUBLIC ARS_VERSION="${PROJECT_VERSION}")
target_link_libraries(ars_generator PUBLIC ars::io Eigen3::Eigen fmt::fmt PRIVATE tinyxml2::tinyxml2 nlohmann_json::nlohmann_json ars::warnings)

add_executable(ars-gen main.cpp)
target_link_libraries(ars-gen PRIVATE ars::generator ars::io ars::warnings)

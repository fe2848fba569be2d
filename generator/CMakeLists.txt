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
  emit/c_emitter.cpp
  emit/kernels.cpp
  emit/step_kernels.cpp
  emit/manifest.cpp
  emit/generate.cpp)
add_library(ars::generator ALIAS ars_generator)
target_include_directories(ars_generator PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_features(ars_generator PUBLIC cxx_std_20)
target_compile_definitions(ars_generator PUBLIC ARS_VERSION="${PROJECT_VERSION}")
target_link_libraries(ars_generator PUBLIC ars::io Eigen3::Eigen fmt::fmt PRIVATE tinyxml2::tinyxml2 nlohmann_json::nlohmann_json ars::warnings)

add_executable(ars-gen main.cpp)
target_link_libraries(ars-gen PRIVATE ars::generator ars::io ars::warnings)

# Speed, always side by side in one run: the generated kernels against MuJoCo 2.2.2 on the
# same model (the MuJoCo model comes from the tests' oracle), and the generator's scaling.
find_package(benchmark REQUIRED)

if(ARS_BUILD_TESTS AND ARS_WITH_MUJOCO)
  add_executable(ars-bench-kernels kernels_bench.cpp)
  target_link_libraries(ars-bench-kernels PRIVATE ars::model_reference ars::model_reference_quat ars_test_support
                        benchmark::benchmark ars::warnings)
  target_compile_definitions(ars-bench-kernels PRIVATE ARS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

add_executable(ars-bench-scaling scaling_bench.cpp)
target_link_libraries(ars-bench-scaling PRIVATE ars::generator ars::warnings ${CMAKE_DL_LIBS})
target_compile_definitions(ars-bench-scaling PRIVATE ARS_C_COMPILER="${CMAKE_C_COMPILER}")

# The paper's 50 s closed loop against real time (target >= 1000x), with its parts as baselines.
add_executable(ars-bench-closed-loop closed_loop_bench.cpp)
target_link_libraries(ars-bench-closed-loop PRIVATE ars::sim benchmark::benchmark ars::warnings)
target_compile_definitions(ars-bench-closed-loop PRIVATE ARS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

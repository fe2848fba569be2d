# The closed-loop simulator (plant, sensors, schedule, scenarios, outputs) and the `ars`
# command line. sim uses runtime, never the reverse.
add_library(ars_sim STATIC plant.cpp sensors.cpp camera.cpp model_error.cpp scenario.cpp simulation.cpp experiments.cpp
            metrics.cpp output.cpp flip.cpp)
add_library(ars::sim ALIAS ars_sim)
target_include_directories(ars_sim PUBLIC ${PROJECT_SOURCE_DIR})
find_package(Threads REQUIRED)  # the campaign's parallel runs
target_link_libraries(ars_sim PUBLIC ars::runtime ars::model_reference ars::model_reference_quat Eigen3::Eigen fmt::fmt
                      PRIVATE yaml-cpp Threads::Threads ${CMAKE_DL_LIBS} ars::warnings)  # dl: model_library
target_compile_features(ars_sim PUBLIC cxx_std_20)

add_executable(ars main.cpp)
target_compile_definitions(ars PRIVATE ARS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")  # ars reproduce's scenarios
target_link_libraries(ars PRIVATE ars::sim ars::tune fmt::fmt ars::warnings)  # ars tune: sim/tune

# ars-flip --out DIR: the flip on the quaternion base (sim/flip.hpp), logged and plotted.
add_executable(ars-flip flip_main.cpp)
target_link_libraries(ars-flip PRIVATE ars::sim fmt::fmt ars::warnings)

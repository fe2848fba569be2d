# The closed-loop simulator (plant, sensors, schedule, scenarios, outputs) and the `ars`
# command line. sim uses runtime, never the reverse.
add_library(ars_sim STATIC plant.cpp sensors.cpp camera.cpp model_error.cpp scenario.cpp log_schema.cpp
            log_file.cpp simulation.cpp metrics.cpp output.cpp criteria.cpp deviations.cpp data_dir.cpp
            physical_limits.cpp cli_options.cpp)
add_library(ars::sim ALIAS ars_sim)
target_include_directories(ars_sim PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
find_package(Threads REQUIRED)  # the campaign's parallel runs
target_link_libraries(ars_sim PUBLIC ars::io ars::runtime ars::model_reference ars::model_reference_quat Eigen3::Eigen
                      fmt::fmt PRIVATE Threads::Threads ${CMAKE_DL_LIBS} ars::warnings)  # dl: model_library
target_compile_features(ars_sim PUBLIC cxx_std_20)

add_subdirectory(campaign)
add_subdirectory(identify)

add_executable(ars main.cpp)
target_link_libraries(ars PRIVATE ars::sim ars::campaign ars::tune ars::identify ars::io fmt::fmt ars::warnings)  # ars tune: sim/tune

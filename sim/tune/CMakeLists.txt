# The gain tuning: Ipopt tunes the controller's gains on simulated runs under the
# paper's stability bound (38). Library ars::tune and the `ars-tune` command.
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(Threads REQUIRED)

add_library(ars_tune STATIC gain_set.cpp visual_cost.cpp visual_report.cpp stability_bound.cpp inner_stability.cpp validation.cpp job.cpp specs.cpp objective.cpp tnlp.cpp tuner.cpp report.cpp cli.cpp)
add_library(ars::tune ALIAS ars_tune)
target_include_directories(ars_tune PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(ars_tune PUBLIC ars::sim ars::campaign ars::runtime ars::io Eigen3::Eigen Threads::Threads
                      PRIVATE PkgConfig::IPOPT yaml-cpp fmt::fmt ars::warnings)
target_compile_features(ars_tune PUBLIC cxx_std_20)

add_executable(ars-tune main.cpp)
target_link_libraries(ars-tune PRIVATE ars::tune fmt::fmt ars::warnings)

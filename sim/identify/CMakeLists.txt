# Identification from logged runs: the base parameters by weighted least squares (`ars identify`).
add_library(ars_identify STATIC identify.cpp cli.cpp)
add_library(ars::identify ALIAS ars_identify)
target_include_directories(ars_identify PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(ars_identify PUBLIC ars::sim ars::io Eigen3::Eigen PRIVATE fmt::fmt ars::warnings)
target_compile_features(ars_identify PUBLIC cxx_std_20)

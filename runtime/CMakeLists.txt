# The paper's controllers (section III), written against the model-agnostic kernel table
# (ars_kernels in generated/abi/ars_kernels.h): any generated model works.
add_library(ars_runtime STATIC model.cpp gains.cpp backstepping.cpp visual_servo.cpp payload_estimator.cpp)
add_library(ars::runtime ALIAS ars_runtime)
target_include_directories(ars_runtime PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(ars_runtime PUBLIC Eigen3::Eigen ars::kernels_abi PRIVATE fmt::fmt ars::warnings)
target_compile_features(ars_runtime PUBLIC cxx_std_20)

# A project outside ars, built against an installed ars (tests/consumer/run.cmake does it on
# every test run): it generates the model of its own arm from a URDF and flies it with the
# paper's controller.
#   cmake -S tests/consumer -B build-consumer -DCMAKE_PREFIX_PATH=PREFIX && cmake --build build-consumer
cmake_minimum_required(VERSION 3.25)
project(ars_consumer LANGUAGES C CXX)

# The README's "Use it from your project" example (run.cmake checks that it is this text):
find_package(ars 0.2 CONFIG REQUIRED)
ars_add_model(my_arm DESCRIPTION my_arm.yaml)   # runs ars-gen; target ars::model_my_arm
add_executable(my_controller my_controller.cpp)
target_link_libraries(my_controller PRIVATE ars::model_my_arm ars::runtime)

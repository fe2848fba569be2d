cmake_minimum_required(VERSION 3.25)
project(ars VERSION 0.2.0 DESCRIPTION "Aerial robotic manipulators: generated dynamics, control, simulation"
        LANGUAGES C CXX)

option(ARS_BUILD_TESTS "Build the Catch2 test suites" ON)
option(ARS_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(ARS_WERROR "Treat compiler warnings as errors (CI)" OFF)
option(ARS_BUILD_PYTHON "Build the Python module ars (pybind11)" ON)
option(ARS_WITH_MUJOCO "Use MuJoCo as an oracle in tests and a peer in benchmarks" ON)
set(ARS_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH
    "The shared/ folder beside the checkout (real robot descriptions used by the tests)")

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/lib")
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/lib")
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(tinyxml2 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# Warnings for every target of the project (not for generated code's users).
add_library(ars_warnings INTERFACE)
target_compile_options(ars_warnings INTERFACE
  $<$<COMPILE_LANG_AND_ID:CXX,GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor>
  $<$<COMPILE_LANG_AND_ID:C,GNU,Clang>:-Wall -Wextra -Wpedantic>
  $<$<BOOL:${ARS_WERROR}>:-Werror>
  # GCC 12's -Wrestrict misfires inside libstdc++'s std::string concatenation at -O3 (GCC
  # bug 105329): reported, never fatal.
  $<$<AND:$<BOOL:${ARS_WERROR}>,$<CXX_COMPILER_ID:GNU>>:-Wno-error=restrict>)
add_library(ars::warnings ALIAS ars_warnings)

add_subdirectory(io)
add_subdirectory(generator)
include(cmake/ArsModel.cmake)
add_subdirectory(generated)
add_subdirectory(runtime)
add_subdirectory(sim)
add_subdirectory(sim/tune)
if(ARS_BUILD_PYTHON)
  add_subdirectory(python)
endif()
include(cmake/ArsInstall.cmake)  # install, export (find_package(ars)), cpack

if(ARS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  include(cmake/ArsPackageTests.cmake)  # install, move, build tests/consumer against it
endif()
if(ARS_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

find_package(Catch2 2.13 REQUIRED)
include(Catch)

# ars_add_test_suite(<target> <folder> LIBS ...): one Catch2 executable from every
# <folder>/*_test.cpp, each test case registered with CTest.
function(ars_add_test_suite target folder)
  cmake_parse_arguments(PARSE_ARGV 2 ARG "" "" "LIBS")
  file(GLOB sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*_test.cpp")
  add_executable(${target} ${CMAKE_CURRENT_SOURCE_DIR}/support/catch_main.cpp ${sources})
  target_link_libraries(${target} PRIVATE ars_test_support ${ARG_LIBS} Catch2::Catch2 ars::warnings)
  target_compile_definitions(${target} PRIVATE
    ARS_SOURCE_DIR="${PROJECT_SOURCE_DIR}" ARS_BINARY_DIR="${PROJECT_BINARY_DIR}"
    ARS_SHARED_DIR="${ARS_SHARED_DIR}" ARS_GEN_EXE="$<TARGET_FILE:ars-gen>")
  # --warn NoTests: a CTest entry whose filter matches no test case fails instead of passing
  # silently (catch_discover_tests cuts a test name at a ';', so such names ran nothing).
  catch_discover_tests(${target} TEST_PREFIX "${folder}/" EXTRA_ARGS --warn NoTests)
endfunction()

# Independent oracles (numeric forward kinematics, MuJoCo) and reusable matchers.
file(GLOB support_sources CONFIGURE_DEPENDS support/*.cpp)
list(FILTER support_sources EXCLUDE REGEX "catch_main\\.cpp$")
add_library(ars_test_support STATIC ${support_sources})
target_include_directories(ars_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ars_test_support PUBLIC ars::generator Eigen3::Eigen Catch2::Catch2 PRIVATE ars::warnings)
if(ARS_WITH_MUJOCO)
  find_package(mujoco REQUIRED)
  target_link_libraries(ars_test_support PUBLIC mujoco::mujoco)
  target_compile_definitions(ars_test_support PUBLIC ARS_WITH_MUJOCO=1)
endif()

# A model generated at build time from a real URDF, through the same CMake function a user
# calls for a new arm, with its single-precision kernels too.
ars_add_model(z1_quad DESCRIPTION ${PROJECT_SOURCE_DIR}/models/z1_quad.yaml FLOAT MODULE
              DEPENDS ${ARS_SHARED_DIR}/models/unitree_z1.urdf)

# The 7-joint arm of one whole-system URDF, for the derivative and regressor kernels' tests;
# its split forward-dynamics derivatives' parts in two more translation units (the tests hold
# them to numeric derivatives).
ars_add_model(seven_joint_arm DESCRIPTION ${CMAKE_CURRENT_SOURCE_DIR}/generator/data/seven_joint_arm.yaml
              TRANSLATION_UNITS 3 DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/generator/data/seven_joint_arm.urdf)
# The Z1 model on the quaternion base (models/z1_quad_quat.yaml extends z1_quad.yaml).
ars_add_model(z1_quad_quat DESCRIPTION ${PROJECT_SOURCE_DIR}/models/z1_quad_quat.yaml
              DEPENDS ${PROJECT_SOURCE_DIR}/models/z1_quad.yaml ${ARS_SHARED_DIR}/models/unitree_z1.urdf)

ars_add_test_suite(ars_generator_tests generator LIBS ars::generator)
# The hardening tests compile what ars-gen wrote with this build's compilers.
get_target_property(ars_eigen_include Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
list(GET ars_eigen_include 0 ars_eigen_include)
target_compile_definitions(ars_generator_tests PRIVATE ARS_CC="${CMAKE_C_COMPILER}"
  ARS_CXX="${CMAKE_CXX_COMPILER}" ARS_EIGEN_INCLUDE="${ars_eigen_include}")
add_dependencies(ars_generator_tests ars-gen)  # the CLI tests run build/bin/ars-gen
ars_add_test_suite(ars_generated_tests generated LIBS ars::model_reference ars::model_z1_quad
                   ars::model_seven_joint_arm
                   ars::model_reference_quat ars::model_z1_quad_quat
                   nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
# The ABI test finds each kernel's symbol by name (dlsym) to check the table against it.
set_target_properties(ars_generated_tests PROPERTIES ENABLE_EXPORTS ON)
ars_add_test_suite(ars_runtime_tests runtime LIBS ars::runtime ars::model_reference)
ars_add_test_suite(ars_sim_tests sim LIBS ars::sim ars::campaign ars::model_reference ars::model_reference_quat)
ars_add_test_suite(ars_identify_tests identify LIBS ars::identify ars::sim ars::model_reference)
ars_add_test_suite(ars_tune_tests tune LIBS ars::tune ars::campaign ars::model_reference)
# The one reader and every format through it: description, scenario, gains file, job.
ars_add_test_suite(ars_io_tests io LIBS ars::io ars::generator ars::tune ars::model_reference)
# A plant with 2% longer links than the reference (the link-length model error): derived from
# models/reference.yaml here, so that the two cannot drift apart; the upper arm (q3's origin
# 0.15 -> 0.153 m) and the forearm (q4's origin 0.13 -> 0.1326 m), on the quaternion base.
set(ref_yaml ${PROJECT_SOURCE_DIR}/models/reference.yaml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${ref_yaml})
file(READ ${ref_yaml} long_yaml)
foreach(edit "name: reference\n|name: reference_long_quat\nbase: quaternion\n"
             "origin: {xyz: [0, 0, 0.15]}|origin: {xyz: [0, 0, 0.153]}"
             "origin: {xyz: [0, 0, 0.13]}|origin: {xyz: [0, 0, 0.1326]}")
  string(REPLACE "|" ";" edit "${edit}")
  list(GET edit 0 from)
  list(GET edit 1 to)
  string(FIND "${long_yaml}" "${from}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "tests/CMakeLists.txt: ${ref_yaml} no longer has '${from}', which the "
                        "link-length plant reference_long_quat changes")
  endif()
  string(REPLACE "${from}" "${to}" long_yaml "${long_yaml}")
endforeach()
set(long_yaml_file ${CMAKE_CURRENT_BINARY_DIR}/reference_long_quat.yaml)
file(CONFIGURE OUTPUT ${long_yaml_file} @ONLY CONTENT
  "# Written by tests/CMakeLists.txt from models/reference.yaml (links 2% longer); do not edit.\n${long_yaml}")
ars_add_model(reference_long_quat DESCRIPTION ${long_yaml_file} MODULE)
set_target_properties(ars_model_reference_long_quat PROPERTIES EXCLUDE_FROM_ALL ON)  # module only
add_dependencies(ars_sim_tests ars ars-tune ars_model_z1_quad_module ars_model_reference_long_quat_module)  # the CLI tests run build/bin/ars
target_compile_definitions(ars_sim_tests PRIVATE  # a user's model, loaded by a scenario
  ARS_Z1_QUAD_MODULE="$<TARGET_FILE:ars_model_z1_quad_module>" ARS_CC="${CMAKE_C_COMPILER}"
  ARS_REFERENCE_LONG_QUAT_MODULE="$<TARGET_FILE:ars_model_reference_long_quat_module>"
  ARS_REFERENCE_LONG_QUAT_YAML="${long_yaml_file}")
ars_add_test_suite(ars_campaign_tests campaign LIBS ars::campaign ars::model_reference)
add_dependencies(ars_campaign_tests ars)  # the command-line tests run build/bin/ars
target_compile_definitions(ars_campaign_tests PRIVATE ARS_MPIEXEC="${ARS_MPIEXEC}")

# The package's tests (CTest): install the build tree into a prefix and move it
# (package/install), then build and run tests/consumer against the moved prefix
# (package/consumer). Both are tests/consumer/run.cmake.
set(ARS_TEST_PREFIX_WORK "${PROJECT_BINARY_DIR}/test-package")
set(args -DBUILD=${PROJECT_BINARY_DIR} -DSOURCE=${PROJECT_SOURCE_DIR} -DWORK=${ARS_TEST_PREFIX_WORK}
         -DGENERATOR=${CMAKE_GENERATOR} -DC_LAUNCHER=${CMAKE_C_COMPILER_LAUNCHER}
         -DCXX_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER})
add_test(NAME package/install COMMAND ${CMAKE_COMMAND} ${args} -DSTEP=install
         -P ${PROJECT_SOURCE_DIR}/tests/consumer/run.cmake)
set_tests_properties(package/install PROPERTIES FIXTURES_SETUP ars_prefix)
add_test(NAME package/consumer COMMAND ${CMAKE_COMMAND} ${args} -DSTEP=consumer
         -P ${PROJECT_SOURCE_DIR}/tests/consumer/run.cmake)
set_tests_properties(package/consumer PROPERTIES FIXTURES_REQUIRED ars_prefix)

# The Python module's tests (pytest), one CTest test per file, against the moved prefix.
if(TARGET ars_python)
  file(GLOB python_tests CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/python/tests/test_*.py")
  foreach(file IN LISTS python_tests)
    get_filename_component(stem "${file}" NAME_WE)
    add_test(NAME python/${stem}
             COMMAND ${ARS_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider "${file}"
             WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}/python/tests")
    set_tests_properties(python/${stem} PROPERTIES FIXTURES_REQUIRED ars_prefix ENVIRONMENT
      "PYTHONDONTWRITEBYTECODE=1;PYTHONPATH=${ARS_TEST_PREFIX_WORK}/prefix/${ARS_PYTHON_INSTALL_DIR};ARS_TEST_PREFIX=${ARS_TEST_PREFIX_WORK}/prefix;ARS_SOURCE_DIR=${PROJECT_SOURCE_DIR};ARS_KERNEL_RESULTS=$<TARGET_FILE:ars-python-kernel-results>")
  endforeach()
endif()

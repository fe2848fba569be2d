# The Python module `ars` (pybind11): python/ars/ (the Python layer, stubs) around ars._ars
# (src/module.cpp). In the build tree it is laid out as installed, build/lib/python3/dist-packages/ars,
# so that both find the data in share/ars above them (sim/data_dir.hpp).
set(ARS_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING
    "Where the module ars is installed, relative to the prefix (Debian's python3 path)")
# Debian's python3 (its python3-numpy, python3-pytest) before any other on the PATH.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python 3 COMPONENTS Interpreter Development.Module NumPy REQUIRED)
find_package(pybind11 2.10 CONFIG REQUIRED)

set(dir "${PROJECT_BINARY_DIR}/${ARS_PYTHON_INSTALL_DIR}/ars")
pybind11_add_module(ars_python MODULE src/module.cpp)
target_link_libraries(ars_python PRIVATE ars::generator ars::sim ars::campaign Python::NumPy fmt::fmt ${CMAKE_DL_LIBS}
                      ars::warnings)
set_target_properties(ars_python PROPERTIES OUTPUT_NAME _ars LIBRARY_OUTPUT_DIRECTORY "${dir}")
# The libraries linked into the module.
set_target_properties(ars_generator ars_runtime ars_sim ars_campaign ars_io PROPERTIES POSITION_INDEPENDENT_CODE ON)

file(GLOB sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/ars/*")
file(MAKE_DIRECTORY "${dir}")
foreach(source IN LISTS sources)
  get_filename_component(file "${source}" NAME)
  file(CREATE_LINK "${source}" "${dir}/${file}" SYMBOLIC)
endforeach()

install(TARGETS ars_python LIBRARY DESTINATION "${ARS_PYTHON_INSTALL_DIR}/ars" COMPONENT python)
install(FILES ${sources} DESTINATION "${ARS_PYTHON_INSTALL_DIR}/ars" COMPONENT python)
# For the Debian package's dependencies and the tests (cmake/ArsInstall.cmake, ArsPackageTests.cmake).
set(ARS_PYTHON_EXECUTABLE "${Python_EXECUTABLE}" PARENT_SCOPE)
set(ARS_PYTHON_VERSION_MAJOR "${Python_VERSION_MAJOR}" PARENT_SCOPE)
set(ARS_PYTHON_VERSION_MINOR "${Python_VERSION_MINOR}" PARENT_SCOPE)

if(ARS_BUILD_TESTS)
  # The C++ side of tests/test_kernels.py.
  add_executable(ars-python-kernel-results tests/kernel_results.cpp)
  target_link_libraries(ars-python-kernel-results PRIVATE ars::model_reference ars::warnings)
endif()

# Install, export and package rules. `cmake --install build --prefix P` lays out
#
#   P/bin/ars-gen, P/bin/ars                         (components generator, sim)
#   P/include/ars/{runtime,sim,io}/*.hpp, NAME.h(pp) (component dev, with the static libraries,
#   P/lib/libars_*.a, P/lib/cmake/ars/               the CMake package and ArsModel.cmake)
#   P/share/ars/{scenarios,jobs,models,generated/abi,generated/NAME}   (component sim: the data)
#   P/share/doc/ars/                                 (component doc: README.md, docs/)
#   P/lib/python3/dist-packages/ars/                 (component python, python/CMakeLists.txt)
#
# for every committed model NAME of generated/models.txt (ARS_COMMITTED_MODELS).
#
# and `cpack -G DEB` (in build/) makes one Debian package per component. The installed binaries
# find their data relative to their own location (sim/data_dir.hpp), so P can be moved. The
# build tree mirrors the layout: build/bin next to build/share/ars, whose entries link to the
# source tree.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# Not configurable: sim/data_dir.cpp looks for share/ars above the binary.
set(ARS_INSTALL_DATADIR share/ars)
set(ARS_INSTALL_INCLUDEDIR "${CMAKE_INSTALL_INCLUDEDIR}/ars")
set(ARS_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/ars")

# The build tree's share/ars: links to the source tree's data (each generated/NAME is a real
# folder: the model's shared library is built into it).
set(data_links scenarios jobs models generated/abi)
foreach(name IN LISTS ARS_COMMITTED_MODELS)
  file(MAKE_DIRECTORY "${PROJECT_BINARY_DIR}/${ARS_INSTALL_DATADIR}/generated/${name}")
  file(GLOB files RELATIVE "${PROJECT_SOURCE_DIR}" "${PROJECT_SOURCE_DIR}/generated/${name}/*")
  list(APPEND data_links ${files})
endforeach()
foreach(entry IN LISTS data_links)
  file(CREATE_LINK "${PROJECT_SOURCE_DIR}/${entry}" "${PROJECT_BINARY_DIR}/${ARS_INSTALL_DATADIR}/${entry}"
       SYMBOLIC)
endforeach()

# Each committed model's kernels as a shared library beside its manifest, for the Python module
# (ars.reference(), ars.load of the folder) and a scenario's model_library.
foreach(name IN LISTS ARS_COMMITTED_MODELS)
  add_library(ars_model_${name}_module MODULE "${PROJECT_SOURCE_DIR}/generated/${name}/${name}.c")
  target_link_libraries(ars_model_${name}_module PRIVATE ars::kernels_abi m)
  set_target_properties(ars_model_${name}_module PROPERTIES C_STANDARD 99 OUTPUT_NAME ars_model_${name}
                        LIBRARY_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/${ARS_INSTALL_DATADIR}/generated/${name}")
endforeach()

# In ars's own build, ars_add_model runs the generator through the same name as after
# find_package(ars).
add_executable(ars::ars-gen ALIAS ars-gen)

# Exported names: ars::runtime, ars::sim, ars::model_NAME, ars::ars-gen; ars::io (the
# input/output layer) because ars::sim links it publicly: the simulator's errors are
# io::InputErrors and its static library needs ars_io's at link time.
set_target_properties(ars_runtime PROPERTIES EXPORT_NAME runtime)
set_target_properties(ars_sim PROPERTIES EXPORT_NAME sim)
set(model_targets)
foreach(name IN LISTS ARS_COMMITTED_MODELS)
  set_target_properties(ars_model_${name} PROPERTIES EXPORT_NAME model_${name})
  list(APPEND model_targets ars_model_${name})
endforeach()
set_target_properties(ars_warnings PROPERTIES EXPORT_NAME warnings)
set_target_properties(ars_kernels_abi PROPERTIES EXPORT_NAME kernels_abi)
set_target_properties(ars_io PROPERTIES EXPORT_NAME io)
foreach(target ars_runtime ars_sim ${model_targets} ars_kernels_abi ars_io)
  target_include_directories(${target} INTERFACE "$<INSTALL_INTERFACE:${ARS_INSTALL_INCLUDEDIR}>")
endforeach()

install(TARGETS ars-gen EXPORT ars-generator RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        COMPONENT generator)
install(TARGETS ars RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT sim)
install(TARGETS ars_runtime ars_sim ${model_targets} ars_warnings ars_kernels_abi ars_io EXPORT ars-dev
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev)

# Headers: the runtime's, the simulator's and the io layer's public headers, each committed
# model's C and Eigen headers.
foreach(folder runtime sim io)
  install(DIRECTORY "${PROJECT_SOURCE_DIR}/${folder}/" DESTINATION "${ARS_INSTALL_INCLUDEDIR}/${folder}"
          COMPONENT dev FILES_MATCHING PATTERN "*.hpp" PATTERN "tune" EXCLUDE)
endforeach()
install(FILES "${PROJECT_SOURCE_DIR}/generated/abi/ars_kernels.h" DESTINATION "${ARS_INSTALL_INCLUDEDIR}"
        COMPONENT dev)
foreach(name IN LISTS ARS_COMMITTED_MODELS)
  install(FILES "${PROJECT_SOURCE_DIR}/generated/${name}/${name}.h" "${PROJECT_SOURCE_DIR}/generated/${name}/${name}.hpp"
          DESTINATION "${ARS_INSTALL_INCLUDEDIR}" COMPONENT dev)
endforeach()

# The CMake package: find_package(ars 0.2 CONFIG REQUIRED).
install(EXPORT ars-generator NAMESPACE ars:: FILE arsGenerator.cmake
        DESTINATION "${ARS_INSTALL_CMAKEDIR}" COMPONENT dev)
install(EXPORT ars-dev NAMESPACE ars:: FILE arsTargets.cmake DESTINATION "${ARS_INSTALL_CMAKEDIR}"
        COMPONENT dev)
configure_package_config_file("${PROJECT_SOURCE_DIR}/cmake/arsConfig.cmake.in"
                              "${PROJECT_BINARY_DIR}/cmake/arsConfig.cmake"
                              INSTALL_DESTINATION "${ARS_INSTALL_CMAKEDIR}"
                              PATH_VARS ARS_INSTALL_DATADIR)
write_basic_package_version_file("${PROJECT_BINARY_DIR}/cmake/arsConfigVersion.cmake"
                                 COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/cmake/arsConfig.cmake"
              "${PROJECT_BINARY_DIR}/cmake/arsConfigVersion.cmake"
              "${PROJECT_SOURCE_DIR}/cmake/ArsModel.cmake"
        DESTINATION "${ARS_INSTALL_CMAKEDIR}" COMPONENT dev)

# Data, read by the binaries through sim/data_dir.hpp.
install(DIRECTORY "${PROJECT_SOURCE_DIR}/scenarios" "${PROJECT_SOURCE_DIR}/jobs"
                  "${PROJECT_SOURCE_DIR}/models"
        DESTINATION "${ARS_INSTALL_DATADIR}" COMPONENT sim)
install(DIRECTORY "${PROJECT_SOURCE_DIR}/generated/abi" DESTINATION "${ARS_INSTALL_DATADIR}/generated" COMPONENT sim)
foreach(name IN LISTS ARS_COMMITTED_MODELS)
  install(DIRECTORY "${PROJECT_SOURCE_DIR}/generated/${name}" DESTINATION "${ARS_INSTALL_DATADIR}/generated"
          COMPONENT sim)
  install(TARGETS ars_model_${name}_module LIBRARY DESTINATION "${ARS_INSTALL_DATADIR}/generated/${name}"
          COMPONENT sim)
endforeach()
install(FILES "${PROJECT_SOURCE_DIR}/README.md" DESTINATION "${CMAKE_INSTALL_DOCDIR}" COMPONENT doc)
install(DIRECTORY "${PROJECT_SOURCE_DIR}/docs/" DESTINATION "${CMAKE_INSTALL_DOCDIR}" COMPONENT doc)

# Debian packages, one per component: `cd build && cpack -G DEB`.
set(CPACK_PACKAGE_NAME ars)
set(CPACK_PACKAGE_VENDOR "ars")
set(CPACK_PACKAGE_CONTACT "ars developers <ars@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_COMPONENTS_ALL generator sim dev doc)
if(TARGET ars_python)
  list(APPEND CPACK_COMPONENTS_ALL python)
  set(CPACK_DEBIAN_PYTHON_PACKAGE_NAME python3-ars)
  set(CPACK_COMPONENT_PYTHON_DESCRIPTION
      "ars for Python: generated models on numpy arrays, the generator, the simulator")
  set(CPACK_COMPONENT_PYTHON_DEPENDS sim generator)  # ars.simulate's data, ars.generate's ars-gen
  math(EXPR next_minor "${ARS_PYTHON_VERSION_MINOR} + 1")  # the module is built for one Python ABI
  set(CPACK_DEBIAN_PYTHON_PACKAGE_DEPENDS "python3 (>= ${ARS_PYTHON_VERSION_MAJOR}.${ARS_PYTHON_VERSION_MINOR}), \
python3 (<< ${ARS_PYTHON_VERSION_MAJOR}.${next_minor}), python3-numpy")
endif()
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_DEBIAN_ENABLE_COMPONENT_DEPENDS ON)  # a component's DEPENDS become the package's Depends
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)  # the shared libraries' packages, from dpkg-shlibdeps
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_GENERATOR_PACKAGE_NAME ars-generator)
set(CPACK_COMPONENT_GENERATOR_DESCRIPTION
    "ars-gen: generates the dynamic model of an aerial manipulator as flat C kernels")
set(CPACK_DEBIAN_SIM_PACKAGE_NAME ars)
set(CPACK_COMPONENT_SIM_DESCRIPTION
    "ars: closed-loop simulation, campaigns, the paper's experiments and gain tuning")
# The plots are drawn by gnuplot (without it the logs and summaries are still written, and each
# command says the plots were skipped); mpirun runs campaigns and tuning over MPI ranks.
set(CPACK_DEBIAN_SIM_PACKAGE_RECOMMENDS "gnuplot-nox | gnuplot")
set(CPACK_DEBIAN_SIM_PACKAGE_SUGGESTS "openmpi-bin")
set(CPACK_DEBIAN_DEV_PACKAGE_NAME ars-dev)
set(CPACK_COMPONENT_DEV_DESCRIPTION
    "ars: the controller and simulator libraries, headers, CMake package (ars_add_model)")
set(CPACK_COMPONENT_DEV_DEPENDS generator sim)  # ars_add_model runs ars-gen; the reference model
# ars_add_model builds the generated C kernels with the user's CMake and C compiler.
set(CPACK_DEBIAN_DEV_PACKAGE_DEPENDS
    "libeigen3-dev (>= 3.4), libfmt-dev, libyaml-cpp-dev, nlohmann-json3-dev, libcli11-dev, \
cmake (>= 3.25), gcc | c-compiler, g++ | c++-compiler")
set(CPACK_DEBIAN_DOC_PACKAGE_NAME ars-doc)
set(CPACK_DEBIAN_DOC_PACKAGE_ARCHITECTURE all)
set(CPACK_COMPONENT_DOC_DESCRIPTION "ars: README and design documents")
include(CPack)

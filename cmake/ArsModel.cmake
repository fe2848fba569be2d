# ars_add_model(<name> DESCRIPTION <file.yaml> [OUTPUT_DIR <dir>] [FLOAT] [MODULE]
#               [TRANSLATION_UNITS <n> [PARTS_COMPILE_OPTIONS <option>...]])
#
# Generates the kernels of an aerial manipulator from its description at build time with
# ars-gen and builds them as the library target ars_model_<name> (alias ars::model_<name>).
# FLOAT adds the single-precision kernels (<name>_float.h, entry points with the suffix _f)
# to the same library. MODULE also builds the kernels (with FLOAT the float ones too) as a
# shared library for `ars sim` and Python's ars.load
# (target ars_model_<name>_module, file libars_model_<name>.so; a scenario names it with
# `model: <name>` and `model_library: PATH`).
# <name> must match the description's `name:`. The generated sources are in OUTPUT_DIR
# (default: ${CMAKE_CURRENT_BINARY_DIR}/models/<name>) and are regenerated whenever the
# description or the generator changes. TRANSLATION_UNITS n (large arms) emits the split
# kernels' parts into <name>_parts1.c ... <name>_parts<n-1>.c beside <name>.c (ars-gen
# --translation-units), which the build compiles in parallel, each compiler process with a share
# of the code. The parts are compiled with PARTS_COMPILE_OPTIONS, after the build's own flags
# (default -O1: at n = 30 joints it takes the compile from 164 to 93 s of CPU, for split kernels
# 0-30% slower; benchmarks/RESULTS.md, "Large arms"); PARTS_COMPILE_OPTIONS -O2 keeps the
# build's optimisation at the compile's cost. The generator is the target ars::ars-gen: ars's own
# in its build tree, the installed executable after find_package(ars) (cmake/arsConfig.cmake).
function(ars_add_model name)
  cmake_parse_arguments(PARSE_ARGV 1 ARG "FLOAT;MODULE" "DESCRIPTION;OUTPUT_DIR;TRANSLATION_UNITS"
                        "DEPENDS;PARTS_COMPILE_OPTIONS")
  if(NOT ARG_DESCRIPTION)
    message(FATAL_ERROR "ars_add_model(${name}): DESCRIPTION <file.yaml> is required")
  endif()
  get_filename_component(description "${ARG_DESCRIPTION}" ABSOLUTE)
  if(NOT ARG_OUTPUT_DIR)
    set(ARG_OUTPUT_DIR "${CMAKE_CURRENT_BINARY_DIR}/models/${name}")
  endif()
  set(outputs "${ARG_OUTPUT_DIR}/${name}.c" "${ARG_OUTPUT_DIR}/${name}.h"
              "${ARG_OUTPUT_DIR}/${name}.hpp" "${ARG_OUTPUT_DIR}/${name}.json")
  set(flags)
  set(parts)
  if(ARG_TRANSLATION_UNITS)
    if(NOT ARG_TRANSLATION_UNITS MATCHES "^[0-9]+$" OR ARG_TRANSLATION_UNITS LESS 1
       OR ARG_TRANSLATION_UNITS GREATER 64)
      message(FATAL_ERROR "ars_add_model(${name}): TRANSLATION_UNITS expects 1..64, found "
                          "'${ARG_TRANSLATION_UNITS}'")
    endif()
    foreach(k RANGE 1 ${ARG_TRANSLATION_UNITS})
      if(k LESS ARG_TRANSLATION_UNITS)
        list(APPEND parts "${ARG_OUTPUT_DIR}/${name}_parts${k}.c")
      endif()
    endforeach()
    list(APPEND outputs ${parts})
    list(APPEND flags --translation-units ${ARG_TRANSLATION_UNITS})
    if(NOT DEFINED ARG_PARTS_COMPILE_OPTIONS)
      set(ARG_PARTS_COMPILE_OPTIONS -O1)
    endif()
    if(parts)
      set_source_files_properties(${parts} PROPERTIES COMPILE_OPTIONS "${ARG_PARTS_COMPILE_OPTIONS}")
    endif()
  elseif(DEFINED ARG_PARTS_COMPILE_OPTIONS)
    message(FATAL_ERROR "ars_add_model(${name}): PARTS_COMPILE_OPTIONS applies to the parts of "
                        "TRANSLATION_UNITS n > 1, found no TRANSLATION_UNITS")
  endif()
  if(ARG_FLOAT)
    list(APPEND outputs "${ARG_OUTPUT_DIR}/${name}_float.c" "${ARG_OUTPUT_DIR}/${name}_float.h")
    list(APPEND flags --float)
  endif()
  add_custom_command(
    OUTPUT ${outputs}
    COMMAND ars::ars-gen "${description}" --out "${ARG_OUTPUT_DIR}" ${flags} --quiet
    DEPENDS $<TARGET_FILE:ars::ars-gen> "${description}" ${ARG_DEPENDS}
    COMMENT "ars-gen: generating the kernels of model '${name}'"
    VERBATIM)
  ars_model_library(${name} "${ARG_OUTPUT_DIR}" ${outputs})
  if(ARG_MODULE)
    set(module_sources "${ARG_OUTPUT_DIR}/${name}.c" ${parts})
    if(ARG_FLOAT)
      list(APPEND module_sources "${ARG_OUTPUT_DIR}/${name}_float.c")
    endif()
    add_library(ars_model_${name}_module MODULE ${module_sources})
    target_include_directories(ars_model_${name}_module PRIVATE "${ARG_OUTPUT_DIR}")
    target_link_libraries(ars_model_${name}_module PRIVATE ars::kernels_abi m)
    set_target_properties(ars_model_${name}_module PROPERTIES C_STANDARD 99
                          OUTPUT_NAME ars_model_${name} LIBRARY_OUTPUT_DIRECTORY "${ARG_OUTPUT_DIR}")
  endif()
endfunction()

# The library target around one model's generated sources (used for committed and for
# build-time generated models alike). Its table conforms to ars_kernels.h (ars::kernels_abi).
function(ars_model_library name dir)
  add_library(ars_model_${name} STATIC ${ARGN})
  add_library(ars::model_${name} ALIAS ars_model_${name})
  target_include_directories(ars_model_${name} PUBLIC "$<BUILD_INTERFACE:${dir}>")
  target_link_libraries(ars_model_${name} PUBLIC ars::kernels_abi Eigen3::Eigen)
  target_compile_features(ars_model_${name} PUBLIC cxx_std_20)
  set_target_properties(ars_model_${name} PROPERTIES C_STANDARD 99 POSITION_INDEPENDENT_CODE ON)
endfunction()

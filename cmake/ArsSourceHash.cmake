# The generator's revision: a SHA-256 over the sources that make ars-gen (their paths relative to
# the top of the tree, and their contents), so that a generated file's banner names the generator
# that wrote it. Content, not a commit: the same sources give the same revision in any clone or
# tarball, and a change to the generator (and only that) makes every committed model stale.
#
#   cmake -DTOP=<source dir> -DDIRS="generator;io" -DOUT=<header> -P ArsSourceHash.cmake
#
# The header is rewritten only when the revision changes, so an unchanged tree rebuilds nothing.
set(files)
foreach(dir IN LISTS DIRS)
  file(GLOB_RECURSE found RELATIVE "${TOP}" "${TOP}/${dir}/*.cpp" "${TOP}/${dir}/*.hpp"
       "${TOP}/${dir}/*.h" "${TOP}/${dir}/CMakeLists.txt")
  list(APPEND files ${found})
endforeach()
list(SORT files)
set(digest "")
foreach(f IN LISTS files)
  file(SHA256 "${TOP}/${f}" h)
  string(APPEND digest "${f} ${h}\n")
endforeach()
string(SHA256 revision "${digest}")
string(SUBSTRING "${revision}" 0 12 revision)
set(text "// Written by cmake/ArsSourceHash.cmake at build time. DO NOT EDIT.\n#pragma once\n#define ARS_GENERATOR_REVISION \"${revision}\"\n")
if(EXISTS "${OUT}")
  file(READ "${OUT}" old)
  if(old STREQUAL text)
    return()
  endif()
endif()
file(WRITE "${OUT}" "${text}")

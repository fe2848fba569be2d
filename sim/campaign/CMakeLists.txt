# The campaign layer: campaign files and sweeps, runs over threads and MPI ranks, the resumable
# journal and the outputs; used by `ars campaign`, `ars reproduce` and the tuner. MPI is
# optional: without it (CMake's FindMPI finds none) campaigns use the threads of one process.
find_package(MPI COMPONENTS C QUIET)
option(ARS_WITH_MPI "Spread campaigns over MPI ranks (needs an MPI, e.g. libopenmpi-dev)" ${MPI_C_FOUND})

add_library(ars_campaign STATIC engine.cpp spec.cpp run.cpp campaign.cpp cli.cpp ../experiments.cpp ../reproduce.cpp)
add_library(ars::campaign ALIAS ars_campaign)
target_include_directories(ars_campaign PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(ars_campaign PUBLIC ars::sim ars::io PRIVATE yaml-cpp fmt::fmt Threads::Threads ars::warnings)
target_compile_features(ars_campaign PUBLIC cxx_std_20)
if(ARS_WITH_MPI)
  if(NOT MPI_C_FOUND)
    message(FATAL_ERROR "ARS_WITH_MPI is on but CMake's FindMPI found no MPI (install libopenmpi-dev)")
  endif()
  target_link_libraries(ars_campaign PRIVATE MPI::MPI_C)
  target_compile_definitions(ars_campaign PRIVATE ARS_WITH_MPI=1)
  # The MPI launcher the tests use (tests/campaign).
  set(ARS_MPIEXEC "${MPIEXEC_EXECUTABLE}" CACHE INTERNAL "")
  message(STATUS "ars: campaigns over MPI (${MPI_C_LIBRARIES})")
else()
  set(ARS_MPIEXEC "" CACHE INTERNAL "")
  message(STATUS "ars: campaigns without MPI (threads only)")
endif()

#include "emit/generate.hpp"

#include "ars_generator_revision.hpp"  // written at build time by cmake/ArsSourceHash.cmake

namespace ars::gen {

const char* generator_revision() { return ARS_GENERATOR_REVISION; }

std::string generator_version() {
  return std::string(ARS_VERSION) + " (generator " + ARS_GENERATOR_REVISION + ")";
}

}  // namespace ars::gen

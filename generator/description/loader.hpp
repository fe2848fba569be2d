// Loading a description file into a validated Model.
#pragma once

#include "description/model.hpp"

#include <string>

namespace ars::gen {

// Reads a YAML description (docs/description.md documents every key). The arm comes inline,
// from a URDF chain, or the whole aerial manipulator from one URDF. Returns a Model that has
// passed validate(). Throws DescriptionError (one line: file, line or key, expected, found).
Model load_description(const std::string& path);

}  // namespace ars::gen

// NAME.json, the machine-readable manifest of a generated model: sizes, coordinates, the
// parameter layout and defaults, and every entry point with each argument's name, direction
// and shape (in terms of the sizes and resolved), complete enough to call it (e.g. by ctypes).
#pragma once

#include "description/model.hpp"
#include "emit/generate.hpp"
#include "emit/kernels.hpp"

#include <string>
#include <vector>

namespace ars::gen::emit {

// One emitted entry point: a kernel of the descriptor table in one precision.
struct EntryPoint {
  const KernelDescriptor* kernel;
  std::string symbol;
  Precision precision = Precision::kDouble;  // of every array argument
};

// `base`: the base parameters the derivation found (named as combinations of theta's names);
// `sources`: the C files to compile (NAME.c, the NAME_partsK.c, NAME_float.c).
std::string manifest_json(const Model& model, const ModelSizes& sizes,
                          const sym::BaseParameters& base, const std::vector<EntryPoint>& entries,
                          const std::vector<KernelReport>& kernels,
                          const std::vector<std::string>& sources);

}  // namespace ars::gen::emit

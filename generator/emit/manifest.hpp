// NAME.json, the machine-readable manifest of a generated model.
#pragma once

#include "description/model.hpp"
#include "emit/generate.hpp"

#include <string>
#include <vector>

namespace ars::gen::emit {

struct EntryPoint {
  std::string symbol;
  std::string doc;
  std::vector<std::string> inputs;                              // "theta", "xi", "xi_dot", "u_bar"
  std::vector<std::pair<std::string, std::pair<int, int>>> outputs;  // name, (rows, cols)
  std::string returns = "void";
  Precision precision = Precision::kDouble;  // of every array argument
};

std::string manifest_json(const Model& model, const std::vector<EntryPoint>& entries,
                          const std::vector<KernelReport>& kernels);

}  // namespace ars::gen::emit

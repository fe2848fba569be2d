// Command-line options that several of the simulator's commands (ars sim, reproduce, campaign,
// tune) share, defined once so that their names and help texts cannot drift apart.
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace ars::sim {

/// --library-dir DIR (repeatable): the folders a scenario's model_library may name
/// (restrict_model_libraries in sim/scenario.hpp).
CLI::Option* add_library_dir_option(CLI::App& app, std::vector<std::string>& dirs);

}  // namespace ars::sim

#include "sim/cli_options.hpp"

namespace ars::sim {

CLI::Option* add_library_dir_option(CLI::App& app, std::vector<std::string>& dirs) {
  return app
      .add_option("--library-dir", dirs,
                  "refuse a scenario's model_library outside DIR (repeatable): a library's code "
                  "runs when it is loaded")
      ->type_name("DIR");
}

}  // namespace ars::sim

#include "sim/identify/cli.hpp"

#include "sim/data_dir.hpp"
#include "sim/identify/identify.hpp"
#include "sim/scenario.hpp"

#include <fmt/format.h>

#include <filesystem>

namespace ars::identify {

CLI::App* add_identify(CLI::App& app, IdentifyArgs& a) {
  CLI::App* c = app.add_subcommand(
      "identify",
      "Estimates the model's base parameters theta_b by weighted least squares from a log.csv\n"
      "of ars sim (the sensors' states and the applied u_bar), with their standard deviations;\n"
      "writes DIR/identification.json, DIR/parameters.csv and DIR/identify.png.");
  c->add_option("LOG", a.log_path, "the log.csv of a run")->required()->type_name("FILE");
  c->add_option("--out", a.out_dir, "the output folder")->required()->type_name("DIR");
  c->add_option("--model", a.model, "the model whose base regressor is used")
      ->type_name("NAME")
      ->capture_default_str();
  c->add_option("--model-library", a.model_library,
                "load the model from this shared library (its manifest NAME.json beside it)")
      ->type_name("FILE");
  c->add_option("--states", a.states,
                "measured: the sensors' noisy columns; true: the plant's (a diagnosis)")
      ->check(CLI::IsMember({"measured", "true"}))
      ->type_name("WHICH")
      ->capture_default_str();
  c->add_option("--cutoff", a.cutoff, "the zero-phase low-pass filter's cut-off, Hz")
      ->check(CLI::PositiveNumber)
      ->type_name("HZ")
      ->capture_default_str();
  c->add_option("--from", a.from, "the window's start, s")->type_name("T");
  c->add_option("--to", a.to, "the window's end, s")->type_name("T");
  c->add_option("--edge", a.edge, "seconds dropped at both ends of the window after filtering")
      ->check(CLI::NonNegativeNumber)
      ->type_name("S")
      ->capture_default_str();
  c->add_option("--decimate", a.decimate, "keep every N-th sample (0: rate / cutoff)")
      ->check(CLI::NonNegativeNumber)
      ->type_name("N")
      ->capture_default_str();
  c->add_flag("--no-plots", a.no_plots, "write no plot");
  c->add_flag("--quiet", a.quiet, "print nothing but errors and warnings");
  return c;
}

int identify_command(const IdentifyArgs& a) {
  try {
    std::string manifest;
    if (!a.model_library.empty()) {
      if (std::string why = sim::load_model_library(a.model_library, a.model); !why.empty())
        throw IdentifyError(fmt::format("--model-library: {}: {}", a.model_library, why));
      manifest =
          (std::filesystem::path(a.model_library).parent_path() / (a.model + ".json")).string();
    } else {
      manifest = (sim::data_dir() / "generated" / a.model / (a.model + ".json")).string();
    }
    const ars_kernels* k = sim::find_model(a.model);
    if (!k)
      throw IdentifyError(
          fmt::format("--model: expected one of {} (or --model-library), found '{}'",
                      sim::known_models(), a.model));
    Options o;
    o.measured = a.states == "measured";
    o.cutoff = a.cutoff;
    o.from = a.from;
    o.to = a.to;
    o.edge = a.edge;
    o.decimate = a.decimate;
    o.names = base_parameter_names(manifest, k->num_base_params);
    std::vector<std::string> cols = needed_columns(k->num_joints, o.measured);
    cols.push_back("payload_true");
    LogTable log;
    try {
      log = read_log_csv(a.log_path, cols);
    } catch (const IdentifyError& e) {
      // payload_true is optional (the truth); retry without it.
      cols.pop_back();
      log = read_log_csv(a.log_path, cols);
    }
    const Estimate e = identify(log, k, o);
    const std::string warning = write_outputs(e, a.out_dir, a.log_path, a.model, o, !a.no_plots);
    if (!a.quiet) {
      fmt::print(
          "ars identify {}: {} base parameters of '{}' from {} samples ({} equations) in [{:.3f}, "
          "{:.3f}] s, {} states, cut-off {} Hz; condition {:.3g}\n",
          a.log_path, e.theta_b.size(), a.model, e.samples, e.equations, e.t_first, e.t_last,
          a.states, a.cutoff,
          e.singular_values(0) / e.singular_values(e.singular_values.size() - 1));
      if (e.has_truth)
        fmt::print(
            "  against the plant's values (payload {} kg): {} of {} outside 3 sigma, chi2 {:.1f} "
            "for {} degrees of freedom\n",
            e.payload, e.outside_3sigma(e.truth), e.theta_b.size(), e.chi2(e.truth),
            e.theta_b.size());
      fmt::print("  outputs in {}\n", a.out_dir);
    }
    if (!warning.empty() && warning.rfind("plot skipped", 0) != 0) {
      fmt::print(stderr, "ars identify: warning: {}\n", warning);
      return 6;
    }
    return 0;
  } catch (const std::exception& e) {
    fmt::print(stderr, "ars identify: {}\n", e.what());
    return 2;
  }
}

}  // namespace ars::identify

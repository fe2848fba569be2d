// The `ars` command line: closed-loop runs of scenario files, and gain-tuning jobs.
//
//   ars sim SCENARIO --out DIR [--gains FILE] [--no-integral] [--no-plots] [--quiet]
//   ars tune JOB.yaml --out DIR [--quiet]          (sim/tune/cli.hpp)
//
// Writes DIR/log.csv, DIR/summary.json and DIR/*.png. Exit status: 0 when the run completed,
// 3 when it diverged (its log up to that point is still written), 2 for bad usage or input
// (one line on stderr).
#include "sim/metrics.hpp"
#include "sim/output.hpp"
#include "sim/scenario.hpp"
#include "sim/simulation.hpp"
#include "sim/tune/cli.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <unistd.h>

namespace {

constexpr const char* kUsage =
    "usage: ars sim SCENARIO --out DIR [--gains FILE] [--no-integral] [--no-plots] [--quiet]\n"
    "  runs the closed loop of a scenario file (scenarios/*.yaml) and writes DIR/log.csv,\n"
    "  DIR/summary.json and PNG plots; --gains replaces the scenario's gains with a gains file\n"
    "  (e.g. the gains.yaml of ars tune); --no-integral zeroes alpha1, alpha2 and alpha_r.\n"
    "usage: ars tune JOB.yaml --out DIR [--quiet]\n"
    "  tunes the gains with Ipopt under the stability bound (38) (jobs/*.yaml).\n";

int sim_command(int argc, char** argv) {
  std::string scenario_path, out_dir, gains_path;
  bool integral = true, plots = true, quiet = false;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc) out_dir = argv[++i];
    else if (a == "--gains" && i + 1 < argc) gains_path = argv[++i];
    else if (a == "--no-integral") integral = false;
    else if (a == "--no-plots") plots = false;
    else if (a == "--quiet") quiet = true;
    else if (!a.empty() && a[0] != '-' && scenario_path.empty()) scenario_path = a;
    else {
      fmt::print(stderr, "ars sim: expected a scenario file and --out DIR, found '{}'\n{}", a, kUsage);
      return 2;
    }
  }
  if (scenario_path.empty() || out_dir.empty()) {
    fmt::print(stderr, "ars sim: expected a scenario file and --out DIR\n{}", kUsage);
    return 2;
  }
  try {
    ars::sim::Scenario scenario = ars::sim::load_scenario(scenario_path);
    if (!gains_path.empty()) {
      scenario.gains = ars::sim::load_gains(gains_path);
      scenario.gains_preset = gains_path;
      const ars_kernels* k = ars::sim::find_model(scenario.model);
      if (std::string msg = scenario.gains.check(k ? k->num_joints : 0); k && !msg.empty())
        throw ars::sim::ScenarioError(fmt::format("{}: {}", gains_path, msg));
    }
    scenario.integral = scenario.integral && integral;
    std::filesystem::create_directories(out_dir);
    ars::sim::Simulation sim(scenario);

    const bool tty = isatty(fileno(stderr));
    auto progress = [&](double t, double duration) {
      if (quiet) return;
      fmt::print(stderr, "{}ars sim {}: t = {:5.1f} / {:.1f} s ({:3.0f}%){}", tty ? "\r" : "",
                 scenario.name, t, duration, 100 * t / duration, tty ? "" : "\n");
    };
    const auto start = std::chrono::steady_clock::now();
    const ars::sim::Outcome outcome = sim.run(progress);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!quiet && tty) fmt::print(stderr, "\n");

    const ars::sim::Summary summary = ars::sim::compute_summary(sim);
    ars::sim::write_file_atomically(out_dir + "/log.csv", ars::sim::csv_text(sim));
    ars::sim::write_file_atomically(out_dir + "/summary.json",
                                    ars::sim::summary_json(sim, summary, wall));
    std::string plot_message = "plots skipped (--no-plots)";
    if (plots) plot_message = ars::sim::write_plots(sim, out_dir).message;

    fmt::print("ars sim {}: {:.1f} s simulated in {:.2f} s wall ({:.0f}x real time){}\n",
               scenario.name, outcome.end_time, wall, outcome.end_time / wall,
               scenario.integral ? "" : ", integral terms off");
    fmt::print("  RMS tracking error after {} s (fraction of the reference amplitude):\n",
               scenario.metrics.transient);
    for (const auto& c : summary.channels)
      fmt::print("    {:8s} rms {:.3e} {:6s} amplitude {:.3g}  ({:.2f}%)\n", c.name, c.rms, c.unit,
                 c.amplitude, 100 * c.rms_fraction);
    for (const auto& e : summary.events) {
      fmt::print("  payload {} kg at {} s: thrust {:.3f} N -> {:.3f} N (delta {:.3f} N, m g = "
                 "{:.3f} N)\n",
                 e.mass, e.time, e.thrust_before, e.thrust_after, e.thrust_delta, e.expected_delta);
      for (const auto& c : e.channels)
        fmt::print("    {:8s} worst {:+.3e} at {:.3f} s, back within {:.0f}% after {:.3f} s{}, "
                   "mean error after {:+.3e}\n",
                   c.name, c.worst, c.worst_time, 100 * scenario.metrics.tolerance, c.recovery_time,
                   c.recovered ? "" : " (NOT recovered)", c.mean_after);
    }
    fmt::print("  {}\n  outputs in {}\n", plot_message, out_dir);
    if (outcome.diverged) {
      fmt::print(stderr, "ars sim: {}: {}\n", scenario_path, outcome.message);
      return 3;
    }
    return 0;
  } catch (const std::exception& e) {
    fmt::print(stderr, "ars sim: {}\n", e.what());
    return 2;
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 2 && std::string(argv[1]) == "sim") return sim_command(argc, argv);
  if (argc >= 2 && std::string(argv[1]) == "tune") return ars::tune::tune_command(argc - 1, argv + 1);
  fmt::print(stderr, "{}", kUsage);
  return 2;
}

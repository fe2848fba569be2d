// The `ars` command line: closed-loop runs of scenario files, and gain-tuning jobs.
//
// clang-format off
//   ars sim SCENARIO --out DIR [--gains FILE] [--no-integral] [--limits] [--plant-base B]
//                              [--no-plots] [--quiet]
//   ars identify LOG.csv --out DIR [--model NAME]                      (sim/identify/cli.hpp)
//   ars campaign CAMPAIGN.yaml --out DIR [--jobs J] [--resume] [--quiet] (sim/campaign/cli.hpp)
//   ars campaign SCENARIO --seeds N --out DIR [--jobs J] [--resume] [--quiet]
//   ars reproduce --out DIR [--seeds N] [--plant-base B] [--quiet]
//   ars tune JOB.yaml --out DIR [--quiet]                                  (sim/tune/cli.hpp)
//   ars [COMMAND] --help                                   (usage on stdout, exit 0)
// clang-format on
//
// sim writes DIR/log.csv, DIR/summary.json and DIR/*.png; campaign runs a campaign file or a
// scenario over seeds 1..N and writes DIR/summary.json, runs.csv, journal.tsv, plots; reproduce
// runs the paper's four experiments (scenarios/fig2..fig5) and the Fig. 5 campaign into DIR
// and writes DIR/REPORT.md. Exit status: 0 when the runs completed, 3 when a run diverged
// (its log up to that point is still written), 4 when the log could not be written (a full
// disk: the run stops at once, DIR/log.csv.partial holds its rows so far), 6 when a plot could
// not be written (a warning on stderr names it; the log and summary are written), 128 + the
// signal when SIGINT or SIGTERM stopped the run (log and summary written up to there), 2 for bad
// usage or input (one line on stderr, io/cli.hpp). --quiet prints nothing but errors and warnings,
// in every command.
#include "io/cli.hpp"
#include "sim/campaign/cli.hpp"
#include "sim/campaign/engine.hpp"
#include "sim/cli_options.hpp"
#include "sim/data_dir.hpp"
#include "sim/experiments.hpp"
#include "sim/identify/cli.hpp"
#include "sim/metrics.hpp"
#include "sim/output.hpp"
#include "sim/reproduce.hpp"
#include "sim/scenario.hpp"
#include "sim/simulation.hpp"
#include "sim/tune/cli.hpp"

#include <fmt/format.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>
#include <unistd.h>

namespace {

// The signal that asked the run to stop (SIGINT, SIGTERM), or 0.
volatile std::sig_atomic_t g_stop = 0;
void request_stop(int signo) { g_stop = signo; }

void print_run(const ars::sim::RunResult& run) {
  fmt::print("ars sim {}: {:.1f} s simulated in {:.2f} s wall ({:.0f}x real time){}\n",
             run.scenario.name, run.outcome.end_time, run.wall_seconds,
             run.outcome.end_time / run.wall_seconds,
             run.scenario.integral ? "" : ", integral terms off");
  if (!run.summary.visual_servo)
    fmt::print("  RMS tracking error after {} s (fraction of the reference amplitude):\n",
               run.scenario.metrics.transient);
  for (const auto& c :
       run.summary.visual_servo ? decltype(run.summary.channels){} : run.summary.channels)
    fmt::print("    {:8s} rms {:.3e} {:6s} amplitude {:.3g}  ({:.2f}%)\n", c.name, c.rms, c.unit,
               c.amplitude, 100 * c.rms_fraction);
  for (const auto& e : run.summary.events) {
    fmt::print(
        "  payload {} kg at {} s: thrust {:.3f} N -> {:.3f} N (delta {:.3f} N, m g = "
        "{:.3f} N)\n",
        e.mass, e.time, e.thrust_before, e.thrust_after, e.thrust_delta, e.expected_delta);
    for (const auto& c : e.channels)
      fmt::print(
          "    {:8s} worst {:+.3e} at {:.3f} s, back within {:.0f}% after {:.3f} s{}, "
          "mean error after {:+.3e}\n",
          c.name, c.worst, c.worst_time, 100 * run.scenario.metrics.tolerance, c.recovery_time,
          c.recovered ? "" : " (NOT recovered)", c.mean_after);
  }
  if (run.summary.visual_servo) {
    const auto& v = *run.summary.visual_servo;
    fmt::print(
        "  visual servo from {:.2f} m (starting at t = {} s): |e| {:.3g} -> {:.3g}, 3D error "
        "{:.3g} m -> {:.3g} m\n",
        v.initial_distance, v.servo_start, v.error_norm_start, v.error_norm_end, v.error3d_start,
        v.error3d_end);
    fmt::print("    below {} m after {:.2f} s; RMS 3D error over the last {} s {:.3g} m: {}\n",
               v.tolerance, v.time_to_tolerance, v.final_window, v.rms3d_final,
               v.reached ? "reached" : "NOT reached");
    fmt::print(
        "    W: UAV {:.3f} -> {:.3f}, arm {:.3f} -> {:.3f}; thrust [{:.2f}, {:.2f}] N; max "
        "tilt {:.2f} deg; joints within limits: {}\n",
        v.uav_weight_start, v.uav_weight_end, v.arm_weight_start, v.arm_weight_end, v.thrust_min,
        v.thrust_max, v.max_tilt_deg, v.joints_within_limits ? "yes" : "NO");
    fmt::print(
        "    total variation: thrust {:.3g} N/s, torques {:.3g} N m/s, v* {:.3g} m/s^2; "
        "frames with lost points {} of {}\n",
        v.thrust_variation, v.torque_variation, v.reference_variation, v.frames_with_lost_points,
        v.frames);
  }
  fmt::print("  {}\n  outputs in {}\n", run.plot_message, run.dir);
}

// --plant-base: euler_zyx (the model itself) or quaternion (its quaternion twin, sim/plant.hpp).
void add_plant_base(CLI::App* app, std::string& base) {
  app->add_option("--plant-base", base,
                  "integrate the plant on this base instead of the scenario's: euler_zyx or "
                  "quaternion (the model's quaternion twin; no singularity)")
      ->check(CLI::IsMember({"euler_zyx", "quaternion"}))
      ->type_name("BASE");
}

struct SimArgs {
  std::string scenario_path, out_dir, gains_path, plant_base;
  bool no_integral = false, no_plots = false, quiet = false, limits = false;
  std::vector<std::string> library_dirs;
};

CLI::App* add_sim(CLI::App& app, SimArgs& a) {
  CLI::App* sim = app.add_subcommand(
      "sim",
      "Runs the closed loop of a scenario file (scenarios/*.yaml) and writes DIR/log.csv,\n"
      "DIR/summary.json and PNG plots. Exit status 3: the run diverged (its log is kept); 4: the\n"
      "log could not be written (full disk); 6: a plot could not be written (named on stderr).");
  sim->add_option("SCENARIO", a.scenario_path, "the scenario file")->required()->type_name("FILE");
  sim->add_option("--out", a.out_dir, "the output folder")->required()->type_name("DIR");
  sim->add_option("--gains", a.gains_path,
                  "replace the scenario's gains with a gains file (e.g. ars tune's gains.yaml)")
      ->type_name("FILE");
  sim->add_flag("--no-integral", a.no_integral, "zero alpha1, alpha2 and alpha_r");
  sim->add_flag("--limits", a.limits,
                "apply the physical limits (physical_limits.enforce: joint stops, effort and "
                "velocity limits, rotor saturation)");
  add_plant_base(sim, a.plant_base);
  sim->add_flag("--no-plots", a.no_plots, "write no PNG plots");
  sim->add_flag("--quiet", a.quiet, "print nothing but errors and warnings");
  ars::sim::add_library_dir_option(*sim, a.library_dirs);
  return sim;
}

int sim_command(const SimArgs& args) {
  const std::string &scenario_path = args.scenario_path, &out_dir = args.out_dir,
                    &gains_path = args.gains_path;
  const bool integral = !args.no_integral, plots = !args.no_plots, quiet = args.quiet;
  try {
    if (!args.library_dirs.empty()) ars::sim::restrict_model_libraries(args.library_dirs);
    ars::sim::Scenario scenario = ars::sim::load_scenario(scenario_path);
    if (!gains_path.empty()) {
      scenario.gains = ars::sim::load_gains(gains_path);
      scenario.gains_preset = gains_path;
      const ars_kernels* k = ars::sim::find_model(scenario.model);
      if (std::string msg = scenario.gains.check(k ? k->num_joints : 0); k && !msg.empty())
        throw ars::sim::ScenarioError(fmt::format("{}: {}", gains_path, msg));
    }
    scenario.integral = scenario.integral && integral;
    if (args.limits) {
      scenario.physical.enforce = true;
      if (std::string m = scenario.check(static_cast<int>(scenario.q0.size())); !m.empty())
        throw ars::sim::ScenarioError(fmt::format("--limits: {}", m));
    }
    if (!args.plant_base.empty()) {
      scenario.plant_base = args.plant_base;
      scenario.plant_model.clear();
      if (std::string m = scenario.check(static_cast<int>(scenario.q0.size())); !m.empty())
        throw ars::sim::ScenarioError(fmt::format("--plant-base: {}", m));
    }
    const bool tty = isatty(fileno(stderr));
    auto progress = [&](double t, double duration) {
      if (quiet) return;
      fmt::print(stderr, "{}ars sim {}: t = {:5.1f} / {:.1f} s ({:3.0f}%){}", tty ? "\r" : "",
                 scenario.name, t, duration, 100 * t / duration, tty ? "" : "\n");
    };
    // SIGINT or SIGTERM: the run stops at the next step and writes what it has.
    struct sigaction action {};
    action.sa_handler = request_stop;
    sigemptyset(&action.sa_mask);
    ::sigaction(SIGINT, &action, nullptr);
    ::sigaction(SIGTERM, &action, nullptr);
    // Beyond a file-size limit a write fails (EFBIG, said as a full disk is) instead of the
    // default SIGXFSZ ending the process.
    std::signal(SIGXFSZ, SIG_IGN);
    const ars::sim::RunResult run =
        ars::sim::run_and_write(scenario, out_dir, plots, progress, &g_stop);
    if (!quiet && tty) fmt::print(stderr, "\n");
    if (!quiet) print_run(run);
    if (run.outcome.diverged) {
      fmt::print(stderr, "ars sim: {}: {}\n", scenario_path, run.outcome.message);
      return 3;
    }
    if (run.outcome.interrupted) {
      fmt::print(stderr, "ars sim: {}: {}; the log up to there is in {}\n", scenario_path,
                 run.outcome.message, out_dir);
      return 128 + static_cast<int>(g_stop);
    }
    if (!run.plots_failed.empty()) {
      fmt::print(stderr, "ars sim: warning: {}\n", run.plot_message);
      return 6;
    }
    return 0;
  } catch (const ars::sim::LogWriteError& e) {
    fmt::print(stderr, "ars sim: {}\n", e.what());
    return 4;
  } catch (const std::exception& e) {
    fmt::print(stderr, "ars sim: {}\n", e.what());
    return 2;
  }
}

void print_campaign(const ars::campaign::Result& c, const std::string& dir) {
  fmt::print(
      "ars campaign {}: {} of {} seeds pass ({:.0f}%), {} threads, {:.1f} s wall; outputs "
      "in {}\n",
      c.name, c.passed, c.runs.size(), 100 * c.share, c.threads, c.wall_seconds, dir);
}

struct ReproduceArgs {
  std::string out_dir, plant_base;
  int seeds = 20;
  bool quiet = false;
};

CLI::App* add_reproduce(CLI::App& app, ReproduceArgs& a) {
  CLI::App* reproduce = app.add_subcommand(
      "reproduce",
      "Runs the paper's four experiments (Figs. 2-5), the Fig. 5 campaign, the same without the\n"
      "joint position anchor and its diagnosis (scenarios/fig5_stiff_joints.yaml), and writes\n"
      "DIR/REPORT.md.");
  reproduce->add_option("--out", a.out_dir, "the output folder")->required()->type_name("DIR");
  reproduce->add_option("--seeds", a.seeds, "the campaigns' seeds 1..N")
      ->check(ars::io::positive_integer())
      ->type_name("N")
      ->capture_default_str();
  add_plant_base(reproduce, a.plant_base);
  reproduce->add_flag("--quiet", a.quiet, "print nothing but errors and warnings");
  return reproduce;
}

int reproduce_command(const ReproduceArgs& args) {
  const std::string& out_dir = args.out_dir;
  const int seeds = args.seeds;
  const bool quiet = args.quiet;
  try {
    // The experiments of sim/reproduce.cpp, in order; REPORT.md from their results.
    const auto& list = ars::sim::experiments();
    std::vector<ars::sim::ExperimentResult> results;
    bool diverged = false, plots_failed = false;
    for (size_t k = 0; k < list.size(); ++k) {
      const ars::sim::Experiment& e = list[k];
      auto run_progress = [&](double t, double duration) {
        if (!quiet && (t == duration || static_cast<long>(1000 * t) % 10000 == 0))
          fmt::print(stderr, "ars reproduce [{}/{}] {}: t = {:.0f} / {:.0f} s\n", k + 1,
                     list.size(), e.name, t, duration);
      };
      auto campaign_progress = [&](int done, int total) {
        if (!quiet)
          fmt::print(stderr, "ars reproduce [{}/{}] {}: {} / {} runs done\n", k + 1, list.size(),
                     e.name, done, total);
      };
      results.push_back(ars::sim::run_experiment(e, out_dir, seeds, run_progress, campaign_progress,
                                                 args.plant_base));
      if (results.back().run && !quiet) print_run(*results.back().run);
      if (results.back().run && !results.back().run->plots_failed.empty()) {
        fmt::print(stderr, "ars reproduce: warning: {}: {}\n", e.name,
                   results.back().run->plot_message);
        plots_failed = true;
      }
      if (results.back().campaign && !quiet)
        print_campaign(*results.back().campaign, out_dir + "/" + e.name);
      // Exit 3 when a run of the project's set-up diverged; the rows that restate another
      // experiment under the paper's law as written (criteria_of) may diverge, and the report
      // says so.
      diverged = diverged || (results.back().diverged() && !e.criteria_of);
    }
    ars::sim::write_file_atomically(out_dir + "/REPORT.md", ars::sim::report_markdown(results));
    if (!quiet) fmt::print("ars reproduce: the report is {}/REPORT.md\n", out_dir);
    return diverged ? 3 : plots_failed ? 6 : 0;
  } catch (const std::exception& e) {
    fmt::print(stderr, "ars reproduce: {}\n", e.what());
    return 2;
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app(
      "Closed-loop runs of scenario files, campaigns over seeds, the paper's experiments "
      "and gain tuning.",
      "ars");
  app.require_subcommand(1);
  SimArgs sim_args;
  ars::campaign::CampaignArgs campaign_args;
  ReproduceArgs reproduce_args;
  ars::tune::TuneArgs tune_args;
  ars::identify::IdentifyArgs identify_args;
  const CLI::App* sim = add_sim(app, sim_args);
  const CLI::App* campaign = ars::campaign::add_campaign(app, campaign_args);
  const CLI::App* reproduce = add_reproduce(app, reproduce_args);
  const CLI::App* tune = ars::tune::add_tune(app, tune_args);
  const CLI::App* identify = ars::identify::add_identify(app, identify_args);
  if (const int status = ars::io::parse(app, argc, argv); status >= 0) return status;
  if (*sim) return sim_command(sim_args);
  if (*identify) return ars::identify::identify_command(identify_args);
  // Under mpirun or srun every rank runs the campaign or the tuning job (sim/campaign/engine.hpp).
  if (const std::string problem = ars::campaign::launch_problem(); !problem.empty()) {
    fmt::print(stderr, "ars: {}\n", problem);
    return 2;
  }
  const ars::campaign::MpiSession mpi(argc, argv);
  if (*campaign) return ars::campaign::campaign_command(campaign_args);
  if (*reproduce) return reproduce_command(reproduce_args);
  if (*tune) return ars::tune::tune_command(tune_args);
  return 2;
}

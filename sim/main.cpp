// The `ars` command line: closed-loop runs of scenario files, and gain-tuning jobs.
//
//   ars sim SCENARIO --out DIR [--gains FILE] [--no-integral] [--no-plots] [--quiet]
//   ars campaign SCENARIO --seeds N --out DIR [--jobs J] [--quiet]
//   ars reproduce --out DIR [--seeds N] [--quiet]
//   ars tune JOB.yaml --out DIR [--quiet]          (sim/tune/cli.hpp)
//
// sim writes DIR/log.csv, DIR/summary.json and DIR/*.png; campaign runs a visual-servo scenario
// over seeds 1..N in parallel and writes DIR/summary.json, runs.csv, campaign.png; reproduce
// runs the paper's four experiments (scenarios/fig2..fig5) and the Fig. 5 campaign into DIR
// and writes DIR/REPORT.md. Exit status: 0 when the runs completed, 3 when a run diverged
// (its log up to that point is still written), 2 for bad usage or input (one line on stderr).
#include "sim/data_dir.hpp"
#include "sim/experiments.hpp"
#include "sim/metrics.hpp"
#include "sim/output.hpp"
#include "sim/scenario.hpp"
#include "sim/simulation.hpp"
#include "sim/tune/cli.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cstdlib>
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
    "usage: ars campaign SCENARIO --seeds N --out DIR [--jobs J] [--quiet]\n"
    "  runs a visual-servo scenario for seeds 1..N in parallel (J threads, default one per core)\n"
    "  and reports the share of runs that reach the target.\n"
    "usage: ars reproduce --out DIR [--seeds N] [--quiet]\n"
    "  runs the paper's four experiments (Figs. 2-5), the Fig. 5 campaign (N seeds, default 20),\n"
    "  the same without the joint position anchor, and the diagnosis of that\n"
    "  (scenarios/fig5_stiff_joints.yaml), and writes DIR/REPORT.md.\n"
    "usage: ars tune JOB.yaml --out DIR [--quiet]\n"
    "  tunes the gains with Ipopt under the stability bound (38) (jobs/*.yaml).\n";

void print_run(const ars::sim::RunResult& run) {
    fmt::print("ars sim {}: {:.1f} s simulated in {:.2f} s wall ({:.0f}x real time){}\n",
               run.scenario.name, run.outcome.end_time, run.wall_seconds, run.outcome.end_time / run.wall_seconds,
               run.scenario.integral ? "" : ", integral terms off");
    if (!run.summary.visual_servo)
      fmt::print("  RMS tracking error after {} s (fraction of the reference amplitude):\n",
                 run.scenario.metrics.transient);
    for (const auto& c : run.summary.visual_servo ? decltype(run.summary.channels){} : run.summary.channels)
      fmt::print("    {:8s} rms {:.3e} {:6s} amplitude {:.3g}  ({:.2f}%)\n", c.name, c.rms, c.unit,
                 c.amplitude, 100 * c.rms_fraction);
    for (const auto& e : run.summary.events) {
      fmt::print("  payload {} kg at {} s: thrust {:.3f} N -> {:.3f} N (delta {:.3f} N, m g = "
                 "{:.3f} N)\n",
                 e.mass, e.time, e.thrust_before, e.thrust_after, e.thrust_delta, e.expected_delta);
      for (const auto& c : e.channels)
        fmt::print("    {:8s} worst {:+.3e} at {:.3f} s, back within {:.0f}% after {:.3f} s{}, "
                   "mean error after {:+.3e}\n",
                   c.name, c.worst, c.worst_time, 100 * run.scenario.metrics.tolerance, c.recovery_time,
                   c.recovered ? "" : " (NOT recovered)", c.mean_after);
    }
    if (run.summary.visual_servo) {
      const auto& v = *run.summary.visual_servo;
      fmt::print("  visual servo from {:.2f} m (starting at t = {} s): |e| {:.3g} -> {:.3g}, 3D error "
                 "{:.3g} m -> {:.3g} m\n",
                 v.initial_distance, v.servo_start, v.error_norm_start, v.error_norm_end,
                 v.error3d_start, v.error3d_end);
      fmt::print("    below {} m after {:.2f} s; RMS 3D error over the last {} s {:.3g} m: {}\n",
                 v.tolerance, v.time_to_tolerance, v.final_window, v.rms3d_final,
                 v.reached ? "reached" : "NOT reached");
      fmt::print("    W: UAV {:.3f} -> {:.3f}, arm {:.3f} -> {:.3f}; thrust [{:.2f}, {:.2f}] N; max "
                 "tilt {:.2f} deg; joints within limits: {}\n",
                 v.uav_weight_start, v.uav_weight_end, v.arm_weight_start, v.arm_weight_end,
                 v.thrust_min, v.thrust_max, v.max_tilt_deg, v.joints_within_limits ? "yes" : "NO");
      fmt::print("    total variation: thrust {:.3g} N/s, torques {:.3g} N m/s, v* {:.3g} m/s^2; "
                 "frames with lost points {} of {}\n",
                 v.thrust_variation, v.torque_variation, v.reference_variation,
                 v.frames_with_lost_points, v.frames);
    }
    fmt::print("  {}\n  outputs in {}\n", run.plot_message, run.dir);
}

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
    const bool tty = isatty(fileno(stderr));
    auto progress = [&](double t, double duration) {
      if (quiet) return;
      fmt::print(stderr, "{}ars sim {}: t = {:5.1f} / {:.1f} s ({:3.0f}%){}", tty ? "\r" : "",
                 scenario.name, t, duration, 100 * t / duration, tty ? "" : "\n");
    };
    const ars::sim::RunResult run = ars::sim::run_and_write(scenario, out_dir, plots, progress);
    if (!quiet && tty) fmt::print(stderr, "\n");
    print_run(run);
    if (run.outcome.diverged) {
      fmt::print(stderr, "ars sim: {}: {}\n", scenario_path, run.outcome.message);
      return 3;
    }
    return 0;
  } catch (const std::exception& e) {
    fmt::print(stderr, "ars sim: {}\n", e.what());
    return 2;
  }
}


// The value of a numeric option, or -1 with a message when it is not a positive integer.
int positive_int(const std::string& option, const char* text) {
  char* end = nullptr;
  const long v = std::strtol(text, &end, 10);
  if (!end || *end != '\0' || v < 1 || v > 100000) {
    fmt::print(stderr, "ars: {}: expected a positive integer, found '{}'\n{}", option, text, kUsage);
    return -1;
  }
  return static_cast<int>(v);
}

void print_campaign(const ars::sim::CampaignResult& c, const std::string& dir) {
  fmt::print("ars campaign {}: {} of {} seeds reach the target ({:.0f}%), {} threads, {:.1f} s wall\n",
             c.scenario, c.reached, c.runs.size(), 100 * c.share, c.jobs, c.wall_seconds);
  for (const auto& r : c.runs)
    fmt::print("    seed {:3d}: RMS 3D error over the final window {:.4f} m {}{}\n", r.seed,
               r.metrics.rms3d_final, r.metrics.reached ? "reached" : "not reached",
               r.diverged ? " (diverged)" : "");
  fmt::print("  outputs in {}\n", dir);
}

int campaign_command(int argc, char** argv) {
  std::string scenario_path, out_dir;
  int seeds = 20, jobs = 0;
  bool quiet = false;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc) out_dir = argv[++i];
    else if (a == "--seeds" && i + 1 < argc) { if ((seeds = positive_int(a, argv[++i])) < 0) return 2; }
    else if (a == "--jobs" && i + 1 < argc) { if ((jobs = positive_int(a, argv[++i])) < 0) return 2; }
    else if (a == "--quiet") quiet = true;
    else if (!a.empty() && a[0] != '-' && scenario_path.empty()) scenario_path = a;
    else {
      fmt::print(stderr, "ars campaign: expected a scenario file, --seeds N and --out DIR, found '{}'\n{}", a, kUsage);
      return 2;
    }
  }
  if (scenario_path.empty() || out_dir.empty()) {
    fmt::print(stderr, "ars campaign: expected a scenario file and --out DIR\n{}", kUsage);
    return 2;
  }
  try {
    const ars::sim::Scenario scenario = ars::sim::load_scenario(scenario_path);
    auto progress = [&](int done, int total) {
      if (!quiet) fmt::print(stderr, "ars campaign {}: {} / {} runs done\n", scenario.name, done, total);
    };
    const auto c = ars::sim::run_campaign(scenario, seeds, jobs, out_dir, progress);
    print_campaign(c, out_dir);
    return 0;
  } catch (const std::exception& e) {
    fmt::print(stderr, "ars campaign: {}\n", e.what());
    return 2;
  }
}

int reproduce_command(int argc, char** argv) {
  std::string out_dir;
  int seeds = 20;
  bool quiet = false;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc) out_dir = argv[++i];
    else if (a == "--seeds" && i + 1 < argc) { if ((seeds = positive_int(a, argv[++i])) < 0) return 2; }
    else if (a == "--quiet") quiet = true;
    else {
      fmt::print(stderr, "ars reproduce: expected --out DIR, found '{}'\n{}", a, kUsage);
      return 2;
    }
  }
  if (out_dir.empty()) {
    fmt::print(stderr, "ars reproduce: expected --out DIR\n{}", kUsage);
    return 2;
  }
  try {
    const std::string root = (ars::sim::data_dir() / "scenarios").string() + "/";
    struct Job { const char* file; const char* dir; bool integral; };
    const Job jobs[] = {{"fig2_velocity_ideal.yaml", "fig2", true},
                        {"fig3_velocity_robust.yaml", "fig3", true},
                        {"fig3_velocity_robust.yaml", "fig3_no_integral", false},
                        {"fig4_visual_servo_ideal.yaml", "fig4", true},
                        {"fig5_visual_servo_robust.yaml", "fig5", true}};
    ars::sim::Reproduction r;
    bool diverged = false;
    int k = 0;
    for (const Job& job : jobs) {
      ars::sim::Scenario s = ars::sim::load_scenario(root + job.file);
      s.integral = job.integral;
      ++k;
      auto progress = [&](double t, double duration) {
        if (!quiet && (t == duration || static_cast<long>(1000 * t) % 10000 == 0))
          fmt::print(stderr, "ars reproduce [{}/6] {}: t = {:.0f} / {:.0f} s\n", k, job.dir, t, duration);
      };
      r.runs.push_back(ars::sim::run_and_write(s, out_dir + "/" + job.dir, true, progress));
      print_run(r.runs.back());
      diverged = diverged || r.runs.back().outcome.diverged;
    }
    const ars::sim::Scenario fig5 = ars::sim::load_scenario(root + "fig5_visual_servo_robust.yaml");
    auto progress = [&](int done, int total) {
      if (!quiet) fmt::print(stderr, "ars reproduce [6/6] campaigns: {} / {} runs done\n", done, total);
    };
    r.campaign = ars::sim::run_campaign(fig5, seeds, 0, out_dir + "/campaign", progress);
    print_campaign(r.campaign, out_dir + "/campaign");
    // The same under the paper's law: the joints on q_dot* alone, no position anchor.
    ars::sim::Scenario paper_law = fig5;
    paper_law.visual_servo.options.position_anchor = 0;
    r.campaign_paper_law =
        ars::sim::run_campaign(paper_law, seeds, 0, out_dir + "/campaign_paper_law", progress);
    print_campaign(r.campaign_paper_law, out_dir + "/campaign_paper_law");
    // The diagnosis of the paper's law: the same with the joints' integral gain 10x.
    const ars::sim::Scenario stiff = ars::sim::load_scenario(root + "fig5_stiff_joints.yaml");
    r.campaign_stiff_joints =
        ars::sim::run_campaign(stiff, seeds, 0, out_dir + "/campaign_stiff_joints", progress);
    print_campaign(r.campaign_stiff_joints, out_dir + "/campaign_stiff_joints");
    ars::sim::write_file_atomically(out_dir + "/REPORT.md", ars::sim::report_markdown(r));
    fmt::print("ars reproduce: the report is {}/REPORT.md\n", out_dir);
    return diverged ? 3 : 0;
  } catch (const std::exception& e) {
    fmt::print(stderr, "ars reproduce: {}\n", e.what());
    return 2;
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 2 && std::string(argv[1]) == "sim") return sim_command(argc, argv);
  if (argc >= 2 && std::string(argv[1]) == "campaign") return campaign_command(argc, argv);
  if (argc >= 2 && std::string(argv[1]) == "reproduce") return reproduce_command(argc, argv);
  if (argc >= 2 && std::string(argv[1]) == "tune") return ars::tune::tune_command(argc - 1, argv + 1);
  fmt::print(stderr, "{}", kUsage);
  return 2;
}

#include "sim/experiments.hpp"

#include "sim/output.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <set>

#include <sys/statvfs.h>

namespace ars::sim {

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

RunResult run_and_write(const Scenario& scenario, const std::string& dir, bool plots,
                        const std::function<void(double, double)>& progress,
                        const volatile std::sig_atomic_t* stop) {
  std::filesystem::create_directories(dir);
  Simulation sim(scenario);
  sim.set_stop_flag(stop);
  // The log is written at the end: a run whose log cannot fit the disk is refused now.
  struct statvfs fs_stats {};
  if (::statvfs(dir.c_str(), &fs_stats) == 0) {
    const double free_bytes =
        static_cast<double>(fs_stats.f_bavail) * static_cast<double>(fs_stats.f_frsize);
    const double needed = static_cast<double>(sim.log_bytes_on_disk());
    if (needed > free_bytes)
      throw ScenarioError(fmt::format(
          "{}: duration: expected a run whose log fits the free space of {} ({:.3g} GB), found "
          "{} s at {} Hz: log.csv would take about {:.3g} GB",
          scenario.file.empty() ? "(scenario)" : scenario.file, dir, free_bytes / 1e9,
          scenario.duration, scenario.control_rate, needed / 1e9));
  }
  const auto start = std::chrono::steady_clock::now();
  RunResult r;
  r.outcome = sim.run(progress);
  r.wall_seconds = seconds_since(start);
  r.scenario = scenario;
  r.dir = dir;
  r.summary = compute_summary(sim);
  write_file_atomically(dir + "/log.csv", csv_text(sim));
  write_file_atomically(dir + "/summary.json", summary_json(sim, r.summary, r.wall_seconds));
  std::set<std::string> produced = {"log.csv", "summary.json"};
  if (plots) {
    const PlotResult p = write_plots(sim, dir);
    r.plot_message = p.message;
    r.plots_failed = p.failed;
    produced.insert(p.produced.begin(), p.produced.end());
  } else {
    r.plot_message = "plots skipped (--no-plots)";
  }
  // A reused folder: the outputs of a previous run that this one did not write go (a grasp
  // plot beside a run without a grasp); files the run does not own stay.
  for (const std::string& f : run_output_files())
    if (!produced.count(f)) {
      std::error_code ec;
      std::filesystem::remove(std::filesystem::path(dir) / f, ec);
    }
  return r;
}

campaign::Result run_campaign(const Scenario& scenario, int seeds, int jobs, const std::string& dir,
                              const std::function<void(std::size_t, std::size_t)>& progress) {
  campaign::Options options;
  options.out = dir;
  options.threads = jobs;
  options.progress = progress;
  return campaign::run(campaign::seeds_campaign(scenario, seeds), options);
}

}  // namespace ars::sim

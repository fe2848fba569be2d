#include "sim/experiments.hpp"

#include "sim/output.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>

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
  Simulation sim(scenario, dir);
  sim.set_stop_flag(stop);
  // The run starts: a previous run's outputs go (a grasp plot beside a run without a grasp;
  // files the run does not own stay; log.csv.partial is this run's now), and the summary says
  // the run has not finished until it has.
  for (const std::string& f : run_output_files())
    if (f != LogFile::kPartialName && f != "summary.json") {
      std::error_code ec;
      std::filesystem::remove(std::filesystem::path(dir) / f, ec);
    }
  write_file_atomically(dir + "/summary.json", unfinished_summary_json(sim));
  const auto start = std::chrono::steady_clock::now();
  RunResult r;
  r.outcome = sim.run(progress);
  r.wall_seconds = seconds_since(start);
  if (r.outcome.log_failed) throw LogWriteError(r.outcome.message);
  sim.finish_log();
  r.scenario = scenario;
  r.dir = dir;
  r.summary = compute_summary(sim);
  write_file_atomically(dir + "/summary.json", summary_json(sim, r.summary, r.wall_seconds));
  if (plots) {
    const PlotResult p = write_plots(sim, dir);
    r.plot_message = p.message;
    r.plots_failed = p.failed;
  } else {
    r.plot_message = "plots skipped (--no-plots)";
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

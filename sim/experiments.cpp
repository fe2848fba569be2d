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
                        const std::function<void(double, double)>& progress) {
  std::filesystem::create_directories(dir);
  Simulation sim(scenario);
  const auto start = std::chrono::steady_clock::now();
  RunResult r;
  r.outcome = sim.run(progress);
  r.wall_seconds = seconds_since(start);
  r.scenario = scenario;
  r.dir = dir;
  r.summary = compute_summary(sim);
  write_file_atomically(dir + "/log.csv", csv_text(sim));
  write_file_atomically(dir + "/summary.json", summary_json(sim, r.summary, r.wall_seconds));
  r.plot_message = plots ? write_plots(sim, dir).message : "plots skipped (--no-plots)";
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

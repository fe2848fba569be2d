#include "sim/experiments.hpp"

#include "sim/output.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <thread>

namespace ars::sim {

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::string num(double x) { return json_number(x); }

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

CampaignResult run_campaign(const Scenario& scenario, int seeds, int jobs, const std::string& dir,
                            const std::function<void(int, int)>& progress) {
  if (!scenario.visual_servo.enabled)
    throw ScenarioError(
        fmt::format("{}: visual_servo: expected a visual-servo scenario for a "
                    "campaign, found none",
                    scenario.file));
  if (seeds < 1) throw ScenarioError(fmt::format("--seeds: expected >= 1, found {}", seeds));
  CampaignResult out;
  out.scenario = scenario.name;
  out.jobs = jobs > 0 ? jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  out.jobs = std::min(out.jobs, seeds);
  out.runs.resize(seeds);
  std::atomic<int> next{0};
  std::mutex mutex;
  int done = 0;
  const auto start = std::chrono::steady_clock::now();
  auto worker = [&] {
    for (int k = next++; k < seeds; k = next++) {
      Scenario s = scenario;
      s.seed = static_cast<std::uint64_t>(k + 1);
      Simulation sim(s);
      const Outcome o = sim.run();
      const Summary summary = compute_summary(sim);
      CampaignRun& run = out.runs[k];
      run.seed = s.seed;
      run.diverged = o.diverged;
      run.message = o.message;
      run.metrics = *summary.visual_servo;
      const std::lock_guard<std::mutex> lock(mutex);
      ++done;
      if (progress) progress(done, seeds);
    }
  };
  std::vector<std::thread> threads;
  for (int j = 0; j < out.jobs; ++j) threads.emplace_back(worker);
  for (std::thread& t : threads) t.join();
  out.wall_seconds = seconds_since(start);
  for (const CampaignRun& r : out.runs) out.reached += r.metrics.reached ? 1 : 0;
  out.share = static_cast<double>(out.reached) / seeds;

  // Files: runs.csv, summary.json, campaign.png.
  std::filesystem::create_directories(dir);
  std::string csv =
      "seed,reached,diverged,rms3d_final_m,error3d_end_m,time_to_tolerance_s,thrust_min_N,"
      "thrust_max_N,max_tilt_deg,joints_within_limits,frames_with_lost_points\n";
  for (const CampaignRun& r : out.runs) {
    const VisualServoMetrics& m = r.metrics;
    csv += fmt::format("{},{},{},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{},{}\n", r.seed,
                       m.reached ? 1 : 0, r.diverged ? 1 : 0, m.rms3d_final, m.error3d_end,
                       m.time_to_tolerance, m.thrust_min, m.thrust_max, m.max_tilt_deg,
                       m.joints_within_limits ? 1 : 0, m.frames_with_lost_points);
  }
  write_file_atomically(dir + "/runs.csv", csv);
  const double tol = scenario.visual_servo.tolerance;
  std::string j = "{\n";
  j += fmt::format("  \"scenario\": \"{}\",\n  \"file\": \"{}\",\n  \"seeds\": [1, {}],\n",
                   scenario.name, scenario.file, seeds);
  j += fmt::format(
      "  \"criterion\": \"RMS 3D error between part and target points over the last "
      "{} s below {} m, run not diverged\",\n",
      scenario.visual_servo.final_window, tol);
  j += fmt::format("  \"runs\": {}, \"reached\": {}, \"share_reached\": {},\n", seeds, out.reached,
                   num(out.share));
  j += fmt::format("  \"jobs\": {}, \"wall_s\": {},\n  \"per_seed\": [\n", out.jobs,
                   num(out.wall_seconds));
  for (size_t i = 0; i < out.runs.size(); ++i) {
    const CampaignRun& r = out.runs[i];
    j += fmt::format(
        "    {{\"seed\": {}, \"reached\": {}, \"diverged\": {}, \"rms3d_final_m\": {}, "
        "\"error3d_end_m\": {}, \"thrust_range_N\": [{}, {}], \"max_tilt_deg\": {}, "
        "\"joints_within_limits\": {}}}{}\n",
        r.seed, r.metrics.reached ? "true" : "false", r.diverged ? "true" : "false",
        num(r.metrics.rms3d_final), num(r.metrics.error3d_end), num(r.metrics.thrust_min),
        num(r.metrics.thrust_max), num(r.metrics.max_tilt_deg),
        r.metrics.joints_within_limits ? "true" : "false", i + 1 < out.runs.size() ? "," : "");
  }
  j += "  ]\n}\n";
  write_file_atomically(dir + "/summary.json", j);
  std::string gp =
      "set terminal pngcairo noenhanced size 1200,600 font ',11'\nset output '.campaign.png.tmp'\n"
      "set datafile separator ','\nset logscale y\nset grid\nset xlabel 'seed'\n"
      "set ylabel 'RMS 3D error over the final window [m]'\nset key top left\n";
  gp += fmt::format("set title '{}: {} of {} seeds reach the target (RMS 3D error < {} m)'\n",
                    scenario.name, out.reached, seeds, tol);
  gp += fmt::format("set xrange [0:{}]\n", seeds + 1);  // the first and last seeds off the frame
  gp += fmt::format(
      "plot 'runs.csv' every ::1 using 1:4 with impulses lw 3 title 'RMS 3D error, last {} s', "
      "{} dt 2 lc rgb 'red' lw 2 title 'tolerance'\nunset output\n",
      scenario.visual_servo.final_window, tol);
  write_file_atomically(dir + "/campaign.gp", gp);
  const std::string cmd = fmt::format("cd '{}' && gnuplot campaign.gp > /dev/null 2>&1", dir);
  if (std::system(cmd.c_str()) == 0) {
    std::error_code ec;
    std::filesystem::rename(dir + "/.campaign.png.tmp", dir + "/campaign.png", ec);
  }
  return out;
}

}  // namespace ars::sim

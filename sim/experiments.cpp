#include "sim/experiments.hpp"

#include "io/json.hpp"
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
  io::Json per_seed = io::Json::array();
  for (const CampaignRun& r : out.runs)
    per_seed.push_back({{"seed", r.seed},
                        {"reached", r.metrics.reached},
                        {"diverged", r.diverged},
                        {"rms3d_final_m", r.metrics.rms3d_final},
                        {"error3d_end_m", r.metrics.error3d_end},
                        {"thrust_range_N", {r.metrics.thrust_min, r.metrics.thrust_max}},
                        {"max_tilt_deg", r.metrics.max_tilt_deg},
                        {"joints_within_limits", r.metrics.joints_within_limits}});
  io::Json j;
  j["scenario"] = scenario.name;
  j["file"] = scenario.file;
  j["seeds"] = {1, seeds};
  j["criterion"] = fmt::format("RMS 3D error between part and target points over the last {} s "
                               "below {} m, run not diverged",
                               scenario.visual_servo.final_window, tol);
  j["runs"] = seeds;
  j["reached"] = out.reached;
  j["share_reached"] = out.share;
  j["jobs"] = out.jobs;
  j["wall_s"] = out.wall_seconds;
  j["per_seed"] = per_seed;
  write_file_atomically(dir + "/summary.json", io::to_text(j));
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

namespace {

const char* mark(bool ok) { return ok ? "met" : "**not met**"; }

std::string fig(const std::string& path, const std::string& caption) {
  return fmt::format("![{}]({})\n\n", caption, path);
}

}  // namespace

std::string report_markdown(const Reproduction& r) {
  auto find = [&](const std::string& name) -> const RunResult* {
    for (const RunResult& run : r.runs)
      if (std::filesystem::path(run.dir).filename() == name) return &run;
    return nullptr;
  };
  std::string md = "# ars: the paper's four experiments, reproduced\n\n";
  md +=
      "Generated by `build/bin/ars reproduce --out results` (the README's main job) on the "
      "built-in reference model. Each row sets the paper's claim (section V) beside what this "
      "run measured; every figure comes from the run's summary.json in the folder named.\n\n";
  md += "| experiment | the paper's claim | measured here | |\n|---|---|---|---|\n";
  if (const RunResult* f2 = find("fig2")) {
    const double w = f2->summary.worst_rms_fraction;
    md += fmt::format(
        "| Fig. 2, velocity control, ideal (`fig2/`) | the references of bv*, omega_z*, "
        "q_dot* are tracked (issue target: RMS error < 2% of each amplitude after 2 s) "
        "| worst channel {:.2f}% | {} |\n",
        100 * w, mark(w < 0.02));
  }
  if (const RunResult* f3 = find("fig3"); f3 && !f3->summary.events.empty()) {
    const EventMetrics& e = f3->summary.events.front();
    md += fmt::format(
        "| Fig. 3, 30% model error, {} kg at {} s (`fig3/`) | the thrust compensates "
        "the grasp (m g = {:.3f} N) | thrust {:.3f} -> {:.3f} N, +{:.3f} N | {} |\n",
        e.mass, e.time, e.expected_delta, e.thrust_before, e.thrust_after, e.thrust_delta,
        mark(std::abs(e.thrust_delta - e.expected_delta) < 0.15 * e.expected_delta));
    for (const ChannelEventMetrics& c : e.channels)
      if (c.name == "v_z")
        md += fmt::format(
            "| | v_z dips and recovers (issue target: within 2% in 3 s) | back within 2% "
            "after {:.2f} s | {} |\n",
            c.recovery_time, mark(c.within_limit));
    int joints_ok = 0, joints = 0;
    for (const ChannelEventMetrics& c : e.channels)
      if (c.name.rfind("qdot_", 0) == 0) ++joints, joints_ok += c.within_limit ? 1 : 0;
    md += fmt::format(
        "| | joint-rate tracking is disturbed, then resumes (within 2% in 3 s) | {} of "
        "{} joints | {} |\n",
        joints_ok, joints, mark(joints_ok == joints));
  }
  if (const RunResult* f3n = find("fig3_no_integral"); f3n && !f3n->summary.events.empty()) {
    for (const ChannelEventMetrics& c : f3n->summary.events.front().channels)
      if (c.name == "v_z")
        md += fmt::format(
            "| Fig. 3 with alpha = 0 (`fig3_no_integral/`) | (the integral terms are "
            "what recovers) | lasting v_z offset {:+.3f} m/s | {} |\n",
            c.mean_after, mark(std::abs(c.mean_after) > 0.02 * 0.5));
  }
  if (const RunResult* f4 = find("fig4"); f4 && f4->summary.visual_servo) {
    const VisualServoMetrics& v = *f4->summary.visual_servo;
    const bool within = std::isfinite(v.time_to_tolerance) && v.time_to_tolerance <= 50;
    md += fmt::format(
        "| Fig. 4, visual servo, ideal (`fig4/`) | from about 5 m, the 3D error between "
        "part and target points goes to zero (issue target: < 1 mm within 50 s) | from "
        "{:.2f} m: 3D error {:.3g} m -> {:.3g} m, below 1 mm from t = {:.1f} s | {} |\n",
        v.initial_distance, v.error3d_start, v.error3d_end, v.time_to_tolerance, mark(within));
    md += fmt::format(
        "| | the visual error e converges to zero | norm(e) {:.3g} -> {:.3g} | {} |\n",
        v.error_norm_start, v.error_norm_end, mark(v.error_norm_end < 1e-2 * v.error_norm_start));
    md += fmt::format(
        "| | W's UAV entries start high and fall while the arm's rise (Fig. 4(c)) | UAV "
        "{:.3f} -> {:.3f}, arm {:.3f} -> {:.3f} | {} |\n",
        v.uav_weight_start, v.uav_weight_end, v.arm_weight_start, v.arm_weight_end,
        mark(v.uav_weight_start > v.uav_weight_end && v.arm_weight_end > v.arm_weight_start));
  }
  if (const RunResult* f5 = find("fig5"); f5 && f5->summary.visual_servo) {
    const VisualServoMetrics& v = *f5->summary.visual_servo;
    md += fmt::format(
        "| Fig. 5, visual servo with the paper's noise and 30% model error (`fig5/`) | the "
        "part is still positioned on the target (issue target: RMS 3D error over the "
        "last 5 s < 2 cm) | {:.2f} cm (the scenario's seed {}; the campaign below has the other "
        "seeds) | {} |\n",
        100 * v.rms3d_final, f5->scenario.seed, mark(v.reached));
    md += fmt::format("| | thrust within about 16-27 N | [{:.2f}, {:.2f}] N | {} |\n", v.thrust_min,
                      v.thrust_max, mark(v.thrust_min >= 16 && v.thrust_max <= 27));
    md += fmt::format("| | attitude within about +-15 deg | max tilt {:.2f} deg | {} |\n",
                      v.max_tilt_deg, mark(v.max_tilt_deg <= 15));
    md += fmt::format("| | joint angles within the arm's limits | {} | {} |\n",
                      v.joints_within_limits ? "all within" : "a joint outside",
                      mark(v.joints_within_limits));
    md += fmt::format(
        "| | the motion stays smooth | total variation: thrust {:.3g} N/s, joint torques "
        "{:.3g} N m/s, v* {:.3g} m/s^2 | (reported) |\n",
        v.thrust_variation, v.torque_variation, v.reference_variation);
  }
  if (!r.campaign.runs.empty())
    md += fmt::format(
        "| Beyond the paper: Fig. 5 over {} seeds of noise and model error (`campaign/`) "
        "| (not in the paper) | {} of {} reach the target ({:.0f}%), {} threads, {:.1f} s "
        "wall | (reported) |\n",
        r.campaign.runs.size(), r.campaign.reached, r.campaign.runs.size(), 100 * r.campaign.share,
        r.campaign.jobs, r.campaign.wall_seconds);
  // A campaign that is not in the paper: one row, its share of runs reaching the target.
  auto campaign_row = [&](const CampaignResult& c, const char* what) {
    if (c.runs.empty()) return;
    md += fmt::format("| {} | (not in the paper) | {} of {} reach the target ({:.0f}%) | (reported) |\n",
                      what, c.reached, c.runs.size(), 100 * c.share);
  };
  campaign_row(r.campaign_paper_law,
               "The same campaign under the paper's law: the joints on q_dot* alone, without the "
               "joint position anchor (`campaign_paper_law/`)");
  campaign_row(r.campaign_stiff_joints,
               "Diagnosis: the paper's law (no anchor) with the joints' integral gain alpha_r 100 "
               "instead of 10 (`campaign_stiff_joints/`)");
  md +=
      "\nThe criteria in parentheses are the project's reading of the paper's figures "
      "(docs/closed-loop.md, docs/visual-servo.md); the paper gives curves, not numbers.\n\n";

  md += "## Velocity control (section V.A)\n\n";
  md += fig("fig2/velocity.png", "Fig. 2: velocities against their references");
  md += fig("fig2/joint_rates.png", "Fig. 2: joint rates against their references");
  md += fig("fig3/grasp.png", "Fig. 3: the grasp at 9 s");
  md += fig("fig3/thrust.png", "Fig. 3: thrust and torques");
  md += fig("fig3_no_integral/grasp.png", "Fig. 3 without the integral terms");
  md += "## Visual servo (section V.B)\n\n";
  for (const char* d : {"fig4", "fig5"}) {
    md += fmt::format("### {}\n\n", std::string(d) == "fig4" ? "Fig. 4: ideal"
                                                             : "Fig. 5: noise and 30% model error");
    md += fig(fmt::format("{}/error_3d.png", d), "3D error between part and target points");
    md += fig(fmt::format("{}/visual_error.png", d), "visual error e and the adaptive gain");
    md += fig(fmt::format("{}/weights.png", d), "the W diagonal: UAV against arm");
    md += fig(fmt::format("{}/image.png", d), "image trajectories of s_r and s_o");
    md += fig(fmt::format("{}/paths_3d.png", d), "UAV and end-effector paths to the target");
    md += fig(fmt::format("{}/thrust.png", d), "thrust and torques");
    md += fig(fmt::format("{}/attitude.png", d), "attitude and joint angles");
    md += fig(fmt::format("{}/joints.png", d), "joint angles against their limits");
  }
  if (!r.campaign.runs.empty()) {
    md += "## Robustness campaign\n\n";
    md +=
        "Fig. 5 over seeds 1..N of noise and model error, with the paper's gains and the "
        "joint position anchor; then under the paper's law (no anchor); then that with the "
        "joints' integral gain alpha_r raised from 10 to 100 (docs/visual-servo.md explains "
        "why).\n\n";
    md += fig("campaign/campaign.png", "per-seed RMS 3D error, the paper's gains with the anchor");
    if (!r.campaign_paper_law.runs.empty())
      md += fig("campaign_paper_law/campaign.png",
                "per-seed RMS 3D error, the paper's law (no anchor)");
    if (!r.campaign_stiff_joints.runs.empty())
      md += fig("campaign_stiff_joints/campaign.png",
                "per-seed RMS 3D error, no anchor, alpha_r 100 on the joints");
  }
  return md;
}

}  // namespace ars::sim

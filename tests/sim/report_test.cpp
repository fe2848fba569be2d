// REPORT.md from the experiment list and the criteria table, on made-up results (no runs):
// one table row per report criterion and reported row, each criterion's verdict as it judges
// the results, and every figure under its experiment's folder.
#include "sim/criteria.hpp"
#include "sim/reproduce.hpp"

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include <sstream>

using namespace ars::sim;

namespace {

bool is_limits_variant(const Experiment& e) {
  const std::string name = e.name;
  return name.size() > 7 && name.compare(name.size() - 7, 7, "_limits") == 0;
}

// Results that meet every criterion but Fig. 3's thrust (off by 20% of m g).
std::vector<ExperimentResult> made_up() {
  std::vector<ExperimentResult> out;
  for (const Experiment& e : experiments()) {
    ExperimentResult r;
    r.experiment = &e;
    r.scenario = experiment_scenario(e);
    if (e.campaign) {
      ars::campaign::Result c;
      c.runs.resize(4);
      c.passed = 3, c.share = 0.75, c.threads = 2;
      r.campaign = c;
    } else {
      RunResult run;
      Summary& s = run.summary;
      s.channels.push_back({"v_x", "m/s", 0.5, 0.001, 0.002, 0.003});
      s.worst_rms_fraction = 0.002;
      EventMetrics ev;
      ev.time = 9, ev.mass = 0.15, ev.expected_delta = 1.4715;
      ev.thrust_before = 21, ev.thrust_after = 21 + 1.2 * 1.4715;
      ev.thrust_delta = 1.2 * 1.4715;
      const bool integral = r.scenario.integral;
      ChannelEventMetrics vz{"v_z", -0.2, 9.6, 1.0, integral, integral, integral ? 1e-4 : -1.3,
                             0.01};
      ChannelEventMetrics q1{"qdot_1", 0.01, 9.2, 0.5, true, true, 0, 0};
      ev.channels = {vz, q1};
      s.events.push_back(ev);
      VisualServoMetrics v;
      v.initial_distance = 4.8, v.error3d_start = 4.4, v.error3d_end = 1e-5;
      v.time_to_tolerance = 30, v.error_norm_start = 2, v.error_norm_end = 1e-5;
      v.uav_weight_start = 0.97, v.arm_weight_start = 0.03;
      v.uav_weight_end = 0.02, v.arm_weight_end = 0.9;
      v.rms3d_final = 0.001, v.reached = true, v.joints_within_limits = true;
      v.thrust_min = 18, v.thrust_max = 24, v.max_tilt_deg = 5;
      s.visual_servo = v;
      run.scenario = r.scenario;
      r.run = run;
    }
    out.push_back(r);
  }
  return out;
}

}  // namespace

TEST_CASE("REPORT.md has a row per report criterion and reported row, judged by the table",
          "[report][criteria]") {
  const std::vector<ExperimentResult> results = made_up();
  const std::string md = report_markdown(results);
  std::istringstream in(md);
  std::vector<std::string> rows;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("## Physical limits", 0) == 0) break;  // its own table (below)
    if (line.rfind("| ", 0) == 0 && line.rfind("| experiment |", 0) != 0) rows.push_back(line);
  }
  size_t k = 0;
  for (const ExperimentResult& r : results) {
    const Experiment& e = *r.experiment;
    if (is_limits_variant(e)) continue;  // in the "Physical limits" section
    bool first = true;
    auto expect = [&](const std::string& claim, const std::string& measured,
                      const std::string& verdict) {
      INFO(e.name << ": " << claim);
      REQUIRE(k < rows.size());
      const std::string lead =
          first ? fmt::format("| {} (`{}/`) | ", e.title(r.scenario, 4), e.name) : "| | ";
      CHECK(rows[k] == lead + claim + " | " + measured + " | " + verdict + " |");
      first = false;
      ++k;
    };
    if (r.run)
      for (const Criterion& c : criteria())
        if (c.report && e.name == std::string(c.experiment)) {
          const Verdict v = c.judge(r.scenario, r.run->summary);
          // The made-up results meet everything but the thrust.
          CHECK(v.met == (std::string(c.id) != "fig3.thrust"));
          expect(c.claim(r.scenario, r.run->summary), v.measured, v.met ? "met" : "**not met**");
        }
    for (const ReportedRow& row : e.reported) expect(row.claim, row.measured(r), "(reported)");
    for (const ReportFigure& f : e.figures)
      CHECK_THAT(md, Catch::Contains(fmt::format("]({}/{})", e.name, f.file)));
  }
  CHECK(k == rows.size());
  CHECK_THAT(md, Catch::Contains("| thrust 21.000 -> 22.766 N, +1.766 N | **not met** |"));
  CHECK_THAT(md, Catch::Contains("3 of 4 reach the target (75%)"));
}

TEST_CASE("REPORT.md sets each experiment with the limits on beside its run without them",
          "[report][criteria][limits]") {
  std::vector<ExperimentResult> results = made_up();
  // With the limits on: the wrist beyond its stop is gone, and a rotor saturates.
  for (ExperimentResult& r : results)
    if (is_limits_variant(*r.experiment) && r.run) {
      r.run->summary.limits.enforced = true;
      r.run->summary.limits.layout = "quad_x";
      r.run->summary.limits.max_thrust = 8.5;
      r.run->summary.limits.rotors.resize(4);
      r.run->summary.limits.rotors[2].saturated_s = 0.25;
    } else if (r.run) {
      JointLimitMetrics q5;
      q5.name = "q5", q5.beyond_position_s = 1.5, q5.max_beyond_rad = 0.1;
      r.run->summary.limits.joints = {q5};
      r.run->summary.limits.layout = "quad_x";
      r.run->summary.limits.max_thrust = 8.5;
    }
  const std::string md = report_markdown(results);
  const size_t section = md.find("## Physical limits");
  REQUIRE(section != std::string::npos);
  const std::string limits = md.substr(section);
  int variants = 0;
  for (const ExperimentResult& r : results) {
    const Experiment& e = *r.experiment;
    if (!is_limits_variant(e)) continue;
    ++variants;
    const std::string base = std::string(e.name).substr(0, std::string(e.name).size() - 7);
    INFO(e.name);
    CHECK_THAT(limits, Catch::Contains(fmt::format("`{}/`, `{}/`", base, e.name)));
    if (!r.run) continue;
    for (const Criterion& c : criteria())
      if (c.report && base == c.experiment)
        CHECK_THAT(limits, Catch::Contains(fmt::format("| {} | ", c.id)));
  }
  CHECK(variants >= 5);
  CHECK_THAT(limits,
             Catch::Contains("| limits | q5: beyond its position limit 1.50 s (by up to 5.7 deg); "
                             "rotors (quad_x, 8.5 N each) never saturated (not applied) | joints "
                             "within every limit; rotors (quad_x, 8.5 N each) saturated: rotor 3 "
                             "0.25 s (limits applied; 0 stop impacts) |"));
  // The Fig. 3 thrust row: not met in both (the made-up results).
  CHECK_THAT(limits,
             Catch::Contains("| fig3.thrust | **not met**: thrust 21.000 -> 22.766 N, "
                             "+1.766 N | **not met**: thrust 21.000 -> 22.766 N, +1.766 N |"));
}

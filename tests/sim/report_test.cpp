// REPORT.md from the experiment list and the criteria table, on made-up results (no runs):
// one table row per report criterion and reported row, each criterion's verdict as it judges
// the results, and every figure under its experiment's folder.
#include "sim/criteria.hpp"
#include "sim/deviations.hpp"
#include "sim/reproduce.hpp"

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include <limits>
#include <sstream>

using namespace ars::sim;
namespace runtime = ars::runtime;

namespace {

bool is_limits_variant(const Experiment& e) { return !e.limits_of.empty(); }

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
      v.all_points_at_end = true;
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
  std::vector<std::string> groups;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("## Physical limits", 0) == 0) break;  // its own table (below)
    if (line.rfind("| **", 0) == 0)
      groups.push_back(line);
    else if (line.rfind("| ", 0) == 0 && line.rfind("| experiment |", 0) != 0)
      rows.push_back(line);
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
      const std::string head = lead + claim + " | " + measured + " | " + verdict + " | ";
      CHECK(rows[k].substr(0, head.size()) == head);
      // The last cell: every deviation active in the run, linked, or "none".
      const std::string ran = rows[k].substr(std::min(head.size(), rows[k].size()));
      const auto active = active_deviations(r.scenario);
      if (active.empty()) CHECK(ran == "none |");
      for (const ActiveDeviation& d : active)
        CHECK_THAT(ran, Catch::Contains(fmt::format("[{}](../{})", d.what, d.link)));
      first = false;
      ++k;
    };
    if (r.run)
      for (const Criterion& c : criteria())
        if (c.report && std::string(e.judged_as()) == c.experiment) {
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
  size_t opened = 0;
  for (const Experiment& e : experiments())
    if (e.group) {
      REQUIRE(opened < groups.size());
      CHECK(groups[opened++] == fmt::format("| **{}** | | | | |", e.group));
    }
  CHECK(opened == groups.size());
  CHECK(opened >= 1);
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
    const std::string& base = e.limits_of;
    INFO(e.name);
    CHECK_THAT(limits, Catch::Contains(fmt::format("`{}/`, `{}/`", base, e.name)));
    // The row is titled by the base experiment, a campaign with its number of seeds.
    const ExperimentResult* unlimited = nullptr;
    for (const ExperimentResult& u : results)
      if (u.experiment->name == base) unlimited = &u;
    REQUIRE(unlimited);
    CHECK_THAT(limits,
               Catch::Contains(fmt::format(
                   "| {} (`{}/`", unlimited->experiment->title(unlimited->scenario, 4), base)));
    if (e.campaign) CHECK_THAT(limits, Catch::Contains("Fig. 5 over 4 seeds"));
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

TEST_CASE("Each limits variant runs its base experiment's scenario with the limits applied",
          "[report][limits]") {
  int variants = 0;
  for (const Experiment& e : experiments()) {
    if (!is_limits_variant(e)) continue;
    ++variants;
    INFO(e.name);
    const Experiment& base = experiment(e.limits_of);
    CHECK(e.name == base.name + "_limits");
    CHECK(std::string(e.scenario) == base.scenario);
    CHECK(e.campaign == base.campaign);
    const Scenario with = experiment_scenario(e), without = experiment_scenario(base);
    CHECK(with.physical.enforce);
    CHECK_FALSE(without.physical.enforce);
    // Everything the base's options set is kept (fig3_no_integral: alpha = 0).
    CHECK(with.integral == without.integral);
    CHECK(with.events.size() == without.events.size());
    CHECK(with.model_error == without.model_error);
    CHECK(with.duration == without.duration);
    CHECK(e.title(with, 3) == base.title(without, 3) + ", limits on");
  }
  CHECK(variants == 6);
  CHECK_FALSE(experiment_scenario(experiment("fig3_no_integral_limits")).integral);
}

TEST_CASE("Each run's deviations from the paper come from its scenario, and paper_law removes them",
          "[report][deviations]") {
  auto ids = [](const Scenario& s) {
    std::vector<std::string> out;
    for (const ActiveDeviation& d : active_deviations(s)) out.push_back(d.id);
    return out;
  };
  using V = std::vector<std::string>;
  // The velocity experiments run the paper's law and set-up (Fig. 3's error is dynamic only,
  // as the paper's).
  CHECK(ids(experiment_scenario(experiment("fig2"))).empty());
  CHECK(ids(experiment_scenario(experiment("fig3"))).empty());
  CHECK(ids(experiment_scenario(experiment("fig3_no_integral"))).empty());
  // Fig. 4 runs with the anchor, the depth-limited c, the damping, the command bounds and W.
  const Scenario fig4 = experiment_scenario(experiment("fig4"));
  CHECK(ids(fig4) == V{"anchor", "compensation", "damping", "bounds", "W"});
  const Scenario fig5 = experiment_scenario(experiment("fig5"));
  CHECK(ids(fig5) == V{"anchor", "compensation", "damping", "warmup", "bounds", "W"});
  // The values are the scenario's.
  CHECK(active_deviations(fig4)[1].what == "c = min(1, 0.45 m / Z)");
  CHECK(active_deviations(fig5)[3].what == "5 s pose hold first");
  // The paper's law leaves only what the paper gives no law for (W) and the model error.
  Scenario law = fig5;
  paper_law(law);
  CHECK(ids(law) == V{"W"});
  CHECK(ids(experiment_scenario(experiment("fig4_paper_law"))) == V{"W"});
  CHECK(ids(experiment_scenario(experiment("campaign_paper_law_exact"))) == V{"W"});
  // Fig. 5's model error is dynamic and kinematic, as the paper's; the dynamic-only campaign
  // says it differs.
  CHECK(ids(experiment_scenario(experiment("campaign_dynamic_error"))) ==
        V{"anchor", "compensation", "damping", "warmup", "bounds", "W", "model_error"});
  // Every deviation on at once: paper_law removes each removable one (none is forgotten).
  Scenario all = fig5;
  runtime::VisualServoOptions& o = all.visual_servo.options;
  o.fast_compensation = true, o.secondary_gain = 1, o.omega_compensation = 0.5;
  o.gain.law = runtime::AdaptiveGain::Law::exponential;
  all.gains_preset = "tuned.yaml";
  all.kinematic_error = KinematicError{};  // a dynamic error alone deviates from Fig. 5's
  all.payload_estimator.enabled = all.payload_estimator.use = true;
  CHECK(ids(all).size() == deviations().size());
  paper_law(all);
  for (const ActiveDeviation& d : active_deviations(all))
    for (const Deviation& t : deviations())
      if (std::string(t.id) == d.id) CHECK_FALSE(t.removable);
  CHECK(ids(all) == V{"W", "gains", "model_error"});
  // The paper-law rows are judged by the criteria of the run they restate.
  CHECK(std::string(experiment("fig4_paper_law").judged_as()) == "fig4");
  CHECK(std::string(experiment("fig4").judged_as()) == "fig4");
}

TEST_CASE("Fig. 4's reach row says when the error never got below the tolerance", "[report]") {
  const Criterion& reach = criterion("fig4.reach");
  const Experiment* fig4 = nullptr;
  for (const Experiment& e : experiments())
    if (e.name == "fig4") fig4 = &e;
  REQUIRE(fig4);
  const Scenario s = experiment_scenario(*fig4);
  REQUIRE(s.visual_servo.tolerance > 1e-5);
  Summary m;
  VisualServoMetrics v;
  v.initial_distance = 4.77, v.error3d_start = 4.45, v.error3d_end = 4.87;
  v.time_to_tolerance = std::numeric_limits<double>::quiet_NaN();
  m.visual_servo = v;
  const Verdict never = reach.judge(s, m);
  CHECK_FALSE(never.met);
  CHECK(never.measured.find("never below") != std::string::npos);
  CHECK(never.measured.find("nan") == std::string::npos);

  m.visual_servo->error3d_end = 1e-5;
  m.visual_servo->time_to_tolerance = 12.3;
  const Verdict reached = reach.judge(s, m);
  CHECK(reached.met);
  CHECK(reached.measured.find("from t = 12.3 s") != std::string::npos);
}

// The visual-servo tuning: the visual cost against a hand computation from a logged run, the
// servo's options as tuning variables (they change the run, and the tuned scenario file reads
// back with them), and the one-line errors of bad jobs.
#include "sim/criteria.hpp"
#include "sim/metrics.hpp"
#include "sim/scenario.hpp"
#include "sim/simulation.hpp"
#include "sim/tune/job.hpp"
#include "sim/tune/objective.hpp"
#include "sim/tune/validation.hpp"
#include "sim/tune/visual_cost.hpp"
#include "sim/tune/visual_report.hpp"

#include "support/job_errors.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

using namespace ars::tune;
using ars::test::error_of;
using Catch::Matchers::Contains;

namespace {

const std::string kFig5 = ARS_SOURCE_DIR "/scenarios/fig5_visual_servo_robust.yaml";
const std::string kFig3 = ARS_SOURCE_DIR "/scenarios/fig3_velocity_robust.yaml";

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Fig. 5 shortened: 5 s of warm-up and 15 s of servo, the final window 5 s.
ars::sim::Scenario short_fig5(std::uint64_t seed, double duration = 20) {
  ars::sim::Scenario s = ars::sim::load_scenario(kFig5);
  s.duration = duration;
  s.seed = seed;
  return s;
}

std::string job(const std::string& scenario, const std::string& vary,
                const std::string& extra = "") {
  return "name: t\nscenarios: [" + scenario +
         "]\ntraining: {seeds: [1, 2]}\nheld_out: {seeds: [3]}\nvary: " + vary + "\n" + extra;
}

}  // namespace

TEST_CASE("the visual cost is the hand computation from the run's log", "[visual_cost]") {
  ars::sim::Scenario s = short_fig5(7, 40);
  s.visual_servo.tolerance = 0.5;  // reached after about 28 s of servo: time_to_tolerance is finite
  ars::sim::Simulation sim(s);
  sim.run();
  REQUIRE_FALSE(sim.outcome().diverged);
  VisualCostOptions o;
  o.levels = {0.5, 0.05, 0.001};
  o.time_weight = 0.3;
  o.rms_weight = 2;
  o.softness = 0.2;
  const VisualRunCost v = visual_run_cost(sim, o);
  REQUIRE(v.present);

  // By hand, from the per-point 3D errors of the log (not the err3d_max column).
  const ars::sim::Log& log = sim.log();
  const size_t t_col = log.column("t");
  const ars::sim::LogGroup& err = log.group("err3d");
  const double end = sim.outcome().end_time, start = s.visual_servo.warmup;
  double sum2 = 0;
  long n2 = 0;
  std::vector<double> soft(3, 0), last(3, -1);
  for (size_t r = 0; r < log.rows(); ++r) {
    const double t = log.at(r, t_col);
    double e = 0;
    for (size_t i = 0; i < err.width; ++i) e = std::max(e, log.at(r, err[i]));
    if (t >= end - s.visual_servo.final_window)
      for (size_t i = 0; i < err.width; ++i) sum2 += std::pow(log.at(r, err[i]), 2), ++n2;
    if (t < start - 1e-9) continue;
    for (int l = 0; l < 3; ++l) {
      // sigma(ln(e / l) / s) written as 1 / (1 + (l / e)^(1 / s)).
      if (r + 1 < log.rows())
        soft[l] += (log.at(r + 1, t_col) - t) / (1 + std::pow(o.levels[l] / e, 1 / o.softness));
      if (e >= o.levels[l]) last[l] = t;
    }
  }
  const double rms = std::sqrt(sum2 / static_cast<double>(n2));
  CHECK(v.rms_final == Approx(rms).epsilon(1e-12));
  CHECK(v.tolerance == 0.5);
  CHECK(v.servo_time == Approx(end - start));
  for (int l = 0; l < 3; ++l) {
    CHECK(v.soft_time[l] == Approx(soft[l]).epsilon(1e-9));
    if (last[l] < end - 1e-9)
      CHECK(v.time_to[l] == Approx(last[l] < 0 ? 0 : last[l] - start));
    else
      CHECK(std::isnan(v.time_to[l]));
  }
  // The 3D error falls from metres: the largest level is reached, the smallest is not.
  INFO("time to levels " << v.time_to[0] << " " << v.time_to[1] << ", rms " << v.rms_final);
  CHECK(std::isfinite(v.time_to[0]));
  CHECK(v.time_to[0] > 0);
  CHECK(std::isnan(v.time_to[2]));
  CHECK(v.soft_time[2] == Approx(end - start).epsilon(0.01));
  CHECK(v.soft_time[0] < v.soft_time[1]);
  const double J = 2 * std::pow(rms / 0.5, 2) + 0.3 * (soft[0] + soft[1] + soft[2]) / (end - start);
  CHECK(v.cost == Approx(J).epsilon(1e-9));

  // One source per criterion: the summary's time to its tolerance, and fig5.positioned.
  const ars::sim::Summary summary = ars::sim::compute_summary(sim);
  CHECK(v.time_to[0] == Approx(summary.visual_servo->time_to_tolerance));
  CHECK(v.positioned == (rms < 0.5));
  CHECK(v.positioned == ars::sim::criterion("fig5.positioned").judge(s, summary).met);

  // The smooth "above" share: 1/2 at the level, sigma(1) one softness above it.
  CHECK(soft_above(0.01, 0.01, 0.1) == Approx(0.5));
  CHECK(soft_above(0.01 * std::exp(0.1), 0.01, 0.1) == Approx(1 / (1 + std::exp(-1.0))));
  CHECK(soft_above(1e-9, 0.01, 0.1) < 1e-30);
}

TEST_CASE("the campaign engine carries a visual cost bit for bit", "[visual_cost]") {
  const std::vector<ars::sim::Scenario> runs = {short_fig5(3, 12), short_fig5(4, 12)};
  const std::vector<RunCost> a = simulate_costs(runs, -1, 2);
  REQUIRE(a.size() == 2);
  for (size_t i = 0; i < 2; ++i) {
    const RunCost b = simulate_cost(runs[i]);
    REQUIRE(a[i].visual.present);
    CHECK(a[i].cost == b.cost);
    CHECK(a[i].cost == b.visual.cost);
    CHECK(a[i].visual.rms_final == b.visual.rms_final);
    CHECK(a[i].visual.positioned == b.visual.positioned);
    REQUIRE(a[i].visual.soft_time.size() == 2);
    CHECK(a[i].visual.soft_time[1] == b.visual.soft_time[1]);
    for (size_t l = 0; l < 2; ++l)  // NaN (never reached) carried as NaN
      CHECK((a[i].visual.time_to[l] == b.visual.time_to[l] ||
             (std::isnan(a[i].visual.time_to[l]) && std::isnan(b.visual.time_to[l]))));
  }
  // A run without a servo has no visual part, and its cost stays the tracking cost.
  ars::sim::Scenario f3 = ars::sim::load_scenario(kFig3);
  f3.duration = 4;
  const RunCost c = simulate_cost(f3);
  CHECK_FALSE(c.visual.present);
  CHECK(c.cost > 0);
}

TEST_CASE("vary on a visual-servo option changes the run", "[visual_cost]") {
  const Job j =
      parse_job(job(kFig5,
                    "{lambda_max: [0.2, 5], beta: [0.02, 1], position_anchor: [1, 50], "
                    "error_half: [0.05, 2], floor: [0.005, 0.2], lambda_min: [0.001, 0.05], "
                    "limit_margin: [0.01, 0.2]}"),
                "j.yaml");
  REQUIRE(j.variables.size() == 7);
  CHECK(j.start.servo);
  CHECK(j.start.visual.gain.lambda_max == 1);
  for (const GainVariable& v : j.variables) {
    CHECK(v.kind == GainVariable::Kind::servo);
    // Each name maps to its own option: setting it moves that option alone.
    GainSet g = j.start;
    v.set(g, 0.0123);
    CHECK(v.get(g) == 0.0123);
    ars::sim::Scenario s = j.scenarios[0];
    apply(g, s);
    int changed = 0;
    for (const ServoParameter& p : servo_parameters())
      changed += p.get(s.visual_servo.options) != p.get(j.scenarios[0].visual_servo.options);
    CHECK(changed == 1);
    CHECK(v.name() == GainVariable::parse(v.name())->name());
  }
  // The same options give the same run bit for bit; lambda_max x 1.5 gives another.
  TrackingObjective objective({short_fig5(11, 15)}, -1, 2, {}, j.cost);
  GainSet faster = j.start;
  j.variables[0].set(faster, 1.5);
  const std::vector<double> c = objective({j.start, faster, j.start});
  REQUIRE(std::isfinite(c[0]));
  CHECK(c[0] == c[2]);
  CHECK(std::abs(c[1] - c[0]) > 1e-3 * c[0]);
  const std::vector<RunCost> a = objective.runs(j.start), b = objective.runs(faster);
  CHECK(a[0].visual.rms_final != b[0].visual.rms_final);
  // The controller's gains still reach the run: the servo's options do not replace them.
  GainSet stiff = j.start;
  stiff.outer.k1 = 1.5;
  CHECK(objective({stiff})[0] != c[0]);
}

TEST_CASE("the tuned scenario file carries the servo's options", "[visual_cost]") {
  const ars::sim::Scenario s = ars::sim::load_scenario(kFig5);
  GainSet g = GainSet::of(s);
  g.visual.gain.lambda_max = 0.8125;
  g.visual.gain.beta = 0.3;
  g.visual.weights.floor = 0.01;
  g.visual.position_anchor = 20;
  const std::string text = slurp(kFig5);
  const std::string out = tuned_servo_text(text, "t.yaml", g);
  const ars::sim::Scenario t = ars::sim::parse_scenario(out, "t.yaml");
  CHECK(t.visual_servo.options.gain.lambda_max == 0.8125);
  CHECK(t.visual_servo.options.gain.beta == 0.3);
  CHECK(t.visual_servo.options.weights.floor == 0.01);
  CHECK(t.visual_servo.options.position_anchor == 20);
  CHECK(t.visual_servo.options.gain.lambda_min == s.visual_servo.options.gain.lambda_min);
  CHECK(t.visual_servo.tolerance == s.visual_servo.tolerance);
  CHECK_THAT(out, Contains("# 1/s: joint rates"));  // comments kept
  // A changed option the file does not set cannot be written: named, not dropped.
  std::string without = text;
  const size_t at = without.find("  position_anchor:");
  REQUIRE(at != std::string::npos);
  without.erase(at, without.find('\n', at) - at + 1);
  CHECK_THROWS_WITH(tuned_servo_text(without, "t.yaml", g), Contains("'position_anchor'"));
}

TEST_CASE("a visual-servo run that misses the criterion fails the validation", "[visual_cost]") {
  RunCost r;
  r.cost = 1;
  r.visual.present = true;
  r.visual.positioned = false;
  CHECK(failure_causes(r, 0).not_positioned);
  CHECK(failure_causes(r, 0).any());
  CHECK(failure_causes(r, 0).text() == "not positioned");
  r.visual.positioned = true;
  CHECK_FALSE(failure_causes(r, 0).any());
  const ValidationStats st = validation_stats({r, r}, {1, 2});
  CHECK(st.failures == 0);
}

TEST_CASE("bad visual-servo jobs fail with one line", "[visual_cost]") {
  const std::string unknown = error_of(job(kFig5, "{lambda_mx: [0.2, 5]}"));
  CHECK_THAT(unknown, Contains("j.yaml:") && Contains("vary") && Contains("'lambda_mx'") &&
                          Contains("lambda_max") && Contains("position_anchor"));
  const std::string no_servo = error_of(job(kFig3, "{lambda_max: [0.2, 5]}"));
  CHECK_THAT(no_servo, Contains("'lambda_max'") && Contains("fig3_velocity_robust") &&
                           Contains("no visual_servo"));
  const std::string no_camera =
      error_of(job(kFig3, "{k1: [1, 10]}", "cost: {visual: {rms_weight: 1}}\n"));
  CHECK_THAT(no_camera, Contains("cost.visual") && Contains("without visual_servo"));
  // lambda_max below the scenario's lambda_min (0.01): the servo would refuse the run.
  const std::string low = error_of(job(kFig5, "{lambda_max: [0.001, 0.005]}"));
  CHECK_THAT(low, Contains("vary.lambda_max") && Contains("lambda_min"));
  const std::string crossing =
      error_of(job(kFig5, "{lambda_max: [0.05, 5], lambda_min: [0.001, 0.1]}"));
  CHECK_THAT(crossing, Contains("together") && Contains("lambda_min"));
  const std::string level =
      error_of(job(kFig5, "{beta: [0.02, 1]}", "cost: {visual: {levels: [0.01, -1]}}\n"));
  CHECK_THAT(level, Contains("levels") && Contains("> 0"));
  const std::string key = error_of(job(kFig5, "{beta: [0.02, 1]}", "cost: {visual: {rms: 1}}\n"));
  CHECK_THAT(key, Contains("rms"));
  for (const std::string& m : {unknown, no_servo, no_camera, low, crossing, level, key})
    CHECK(m.find('\n') == std::string::npos);
}

TEST_CASE("the shipped visual-servo job loads", "[visual_cost]") {
  const Job j = load_job(ARS_SOURCE_DIR "/jobs/tune_fig5.yaml");
  CHECK(j.name == "tune_fig5");
  REQUIRE(j.scenarios.size() == 1);
  CHECK(j.scenarios[0].visual_servo.enabled);
  CHECK(j.validation.seeds.size() >= 100);
  CHECK(j.gradient.threads == 1);
  for (std::uint64_t s : j.validation.seeds) {
    CHECK(std::find(j.training_seeds.begin(), j.training_seeds.end(), s) == j.training_seeds.end());
    CHECK(std::find(j.held_out_seeds.begin(), j.held_out_seeds.end(), s) == j.held_out_seeds.end());
  }
  for (const GainVariable& v : j.variables) CHECK(v.kind == GainVariable::Kind::servo);
}

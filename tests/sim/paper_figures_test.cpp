// What the paper's velocity-control runs must show, measured on the experiments of
// `ars reproduce` (sim/reproduce.cpp) exactly as they run there, judged by the criteria table
// (sim/criteria.cpp) that REPORT.md uses. Criteria this model and the paper's gains do not
// meet yet run at full strength as expected failures ([!shouldfail]): they pass while the
// criterion fails and fail when it starts being met; the reasons are in docs/closed-loop.md
// ("What the runs show").
#include "criteria_helpers.hpp"
#include "sim/metrics.hpp"
#include "sim/reproduce.hpp"
#include "sim/simulation.hpp"

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include <cmath>
#include <set>

using namespace ars::sim;
using ars::sim::testing::check_criterion;
using ars::sim::testing::expect_unmet;

namespace {
struct Run {
  Scenario scenario;
  Summary summary;
  Outcome outcome;
};
Run run(const char* name) {
  const Scenario s = experiment_scenario(experiment(name));
  Simulation sim(s);
  sim.run();
  return {s, compute_summary(sim), sim.outcome()};
}
const Run& fig2() {
  static const Run r = run("fig2");
  return r;
}
const Run& fig3() {
  static const Run r = run("fig3");
  return r;
}
const Run& fig3_no_integral() {
  static const Run r = run("fig3_no_integral");
  return r;
}
const ChannelEventMetrics& channel(const Run& r, const std::string& name) {
  for (const auto& c : r.summary.events.at(0).channels)
    if (c.name == name) return c;
  throw std::out_of_range(name);
}
}  // namespace

TEST_CASE("Fig. 2: after 2 s every channel's RMS error is below 2% of its amplitude",
          "[paper][fig2]") {
  REQUIRE_FALSE(fig2().outcome.diverged);
  REQUIRE(fig2().summary.channels.size() == 9);
  for (const ChannelMetrics& c : fig2().summary.channels) {
    INFO(c.name << ": rms " << c.rms << " " << c.unit << ", " << 100 * c.rms_fraction << "% of "
                << c.amplitude);
    CHECK(c.amplitude > 0);
  }
  check_criterion("fig2.tracking", fig2().scenario, fig2().summary);
}

TEST_CASE("Fig. 3: v_z dips at the grasp and the thrust settles m g higher", "[paper][fig3]") {
  REQUIRE_FALSE(fig3().outcome.diverged);
  // A dip (downwards), well beyond the 2% band of 0.01 m/s, soon after the grasp at 9 s.
  check_criterion("fig3.dip", fig3().scenario, fig3().summary);
  // 0.15 kg x 9.81 = 1.47 N; the windows are one v_z period apart, so the references' own
  // thrust variations cancel to a few hundredths of a newton.
  check_criterion("fig3.thrust", fig3().scenario, fig3().summary);
  // v_z comes back and stays within 2% of its amplitude (whatever the time it takes).
  check_criterion("fig3.no_offset", fig3().scenario, fig3().summary);
}

TEST_CASE("Fig. 3: v_z is back within 2% of its amplitude within 3 s",
          "[paper][fig3][!shouldfail]") {
  // Measured: 4.9 s. The outer loop's slowest pole with the paper's gains is -0.65 1/s
  // (s^4 + 13 s^3 + 49 s^2 + 65 s + 25); on the exact model the same step of weight needs 1.9 s
  // to re-enter the band, and the controller's mass (30% error: 1.57 kg for 2.19 kg) scales its
  // outer gains by 0.72; docs/closed-loop.md.
  const ChannelEventMetrics& vz = channel(fig3(), "v_z");
  INFO("v_z recovery time " << vz.recovery_time << " s");
  expect_unmet("fig3.vz_recovery", fig3().scenario, fig3().summary);
}

TEST_CASE("Fig. 3: the joint rates recover within 2% of their amplitudes within 3 s",
          "[paper][fig3][!shouldfail]") {
  // Measured: joint 1 recovers at once; joints 2-4 leave the 2% band again periodically (rms
  // after the grasp 2-8% of their amplitudes); joint 5 does not recover (excursions to 5 rad/s).
  // The 150 g at the end effector makes the wrist pitch inertia 20 times, and q1's twice, what
  // the controller's model has; the model-based law divides its effective gains by as much,
  // and the near-massless wrist roll (7.6e-8 kg m^2) is dragged by the others' unexpected
  // accelerations; docs/closed-loop.md.
  for (int j = 1; j <= 5; ++j) {
    const ChannelEventMetrics& q = channel(fig3(), "qdot_" + std::to_string(j));
    UNSCOPED_INFO(q.name << ": recovery " << q.recovery_time << " s, rms after " << q.rms_after);
  }
  expect_unmet("fig3.joint_recovery", fig3().scenario, fig3().summary);
}

TEST_CASE("Fig. 3's grasp metrics say which joints it disturbed, and the report row names each",
          "[paper][fig3][criteria]") {
  const Scenario& s = fig3().scenario;
  const EventMetrics& ev = fig3().summary.events.at(0);
  int disturbed = 0;
  for (const ChannelEventMetrics& c : ev.channels) {
    INFO(c.name << ": worst " << c.worst << ", outside " << c.outside_fraction);
    double amplitude = 0;
    for (const ChannelMetrics& t : fig3().summary.channels)
      if (t.name == c.name) amplitude = t.amplitude;
    const double band = s.metrics.tolerance * amplitude;
    // Disturbed iff the worst error within the recovery limit leaves the band.
    CHECK(c.disturbed == (std::abs(c.worst) > band));
    CHECK(c.outside_fraction >= 0);
    CHECK(c.outside_fraction <= 1);
    if (!c.disturbed && c.recovery_time == 0) CHECK(c.outside_fraction == 0);
    if (!c.recovered) CHECK(c.outside_fraction > 0);
    CHECK(std::isfinite(c.mean_before));
    if (c.name.rfind("qdot_", 0) == 0 && c.disturbed) ++disturbed;
  }
  const Verdict v = criterion("fig3.joint_recovery").judge(s, fig3().summary);
  INFO(v.measured);
  CHECK_THAT(v.measured, Catch::Matchers::Contains("disturbed joints back"));
  CHECK_THAT(v.measured, Catch::Matchers::Contains(fmt::format("of {} disturbed", disturbed)));
  for (int j = 1; j <= 5; ++j)
    CHECK_THAT(v.measured, Catch::Matchers::Contains("qdot_" + std::to_string(j) + " "));
}

TEST_CASE("Fig. 3 without the integral terms: a lasting offset", "[paper][fig3]") {
  REQUIRE_FALSE(fig3_no_integral().outcome.diverged);
  const ChannelEventMetrics& with = channel(fig3(), "v_z");
  const ChannelEventMetrics& without = channel(fig3_no_integral(), "v_z");
  INFO("mean v_z error after the grasp: with " << with.mean_after << ", without "
                                               << without.mean_after);
  // alpha = 0 leaves delta1 = -(g/k1)(m_true/m_model - 1) ~ -1.3 m/s: beyond 100 times the 2%
  // band, and not recovered.
  check_criterion("fig3_no_integral.offset", fig3_no_integral().scenario,
                  fig3_no_integral().summary);
  CHECK(std::abs(with.mean_after) < 0.01 * std::abs(without.mean_after));
  // The offset is there before the grasp already (the model's mass is wrong by 30%), and the
  // grasp's 150 g adds to it in the same direction: the row gives both.
  INFO("before the grasp: with " << with.mean_before << ", without " << without.mean_before);
  CHECK(without.mean_before < 0);
  CHECK(without.mean_after < without.mean_before);
  CHECK(std::abs(with.mean_before) < 0.05 * std::abs(without.mean_before));
  const Verdict v = criterion("fig3_no_integral.offset")
                        .judge(fig3_no_integral().scenario, fig3_no_integral().summary);
  CHECK_THAT(v.measured, Catch::Matchers::Contains("after the grasp") &&
                             Catch::Matchers::Contains("before it"));
}

TEST_CASE("the criteria table and the experiment list agree", "[paper][criteria]") {
  std::set<std::string> ids;
  for (const Criterion& c : criteria()) {
    INFO(c.id);
    CHECK(ids.insert(c.id).second);
    CHECK_NOTHROW(experiment(c.experiment));
    CHECK_FALSE(experiment(c.experiment).campaign);  // criteria judge single runs
    // The id names its experiment.
    CHECK(std::string(c.id).rfind(std::string(c.experiment) + ".", 0) == 0);
  }
  std::set<std::string> names;
  for (const Experiment& e : experiments()) CHECK(names.insert(e.name).second);
  CHECK_THROWS_WITH(criterion("fig9.flight"), "no criterion 'fig9.flight'");
  CHECK_THROWS_WITH(experiment("fig9"), "no experiment 'fig9'");
}

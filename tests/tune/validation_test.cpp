// The Monte Carlo check after tuning: conditions replace what they say, the statistics of a set
// of runs, the same gains on the same fresh seeds give the same distribution, and the job's
// `validation:` keys (fresh seeds only).
#include "sim/tune/validation.hpp"

#include "sim/tune/job.hpp"
#include "sim/physical_limits.hpp"
#include "sim/simulation.hpp"

#include "support/job_errors.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

using namespace ars::tune;
using ars::test::error_of;
using Catch::Matchers::Contains;
using Catch::Matchers::WithinRel;

namespace {

std::string job_text(const std::string& validation) {
  return "name: t\n"
         "scenarios: [" ARS_SOURCE_DIR
         "/scenarios/fig3_velocity_robust.yaml]\n"
         "training: {seeds: [1, 2]}\n"
         "held_out: {seeds: [3]}\n"
         "vary: {k1: [1, 10]}\n" +
         validation;
}

}  // namespace

TEST_CASE("a validation condition replaces the payload, the model error and the noise",
          "[validation]") {
  ars::sim::Scenario s =
      ars::sim::load_scenario(ARS_SOURCE_DIR "/scenarios/fig3_velocity_robust.yaml");
  s.events.push_back({12, 0.05});  // 0.15 + 0.05 = 0.2 kg in all
  ValidationCondition c;
  c.payload_mass = 0.25;
  const ars::sim::Scenario p = c.apply(s);
  REQUIRE(p.events.size() == 2);
  CHECK_THAT(p.events[0].mass + p.events[1].mass, WithinRel(0.25, 1e-12));
  CHECK_THAT(p.events[0].mass / p.events[1].mass, WithinRel(3.0, 1e-12));  // shares kept
  CHECK(p.model_error == s.model_error);
  c = {};
  c.model_error = 0.2;
  ars::sim::SensorNoise n;
  n.velocity = 0.01;
  c.noise = n;
  const ars::sim::Scenario m = c.apply(s);
  CHECK(m.model_error == 0.2);
  CHECK(m.noise.velocity == 0.01);
  CHECK(m.events[0].mass == s.events[0].mass);
}

TEST_CASE("validation statistics: failures, sorted costs and quantiles", "[validation]") {
  std::vector<RunCost> runs(5);
  const double j[5] = {4, 1, 3, 2, 0};
  for (int i = 0; i < 5; ++i) runs[i].cost = j[i];
  runs[4].diverged = true, runs[4].cost = std::nan("");
  const ValidationStats st = validation_stats(runs, {10, 11, 12, 13, 14});
  CHECK(st.runs == 5);
  CHECK(st.failures == 1);
  REQUIRE(st.failed_seeds.size() == 1);
  CHECK(st.failed_seeds[0] == 14);
  CHECK(st.costs == std::vector<double>{1, 2, 3, 4});
  CHECK(st.median == 2.5);  // between the 2nd and 3rd of 4
  CHECK_THAT(st.p90, WithinRel(3.7, 1e-12));
  CHECK(st.worst == 4);
}

TEST_CASE("the same gains on the same fresh seeds give the same distribution", "[validation]") {
  ars::sim::Scenario s =
      ars::sim::load_scenario(ARS_SOURCE_DIR "/scenarios/fig3_velocity_robust.yaml");
  s.duration = 3;
  ValidationOptions o;
  o.seeds = {500, 501};
  o.conditions = {{"nominal", {}, {}, {}}, {"20% model error", {}, 0.2, {}}};
  const ValidationResult r = validate({s}, o, s.gains, s.gains, 1, 2, nullptr);
  REQUIRE(r.rows.size() == 2);
  // 2 seeds x 2 conditions x 2 gain sets, and the nominal condition's best, median and worst
  // runs of each gain set simulated again for their time responses.
  CHECK(r.simulations == 8 + 6);
  REQUIRE(r.responses.size() == 6);
  for (const TimeResponse& tr : r.responses) {
    const ValidationStats& st = tr.tuned ? r.rows[0].tuned : r.rows[0].start;
    // The run simulated again is the campaign's run: the same J, the rank it was picked at.
    const double expected = tr.label == std::string("best") ? st.costs.front() : st.costs.back();
    if (tr.label != std::string("median")) CHECK(tr.cost == expected);
    CHECK(std::find(o.seeds.begin(), o.seeds.end(), tr.seed) != o.seeds.end());
    REQUIRE_FALSE(tr.t.empty());
    CHECK(tr.t.size() == tr.tracking.size());
    CHECK(tr.t.back() == Approx(2.99).margin(0.011));
  }
  for (const ValidationRow& w : r.rows) {
    CHECK(w.start.runs == 2);
    CHECK(w.start.costs == w.tuned.costs);
    CHECK(w.start.failures == 0);
  }
  // Another model error is another run: the costs differ.
  CHECK(r.rows[0].start.costs != r.rows[1].start.costs);
}

TEST_CASE("validation seeds must be fresh, conditions strict", "[validation][job]") {
  const Job job = parse_job(job_text("validation:\n  seeds: {first: 100, count: 3}\n  "
                                     "conditions: [{name: heavy, payload_mass: 0.25}]\n"),
                            "j.yaml");
  CHECK(job.validation.seeds == std::vector<std::uint64_t>{100, 101, 102});
  REQUIRE(job.validation.conditions.size() == 2);
  CHECK(job.validation.conditions[0].name == "nominal");
  CHECK(job.validation.conditions[1].payload_mass == 0.25);
  CHECK_THAT(error_of(job_text("validation: {seeds: {first: 2, count: 3}}\n")),
             Contains("expected fresh seeds, found 2 in training.seeds"));
  CHECK_THAT(error_of(job_text("validation: {seeds: {first: 3, count: 1}}\n")),
             Contains("expected fresh seeds, found 3 in held_out.seeds"));
  CHECK_THAT(error_of(job_text("validation: {seeds: {first: 9, count: 1}, conditions: "
                               "[{name: x, mass: 1}]}\n")),
             Contains("unknown key 'mass'"));
}

TEST_CASE("limit violations are failures by cause and the cost counts while the run lasted",
          "[validation]") {
  std::vector<RunCost> runs(6);
  for (int i = 0; i < 6; ++i) runs[i].cost = i + 1;
  runs[1].limits.joints_beyond_position = 1;
  runs[2].limits.joints_beyond_velocity = 2;
  runs[3].limits.joints_at_effort = 1;
  runs[4].limits.rotors_saturated_s = 0.02;
  runs[5].diverged = true, runs[5].cost = std::nan("");
  runs[5].limits.joints_beyond_velocity = 1;
  const ValidationStats strict = validation_stats(runs, {0, 1, 2, 3, 4, 5});
  CHECK(strict.failures == 5);
  CHECK(strict.diverged == 1);
  CHECK(strict.joint_position == 1);
  CHECK(strict.joint_velocity == 2);  // runs 2 and 5
  CHECK(strict.joint_effort == 1);
  CHECK(strict.rotor_saturation == 1);
  CHECK(strict.failed_seeds == std::vector<std::uint64_t>{1, 2, 3, 4, 5});
  CHECK(strict.failed_causes[4] == "diverged, joint velocity");
  // The runs that broke a limit but did not diverge still have a cost.
  CHECK(strict.costs == std::vector<double>{1, 2, 3, 4, 5});
  // 20 ms of saturation within a 50 ms tolerance is no failure.
  const ValidationStats tolerant = validation_stats(runs, {0, 1, 2, 3, 4, 5}, 0.05);
  CHECK(tolerant.failures == 4);
  CHECK(tolerant.rotor_saturation == 0);
}

TEST_CASE("a run whose joint passes its stop counts it, through the campaign engine too",
          "[validation]") {
  // Fig. 3 with the paper's gains at seed 1001: the wrist (q5) drifts past its +-2.79 rad stop
  // after the grasp (the limits are measured, not applied). The check against the log: q5's
  // largest |q| against the description's limit, read here and not from the metrics.
  ars::sim::Scenario s =
      ars::sim::load_scenario(ARS_SOURCE_DIR "/scenarios/fig3_velocity_robust.yaml");
  s.seed = 1001;
  ars::sim::Simulation sim(s);
  sim.run();
  const ars::sim::JointLimits limits(sim.plant().kernels());
  const ars::sim::Log& log = sim.log();
  const ars::sim::LogGroup& q = log.group("q");
  int beyond = 0;
  for (int j = 0; j < static_cast<int>(q.width); ++j) {
    double lo = 1e9, hi = -1e9;
    for (size_t r = 0; r < log.rows(); ++r)
      lo = std::min(lo, log.at(r, q[static_cast<size_t>(j)])),
      hi = std::max(hi, log.at(r, q[static_cast<size_t>(j)]));
    beyond += (hi > limits.upper(j) + 1e-9 || lo < limits.lower(j) - 1e-9) ? 1 : 0;
  }
  REQUIRE(beyond >= 1);
  const RunLimits l = run_limits(sim);
  CHECK(l.joints_beyond_position == beyond);
  const std::vector<RunCost> viaengine = simulate_costs({s}, -1, 1);
  CHECK(viaengine[0].limits.joints_beyond_position == beyond);
  CHECK(viaengine[0].limits.peak_rate_ratio == l.peak_rate_ratio);
  CHECK(failure_causes(viaengine[0], 0).joint_position);
  CHECK_FALSE(failure_causes(viaengine[0], 0).diverged);
}

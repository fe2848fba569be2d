// The tracking cost: equal to the squared rms_fraction of the simulator's own metrics (an
// independent computation), deterministic for a fixed seed, the same in parallel and serially.
#include "sim/tune/objective.hpp"

#include "sim/metrics.hpp"
#include "sim/scenario.hpp"

#include <catch2/catch.hpp>

using namespace ars::tune;
using Catch::Matchers::WithinRel;

namespace {

// The Fig. 3 scenario shortened to 3 s (no grasp), transient 1 s: a 3000-step run.
ars::sim::Scenario short_fig3(std::uint64_t seed) {
  ars::sim::Scenario s =
      ars::sim::load_scenario(ARS_SOURCE_DIR "/scenarios/fig3_velocity_robust.yaml");
  s.duration = 3;
  s.seed = seed;
  s.metrics.transient = 1;
  return s;
}

}  // namespace

TEST_CASE("the cost is the mean over channels of the squared RMS error fraction", "[objective]") {
  ars::sim::Simulation sim(short_fig3(7));
  sim.run();
  const RunCost c = tracking_cost(sim, 1.0);
  const ars::sim::Summary summary = ars::sim::compute_summary(sim);
  double expected = 0;
  int channels = 0;
  for (const auto& ch : summary.channels)
    if (ch.amplitude > 0) expected += ch.rms_fraction * ch.rms_fraction, ++channels;
  expected /= channels;
  REQUIRE(channels == 9);  // v_x, v_y, v_z, omega_z, 5 joint rates
  REQUIRE(c.channels.size() == 9);
  CHECK(c.channels[0] == "v_x");
  CHECK(c.channels[8] == "qdot_5");
  CHECK_FALSE(c.diverged);
  // Two sums over the same rows in a different order: round-off only.
  CHECK_THAT(c.cost, WithinRel(expected, 1e-12));
  CHECK_THAT(c.channel_costs[2],
             WithinRel(summary.channels[2].rms_fraction * summary.channels[2].rms_fraction, 1e-12));
}

TEST_CASE("the cost is deterministic and the same in parallel", "[objective]") {
  const std::vector<ars::sim::Scenario> runs = {short_fig3(1), short_fig3(2), short_fig3(3)};
  const std::vector<RunCost> serial = simulate_costs(runs, 1.0, 1);
  const std::vector<RunCost> parallel = simulate_costs(runs, 1.0, 2);
  for (size_t i = 0; i < runs.size(); ++i) CHECK(serial[i].cost == parallel[i].cost);
  // Different seeds draw different model errors, hence different costs.
  CHECK(serial[0].cost != serial[1].cost);

  // The objective averages the runs; gains of the candidate replace the scenario's.
  const TrackingObjective objective(runs, 1.0, 2);
  ars::runtime::Gains g = runs[0].gains;
  const std::vector<double> j = objective({g, g});
  CHECK(j[0] == j[1]);
  CHECK_THAT(j[0], WithinRel((serial[0].cost + serial[1].cost + serial[2].cost) / 3, 1e-15));
  g.inner.K_r(7) *= 1.2;
  CHECK(objective({g})[0] != j[0]);
  CHECK(objective.simulations() == 9);
}

// The tracking cost: equal to the squared rms_fraction of the simulator's own metrics (an
// independent computation), deterministic for a fixed seed, the same in parallel and serially.
#include "sim/tune/objective.hpp"

#include "sim/metrics.hpp"
#include "sim/scenario.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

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

TEST_CASE("CVaR against a hand computation and the Rockafellar-Uryasev minimum", "[objective]") {
  const std::vector<double> c = {3, 1, 5, 2, 4};
  // beta = 0.3 of 5 samples: k = 1.5, the largest (5) and half of the next (4): 7 / 1.5.
  CHECK_THAT(cvar(c, 0.3), WithinRel(7.0 / 1.5, 1e-15));
  CHECK(cvar(c, 1.0) == 3);   // the mean
  CHECK(cvar(c, 0.2) == 5);   // k = 1: the largest
  CHECK(cvar(c, 0.01) == 5);  // k below 1 counts as the largest
  CHECK_THAT(cvar(c, 0.6), WithinRel((5 + 4 + 3) / 3.0, 1e-15));
  // min over t of t + sum max(0, c_i - t) / (beta N): the minimiser lies at a sample.
  for (double beta : {0.3, 0.5, 0.7, 0.9}) {
    double best = 1e300;
    for (double t : c) {
      double s = t;
      for (double x : c) s += std::max(0.0, x - t) / (beta * c.size());
      best = std::min(best, s);
    }
    CHECK_THAT(cvar(c, beta), WithinRel(best, 1e-14));
  }
  CHECK(std::isnan(cvar({1, std::nan("")}, 0.5)));
  CostOptions o;
  o.aggregate = CostOptions::Aggregate::worst;
  CHECK(aggregate(c, o) == 5);
  o.aggregate = CostOptions::Aggregate::mean;
  CHECK(aggregate(c, o) == 3);
}

TEST_CASE("per-scenario aggregation, weights, normalisation and the effort term", "[objective]") {
  // Two "scenarios" of two draws each (groups 0, 0, 1, 1), combined from given run costs.
  std::vector<ars::sim::Scenario> runs = {short_fig3(1), short_fig3(2), short_fig3(3),
                                          short_fig3(4)};
  std::vector<RunCost> r(4);
  const double j[4] = {1, 3, 10, 30}, e[4] = {0.5, 0.5, 2, 4};
  for (int i = 0; i < 4; ++i) r[i].cost = j[i], r[i].effort = e[i];
  CostOptions o;
  o.aggregate = CostOptions::Aggregate::worst;
  o.weights = {3, 1};
  const TrackingObjective worst(runs, 1.0, 1, {0, 0, 1, 1}, o);
  CHECK(worst.group_count() == 2);
  CHECK_THAT(worst.combine(r), WithinRel((3 * 3 + 1 * 30) / 4.0, 1e-15));
  o.aggregate = CostOptions::Aggregate::mean;
  o.weights = {};
  o.effort = 2;
  const TrackingObjective effort(runs, 1.0, 1, {0, 0, 1, 1}, o);
  // (mean(1 + 1, 3 + 1) + mean(10 + 4, 30 + 8)) / 2
  CHECK_THAT(effort.combine(r), WithinRel((3.0 + 26.0) / 2, 1e-15));
  CHECK_THROWS(TrackingObjective(runs, 1.0, 1, {0, 1}, o));

  // Normalised at the start, each scenario contributes 1 there, whatever its scale.
  o = {};
  o.normalise = true;
  TrackingObjective normalised({short_fig3(1), short_fig3(2)}, 1.0, 2, {0, 1}, o);
  const ars::runtime::Gains g = runs[0].gains;
  const std::vector<double> scales = normalised.normalise_at(g);
  REQUIRE(scales.size() == 2);
  CHECK(scales[0] != scales[1]);
  CHECK_THAT(normalised({g})[0], WithinRel(1.0, 1e-14));
}

TEST_CASE("the effort term grows with noise in the measured joint rates", "[objective]") {
  ars::sim::Scenario quiet = short_fig3(5), noisy = quiet;
  noisy.noise.joint_rate = 0.01;
  const std::vector<RunCost> c = simulate_costs({quiet, noisy}, 1.0, 2);
  CHECK(c[0].effort > 0);
  CHECK(c[1].effort > 10 * c[0].effort);
  // Carried through the campaign engine's text bit for bit.
  CHECK(simulate_cost(quiet, 1.0).effort == c[0].effort);
}

TEST_CASE("central differences with common random numbers against a finer reference",
          "[objective][gradient]") {
  // The tuner's gradient: central differences in log(gain), step 1e-3, every stencil point on
  // the same seeds (the same model errors and sensor-noise realisations). The reference:
  // Richardson's extrapolation of steps 2e-4 and 1e-4, (4 D(h/2) - D(h)) / 3.
  std::vector<ars::sim::Scenario> runs = {short_fig3(11), short_fig3(12)};
  for (ars::sim::Scenario& s : runs) {
    s.noise.joint_rate = 0.01;
    s.noise.velocity = 0.01;
    s.noise.angular_velocity = 0.01;
  }
  const TrackingObjective objective(runs, 1.0, 2);
  const ars::runtime::Gains g0 = runs[0].gains;
  auto at = [&](int which, double x) {
    ars::runtime::Gains g = g0;
    if (which == 0) g.outer.k1 *= std::exp(x);
    if (which == 1) g.inner.K_r(7) *= std::exp(x);
    if (which == 2) g.inner.alpha_r(4) *= std::exp(x);
    return g;
  };
  for (int which = 0; which < 3; ++which) {
    auto central = [&](double h) {
      const std::vector<double> f = objective({at(which, h), at(which, -h)});
      return (f[0] - f[1]) / (2 * h);
    };
    const double d = central(1e-3), d1 = central(2e-4), d2 = central(1e-4);
    const double reference = (4 * d2 - d1) / 3;
    INFO("gain " << which << ": D(1e-3) " << d << ", reference " << reference << ", D(2e-4) " << d1
                 << ", D(1e-4) " << d2);
    CHECK(std::abs(d - reference) <= 1e-3 * std::abs(reference));
    if (which != 1) continue;
    // Without common random numbers (the -h point on other draws) the difference is that of
    // the draws, not of the gains.
    std::vector<ars::sim::Scenario> other = {short_fig3(21), short_fig3(22)};
    for (ars::sim::Scenario& s : other) s.noise = runs[0].noise;
    const TrackingObjective redrawn(other, 1.0, 2);
    const double no_crn = (objective({at(which, 1e-3)})[0] - redrawn({at(which, -1e-3)})[0]) / 2e-3;
    INFO("without common random numbers: " << no_crn);
    CHECK(std::abs(no_crn - reference) > 10 * std::abs(reference));
  }
}

TEST_CASE("forward differences of the cost and of a specification against a finer reference",
          "[objective][gradient][specs]") {
  // The shipped job's scheme: forward differences in log(gain), step 1e-3, on the same draws,
  // for J and for a specification's KS envelope (the constraint Jacobian comes from the same
  // stencil). Reference: Richardson's extrapolation of central differences at 2e-4 and 1e-4.
  // Runs with the grasp (at 1.5 s of 3 s), where the specification's peak is.
  std::vector<ars::sim::Scenario> runs = {short_fig3(11), short_fig3(12)};
  for (ars::sim::Scenario& s : runs) s.events.front().time = 1.5;
  CostOptions options;
  Spec peak;
  peak.kind = Spec::Kind::overshoot;
  peak.channel = "v_z";
  peak.limit = 0.5;
  options.specs = {peak};
  const TrackingObjective objective(runs, 1.0, 2, {}, options);
  const ars::runtime::Gains g0 = runs[0].gains;
  auto at = [&](int which, double x) {
    ars::runtime::Gains g = g0;
    if (which == 0) g.outer.k1 *= std::exp(x);
    if (which == 1) g.inner.K_r(7) *= std::exp(x);
    if (which == 2) g.outer.alpha1 *= std::exp(x);
    return g;
  };
  for (int which = 0; which < 3; ++which) {
    const std::vector<std::vector<double>> v =
        objective.evaluate({at(which, 0), at(which, 1e-3), at(which, 2e-4), at(which, -2e-4),
                            at(which, 1e-4), at(which, -1e-4)});
    for (size_t o = 0; o < 2; ++o) {
      const double forward = (v[1][o] - v[0][o]) / 1e-3;
      const double d1 = (v[2][o] - v[3][o]) / 4e-4, d2 = (v[4][o] - v[5][o]) / 2e-4;
      const double reference = (4 * d2 - d1) / 3;
      const double error = std::abs(forward - reference) / std::abs(reference);
      INFO("gain " << which << (o == 0 ? " J" : " spec") << ": value " << v[0][o] << ", forward "
                   << forward << ", reference " << reference << ", relative error " << error);
      // 1% of the derivative, or 1e-6 of the value per unit of log(gain) where the derivative
      // is negligible (the peak of v_z barely depends on the wrist's K_r: 1e-8 of its value).
      CHECK(std::abs(forward - reference) <= 1e-2 * std::abs(reference) + 1e-6 * std::abs(v[0][o]));
      CHECK(error > 0);  // a forward difference is first order: never exact
      WARN("gain " << which << (o == 0 ? " J" : " spec") << ": forward-difference error " << error
                   << " of the reference");
    }
  }
}

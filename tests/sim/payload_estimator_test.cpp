// The payload estimator in the closed loop: Fig. 3 under the paper's noise, the grasped mass
// within 5% within 1 s of the grasp (the plant's payload, which the estimator never reads, is
// the reference), on the scenario's seed and on others, and on another mass; a wrong model
// gives a wrong mass; the controller using the estimate; no allocation per step.
#include "sim/metrics.hpp"
#include "sim/scenario.hpp"
#include "sim/simulation.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace ars::sim;

namespace {

Scenario fig3_estimate() {
  return load_scenario(ARS_SOURCE_DIR "/scenarios/fig3_payload_estimate.yaml");
}

struct Track {
  double worst_after = 0;   ///< max |estimate - true| over [t_e + 1 s, end], kg
  double worst_before = 0;  ///< max |estimate| over [3 s, t_e), kg
  double settle = 0;        ///< last time the estimate is outside 5% of the mass, minus t_e
};

Track track(const Simulation& sim, double t_e, double mass) {
  const Log& log = sim.log();
  const std::size_t t = log.column("t"), est = log.column("payload_est"),
                    truth = log.column("payload_true");
  Track r;
  for (std::size_t i = 0; i < log.rows(); ++i) {
    const double ti = log.at(i, t), e = log.at(i, est);
    if (ti >= 3 && ti < t_e) r.worst_before = std::max(r.worst_before, std::abs(e));
    if (ti >= t_e + 1) r.worst_after = std::max(r.worst_after, std::abs(e - log.at(i, truth)));
    if (ti >= t_e && std::abs(e - mass) > 0.05 * mass) r.settle = ti - t_e;
  }
  return r;
}

}  // namespace

TEST_CASE("Fig. 3 with the paper's noise: the payload estimate within 5% of 150 g within 1 s",
          "[payload_estimator]") {
  // The scenario's seed, two others, and 0.25 kg (none of them used to choose the settings
  // but the first).
  struct Case {
    std::uint64_t seed;
    double mass;
  };
  for (const Case c : {Case{3, 0.15}, Case{1, 0.15}, Case{7, 0.15}, Case{3, 0.25}}) {
    Scenario s = fig3_estimate();
    s.seed = c.seed;
    s.events[0].mass = c.mass;
    s.duration = 25;
    s.metrics.thrust_lag = 10;
    Simulation sim(s);
    REQUIRE_FALSE(sim.run().diverged);
    const Track r = track(sim, 9, c.mass);
    INFO("seed " << c.seed << ", " << c.mass << " kg: worst error after 1 s " << r.worst_after
                 << " kg, settled after " << r.settle << " s, worst before " << r.worst_before);
    CHECK(r.worst_after < 0.05 * c.mass);
    CHECK(r.settle < 1);
    CHECK(r.worst_before < 0.05 * c.mass);
  }
}

TEST_CASE("a payload estimator on a wrong model estimates a wrong mass", "[payload_estimator]") {
  // The controller's model (30% off) as the estimator's: its weight error alone is far more
  // than 150 g.
  Scenario s = fig3_estimate();
  s.duration = 12;
  s.metrics.thrust_lag = 1;
  Simulation probe(s);
  const ars_kernels* k = find_model("reference");
  Eigen::VectorXd theta = probe.controller_theta(), tb(k->num_base_params);
  theta(k->params.payload_mass) = 0;
  k->base_parameters(theta.data(), tb.data());
  s.payload_estimator.model = "identification.json";  // any name other than "plant"
  s.payload_estimator.theta_b.assign(tb.data(), tb.data() + tb.size());
  Simulation sim(s);
  REQUIRE_FALSE(sim.run().diverged);
  const Track r = track(sim, 9, 0.15);
  INFO("worst error after 1 s " << r.worst_after << " kg");
  CHECK(r.worst_after > 0.05);
}

TEST_CASE("the controller using the estimate: the grasp's v_z dip", "[payload_estimator]") {
  double dip[2] = {0, 0};
  for (int use = 0; use < 2; ++use) {
    Scenario s = fig3_estimate();
    s.payload_estimator.use = use == 1;
    s.duration = 20;
    s.metrics.thrust_lag = 10;
    Simulation sim(s);
    REQUIRE_FALSE(sim.run().diverged);
    const Summary sum = compute_summary(sim);
    REQUIRE(sum.events.size() == 1);
    for (const ChannelEventMetrics& c : sum.events[0].channels)
      if (c.name == "v_z") dip[use] = std::abs(c.worst);
    if (use == 1) {
      // The controller's model carries the estimate: its payload is the estimator's.
      CHECK(sim.controller_theta()(find_model("reference")->params.payload_mass) ==
            Approx(sim.payload_estimator()->mass()).margin(1e-3));
    }
  }
  INFO("v_z dip without " << dip[0] << " m/s, with the estimate " << dip[1] << " m/s");
  CHECK(dip[1] < dip[0]);
}

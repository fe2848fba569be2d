// The payload estimator in the closed loop: Fig. 3 under the paper's noise, the grasped mass
// within 5% within 1 s of the grasp (the plant's payload, which the estimator never reads, is
// the reference), on the scenario's seed and on others, and on other masses; a wrong model
// gives a wrong mass; the RLS against the batch weighted least-squares solution of the same
// rows; on a noise-free trajectory whose input comes from the inverse dynamics (not the
// regressor) the mass is exact; the controller using the estimate; bad input.
#include "runtime/payload_estimator.hpp"
#include "sim/metrics.hpp"
#include "sim/scenario.hpp"
#include "sim/simulation.hpp"
#include "tests/sim/helpers.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace ars::sim;
using ars::sim::testing::error_of;

namespace {

Scenario fig3_estimate() {
  return load_scenario(ARS_SOURCE_DIR "/scenarios/fig3_payload_estimate.yaml");
}

struct Track {
  double worst_window = 0;  ///< max |estimate - true| over [t_e + 1, t_e + 5] s, kg
  double worst_after = 0;   ///< max |estimate - true| over [t_e + 1 s, end], kg
  double worst_before = 0;  ///< max |estimate| over [3 s, t_e), kg
  double settle = 0;        ///< the last time in [t_e, t_e + 5] s the estimate is outside 5%
};

Track track(const Simulation& sim, double t_e, double mass) {
  const Log& log = sim.log();
  const std::size_t t = log.column("t"), est = log.column("payload_est"),
                    truth = log.column("payload_true");
  Track r;
  for (std::size_t i = 0; i < log.rows(); ++i) {
    const double ti = log.at(i, t), e = log.at(i, est), err = std::abs(e - log.at(i, truth));
    if (ti >= 3 && ti < t_e) r.worst_before = std::max(r.worst_before, std::abs(e));
    if (ti >= t_e + 1) r.worst_after = std::max(r.worst_after, err);
    if (ti >= t_e + 1 && ti <= t_e + 5) r.worst_window = std::max(r.worst_window, err);
    if (ti >= t_e && ti <= t_e + 5 && std::abs(e - mass) > 0.05 * mass) r.settle = ti - t_e;
  }
  return r;
}

}  // namespace

TEST_CASE("Fig. 3 with the paper's noise: the payload estimate within 5% of 150 g within 1 s",
          "[payload_estimator]") {
  // The scenario (seed 3, 150 g, 50 s): within 5% from 1 s after the grasp to the end.
  {
    Simulation sim(fig3_estimate());
    REQUIRE_FALSE(sim.run().diverged);
    const Track r = track(sim, 9, 0.15);
    INFO("worst error after 1 s " << r.worst_after << " kg, settled after " << r.settle
                                  << " s, worst before " << r.worst_before);
    CHECK(r.settle < 1);
    CHECK(r.worst_after < 0.05 * 0.15);
    CHECK(r.worst_before < 0.05 * 0.15);
  }
  // Seeds and masses the settings were not chosen on: within 5% from 1 s to 5 s after the
  // grasp, and within 10% to the end of a 25 s run (docs/identification.md counts the seeds).
  struct Case {
    std::uint64_t seed;
    double mass;
  };
  for (const Case c : {Case{1, 0.15}, Case{7, 0.15}, Case{3, 0.25}, Case{5, 0.1}}) {
    Scenario s = fig3_estimate();
    s.seed = c.seed;
    s.events[0].mass = c.mass;
    s.duration = 25;
    s.metrics.thrust_lag = 10;
    Simulation sim(s);
    REQUIRE_FALSE(sim.run().diverged);
    const Track r = track(sim, 9, c.mass);
    INFO("seed " << c.seed << ", " << c.mass << " kg: worst error 1-5 s after " << r.worst_window
                 << " kg, after 1 s " << r.worst_after << " kg, settled after " << r.settle
                 << " s, worst before " << r.worst_before);
    CHECK(r.settle < 1);
    CHECK(r.worst_window < 0.05 * c.mass);
    CHECK(r.worst_after < 0.1 * c.mass);
    CHECK(r.worst_before < 0.05 * c.mass);
  }
}

TEST_CASE("the estimate is relative to the estimator's model", "[payload_estimator]") {
  Scenario s = fig3_estimate();
  s.duration = 15;
  s.metrics.thrust_lag = 1;
  Simulation probe(s);
  const ars_kernels* k = find_model("reference");
  auto theta_b = [k](Eigen::VectorXd theta, double payload) {
    Eigen::VectorXd tb(k->num_base_params);
    theta(k->params.payload_mass) = payload;
    k->base_parameters(theta.data(), tb.data());
    return std::vector<double>(tb.data(), tb.data() + tb.size());
  };
  SECTION("a model that carries 50 g at the end effector already: the estimate is 100 g") {
    s.payload_estimator.model = "identification.json";  // any name other than "plant"
    s.payload_estimator.theta_b = theta_b(probe.true_theta_initial(), 0.05);
    Simulation sim(s);
    REQUIRE_FALSE(sim.run().diverged);
    const Track r = track(sim, 9, 0.15);
    INFO("worst error 1-5 s after the grasp " << r.worst_window << " kg");
    CHECK(r.worst_window > 0.04);
    CHECK(r.worst_window < 0.06);
    CHECK(sim.payload_estimator()->mass() == Approx(0.10).margin(0.0075));
  }
  SECTION("the controller's model (30% off): its rows' errors weigh little") {
    // The weights come from the residuals before the grasp: the base's rows, where the 30%
    // error on the 2 kg multirotor shows, count for little beside the arm's.
    s.payload_estimator.model = "identification.json";
    s.payload_estimator.theta_b = theta_b(probe.controller_theta(), 0);
    Simulation sim(s);
    REQUIRE_FALSE(sim.run().diverged);
    const Track r = track(sim, 9, 0.15);
    INFO("worst error 1-5 s after the grasp " << r.worst_window << " kg, settled after " << r.settle
                                              << " s");
    CHECK(r.settle < 1);
    CHECK(r.worst_window < 0.05 * 0.15);
  }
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

TEST_CASE("the RLS estimate is the batch weighted least-squares solution of its rows",
          "[payload_estimator]") {
  // Every update's rows (r, y_p, the weights) from the closed loop under noise; the batch
  // solution m = sum_k lambda^(N-k) y_k' W r_k / sum_k lambda^(N-k) y_k' W y_k, summed here in
  // long double, against the recursion's estimate at several times.
  Scenario s = fig3_estimate();
  s.duration = 12;
  s.metrics.thrust_lag = 1;
  Simulation sim(s);
  const ars::runtime::PayloadEstimator* e = sim.payload_estimator();
  REQUIRE(e != nullptr);
  const long double lambda = e->forgetting_factor();
  long double num = 0, den = 0;
  int compared = 0;
  long rows = 0;
  while (sim.step()) {
    if (!e->updated()) continue;
    long double yWr = 0, yWy = 0;
    for (Eigen::Index c = 0; c < e->residual().size(); ++c) {
      yWr += static_cast<long double>(e->weights()(c)) * e->payload_column()(c) * e->residual()(c);
      yWy += static_cast<long double>(e->weights()(c)) * e->payload_column()(c) *
             e->payload_column()(c);
    }
    num = lambda * num + yWr;
    den = lambda * den + yWy;
    if (++rows % 1000 == 0) {
      const double batch = static_cast<double>(num / den);
      INFO("after " << rows << " updates: RLS " << e->mass() << " kg, batch " << batch << " kg");
      CHECK(e->mass() == Approx(batch).epsilon(1e-9).margin(1e-12));
      ++compared;
    }
  }
  CHECK(compared >= 10);
  CHECK(e->weights().minCoeff() > 0);
}

namespace {

// A smooth trajectory of every coordinate and its input u_bar = B xi_ddot + c + g from the
// mass-matrix and bias kernels (not the regressor) with the payload `mass` from t = 2 s.
struct Synthetic {
  const ars_kernels* k = find_model("reference");
  Eigen::VectorXd theta, xi, xi_dot, xi_ddot, u, h;
  Eigen::MatrixXd B;
  ars::runtime::Measurement m;
  Synthetic() {
    const int nv = k->nv;
    theta.resize(k->num_params);
    k->default_parameters(theta.data());
    xi = xi_dot = xi_ddot = u = h = Eigen::VectorXd::Zero(nv);
    B.resize(nv, nv);
  }
  Eigen::VectorXd payload_free_theta_b() {
    Eigen::VectorXd th = theta, tb(k->num_base_params);
    th(k->params.payload_mass) = 0;
    k->base_parameters(th.data(), tb.data());
    return tb;
  }
  void at(double t, double mass) {
    const int nv = k->nv, n = k->num_joints;
    for (int j = 0; j < nv; ++j) {
      const double a = j < 3 ? 0.4 : (j < 6 ? 0.15 : 0.5), w = 1.3 + 0.37 * j, p = 0.5 * j;
      xi(j) = (j == 2 ? 2.0 : 0.0) + a * std::sin(w * t + p);
      xi_dot(j) = a * w * std::cos(w * t + p);
      xi_ddot(j) = -a * w * w * std::sin(w * t + p);
    }
    theta(k->params.payload_mass) = t < 2 ? 0 : mass;
    k->mass_matrix(theta.data(), xi.data(), B.data());
    k->bias(theta.data(), xi.data(), xi_dot.data(), h.data());
    u = B * xi_ddot + h;
    Eigen::Matrix3d R, T;
    k->body_rotation(xi.data(), R.data());
    k->euler_rate_matrix(xi.data(), T.data());
    m.phi = xi.segment<3>(3);
    m.omega_B = R.transpose() * (T * xi_dot.segment<3>(3));
    m.v_W = xi_dot.head<3>();
    m.q = xi.tail(n);
    m.q_dot = xi_dot.tail(n);
  }
};

}  // namespace

TEST_CASE("noise-free: the input from the inverse dynamics with a payload gives its mass",
          "[payload_estimator]") {
  // The estimator (the filtered regressor's payload column) must find the mass it never sees.
  Synthetic syn;
  const double dt = 1e-3;
  ars::runtime::PayloadEstimator est(syn.k, syn.payload_free_theta_b(), {}, dt);
  for (const double mass : {0.15, 0.25}) {
    double at_1s = 0;
    for (long i = 0; i <= 4000; ++i) {
      syn.at(static_cast<double>(i) * dt, mass);
      if (i == 0) est.reset(syn.m, syn.u);
      est.update(syn.m, syn.u);
      if (i == 1999) CHECK(std::abs(est.mass()) < 1e-4);  // before the payload: none
      if (i == 3000) at_1s = est.mass();
    }
    INFO(mass << " kg: 1 s after " << at_1s << " kg, 2 s after " << est.mass() << " kg");
    CHECK(at_1s == Approx(mass).epsilon(0.03));  // what the 0.2 s memory leaves of t < 2 s
    CHECK(est.mass() == Approx(mass).epsilon(0.002));
    CHECK(est.skipped() == 0);
  }
}

TEST_CASE("a NaN measurement is skipped: the estimate holds, then resumes", "[payload_estimator]") {
  Synthetic syn;
  const double dt = 1e-3;
  ars::runtime::PayloadEstimator est(syn.k, syn.payload_free_theta_b(), {}, dt);
  double before = 0;
  for (long i = 0; i <= 4000; ++i) {
    syn.at(static_cast<double>(i) * dt, 0.15);
    if (i == 3000 || i == 3001) {
      if (i == 3000) before = est.mass();
      syn.m.v_W(2) = std::nan("");
      est.update(syn.m, syn.u);
      CHECK(est.mass() == before);
      CHECK_FALSE(est.updated());
      continue;
    }
    est.update(syn.m, syn.u);
  }
  CHECK(est.skipped() == 1);  // the second NaN finds the filters not started
  CHECK(est.updated());
  INFO("after the NaN: " << est.mass() << " kg");
  CHECK(est.mass() == Approx(0.15).epsilon(0.005));
}

TEST_CASE("payload_estimator errors are one line naming the key", "[payload_estimator]") {
  const std::string base =
      "name: t\nduration: 12\nreferences: {}\nevents: [{time: 9, payload_mass: 0.15}]\n";
  CHECK(error_of(base + "payload_estimator: {forget: 0.9}\n") ==
        "x.yaml:5: payload_estimator: expected one of model, cutoff, memory, variance_time, use, "
        "found unknown key 'forget'");
  CHECK(error_of(base + "payload_estimator: {memory: -1}\n") ==
        "x.yaml:5: payload_estimator.memory: expected a value > 0 s (the forgetting factor is "
        "exp(-dt / memory)), found -1");
  CHECK(error_of(base + "payload_estimator: {memory: .nan}\n")
            .find("x.yaml:5: payload_estimator.memory: expected a finite number, found") == 0);
  CHECK(error_of(base + "payload_estimator: {cutoff: 0}\n") ==
        "x.yaml:5: payload_estimator.cutoff: expected a value > 0 Hz, found 0");
  CHECK(error_of("name: t\nduration: 12\nreferences: {}\npayload_estimator: {}\n") ==
        "x.yaml: payload_estimator: expected a grasp to estimate (an events entry with "
        "payload_mass > 0), found none");
  CHECK(error_of("name: t\nduration: 12\nreferences: {}\nevents: [{time: 0.5, payload_mass: "
                 "0.15}]\npayload_estimator: {}\n") ==
        "x.yaml: payload_estimator.variance_time: expected the first event after the filters' "
        "start and variance_time, 1.23 s, found it at 0.5 s");
  CHECK(error_of(base + "payload_estimator: {model: nowhere.json}\n")
            .find("x.yaml:5: payload_estimator.model: expected plant or an identification.json "
                  "of ars identify, found 'nowhere.json'") == 0);
}

// The inner loop's discrete-time stability condition: Phi against the scalar closed form
// (characteristic polynomial and the Jury boundary), the analytic derivative of rho against
// central finite differences, M against exactly known model errors, and the condition against
// the closed-loop simulation on the worst model-error draw.
#include "sim/tune/inner_stability.hpp"

#include "runtime/model.hpp"
#include "sim/rng.hpp"
#include "sim/tune/tuner.hpp"

#include "reference.h"
#include "sim/model_error.hpp"
#include "sim/scenario.hpp"
#include "sim/simulation.hpp"
#include "tune/per_joint_fig3_job.hpp"

#include <catch2/catch.hpp>

#include <Eigen/Dense>

#include <cmath>
#include <complex>

using namespace ars::tune;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

Eigen::VectorXd reference_theta() {
  Eigen::VectorXd theta(ARS_REFERENCE_NUM_PARAMS);
  ars_reference_default_parameters(theta.data());
  return theta;
}

const ars_kernels* reference() { return ars::sim::find_model("reference"); }

}  // namespace

TEST_CASE("the sampled scalar loop: Phi's eigenvalues solve the characteristic polynomial",
          "[inner]") {
  // Scalar loop e' = e - dt m (K e + a s), s' = s + dt e: z^2 - (2 - dt m K) z + (1 - dt m K +
  // dt^2 m a) = 0. Jury: stable iff dt a < K and dt m K < 2 + dt^2 m a / 2.
  const double dt = 1e-3, m = 1.4, a = 2500;
  for (double K : {100.0, 800.0, 1400.0}) {
    Eigen::MatrixXd M(1, 1);
    M(0, 0) = m;
    const double b = -(2 - dt * m * K), c = 1 - dt * m * K + dt * dt * m * a;
    const std::complex<double> disc = std::sqrt(std::complex<double>(b * b - 4 * c));
    const double rho = std::max(std::abs((-b + disc) / 2.0), std::abs((-b - disc) / 2.0));
    const SpectralRadius r = inner_loop_radius(M, Eigen::VectorXd::Constant(1, K),
                                               Eigen::VectorXd::Constant(1, a), dt, false);
    CHECK_THAT(r.rho, WithinRel(rho, 1e-12));
  }
  // On the Jury boundary dt m K = 2 + dt^2 m a / 2 the root z = -1 makes rho = 1.
  Eigen::MatrixXd M(1, 1);
  M(0, 0) = m;
  const double K_crit = (2 + dt * dt * m * a / 2) / (dt * m);
  auto rho_at = [&](double K) {
    return inner_loop_radius(M, Eigen::VectorXd::Constant(1, K), Eigen::VectorXd::Constant(1, a),
                             dt, false)
        .rho;
  };
  CHECK_THAT(rho_at(K_crit), WithinAbs(1, 1e-9));
  CHECK(rho_at(0.99 * K_crit) < 1);
  CHECK(rho_at(1.01 * K_crit) > 1);
  // The integral's boundary dt a = K: c = 1, the complex pair on the unit circle.
  const double K_low = 50;
  CHECK(inner_loop_radius(M, Eigen::VectorXd::Constant(1, K_low),
                          Eigen::VectorXd::Constant(1, 1.02 * K_low / dt), dt, false)
            .rho > 1);
  CHECK(inner_loop_radius(M, Eigen::VectorXd::Constant(1, K_low),
                          Eigen::VectorXd::Constant(1, 0.98 * K_low / dt), dt, false)
            .rho < 1);
}

TEST_CASE("d rho / d gains is the central finite difference", "[inner]") {
  // A coupled M (symmetric positive definite times SPD, as S_t^-1 S_m is) and distinct gains,
  // at a point where the fast pole dominates (rho > 1) and at one where a slow pole does.
  Eigen::MatrixXd P(4, 4), Q(4, 4);
  P << 4, 1, 0.5, 0, 1, 3, 0.2, 0.1, 0.5, 0.2, 2, 0.3, 0, 0.1, 0.3, 1.5;
  Q << 2, 0.3, 0, 0.1, 0.3, 2.5, 0.4, 0, 0, 0.4, 1.8, 0.2, 0.1, 0, 0.2, 1.2;
  const Eigen::MatrixXd M = P.ldlt().solve(Q) * 1.7;
  const double dt = 1e-3;
  for (double scale : {1.0, 0.2}) {
    Eigen::VectorXd K(4), a(4);
    K << 900, 1300, 700, 1100;
    K *= scale;
    a << 2000, 5000, 3000, 12000;
    // Every sorted modulus (the constraint's rows), not only the largest.
    const std::vector<SpectralRadius> rows = inner_loop_moduli(M, K, a, dt, 4, true);
    const SpectralRadius& r = rows.front();
    INFO("rho " << r.rho);
    auto moduli = [&](const Eigen::VectorXd& KK, const Eigen::VectorXd& aa) {
      std::vector<double> v;
      for (const SpectralRadius& x : inner_loop_moduli(M, KK, aa, dt, 4, false)) v.push_back(x.rho);
      return v;
    };
    for (int i = 0; i < 4; ++i) {
      const double hK = 1e-4 * K(i), ha = 1e-4 * a(i);
      Eigen::VectorXd Kp = K, Km = K, ap = a, am = a;
      Kp(i) += hK, Km(i) -= hK, ap(i) += ha, am(i) -= ha;
      const std::vector<double> kp = moduli(Kp, a), km = moduli(Km, a), aP = moduli(K, ap),
                                aM = moduli(K, am);
      for (size_t j = 0; j < rows.size(); ++j) {
        INFO("row " << j << " (modulus " << rows[j].rho << "), gain " << i);
        const double fdK = (kp[j] - km[j]) / (2 * hK), fda = (aP[j] - aM[j]) / (2 * ha);
        CHECK_THAT(rows[j].d_K(i), WithinAbs(fdK, 1e-6 * std::abs(fdK) + 1e-12));
        CHECK_THAT(rows[j].d_alpha(i), WithinAbs(fda, 1e-6 * std::abs(fda) + 1e-12));
      }
    }
    if (scale == 1.0) CHECK(r.rho > 1);  // the fast pole of the stiffest channel
  }
}

TEST_CASE("M is I for an exact model and c I for a model c times too heavy", "[inner]") {
  const ars_kernels* k = reference();
  REQUIRE(k);
  const Eigen::VectorXd theta = reference_theta();
  Eigen::VectorXd xi = Eigen::VectorXd::Zero(k->dof);
  xi.segment<3>(3) << 0.1, -0.2, 0.3;
  xi.tail(5) << 0.3, -0.8, 1.0, -0.6, 0.2;
  Eigen::VectorXd th0 = theta;
  th0(k->params.payload_mass) = 0;
  const Eigen::Matrix3d R_BS = Eigen::Vector3d(-1, 1, -1).asDiagonal();
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(8, 8);
  CHECK((inner_loop_gain(k, th0, th0, xi, R_BS) - I).norm() < 1e-10);
  // Every mass and inertia 1.3 times the truth, the centres of mass kept: B_m = 1.3 B_t.
  std::vector<ars::sim::BodyError> e(static_cast<size_t>(k->params.num_bodies),
                                     ars::sim::BodyError{1.3, 1.0, 1.3});
  Eigen::VectorXd th1 = th0;
  ars::sim::apply_body_errors(th1, k->params, e);
  CHECK((inner_loop_gain(k, th0, th1, xi, R_BS) - 1.3 * I).norm() < 1e-10);
  // A payload the model does not know makes the plant heavier: M's largest eigenvalue < 1.
  Eigen::VectorXd th2 = th0;
  th2(k->params.payload_mass) = 0.15;
  const Eigen::VectorXcd ev = inner_loop_gain(k, th2, th0, xi, R_BS).eigenvalues();
  for (Eigen::Index i = 0; i < ev.size(); ++i) CHECK(ev(i).real() <= 1 + 1e-12);
}

TEST_CASE("gains the condition rejects diverge on the worst draw, gains it accepts do not",
          "[inner][sim]") {
  // The Fig. 3 scenario's start posture held (no references), 30% model error. The condition
  // (margin 0) at that configuration over the error's vertices gives the scale s* of the
  // joints' K_r at which rho = 1; the simulator then runs the draw (seed) whose factors are
  // that worst vertex at 0.95 s* and at 1.05 s*.
  const ars_kernels* k = reference();
  REQUIRE(k);
  ars::sim::Scenario s =
      ars::sim::load_scenario(ARS_SOURCE_DIR "/scenarios/fig3_velocity_robust.yaml");
  s.duration = 1.5;
  s.events.clear();
  for (auto& r : s.references.v_W) r.amplitude = 0;
  s.references.omega_z.amplitude = 0;
  for (auto& r : s.references.q_dot) r.amplitude = 0;

  WorkspaceOptions w;
  for (int j = 0; j < 5; ++j) w.joints.push_back({"q", s.q0(j), s.q0(j)});
  w.samples = 0;
  w.payload_masses = {0.0};
  w.extra_configurations = {s.q0};
  InnerOptions o;
  o.fraction = s.model_error;
  o.margin = 0;
  o.cases = 1;
  ars::runtime::InnerGains probe = s.gains.inner;
  probe.K_r.tail(5) *= 1.5;
  const InnerStability c = find_inner_cases(k, reference_theta(), w, o, {{"probe", probe}});
  REQUIRE(c.cases.size() == 1);

  auto scaled = [&](double x) {
    ars::runtime::InnerGains g = s.gains.inner;
    g.K_r.tail(5) *= x;
    return g;
  };
  double lo = 0.1, hi = 10;
  REQUIRE(c.worst(scaled(lo)) < 1);
  REQUIRE(c.worst(scaled(hi)) > 1);
  for (int i = 0; i < 50; ++i) {
    const double mid = std::sqrt(lo * hi);
    (c.worst(scaled(mid)) < 1 ? lo : hi) = mid;
  }
  const double s_crit = lo;
  INFO("critical K_r scale " << s_crit);
  // With the error the scale is below the exact model's 2 + ... (~2.0): the model is too heavy
  // somewhere on the worst vertex.
  CHECK(s_crit < 1.9);

  // The seed whose draw is the worst vertex.
  const int bodies = k->params.num_bodies;
  std::uint64_t seed = 0;
  for (std::uint64_t t = 1; t < 20000000 && seed == 0; ++t) {
    ars::sim::Scenario probe_s;
    probe_s.seed = t;
    const auto d = ars::sim::draw_body_errors(bodies, s.model_error, probe_s.model_error_seed());
    bool same = true;
    for (int b = 0; b < bodies && same; ++b)
      same = d[b].mass == c.cases[0].error[b].mass && d[b].com == c.cases[0].error[b].com &&
             d[b].inertia == c.cases[0].error[b].inertia;
    if (same) seed = t;
  }
  REQUIRE(seed != 0);
  s.seed = seed;
  auto run = [&](double x) {
    ars::sim::Scenario r = s;
    r.gains.inner = scaled(x);
    ars::sim::Simulation sim(r);
    return sim.run();
  };
  const ars::sim::Outcome accepted = run(0.95 * s_crit);
  const ars::sim::Outcome rejected = run(1.05 * s_crit);
  INFO("accepted: " << accepted.message << "; rejected: " << rejected.message);
  CHECK_FALSE(accepted.diverged);
  CHECK(rejected.diverged);
}

TEST_CASE("cases found at probe gains miss what tuned gains break, the search at them finds it",
          "[inner][tuner]") {
  // The gains the shipped job returned before the cutting-plane rounds (its result of
  // 2026-12-16): they hold rho <= 1 on the cases found at the job's three probes, yet seed 1058's
  // draw makes the wrist loops unstable at the start posture, and joint-rate noise (0.01 rad/s)
  // grows into a divergence within a second. The search at these gains (what a cutting-plane
  // round runs) finds a case at least as bad as that draw. The job's three probes alone (no
  // random probes, no warm start among them), as the job was then; with them, the cases break
  // at these gains before any solve.
  Job job = per_joint_fig3_job();
  job.inner_probes = 0;
  job.initial.reset();
  ars::runtime::Gains tuned = job.start;
  const double K[5] = {547.29, 678.03, 627.30, 1031.52, 1404.89};
  const double a[5] = {5269.7, 4927.4, 17381.5, 30808.4, 89098.0};
  for (int i = 0; i < 5; ++i) tuned.inner.K_r(3 + i) = K[i], tuned.inner.alpha_r(3 + i) = a[i];
  const InnerStability probes = job_inner_stability(job);
  CHECK(probes.hold(tuned.inner));
  {
    const Job with_probes = per_joint_fig3_job();
    CHECK_FALSE(job_inner_stability(with_probes).hold(tuned.inner));
  }

  const ars_kernels* k = reference();
  const Eigen::VectorXd theta = reference_theta();
  Eigen::VectorXd model = theta;
  ars::sim::Scenario s = job.scenarios[0];
  s.seed = 1058;
  ars::sim::perturb_parameters(model, k->params, s.model_error, s.model_error_seed());
  Eigen::Vector3d p_BS;
  Eigen::Matrix3d R_BS;
  ars::runtime::camera_in_body(k, p_BS, R_BS);
  Eigen::VectorXd xi = Eigen::VectorXd::Zero(k->dof);
  xi.tail(k->num_joints) = s.q0;
  const Eigen::MatrixXd M = inner_loop_gain(k, theta, model, xi, R_BS);
  const double rho_1058 =
      inner_loop_radius(M, tuned.inner.K_r, tuned.inner.alpha_r, 1 / s.control_rate, false).rho;
  const double rho_1058_margin = inner_loop_radius((1 + job.inner_margin) * M, tuned.inner.K_r,
                                                   tuned.inner.alpha_r, 1 / s.control_rate, false)
                                     .rho;
  CHECK(rho_1058 > 1);

  s.duration = 1.5;
  s.noise.joint_rate = 0.01;
  auto run = [&](const ars::sim::Scenario& r) {
    ars::sim::Simulation sim(r);
    return sim.run();
  };
  ars::sim::Scenario with_tuned = s;
  with_tuned.gains = tuned;
  const ars::sim::Outcome t = run(with_tuned), paper = run(s);
  INFO("tuned: " << t.message << "; paper: " << paper.message);
  CHECK(t.diverged);
  CHECK_FALSE(paper.diverged);

  const InnerStability at = job_inner_stability(job, {{"tuned", tuned.inner}});
  CHECK(at.worst(tuned.inner) >= rho_1058_margin);
  CHECK(at.worst(tuned.inner) > 1);
}

// Inverse dynamics, the dynamics' first derivatives, the regressor and the base parameters on
// the graph (symbolic/dynamics_derivatives, symbolic/base_parameters), against what they did
// not produce: B xi_ddot + h from the mass-matrix and bias graphs, sixth-order central
// differences of the inverse and forward dynamics, tau at other parameters, the singular
// values of the stacked regressor. On the reference model, the Z1 model (a URDF arm, 6 joints)
// and a 7-joint arm written as one URDF. (The emitted kernels: tests/generated.)
#include "description/loader.hpp"
#include "description/parameters.hpp"
#include "support/finite_difference.hpp"
#ifdef ARS_WITH_MUJOCO
#include "support/mujoco_oracle.hpp"
#endif
#include "support/random_states.hpp"
#include "symbolic/base_parameters.hpp"
#include "symbolic/dynamics_derivatives.hpp"
#include "symbolic/forward_dynamics.hpp"
#include "symbolic/lagrangian.hpp"

#include <Eigen/Dense>
#include <catch2/catch.hpp>

#include <string>

using namespace ars::gen;
using ars::test::Rng;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

const std::vector<std::string>& model_files() {
  static const std::vector<std::string> files = {
      ARS_SOURCE_DIR "/models/reference.yaml", ARS_SOURCE_DIR "/models/z1_quad.yaml",
      ARS_SOURCE_DIR "/tests/generator/data/seven_joint_arm.yaml"};
  return files;
}

// One model's symbolic dynamics with every derived quantity the tests read.
struct Derived {
  Model model;
  sym::SymbolicModel sm;
  sym::DynamicsGraph dg;
  sym::InverseDynamicsDerivatives id;
  sym::ForwardDynamicsDerivatives fdd;
  sym::ForwardDynamics fd;
  std::vector<sym::Id> Y;
  int N = 0, P = 0;
};

Derived& derived(size_t which) {
  static std::vector<std::unique_ptr<Derived>> cache(model_files().size());
  if (!cache[which]) {
    auto d = std::make_unique<Derived>();
    d->model = load_description(model_files()[which]);
    d->sm = sym::derive(d->model);
    d->N = d->sm.dof, d->P = num_parameters(d->model);
    d->dg = sym::dynamics_graph(d->sm, d->P, gravity_parameter_index(d->model));
    d->id = sym::inverse_dynamics_derivatives(d->sm.graph, d->dg);
    d->fdd = sym::forward_dynamics_derivatives(d->sm.graph, d->dg, d->id);
    d->fd = sym::forward_dynamics(d->sm.graph, d->sm.mass_matrix, d->sm.bias, d->N);
    d->Y = sym::regressor(d->sm.graph, d->dg);
    cache[which] = std::move(d);
  }
  return *cache[which];
}

// Parameters other than the defaults: masses, first moments and inertias each scaled by
// [0.5, 1.5] (not physical in general: the identities hold for any theta), the payload 0.15 kg.
VectorXd random_theta(const Model& m, Rng& rng) {
  const std::vector<double> t0 = default_parameters(m);
  VectorXd t = Eigen::Map<const VectorXd>(t0.data(), static_cast<Eigen::Index>(t0.size()));
  for (int i = 0; i < gravity_parameter_index(m); ++i) t[i] *= rng.uniform(0.5, 1.5);
  t[payload_parameter_index(m)] = 0.15;
  return t;
}

struct Point {
  VectorXd theta, xi, xi_dot, xi_ddot, u_bar;
  sym::Inputs inputs() const {
    return {theta.data(), xi.data(), xi_dot.data(), u_bar.data(), xi_ddot.data()};
  }
};

Point random_point(const Derived& d, Rng& rng) {
  Point p;
  p.theta = random_theta(d.model, rng);
  p.xi = ars::test::random_configuration(d.model, rng);
  p.xi_dot = ars::test::random_velocity(d.model, rng);
  p.xi_ddot = rng.uniform(d.N, -3.0, 3.0);
  p.u_bar = rng.uniform(d.N, -20.0, 20.0);
  p.u_bar[2] += 40.0;  // roughly hovering
  return p;
}

MatrixXd eval(const Derived& d, const std::vector<sym::Id>& ids, const Point& p, int rows) {
  const std::vector<double> v = sym::evaluate(d.sm.graph, ids, p.inputs());
  return Eigen::Map<const MatrixXd>(v.data(), rows, static_cast<Eigen::Index>(v.size()) / rows);
}

double rel_error(const MatrixXd& a, const MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}

}  // namespace

TEST_CASE("inverse dynamics equals B xi_ddot + C xi_dot + g", "[dynamics_derivatives]") {
  for (size_t m = 0; m < model_files().size(); ++m) {
    const Derived& d = derived(m);
    INFO(d.model.name);
    Rng rng(100 + m);
    for (int trial = 0; trial < 8; ++trial) {
      const Point p = random_point(d, rng);
      const MatrixXd B = eval(d, d.sm.mass_matrix, p, d.N);
      const VectorXd h = eval(d, d.sm.bias, p, d.N);
      const VectorXd tau = eval(d, d.dg.tau, p, d.N);
      CHECK(rel_error(tau, B * p.xi_ddot + h) < 1e-13);
    }
  }
}

#ifdef ARS_WITH_MUJOCO
TEST_CASE("inverse dynamics equals MuJoCo's mj_inverse", "[dynamics_derivatives][mujoco]") {
  for (size_t m = 0; m < model_files().size(); ++m) {
    const Derived& d = derived(m);
    INFO(d.model.name);
    Rng rng(700 + m);
    for (int trial = 0; trial < 4; ++trial) {
      // Physical parameters (MuJoCo's compiler checks them), not random_theta's.
      Point p = random_point(d, rng);
      const std::vector<double> theta =
          default_parameters(ars::test::perturbed_model(d.model, rng));
      p.theta = Eigen::Map<const VectorXd>(theta.data(), d.P);
      ars::test::MujocoOracle mj(d.model, theta);
      const VectorXd tau = eval(d, d.dg.tau, p, d.N);
      CHECK(rel_error(tau, mj.inverse_dynamics(p.xi, p.xi_dot, p.xi_ddot)) < 1e-10);
    }
  }
}
#endif

TEST_CASE("inverse dynamics derivatives equal central differences of tau",
          "[dynamics_derivatives]") {
  for (size_t m = 0; m < model_files().size(); ++m) {
    const Derived& d = derived(m);
    INFO(d.model.name);
    Rng rng(200 + m);
    for (int trial = 0; trial < 4; ++trial) {
      const Point p = random_point(d, rng);
      auto tau_at = [&](const VectorXd& xi, const VectorXd& xi_dot) {
        Point q = p;
        q.xi = xi, q.xi_dot = xi_dot;
        return VectorXd(eval(d, d.dg.tau, q, d.N));
      };
      const MatrixXd dq =
          ars::test::jacobian([&](const VectorXd& x) { return tau_at(x, p.xi_dot); }, p.xi);
      const MatrixXd dv =
          ars::test::jacobian([&](const VectorXd& x) { return tau_at(p.xi, x); }, p.xi_dot);
      CHECK(rel_error(eval(d, d.id.dtau_dq, p, d.N), dq) < 1e-9);
      CHECK(rel_error(eval(d, d.id.dtau_dv, p, d.N), dv) < 1e-9);
    }
  }
}

TEST_CASE("forward dynamics derivatives equal central differences of forward dynamics",
          "[dynamics_derivatives]") {
  for (size_t m = 0; m < model_files().size(); ++m) {
    const Derived& d = derived(m);
    INFO(d.model.name);
    Rng rng(300 + m);
    for (int trial = 0; trial < 4; ++trial) {
      // u_bar of a moderate xi_ddot (a random one on the reference's light wrist gives
      // accelerations of 1e5 rad/s^2, whose differences lose digits): u_bar = tau(xi_ddot).
      Point p = random_point(d, rng);
      p.u_bar = eval(d, d.dg.tau, p, d.N);
      auto fd_at = [&](const VectorXd& xi, const VectorXd& xi_dot, const VectorXd& u) {
        Point q = p;
        q.xi = xi, q.xi_dot = xi_dot, q.u_bar = u;
        return VectorXd(eval(d, d.fd.xi_ddot, q, d.N));
      };
      const VectorXd a = fd_at(p.xi, p.xi_dot, p.u_bar);
      CHECK(rel_error(a, p.xi_ddot) < 1e-9);  // forward dynamics inverts inverse dynamics
      CHECK(rel_error(eval(d, d.fdd.xi_ddot, p, d.N), a) < 1e-13);
      // A smaller step in xi than the default: B^-1 grows as 1/cos(pitch), and at pitch 1.34
      // (random_configuration goes to 1.4) the stencil's seventh derivative with it (measured:
      // 2e-8 at h = 5e-3, 2e-11 at h = 1.5e-3).
      const MatrixXd dq = ars::test::jacobian(
          [&](const VectorXd& x) { return fd_at(x, p.xi_dot, p.u_bar); }, p.xi, 1.5e-3);
      const MatrixXd dv =
          ars::test::jacobian([&](const VectorXd& x) { return fd_at(p.xi, x, p.u_bar); }, p.xi_dot);
      const MatrixXd du =
          ars::test::jacobian([&](const VectorXd& x) { return fd_at(p.xi, p.xi_dot, x); }, p.u_bar);
      CHECK(rel_error(eval(d, d.fdd.da_dq, p, d.N), dq) < 1e-8);
      CHECK(rel_error(eval(d, d.fdd.da_dv, p, d.N), dv) < 1e-8);
      const MatrixXd B_inv = eval(d, d.fdd.B_inv, p, d.N);
      CHECK(rel_error(B_inv, du) < 1e-8);
      const MatrixXd B = eval(d, d.sm.mass_matrix, p, d.N);
      CHECK(rel_error(B_inv * B, MatrixXd::Identity(d.N, d.N)) < 1e-10);
    }
  }
}

// The emitted kernel's form: d tau/dx at the solution (substituted on the graph) times -B^-1,
// against d tau/dx evaluated with the solution as the acceleration input and against the
// column solves with the factors (the previous case holds those to central differences).
TEST_CASE("forward dynamics derivatives: -B^-1 d tau/dx at xi_ddot equals the column solves",
          "[dynamics_derivatives]") {
  for (size_t m = 0; m < model_files().size(); ++m) {
    const Derived& d = derived(m);
    INFO(d.model.name);
    Rng rng(350 + m);
    for (int trial = 0; trial < 4; ++trial) {
      Point p = random_point(d, rng);
      p.u_bar = eval(d, d.dg.tau, p, d.N);
      Point at = p;
      at.xi_ddot = eval(d, d.fdd.xi_ddot, p, d.N);
      const MatrixXd tq = eval(d, d.fdd.dtau_dq_at, p, d.N);
      const MatrixXd tv = eval(d, d.fdd.dtau_dv_at, p, d.N);
      CHECK(rel_error(tq, eval(d, d.id.dtau_dq, at, d.N)) < 1e-12);
      CHECK(rel_error(tv, eval(d, d.id.dtau_dv, at, d.N)) < 1e-12);
      const MatrixXd B_inv = eval(d, d.fdd.B_inv, p, d.N);
      CHECK(rel_error(-B_inv * tq, eval(d, d.fdd.da_dq, p, d.N)) < 1e-10);
      CHECK(rel_error(-B_inv * tv, eval(d, d.fdd.da_dv, p, d.N)) < 1e-10);
    }
  }
}

TEST_CASE("regressor: Y theta = tau at random parameters, Y independent of theta but gravity",
          "[dynamics_derivatives]") {
  for (size_t m = 0; m < model_files().size(); ++m) {
    const Derived& d = derived(m);
    INFO(d.model.name);
    Rng rng(400 + m);
    for (int trial = 0; trial < 8; ++trial) {
      const Point p = random_point(d, rng);
      const MatrixXd Y = eval(d, d.Y, p, d.N);
      REQUIRE(Y.cols() == d.P);
      CHECK(rel_error(Y * p.theta, eval(d, d.dg.tau, p, d.N)) < 1e-13);
      // Other inertial parameters at the same gravity: the same Y gives their tau.
      Point q = p;
      q.theta = random_theta(d.model, rng);
      CHECK(rel_error(Y * q.theta, eval(d, d.dg.tau, q, d.N)) < 1e-13);
      CHECK(Y.col(gravity_parameter_index(d.model)).isZero(0.0));
    }
  }
}

// The payload mass's column is built from the last link's columns (the chain rule through
// the parameters it adds to): it must be what tau does when only the payload changes. tau is
// linear in the payload mass, so the difference of two taus is exact up to rounding.
TEST_CASE("regressor: the payload column is tau's change per kg of payload, both bases",
          "[dynamics_derivatives]") {
  for (const std::string& file : model_files())
    for (BaseKind base : {BaseKind::kEulerZyx, BaseKind::kQuaternion}) {
      Model model = load_description(file);
      model.base_kind = base;
      INFO(model.name << (base == BaseKind::kQuaternion ? " (quaternion)" : ""));
      sym::SymbolicModel sm = sym::derive(model);
      const int N = sm.dof, P = num_parameters(model), mp = payload_parameter_index(model);
      const sym::DynamicsGraph dg = sym::dynamics_graph(sm, P, gravity_parameter_index(model));
      const std::vector<sym::Id> Y = sym::regressor(sm.graph, dg);
      Rng rng(700);
      for (int trial = 0; trial < 4; ++trial) {
        VectorXd theta = random_theta(model, rng), xi = rng.uniform(sm.nq, -1.5, 1.5);
        if (base == BaseKind::kQuaternion) xi.segment<4>(3).normalize();
        const VectorXd v = rng.uniform(N, -2.0, 2.0), a = rng.uniform(N, -3.0, 3.0);
        auto ev = [&](const std::vector<sym::Id>& ids, const VectorXd& th) {
          const std::vector<double> r =
              sym::evaluate(sm.graph, ids, {th.data(), xi.data(), v.data(), nullptr, a.data()});
          return MatrixXd(
              Eigen::Map<const MatrixXd>(r.data(), N, static_cast<Eigen::Index>(r.size()) / N));
        };
        VectorXd light = theta, heavy = theta;
        light[mp] = 0.0, heavy[mp] = rng.uniform(0.5, 2.0);
        const VectorXd per_kg = (ev(dg.tau, heavy) - ev(dg.tau, light)) / heavy[mp];
        const VectorXd column = ev(Y, theta).col(mp);
        CHECK(per_kg.norm() > 1e-3);  // the payload moves tau at this state
        CHECK(rel_error(column, per_kg) < 1e-12);
        // Y theta = tau with a payload other than the fixture's 0.15 kg.
        CHECK(rel_error(ev(Y, heavy) * heavy, ev(dg.tau, heavy)) < 1e-13);
      }
    }
}

TEST_CASE("base parameters: the numeric rank, and Y_b theta_b = Y theta at fresh states",
          "[dynamics_derivatives]") {
  for (size_t m = 0; m < model_files().size(); ++m) {
    Derived& d = derived(m);
    INFO(d.model.name);
    Rng rng(500 + m);
    std::vector<Point> pts;
    for (int s = 0; s < 2 * d.P; ++s) pts.push_back(random_point(d, rng));
    std::vector<sym::Inputs> states;
    for (const Point& p : pts) states.push_back(p.inputs());
    const sym::BaseParameters bp = sym::find_base_parameters(d.sm.graph, d.Y, d.N, states);
    const int r = static_cast<int>(bp.independent.size());
    // The gap the tolerance sits in: exact dependencies at rounding level, the kept ones far up.
    CHECK(bp.largest_dropped < 1e-12);
    CHECK(bp.smallest_kept > 1e-5);
    // The rank by singular values of a stack at other states (not the QR the search used).
    MatrixXd A(0, d.P);
    for (int s = 0; s < 3 * d.P; ++s) {
      const MatrixXd Y = eval(d, d.Y, random_point(d, rng), d.N);
      A.conservativeResize(A.rows() + d.N, Eigen::NoChange);
      A.bottomRows(d.N) = Y;
    }
    const VectorXd sv = Eigen::JacobiSVD<MatrixXd>(A).singularValues();
    int rank = 0;
    for (Eigen::Index i = 0; i < sv.size(); ++i) rank += sv[i] > 1e-9 * sv[0];
    CHECK(rank == r);
    INFO("base parameters " << r << " of " << d.P << ", singular value gap " << sv[r - 1] / sv[0]
                            << " / " << sv[r] / sv[0]);
    CHECK(sv[r] < 1e-12 * sv[0]);
    // Y_b theta_b = Y theta at states and parameters the search did not see.
    std::vector<sym::Id> theta_ids = d.dg.theta;
    const std::vector<sym::Id> map = sym::base_parameter_map(d.sm.graph, bp, theta_ids);
    for (int trial = 0; trial < 6; ++trial) {
      const Point p = random_point(d, rng);
      const MatrixXd Y = eval(d, d.Y, p, d.N);
      MatrixXd Yb(d.N, r);
      for (int k = 0; k < r; ++k) Yb.col(k) = Y.col(bp.independent[k]);
      const VectorXd theta_b = eval(d, map, p, r);
      CHECK(rel_error(Yb * theta_b, Y * p.theta) < 1e-10);
    }
    const std::vector<std::string> names = bp.names(parameter_names(d.model));
    REQUIRE(names.size() == static_cast<size_t>(r));
    // The generator's seeded draw finds the same parameters.
    const sym::BaseParameters seeded = sym::find_base_parameters(
        d.sm.graph, d.Y, d.sm.nq, d.N, default_parameters(d.model), 2 * d.P);
    CHECK(seeded.independent == bp.independent);
    CHECK(seeded.largest_dropped < 1e-12);
  }
}

TEST_CASE("quaternion base: inverse dynamics is B nu_dot + h, Y theta = tau, d tau/d nu",
          "[dynamics_derivatives]") {
  for (const std::string& file : model_files()) {
    Model model = load_description(file);
    model.base_kind = BaseKind::kQuaternion;
    INFO(model.name);
    sym::SymbolicModel sm = sym::derive(model);
    const int N = sm.dof, P = num_parameters(model);
    const sym::DynamicsGraph dg = sym::dynamics_graph(sm, P, gravity_parameter_index(model));
    const sym::InverseDynamicsDerivatives id = sym::inverse_dynamics_derivatives(sm.graph, dg);
    const std::vector<sym::Id> Y = sym::regressor(sm.graph, dg);
    Rng rng(600);
    for (int trial = 0; trial < 4; ++trial) {
      VectorXd theta = random_theta(model, rng), xi = rng.uniform(sm.nq, -1.5, 1.5);
      xi.segment<4>(3).normalize();  // a unit quaternion
      const VectorXd nu = rng.uniform(N, -2.0, 2.0), nu_dot = rng.uniform(N, -3.0, 3.0);
      const sym::Inputs in{theta.data(), xi.data(), nu.data(), nullptr, nu_dot.data()};
      auto ev = [&](const std::vector<sym::Id>& ids, const sym::Inputs& at) {
        const std::vector<double> v = sym::evaluate(sm.graph, ids, at);
        return MatrixXd(
            Eigen::Map<const MatrixXd>(v.data(), N, static_cast<Eigen::Index>(v.size()) / N));
      };
      const VectorXd tau = ev(dg.tau, in);
      CHECK(rel_error(tau, ev(sm.mass_matrix, in) * nu_dot + ev(sm.bias, in)) < 1e-13);
      CHECK(rel_error(ev(Y, in) * theta, tau) < 1e-13);
      const MatrixXd dv = ars::test::jacobian(
          [&](const VectorXd& v) {
            return VectorXd(
                ev(dg.tau, {theta.data(), xi.data(), v.data(), nullptr, nu_dot.data()}));
          },
          nu);
      CHECK(rel_error(ev(id.dtau_dv, in), dv) < 1e-9);
    }
  }
}

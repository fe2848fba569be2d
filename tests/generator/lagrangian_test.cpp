// The symbolic model on the reference description, checked against other formulations on the
// same graph: the composite-inertia B against the plain Hessian of T, the Christoffel C
// against the Euler-Lagrange residual, structure the physics dictates. (The generated code
// against independent numeric and MuJoCo implementations: tests/generated.)
#include "description/loader.hpp"
#include "description/parameters.hpp"
#include "emit/c_emitter.hpp"
#include "symbolic/lagrangian.hpp"

#include <Eigen/Geometry>
#include <catch2/catch.hpp>

#include <random>

using namespace ars::gen;

namespace {

const Model& reference() {
  static const Model m = load_description(ARS_SOURCE_DIR "/models/reference.yaml");
  return m;
}

// Does the expression read input `in`[index]?
bool depends_on(const sym::Graph& g, sym::Id root, sym::Input in, int index) {
  std::vector<char> seen(static_cast<size_t>(root) + 1, 0);
  seen[static_cast<size_t>(root)] = 1;
  for (sym::Id i = root; i >= 0; --i) {
    if (!seen[static_cast<size_t>(i)]) continue;
    const sym::Node& n = g.node(i);
    if (n.op == sym::Op::kVar && n.input == in && n.index == index) return true;
    if (n.a >= 0) seen[static_cast<size_t>(n.a)] = 1;
    if (n.b >= 0) seen[static_cast<size_t>(n.b)] = 1;
  }
  return false;
}

struct State {
  std::vector<double> theta, xi, xi_dot;
  sym::Inputs inputs() const { return {theta.data(), xi.data(), xi_dot.data()}; }
};

State random_state(const Model& m, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  State s{default_parameters(m), std::vector<double>(m.dof()), std::vector<double>(m.dof())};
  s.theta[payload_parameter_index(m)] = 0.15;  // the paper's grasped mass
  for (double& x : s.xi) x = u(rng);
  for (double& x : s.xi_dot) x = u(rng);
  return s;
}

double max_abs(const std::vector<double>& v) {
  double r = 0;
  for (double x : v) r = std::max(r, std::abs(x));
  return r;
}

}  // namespace

TEST_CASE("lagrangian: composite-inertia B equals the Hessian of T in xi_dot", "[lagrangian]") {
  sym::SymbolicModel sm = sym::derive(reference());
  const std::vector<sym::Id> H = sym::kinetic_hessian(sm);
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 10; ++trial) {
    const State s = random_state(reference(), rng);
    const std::vector<double> B = sym::evaluate(sm.graph, sm.mass_matrix, s.inputs());
    const std::vector<double> Hv = sym::evaluate(sm.graph, H, s.inputs());
    // Two exact formulations of the same quantity: they differ by rounding only.
    for (size_t i = 0; i < B.size(); ++i) CHECK(B[i] == Approx(Hv[i]).margin(1e-13 * max_abs(Hv)));
  }
}

TEST_CASE("lagrangian: Christoffel C times xi_dot is the Euler-Lagrange residual", "[lagrangian]") {
  sym::SymbolicModel sm = sym::derive(reference());
  const int N = sm.dof;
  std::mt19937_64 rng(12);
  for (int trial = 0; trial < 10; ++trial) {
    const State s = random_state(reference(), rng);
    const std::vector<double> C = sym::evaluate(sm.graph, sm.coriolis_matrix, s.inputs());
    const std::vector<double> c = sym::evaluate(sm.graph, sm.coriolis, s.inputs());
    for (int i = 0; i < N; ++i) {
      double Cv = 0;
      for (int j = 0; j < N; ++j) Cv += C[i + N * j] * s.xi_dot[j];
      CHECK(Cv == Approx(c[i]).margin(1e-12 * max_abs(c)));
    }
  }
}

TEST_CASE("lagrangian: the bodies' Kirchhoff wrenches give the Euler-Lagrange residual",
          "[lagrangian]") {
  // C xi_dot is emitted as sum_b J_b^T F_b (one reverse sweep seeded with each body's wrench);
  // the direct form d/dt(dT/dxi_dot) - dT/dxi, forward mode over the reverse sweep of T, is a
  // different graph for the same quantity. A wrong cross product or acceleration term in the
  // wrench shows here as an O(1) difference.
  sym::SymbolicModel sm = sym::derive(reference());
  std::mt19937_64 rng(15);
  for (int trial = 0; trial < 10; ++trial) {
    const State s = random_state(reference(), rng);
    const std::vector<double> c = sym::evaluate(sm.graph, sm.coriolis, s.inputs());
    const std::vector<double> r = sym::evaluate(sm.graph, sm.residual, s.inputs());
    for (size_t i = 0; i < c.size(); ++i) CHECK(c[i] == Approx(r[i]).margin(1e-12 * max_abs(r)));
  }
}

TEST_CASE("lagrangian: C(xi, 0) = 0 exactly", "[lagrangian]") {
  sym::SymbolicModel sm = sym::derive(reference());
  std::mt19937_64 rng(13);
  State s = random_state(reference(), rng);
  std::fill(s.xi_dot.begin(), s.xi_dot.end(), 0.0);
  for (double v : sym::evaluate(sm.graph, sm.coriolis, s.inputs())) CHECK(v == 0.0);
  for (double v : sym::evaluate(sm.graph, sm.coriolis_matrix, s.inputs())) CHECK(v == 0.0);
}

TEST_CASE("lagrangian: the structure of B that the physics dictates", "[lagrangian]") {
  const sym::SymbolicModel sm = sym::derive(reference());
  const sym::Graph& g = sm.graph;
  const int N = sm.dof;
  auto B = [&](int i, int j) { return sm.mass_matrix[static_cast<size_t>(i + N * j)]; };
  // B11 = m_total I3, structurally (one node on the diagonal, exact zeros off it).
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      if (i == j)
        CHECK(B(i, j) == B(0, 0));
      else
        CHECK(g.is_constant(B(i, j), 0.0));
    }
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) {
      CHECK(B(i, j) == B(j, i));  // symmetric by construction
      for (int k = 0; k < N; ++k) CHECK_FALSE(depends_on(g, B(i, j), sym::Input::kXiDot, k));
      // Translation never enters B; yaw only rotates the rows of the translational block.
      for (int k = 0; k < 3; ++k) CHECK_FALSE(depends_on(g, B(i, j), sym::Input::kXi, k));
      if (i >= 3 && j >= 3) CHECK_FALSE(depends_on(g, B(i, j), sym::Input::kXi, 5));
    }
}

TEST_CASE("lagrangian: the reference kernels stay within their operation budgets",
          "[lagrangian][ops]") {
  // Operation counts are a deterministic property of the derivation, not a timing.
  sym::SymbolicModel sm = sym::derive(reference());
  const emit::OpCount B = emit::emit_body(sm.graph, {{"B", sm.mass_matrix, {}}}).ops;
  const emit::OpCount g = emit::emit_body(sm.graph, {{"g", sm.gravity, {}}}).ops;
  const emit::OpCount c = emit::emit_body(sm.graph, {{"c", sm.coriolis, {}}}).ops;
  INFO("B: " << B.total() << " ops, C xi_dot: " << c.total() << " ops, g: " << g.total() << " ops");
  CHECK(B.total() <= 1500);
  CHECK(c.total() <= 1000);
  CHECK(g.total() <= 250);
}

TEST_CASE("lagrangian: g is gravity times B's vertical column, and the bias uses it",
          "[lagrangian]") {
  // U is the work of lifting every mass, so dU/dxi = grav * B e_z: the identity that lets the
  // bias kernel get gravity from the residual with xi_ddot = grav e_z.
  sym::SymbolicModel sm = sym::derive(reference());
  const int N = sm.dof;
  std::mt19937_64 rng(14);
  for (int trial = 0; trial < 10; ++trial) {
    const State s = random_state(reference(), rng);
    const double grav = s.theta[gravity_parameter_index(reference())];
    const std::vector<double> g = sym::evaluate(sm.graph, sm.gravity, s.inputs());
    const std::vector<double> B = sym::evaluate(sm.graph, sm.mass_matrix, s.inputs());
    const std::vector<double> c = sym::evaluate(sm.graph, sm.coriolis, s.inputs());
    const std::vector<double> h = sym::evaluate(sm.graph, sm.bias, s.inputs());
    for (int i = 0; i < N; ++i) {
      CHECK(g[i] == Approx(grav * B[i + N * 2]).margin(1e-12 * max_abs(g)));
      CHECK(h[i] == Approx(c[i] + g[i]).margin(1e-12 * (max_abs(c) + max_abs(g))));
    }
  }
}

TEST_CASE("lagrangian: the camera pose is X_WB X_BS, and the part points are seen from it",
          "[lagrangian][kinematics]") {
  // A camera tilted about all three axes and off every body axis, so that R_BS against R_BS^T,
  // R_WB R_BS against R_BS R_WB or a dropped offset would all show.
  auto rotation = [](double roll, double pitch, double yaw) {
    return Eigen::Matrix3d(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                           Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                           Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()));
  };
  Model model = reference();
  model.X_base_camera = {rotation(0.3, -0.7, 1.1), Eigen::Vector3d(0.12, -0.04, -0.06)};
  sym::SymbolicModel sm = sym::derive(model);
  auto matrix = [](const std::vector<double>& v) {
    return Eigen::Map<const Eigen::Matrix3d>(v.data()).eval();
  };
  auto vector = [](const std::vector<double>& v) {
    return Eigen::Map<const Eigen::Vector3d>(v.data()).eval();
  };
  std::mt19937_64 rng(15);
  for (int trial = 0; trial < 10; ++trial) {
    const State s = random_state(model, rng);
    const Eigen::Vector3d p_WB(s.xi[0], s.xi[1], s.xi[2]);
    const Eigen::Matrix3d R_WB = rotation(s.xi[3], s.xi[4], s.xi[5]);
    const Eigen::Matrix3d R_WS = matrix(sym::evaluate(sm.graph, sm.camera_rotation, s.inputs()));
    const Eigen::Vector3d p_WS = vector(sym::evaluate(sm.graph, sm.camera_position, s.inputs()));
    // Rounding of a product of two rotations and a 0.15 m offset added to ~1.5 m: 1e-14.
    CHECK((R_WS - R_WB * model.X_base_camera.R).norm() <= 1e-14);
    CHECK((p_WS - (p_WB + R_WB * model.X_base_camera.p)).norm() <= 1e-14);
    // p_S = R_WS^T (p_WE + R_WE r - p_WS), from the ee pose, against the part-point outputs.
    const Eigen::Matrix3d R_WE = matrix(sym::evaluate(sm.graph, sm.ee_rotation, s.inputs()));
    const Eigen::Vector3d p_WE = vector(sym::evaluate(sm.graph, sm.ee_position, s.inputs()));
    const std::vector<double> p_S = sym::evaluate(sm.graph, sm.part_points, s.inputs());
    for (size_t i = 0; i < model.part_points_ee.size(); ++i) {
      const Eigen::Vector3d expected =
          R_WS.transpose() * (p_WE + R_WE * model.part_points_ee[i] - p_WS);
      CHECK((Eigen::Map<const Eigen::Vector3d>(p_S.data() + 3 * i) - expected).norm() <= 1e-13);
    }
  }
}

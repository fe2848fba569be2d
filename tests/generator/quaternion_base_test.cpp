// The quaternion base (`base: quaternion`) on the symbolic graph, before any code is emitted:
// against MuJoCo's free joint (qpos = (p_W, q_WB w-x-y-z, q), qvel = (v_W, omega_B, q_dot)),
// against the Euler-angle derivation through nu = J(xi) xi_dot, against numeric derivatives
// of its own energy, and its C's skew property with B_dot by finite differences along the
// motion, on the reference model, the Z1 model and a whole-system URDF. (The emitted kernels:
// tests/generated/quaternion_kernels_test.cpp.)
#include "description/error.hpp"
#include "description/loader.hpp"
#include "description/parameters.hpp"
#include "symbolic/lagrangian.hpp"
#include "support/base_maps.hpp"
#include "support/matchers.hpp"
#include "support/mujoco_oracle.hpp"

#include <Eigen/Geometry>
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <random>

using namespace ars::gen;
using ars::test::IsApproxRel;
using ars::test::QuaternionState;
using ars::test::to_quaternion_base;

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

Model with_quaternion_base(Model m) {
  m.base_kind = BaseKind::kQuaternion;
  m.name += "_quat";
  return m;
}

struct Case {
  const char* name;
  Model euler, quat;
};

const std::vector<Case>& cases() {
  static const std::vector<Case> all = [] {
    std::vector<Case> v;
    for (auto [name, path] : {std::pair{"reference", ARS_SOURCE_DIR "/models/reference.yaml"},
                              std::pair{"z1_quad", ARS_SOURCE_DIR "/models/z1_quad.yaml"},
                              std::pair{"urdf whole system", ARS_SOURCE_DIR
                                        "/tests/generator/data/aerial_manipulator.yaml"}}) {
      const Model m = load_description(path);
      v.push_back({name, m, with_quaternion_base(m)});
    }
    return v;
  }();
  return all;
}

// One derived model and numeric evaluation of its outputs.
struct Sym {
  sym::SymbolicModel sm;
  explicit Sym(const Model& m) : sm(sym::derive(m)) {}
  VectorXd eval(const std::vector<sym::Id>& out, const VectorXd& theta, const VectorXd& xi,
                const VectorXd& v) const {
    const std::vector<double> r = sym::evaluate(sm.graph, out, {theta.data(), xi.data(), v.data()});
    return Eigen::Map<const VectorXd>(r.data(), static_cast<Eigen::Index>(r.size()));
  }
  MatrixXd mat(const std::vector<sym::Id>& out, const VectorXd& theta, const VectorXd& xi,
               const VectorXd& v) const {
    const VectorXd r = eval(out, theta, xi, v);
    return Eigen::Map<const MatrixXd>(r.data(), sm.dof, sm.dof);
  }
};

VectorXd theta_of(const Model& m) {
  std::vector<double> t = default_parameters(m);
  t[static_cast<size_t>(payload_parameter_index(m))] = 0.15;
  return Eigen::Map<VectorXd>(t.data(), static_cast<Eigen::Index>(t.size()));
}

// A random configuration of the quaternion base: any attitude (the unit quaternion of four
// normal deviates), joints and velocities in [-1.5, 1.5].
void random_quat_state(const Model& m, std::mt19937_64& rng, VectorXd& xi, VectorXd& nu) {
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  std::normal_distribution<double> normal;
  xi.resize(m.nq());
  nu.resize(m.dof());
  for (int i = 0; i < m.nq(); ++i) xi[i] = u(rng);
  Eigen::Vector4d q(normal(rng), normal(rng), normal(rng), normal(rng));
  xi.segment<4>(3) = q.normalized();
  for (int i = 0; i < m.dof(); ++i) nu[i] = u(rng);
}

}  // namespace

TEST_CASE("quaternion base: B, bias and g equal MuJoCo's free joint to 1e-10",
          "[quaternion][mujoco]") {
#ifdef ARS_WITH_MUJOCO
  for (const Case& c : cases()) {
    DYNAMIC_SECTION(c.name) {
      const Sym q(c.quat);
      const VectorXd theta = theta_of(c.quat);
      ars::test::MujocoOracle mujoco(
          c.quat, std::vector<double>(theta.data(), theta.data() + theta.size()));
      REQUIRE(mujoco.nq() == c.quat.nq());
      std::mt19937_64 rng(0x9a7e);
      for (int trial = 0; trial < 10; ++trial) {
        VectorXd xi, nu;
        random_quat_state(c.quat, rng, xi, nu);
        INFO("xi = " << xi.transpose() << "\nnu = " << nu.transpose());
        const VectorXd zero = VectorXd::Zero(c.quat.dof());
        CHECK_THAT(q.mat(q.sm.mass_matrix, theta, xi, zero),
                   IsApproxRel(mujoco.mass_matrix(xi), 1e-10));
        CHECK_THAT(MatrixXd(q.eval(q.sm.bias, theta, xi, nu)),
                   IsApproxRel(mujoco.bias(xi, nu), 1e-10));
        CHECK_THAT(MatrixXd(q.eval(q.sm.gravity, theta, xi, zero)),
                   IsApproxRel(mujoco.gravity(xi), 1e-10));
        CHECK_THAT(
            MatrixXd(q.eval(q.sm.coriolis, theta, xi, nu) + q.eval(q.sm.gravity, theta, xi, zero)),
            IsApproxRel(mujoco.bias(xi, nu), 1e-10));
      }
    }
  }
#else
  WARN("built without MuJoCo");
#endif
}

TEST_CASE("quaternion base: the Euler kernels through nu = J(xi) xi_dot", "[quaternion]") {
  // With nu = J xi_dot, J = diag(I3, E(phi), I_n): B_euler = J^T B J, g_euler = J^T g and
  // C_euler xi_dot = J^T (B J_dot xi_dot + C nu); the energies and every pose agree.
  for (const Case& c : cases()) {
    DYNAMIC_SECTION(c.name) {
      const Sym e(c.euler), q(c.quat);
      const VectorXd theta = theta_of(c.euler);
      const int N = c.euler.dof();
      std::mt19937_64 rng(0x9a7f);
      std::uniform_real_distribution<double> u(-1.5, 1.5);
      for (int trial = 0; trial < 10; ++trial) {
        VectorXd xi(N), xi_dot(N);
        for (int i = 0; i < N; ++i) xi[i] = u(rng), xi_dot[i] = u(rng);
        xi[4] = std::uniform_real_distribution<double>(-1.2, 1.2)(rng);  // away from +-90 deg
        const QuaternionState qs = to_quaternion_base(xi, xi_dot);
        const VectorXd &xq = qs.xi, &nu = qs.nu;
        const MatrixXd &J = qs.J, &J_dot = qs.J_dot;
        const VectorXd zero = VectorXd::Zero(N);
        INFO("xi = " << xi.transpose() << "\nxi_dot = " << xi_dot.transpose());

        const MatrixXd Bq = q.mat(q.sm.mass_matrix, theta, xq, zero);
        CHECK_THAT(MatrixXd(J.transpose() * Bq * J),
                   IsApproxRel(e.mat(e.sm.mass_matrix, theta, xi, zero), 1e-12));
        CHECK_THAT(MatrixXd(J.transpose() * q.eval(q.sm.gravity, theta, xq, zero)),
                   IsApproxRel(e.eval(e.sm.gravity, theta, xi, zero), 1e-12));
        const VectorXd cq = q.eval(q.sm.coriolis, theta, xq, nu);
        CHECK_THAT(MatrixXd(J.transpose() * (Bq * J_dot * xi_dot + cq)),
                   IsApproxRel(e.eval(e.sm.coriolis, theta, xi, xi_dot), 1e-12));
        CHECK_THAT(MatrixXd(q.eval(q.sm.energy, theta, xq, nu)),
                   IsApproxRel(e.eval(e.sm.energy, theta, xi, xi_dot), 1e-12));
        for (auto member : {&sym::SymbolicModel::body_rotation, &sym::SymbolicModel::ee_position,
                            &sym::SymbolicModel::ee_rotation, &sym::SymbolicModel::camera_position,
                            &sym::SymbolicModel::camera_rotation, &sym::SymbolicModel::part_points,
                            &sym::SymbolicModel::part_jacobian})
          CHECK_THAT(MatrixXd(q.eval(q.sm.*member, theta, xq, nu)),
                     IsApproxRel(e.eval(e.sm.*member, theta, xi, xi_dot), 1e-13));
      }
    }
  }
}

TEST_CASE("quaternion base: g is the derivative of U as the body moves and turns", "[quaternion]") {
  // g's rows: dU/dp_W, the derivative of U as the body turns about its own axes
  // (R_WB exp([e_k]x eps), central differences of the exactly rotated quaternion), dU/dq.
  for (const Case& c : cases()) {
    DYNAMIC_SECTION(c.name) {
      const Sym q(c.quat);
      const VectorXd theta = theta_of(c.quat);
      const int N = c.quat.dof();
      std::mt19937_64 rng(0x9a80);
      for (int trial = 0; trial < 5; ++trial) {
        VectorXd xi, nu;
        random_quat_state(c.quat, rng, xi, nu);
        const VectorXd zero = VectorXd::Zero(N);
        auto U = [&](const VectorXd& x) { return q.eval(q.sm.energy, theta, x, zero)[1]; };
        VectorXd g_num(N);
        const double h = 1e-5;
        for (int k = 0; k < N; ++k) {
          const VectorXd dir = VectorXd::Unit(N, k);
          g_num[k] = (U(ars::test::advance_quaternion_base(xi, dir, h)) -
                      U(ars::test::advance_quaternion_base(xi, dir, -h))) /
                     (2 * h);
        }
        CHECK_THAT(MatrixXd(q.eval(q.sm.gravity, theta, xi, zero)), IsApproxRel(g_num, 1e-8));
      }
    }
  }
}

TEST_CASE("quaternion base: C nu is the Kirchhoff residual and Hamel's, B_dot - 2C is skew",
          "[quaternion]") {
  for (const Case& c : cases()) {
    DYNAMIC_SECTION(c.name) {
      const Sym q(c.quat);
      const VectorXd theta = theta_of(c.quat);
      const int N = c.quat.dof();
      std::mt19937_64 rng(0x9a81);
      for (int trial = 0; trial < 5; ++trial) {
        VectorXd xi, nu;
        random_quat_state(c.quat, rng, xi, nu);
        const VectorXd zero = VectorXd::Zero(N);
        const VectorXd cq = q.eval(q.sm.coriolis, theta, xi, nu);
        // Two derivations on different graphs: Newton-Euler-like wrenches pulled back, and
        // Hamel's equations from T (forward over reverse mode, the turn derivatives X_k T).
        CHECK_THAT(MatrixXd(q.eval(q.sm.residual, theta, xi, nu)), IsApproxRel(cq, 1e-12));
        const MatrixXd C = q.mat(q.sm.coriolis_matrix, theta, xi, nu);
        CHECK_THAT(MatrixXd(C * nu), IsApproxRel(cq, 1e-12));
        // B_dot by central differences of B along the motion (the quaternion turned exactly).
        const double h = 1e-5;
        const MatrixXd B_dot =
            (q.mat(q.sm.mass_matrix, theta, ars::test::advance_quaternion_base(xi, nu, h), zero) -
             q.mat(q.sm.mass_matrix, theta, ars::test::advance_quaternion_base(xi, nu, -h), zero)) /
            (2 * h);
        const MatrixXd N_skew = B_dot - 2 * C;
        CHECK((N_skew + N_skew.transpose()).norm() < 1e-8 * (B_dot.norm() + C.norm()));
        // Not vacuous: C is not symmetric-trivial and B_dot is not zero.
        CHECK(B_dot.norm() > 1e-3);
      }
    }
  }
}

TEST_CASE("quaternion base: no Euler rate matrix, xi has 7 + n entries", "[quaternion]") {
  const Sym q(cases()[0].quat);
  CHECK(q.sm.euler_rate.empty());
  CHECK(q.sm.euler_rate_dot.empty());
  CHECK(q.sm.nq == q.sm.dof + 1);
  CHECK(q.sm.base == BaseKind::kQuaternion);
}

TEST_CASE("quaternion base: the description's base: and extends: keys",
          "[quaternion][description]") {
  const std::string dir = ARS_BINARY_DIR "/quaternion_base_test";
  std::filesystem::create_directories(dir);
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir + "/" + name) << text;
    return dir + "/" + name;
  };
  const std::string ref = ARS_SOURCE_DIR "/models/reference.yaml";
  SECTION("extends gives the same model under the new name and base") {
    const Model base = load_description(ref);
    const Model m = load_description(
        write("ext.yaml", "name: ref_q\nbase: quaternion\nextends: " + ref + "\n"));
    CHECK(m.name == "ref_q");
    CHECK(m.base_kind == BaseKind::kQuaternion);
    CHECK(base.base_kind == BaseKind::kEulerZyx);
    CHECK(default_parameters(m) == default_parameters(base));
    CHECK(m.joints.size() == base.joints.size());
    CHECK(m.X_base_camera.p == base.X_base_camera.p);
    CHECK(m.source_hash != base.source_hash);
  }
  SECTION("an unknown base: is a one-line error naming the allowed values") {
    const std::string path =
        write("bad_base.yaml", "name: x\nbase: rodrigues\nextends: " + ref + "\n");
    try {
      load_description(path);
      FAIL("no error");
    } catch (const DescriptionError& e) {
      const std::string what = e.what();
      CHECK(
          what.find("bad_base.yaml:2: base: expected euler_zyx or quaternion, found 'rodrigues'") !=
          std::string::npos);
      CHECK(what.find('\n') == std::string::npos);
    }
  }
  SECTION("extends: takes no other model keys") {
    const std::string path =
        write("ext_gravity.yaml", "name: x\ngravity: 3\nextends: " + ref + "\n");
    CHECK_THROWS_WITH(load_description(path),
                      Catch::Contains("gravity: expected only name: and base: beside extends:"));
  }
  SECTION("one level of extends only") {
    write("ext1.yaml", "name: a\nextends: " + ref + "\n");
    const std::string path = write("ext2.yaml", "name: b\nextends: ext1.yaml\n");
    CHECK_THROWS_WITH(load_description(path), Catch::Contains("one level only"));
  }
}

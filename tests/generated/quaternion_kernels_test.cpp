// The emitted kernels of the quaternion base (generated/reference_quat, committed, and the Z1
// model's z1_quad_quat, generated at build time) against MuJoCo's free joint, against the
// Euler-angle kernels of the same arm through nu = J(xi) xi_dot, and their own identities
// (C nu, the skew property with B_dot by central differences along the exact motion).
#include "ars_kernels.h"
#include "reference.h"
#include "reference_quat.h"
#include "z1_quad.h"
#include "z1_quad_quat.h"

#include "description/loader.hpp"
#include "support/base_maps.hpp"
#include "support/matchers.hpp"
#include "support/mujoco_oracle.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <catch2/catch.hpp>

#include <random>

namespace {

using ars::test::IsApproxRel;
using ars::test::QuaternionState;
using ars::test::to_quaternion_base;
using Eigen::MatrixXd;
using Eigen::VectorXd;

struct Pair {
  const char* name;
  const ars_kernels* euler;
  const ars_kernels* quat;
  const char* quat_description;
};

std::vector<Pair> pairs() {
  return {{"reference", ars_reference_kernels(), ars_reference_quat_kernels(),
           ARS_SOURCE_DIR "/models/reference_quat.yaml"},
          {"z1_quad", ars_z1_quad_kernels(), ars_z1_quad_quat_kernels(),
           ARS_SOURCE_DIR "/models/z1_quad_quat.yaml"}};
}

VectorXd default_theta(const ars_kernels* k) {
  VectorXd theta(k->num_params);
  k->default_parameters(theta.data());
  theta[k->params.payload_mass] = 0.15;
  return theta;
}

MatrixXd mass_matrix(const ars_kernels* k, const VectorXd& theta, const VectorXd& xi) {
  MatrixXd B(k->nv, k->nv);
  k->mass_matrix(theta.data(), xi.data(), B.data());
  return B;
}
VectorXd vec(int n) { return VectorXd::Zero(n); }

void random_state(const ars_kernels* k, std::mt19937_64& rng, VectorXd& xi, VectorXd& nu) {
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  std::normal_distribution<double> normal;
  xi.resize(k->nq);
  nu.resize(k->nv);
  for (int i = 0; i < k->nq; ++i) xi[i] = u(rng);
  xi.segment<4>(3) =
      Eigen::Vector4d(normal(rng), normal(rng), normal(rng), normal(rng)).normalized();
  for (int i = 0; i < k->nv; ++i) nu[i] = u(rng);
}

}  // namespace

TEST_CASE("quaternion kernels: the table states the base and lacks the Euler rate matrix",
          "[generated][quaternion]") {
  for (const Pair& p : pairs()) {
    DYNAMIC_SECTION(p.name) {
      CHECK(p.quat->base_kind == ARS_BASE_QUATERNION);
      CHECK(p.euler->base_kind == ARS_BASE_EULER_ZYX);
      CHECK(p.quat->nq == p.quat->nv + 1);
      CHECK(p.quat->nv == p.euler->nv);
      CHECK(p.quat->num_params == p.euler->num_params);
      CHECK(p.quat->euler_rate_matrix == nullptr);
      CHECK(p.quat->euler_rate_matrix_dot == nullptr);
      CHECK(p.quat->forward_dynamics != nullptr);
      CHECK(p.quat->coriolis_matrix != nullptr);
    }
  }
}

TEST_CASE(
    "quaternion kernels: B, bias, g, C nu + g and forward dynamics equal MuJoCo's free "
    "joint",
    "[generated][quaternion][mujoco]") {
#ifdef ARS_WITH_MUJOCO
  for (const Pair& p : pairs()) {
    DYNAMIC_SECTION(p.name) {
      const ars_kernels* k = p.quat;
      const ars::gen::Model model = ars::gen::load_description(p.quat_description);
      const VectorXd theta = default_theta(k);
      ars::test::MujocoOracle mujoco(
          model, std::vector<double>(theta.data(), theta.data() + theta.size()));
      REQUIRE(mujoco.nq() == k->nq);
      std::mt19937_64 rng(0x51ab);
      for (int trial = 0; trial < 10; ++trial) {
        VectorXd xi, nu;
        random_state(k, rng, xi, nu);
        INFO("xi = " << xi.transpose() << "\nnu = " << nu.transpose());
        const MatrixXd B_mj = mujoco.mass_matrix(xi);
        const VectorXd h_mj = mujoco.bias(xi, nu);
        CHECK_THAT(mass_matrix(k, theta, xi), IsApproxRel(B_mj, 1e-10));
        VectorXd h = vec(k->nv), c = vec(k->nv), g = vec(k->nv);
        k->bias(theta.data(), xi.data(), nu.data(), h.data());
        k->coriolis(theta.data(), xi.data(), nu.data(), c.data());
        k->gravity(theta.data(), xi.data(), g.data());
        CHECK_THAT(MatrixXd(h), IsApproxRel(h_mj, 1e-10));
        CHECK_THAT(MatrixXd(c + g), IsApproxRel(h_mj, 1e-10));
        CHECK_THAT(MatrixXd(g), IsApproxRel(mujoco.gravity(xi), 1e-10));
        // Forward dynamics against MuJoCo's B and bias solved densely: both exact, they differ
        // by rounding amplified by cond(B).
        VectorXd u(k->nv), a(k->nv);
        for (int i = 0; i < k->nv; ++i) u[i] = std::uniform_real_distribution<double>(-5, 5)(rng);
        REQUIRE(k->forward_dynamics(theta.data(), xi.data(), nu.data(), u.data(), a.data()) == 0);
        const VectorXd a_mj = B_mj.ldlt().solve(u - h_mj);
        CHECK_THAT(MatrixXd(a), IsApproxRel(a_mj, 1e-8));
      }
    }
  }
#else
  WARN("built without MuJoCo");
#endif
}

TEST_CASE("quaternion kernels: the Euler kernels through nu = J(xi) xi_dot",
          "[generated][quaternion]") {
  for (const Pair& p : pairs()) {
    DYNAMIC_SECTION(p.name) {
      const int N = p.euler->nv;
      const VectorXd theta = default_theta(p.euler);
      std::mt19937_64 rng(0x51ac);
      std::uniform_real_distribution<double> u(-1.5, 1.5);
      for (int trial = 0; trial < 10; ++trial) {
        VectorXd xi(N), xi_dot(N);
        for (int i = 0; i < N; ++i) xi[i] = u(rng), xi_dot[i] = u(rng);
        xi[4] = std::uniform_real_distribution<double>(-1.2, 1.2)(rng);  // away from +-90 deg
        const QuaternionState qs = to_quaternion_base(xi, xi_dot);
        const VectorXd &xq = qs.xi, &nu = qs.nu;
        const MatrixXd &J = qs.J, &J_dot = qs.J_dot;
        INFO("xi = " << xi.transpose() << "\nxi_dot = " << xi_dot.transpose());

        const MatrixXd Bq = mass_matrix(p.quat, theta, xq);
        CHECK_THAT(MatrixXd(J.transpose() * Bq * J),
                   IsApproxRel(mass_matrix(p.euler, theta, xi), 1e-12));
        VectorXd gq = vec(N), ge = vec(N), cq = vec(N), ce = vec(N), hq = vec(N), he = vec(N);
        p.quat->gravity(theta.data(), xq.data(), gq.data());
        p.euler->gravity(theta.data(), xi.data(), ge.data());
        CHECK_THAT(MatrixXd(J.transpose() * gq), IsApproxRel(ge, 1e-12));
        p.quat->coriolis(theta.data(), xq.data(), nu.data(), cq.data());
        p.euler->coriolis(theta.data(), xi.data(), xi_dot.data(), ce.data());
        CHECK_THAT(MatrixXd(J.transpose() * (Bq * J_dot * xi_dot + cq)), IsApproxRel(ce, 1e-12));
        p.quat->bias(theta.data(), xq.data(), nu.data(), hq.data());
        p.euler->bias(theta.data(), xi.data(), xi_dot.data(), he.data());
        CHECK_THAT(MatrixXd(J.transpose() * (Bq * J_dot * xi_dot + hq)), IsApproxRel(he, 1e-12));
        // Forward dynamics: nu_dot = J xi_ddot + J_dot xi_dot under u_q = J^-T u_euler.
        VectorXd ue(N), ae(N), aq(N);
        for (int i = 0; i < N; ++i) ue[i] = u(rng);
        const VectorXd uq = J.transpose().lu().solve(ue);
        REQUIRE(p.euler->forward_dynamics(theta.data(), xi.data(), xi_dot.data(), ue.data(),
                                          ae.data()) == 0);
        REQUIRE(p.quat->forward_dynamics(theta.data(), xq.data(), nu.data(), uq.data(),
                                         aq.data()) == 0);
        CHECK_THAT(MatrixXd(aq), IsApproxRel(J * ae + J_dot * xi_dot, 1e-9));
        Eigen::Vector2d TUq, TUe;
        p.quat->energy(theta.data(), xq.data(), nu.data(), TUq.data());
        p.euler->energy(theta.data(), xi.data(), xi_dot.data(), TUe.data());
        CHECK_THAT(MatrixXd(TUq), IsApproxRel(TUe, 1e-12));
        Eigen::Matrix3d Rq, Re;
        Eigen::Vector3d pq, pe;
        p.quat->body_rotation(xq.data(), Rq.data());
        p.euler->body_rotation(xi.data(), Re.data());
        CHECK_THAT(MatrixXd(Rq), IsApproxRel(Re, 1e-13));
        p.quat->ee_pose(xq.data(), pq.data(), Rq.data());
        p.euler->ee_pose(xi.data(), pe.data(), Re.data());
        CHECK_THAT(MatrixXd(pq), IsApproxRel(pe, 1e-13));
        CHECK_THAT(MatrixXd(Rq), IsApproxRel(Re, 1e-13));
        p.quat->camera_pose(xq.data(), pq.data(), Rq.data());
        p.euler->camera_pose(xi.data(), pe.data(), Re.data());
        CHECK_THAT(MatrixXd(pq), IsApproxRel(pe, 1e-13));
        CHECK_THAT(MatrixXd(Rq), IsApproxRel(Re, 1e-13));
        MatrixXd Sq(3, p.euler->num_points), Se(3, p.euler->num_points);
        p.quat->part_points_camera(xq.data(), Sq.data());
        p.euler->part_points_camera(xi.data(), Se.data());
        CHECK_THAT(Sq, IsApproxRel(Se, 1e-13));
        MatrixXd Jq(3 * p.euler->num_points, p.euler->num_joints), Je = Jq;
        p.quat->part_jacobian_camera(xq.data(), Jq.data());
        p.euler->part_jacobian_camera(xi.data(), Je.data());
        CHECK_THAT(Jq, IsApproxRel(Je, 1e-13));
      }
    }
  }
}

TEST_CASE("quaternion kernels: C nu = coriolis and B_dot - 2C is skew-symmetric",
          "[generated][quaternion]") {
  for (const Pair& p : pairs()) {
    DYNAMIC_SECTION(p.name) {
      const ars_kernels* k = p.quat;
      const VectorXd theta = default_theta(k);
      std::mt19937_64 rng(0x51ad);
      for (int trial = 0; trial < 10; ++trial) {
        VectorXd xi, nu;
        random_state(k, rng, xi, nu);
        MatrixXd C(k->nv, k->nv);
        VectorXd c = vec(k->nv);
        k->coriolis_matrix(theta.data(), xi.data(), nu.data(), C.data());
        k->coriolis(theta.data(), xi.data(), nu.data(), c.data());
        CHECK_THAT(MatrixXd(C * nu), IsApproxRel(c, 1e-12));
        const double h = 1e-5;
        const MatrixXd B_dot =
            (mass_matrix(k, theta, ars::test::advance_quaternion_base(xi, nu, h)) -
             mass_matrix(k, theta, ars::test::advance_quaternion_base(xi, nu, -h))) /
            (2 * h);
        const MatrixXd S = B_dot - 2 * C;
        CHECK((S + S.transpose()).norm() < 1e-8 * (B_dot.norm() + C.norm()));
        CHECK(B_dot.norm() > 1e-3);
      }
    }
  }
}

// The stability bound (38): the terms from a B built by hand, the reference model at hover
// against the closed form |B12 A^+| = |s| (s the first moment of mass), the A of (33) against
// a finite difference of F = u R_WB e3, and the worst case over the workspace.
#include "sim/tune/stability_bound.hpp"

#include "reference.h"
#include "sim/tune/job.hpp"

#include <catch2/catch.hpp>

#include <Eigen/Geometry>

#include <cmath>

using namespace ars::tune;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

Eigen::VectorXd reference_theta() {
  Eigen::VectorXd theta(ARS_REFERENCE_NUM_PARAMS);
  ars_reference_default_parameters(theta.data());
  return theta;
}

}  // namespace

TEST_CASE("bound terms of a hand-built B at hover", "[stability]") {
  // B11 = m I3, B12 = diag(a, b, c); at hover A = -[e3]x, A^+ = [e3]x, so
  // B12 A^+ = [[0, -a, 0], [b, 0, 0], [0, 0, 0]] with spectral norm max(a, b);
  // |B12|_2 = max(a, b, c); u = m g; beta = max(a, b) / (m g); k = m / max(a, b, c).
  const double m = 2.0, a = 0.03, b = 0.05, c = 0.08, g = 9.81;
  Eigen::MatrixXd B = Eigen::MatrixXd::Identity(8, 8);
  B.topLeftCorner<3, 3>() = m * Eigen::Matrix3d::Identity();
  B.block<3, 3>(0, 3) = Eigen::Vector3d(a, b, c).asDiagonal();
  B.block<3, 3>(3, 0) = B.block<3, 3>(0, 3).transpose();
  const Eigen::Matrix3d A =
      thrust_rate_matrix(Eigen::Matrix3d::Identity(), Eigen::Matrix3d::Identity());
  Eigen::Matrix3d A_hand;
  A_hand << 0, 1, 0, -1, 0, 0, 0, 0, 0;
  CHECK((A - A_hand).norm() == 0);
  const BoundTerms t = bound_terms(B, A, g);
  CHECK_THAT(t.u, WithinRel(m * g, 1e-15));
  CHECK_THAT(t.B12_Aplus, WithinRel(b, 1e-12));  // SVD to round-off
  CHECK_THAT(t.B12_norm, WithinRel(c, 1e-12));
  CHECK_THAT(t.beta, WithinRel(b / (m * g), 1e-12));
  CHECK_THAT(t.k, WithinRel(m / c, 1e-12));

  // The three forms at the paper's gains (k1 3, alpha1 5, k2 10): k1(k1+k2)+alpha1 = 44.
  StabilityConstraints s{t.beta, t.k, g, 0.1};
  const ars::runtime::OuterGains paper;
  CHECK(gain_combination(paper) == 44);
  const auto v = s.values(paper);
  CHECK_THAT(v[0], WithinRel(5 * b / (m * g), 1e-12));
  CHECK_THAT(v[1], WithinRel(44 * b / (m * g), 1e-12));
  CHECK_THAT(v[2], WithinRel(44 / (2 * (m / c) * g), 1e-12));
  CHECK(s.hold(paper));
  // The limits with the margin: (1 - 0.1) m g / b = 353.16 and 0.9 * 2 (m/c) g = 441.45.
  CHECK_THAT(s.limit_b(), WithinRel(0.9 * m * g / b, 1e-12));
  CHECK_THAT(s.limit_condensed(), WithinRel(0.9 * 2 * m / c * g, 1e-12));
  ars::runtime::OuterGains big = paper;
  big.k1 = 18;  // 18 * 28 + 5 = 509 > 441
  CHECK_FALSE(s.hold(big));
}

TEST_CASE("the reference model at hover: |B12 A^+| = |B12| = |s|, s the first moment of mass",
          "[stability]") {
  // At phi = 0, T = I and the translational momentum is m v + omega x s, so B12 = -[s]x; with
  // A^+ = [e3]x, M = B12 A^+ has M^T M = diag-block [[s3^2+s1^2, s1 s2], [s1 s2, s3^2+s2^2]] whose
  // largest eigenvalue is |s|^2. s is read off B's entries: B(1,5) = -s1... (B12 = -[s]x).
  const Eigen::VectorXd theta = reference_theta();
  Eigen::VectorXd xi = Eigen::VectorXd::Zero(ARS_REFERENCE_DOF);
  xi.tail<5>() << 0.4, -0.8, 1.0, -0.6, 0.3;
  Eigen::MatrixXd B(ARS_REFERENCE_DOF, ARS_REFERENCE_DOF);
  ars_reference_mass_matrix(theta.data(), xi.data(), B.data());
  const Eigen::Matrix3d B12 = B.block<3, 3>(0, 3);
  // -[s]x = [[0, s3, -s2], [-s3, 0, s1], [s2, -s1, 0]]
  const Eigen::Vector3d s(B12(1, 2), B12(2, 0), B12(0, 1));
  REQUIRE((B12 + skew(s)).norm() < 1e-14);  // B12 is exactly -[s]x at hover
  const double m = B(0, 0), g = theta(ARS_REFERENCE_NUM_PARAMS - 1);
  const Eigen::Matrix3d A =
      thrust_rate_matrix(Eigen::Matrix3d::Identity(), Eigen::Matrix3d::Identity());
  const BoundTerms t = bound_terms(B, A, g);
  CHECK_THAT(t.B12_Aplus, WithinRel(s.norm(), 1e-12));
  CHECK_THAT(t.B12_norm, WithinRel(s.norm(), 1e-12));
  CHECK_THAT(t.beta, WithinRel(s.norm() / (m * g), 1e-12));  // = |c| / g, c the CoM offset
  CHECK_THAT(t.k, WithinRel(m / s.norm(), 1e-12));
}

TEST_CASE("A of (33) is the phi_ddot term of d^2/dt^2 (u R_WB e3)", "[stability]") {
  // Along phi(t) = phi0 + phi_ddot t^2 / 2 (phi_dot(0) = 0, u constant) F_dot(0) = u A phi_ddot
  // exactly; the central second difference has error O(h^2) ~ 1e-8 relative at h = 1e-4.
  const double u = 20;
  const Eigen::Vector3d phi0(0.2, -0.35, 0.7), phi_ddot(1.3, -0.4, 2.1);
  auto F = [&](double t) {
    Eigen::VectorXd xi = Eigen::VectorXd::Zero(ARS_REFERENCE_DOF);
    xi.segment<3>(3) = phi0 + 0.5 * t * t * phi_ddot;
    Eigen::Matrix3d R;
    ars_reference_body_rotation(xi.data(), R.data());
    return Eigen::Vector3d(u * R.col(2));
  };
  const double h = 1e-4;
  const Eigen::Vector3d F_ddot = (F(h) - 2 * F(0) + F(-h)) / (h * h);
  Eigen::VectorXd xi = Eigen::VectorXd::Zero(ARS_REFERENCE_DOF);
  xi.segment<3>(3) = phi0;
  Eigen::Matrix3d R, T;
  ars_reference_body_rotation(xi.data(), R.data());
  ars_reference_euler_rate_matrix(xi.data(), T.data());
  const Eigen::Vector3d predicted = u * thrust_rate_matrix(R, T) * phi_ddot;
  CHECK((F_ddot - predicted).norm() < 1e-5 * predicted.norm());
}

TEST_CASE("the workspace's worst case covers its samples, the grasp and the corners",
          "[stability]") {
  WorkspaceOptions o;
  o.joints = joint_ranges(ars_reference_kernels());
  REQUIRE(o.joints.size() == 5);
  CHECK_THAT(o.joints[1].lower, WithinAbs(-5 * M_PI / 6, 1e-15));
  CHECK_THAT(o.joints[1].upper, WithinAbs(M_PI / 3, 1e-15));
  o.samples = 200;
  const Eigen::VectorXd theta = reference_theta();
  const WorkspaceBound empty = evaluate_workspace(ars_reference_kernels(), theta, o);
  o.payload_masses = {0.0, 0.15};
  const WorkspaceBound grasp = evaluate_workspace(ars_reference_kernels(), theta, o);
  // The grid: q1, q5 in [-160, 160] deg at -160, 160, 0 (the midpoint); q2..q4 in [-150, 60] deg
  // at -150, 60, -45 and 0: 3 * 4^3 * 3 = 576 configurations, plus 200 draws, plus the search.
  CHECK(empty.sampling.find("a grid of 576") != std::string::npos);
  CHECK(empty.configurations > 576 + 200);
  CHECK(grasp.configurations > 2 * (576 + 200));
  // A payload at the end effector moves the centre of mass further from the UAV origin.
  CHECK(grasp.beta > empty.beta);
  CHECK(grasp.payload_beta == 0.15);
  CHECK(grasp.k < empty.k);
  // The worst beta is at least that of the grid's configurations, e.g. the arm hanging straight.
  Eigen::VectorXd xi = Eigen::VectorXd::Zero(ARS_REFERENCE_DOF);
  Eigen::MatrixXd B(ARS_REFERENCE_DOF, ARS_REFERENCE_DOF);
  ars_reference_mass_matrix(theta.data(), xi.data(), B.data());
  const BoundTerms straight = bound_terms(
      B, thrust_rate_matrix(Eigen::Matrix3d::Identity(), Eigen::Matrix3d::Identity()), 9.81);
  CHECK(empty.beta >= straight.beta);
  // |c| of the reference model is a few cm: beta = |c| / g of order 1e-3 .. 1e-2 s^2.
  CHECK(empty.beta > 1e-3);
  CHECK(empty.beta < 2e-2);
  CHECK_THAT(empty.g, WithinRel(9.81, 1e-15));
}

// The generated kinematics kernels (end-effector pose, camera pose, part points and their
// Jacobian in the camera frame, the Euler rate matrix and its derivative) against the numeric
// oracle's world-frame forward kinematics, against each other and against finite differences,
// for every generated model.
//
// Tolerances:
// - Poses and points: both sides are products of ~10 exact transforms, so they differ by
//   rounding only: 1e-12 norm-wise relative. Part points recomputed from world-frame poses
//   lose ~1 digit in the difference of positions of a few metres (see that test): 1e-11.
// - T(phi): the oracle's T is exact (product rule on the elementary rotations): 1e-13.
// - Derivatives by sixth-order central differences (finite_difference.hpp), ~1e-13 relative
//   on unit-scale angles: part Jacobian, T_dot, omega_W vs R_dot: 1e-9.
#include "model_kernels.hpp"

#include "support/finite_difference.hpp"
#include "support/matchers.hpp"
#include "support/numeric_dynamics.hpp"
#include "support/random_states.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

namespace ars::test {
namespace {

constexpr double kRoundingTol = 1e-12;
constexpr double kDifferenceTol = 1e-9;
constexpr int kRandomStates = 8;

// The part points as one stacked vector (p_1; ...; p_m), the row order of the Jacobian.
Eigen::VectorXd stacked(const Eigen::Matrix3Xd& p) {
  return Eigen::Map<const Eigen::VectorXd>(p.data(), p.size());
}

// xi with its joint angles replaced by q.
Eigen::VectorXd with_joints(const Eigen::VectorXd& xi, const Eigen::VectorXd& q) {
  Eigen::VectorXd out = xi;
  out.tail(q.size()) = q;
  return out;
}

}  // namespace

TEST_CASE("generated: ee pose equals the numeric forward kinematics", "[generated][kinematics]") {
  for (const KernelApi& api : generated_models()) {
    DYNAMIC_SECTION(api.name) {
      const Kernels k(api);
      const NumericDynamics oracle(k.model());
      for (const TestState& s : test_states(k.model(), 0xd0001, kRandomStates)) {
        INFO("state: " << s.name << "\nxi = " << s.xi.transpose());
        const Eigen::Matrix4d X_WE = k.ee_pose(s.xi);
        CHECK_THAT(Eigen::MatrixXd(X_WE), IsApproxRel(oracle.ee_transform(s.xi), kRoundingTol));
        // R_WE is a proper rotation.
        const Eigen::Matrix3d R = X_WE.topLeftCorner<3, 3>();
        CHECK_THAT(Eigen::MatrixXd(R.transpose() * R),
                   IsApproxRel(Eigen::Matrix3d::Identity(), 1e-14));
        CHECK(R.determinant() == Approx(1.0).epsilon(1e-14));
      }
    }
  }
}

TEST_CASE("generated: the camera pose is the body pose composed with the description's camera",
          "[generated][kinematics]") {
  for (const KernelApi& api : generated_models()) {
    DYNAMIC_SECTION(api.name) {
      const Kernels k(api);
      const gen::Pose& X_BS = k.model().X_base_camera;
      const NumericDynamics oracle(k.model());
      for (const TestState& s : test_states(k.model(), 0xd0007, kRandomStates)) {
        INFO("state: " << s.name << "\nxi = " << s.xi.transpose());
        const Eigen::Matrix4d X_WS = k.camera_pose(s.xi);
        const Eigen::Matrix3d R_WS = X_WS.topLeftCorner<3, 3>();
        const Eigen::Vector3d p_WS = X_WS.topRightCorner<3, 1>();
        // R_WS = R_WB R_BS and p_WS = p_WB + R_WB p_BS, with R_WB from body_rotation.
        const Eigen::Matrix3d R_WB = k.body_rotation(s.xi);
        CHECK_THAT(Eigen::MatrixXd(R_WS), IsApproxRel(R_WB * X_BS.R, kRoundingTol));
        CHECK_THAT(Eigen::MatrixXd(p_WS),
                   IsApproxRel(s.xi.head<3>() + R_WB * X_BS.p, kRoundingTol));
        // The oracle's X_W,B X_BS, with its own R_WB.
        CHECK_THAT(Eigen::MatrixXd(X_WS), IsApproxRel(oracle.camera_transform(s.xi), kRoundingTol));
        // The joints do not move the camera.
        Eigen::VectorXd bent = s.xi;
        bent.tail(k.dof() - 6).array() += 0.3;
        CHECK_THAT(Eigen::MatrixXd(k.camera_pose(bent)), IsApproxRel(X_WS, 1e-15));
      }
    }
  }
}

TEST_CASE("generated: the part points are the ee pose's points seen from the camera pose",
          "[generated][kinematics]") {
  // p_S,i = R_WS^T (p_WE + R_WE r_i - p_WS): camera_pose and ee_pose against
  // part_points_camera, three kernels that share no emitted code.
  for (const KernelApi& api : generated_models()) {
    DYNAMIC_SECTION(api.name) {
      const Kernels k(api);
      const std::vector<Eigen::Vector3d>& r = k.model().part_points_ee;
      for (const TestState& s : test_states(k.model(), 0xd0008, kRandomStates)) {
        INFO("state: " << s.name << "\nxi = " << s.xi.transpose());
        const Eigen::Matrix4d X_WS = k.camera_pose(s.xi), X_WE = k.ee_pose(s.xi);
        const Eigen::Matrix3d R_WS = X_WS.topLeftCorner<3, 3>(), R_WE = X_WE.topLeftCorner<3, 3>();
        const Eigen::Vector3d p_WS = X_WS.topRightCorner<3, 1>(),
                              p_WE = X_WE.topRightCorner<3, 1>();
        Eigen::Matrix3Xd expected(3, r.size());
        for (size_t i = 0; i < r.size(); ++i)
          expected.col(static_cast<Eigen::Index>(i)) =
              R_WS.transpose() * (p_WE + R_WE * r[i] - p_WS);
        // Positions of up to ~4 m enter the difference p_WE - p_WS, whose size is ~0.5 m: the
        // rounding of p is amplified ~10 times relative to the points.
        CHECK_THAT(Eigen::MatrixXd(k.part_points_camera(s.xi)), IsApproxRel(expected, 1e-11));
      }
    }
  }
}

TEST_CASE("generated: part points in the camera frame", "[generated][kinematics]") {
  for (const KernelApi& api : generated_models()) {
    DYNAMIC_SECTION(api.name) {
      const Kernels k(api);
      const NumericDynamics oracle(k.model());
      Rng rng(0xd0002);
      for (const TestState& s : test_states(k.model(), 0xd0003, kRandomStates)) {
        INFO("state: " << s.name << "\nxi = " << s.xi.transpose());
        const Eigen::Matrix3Xd p_S = k.part_points_camera(s.xi);
        CHECK_THAT(Eigen::MatrixXd(p_S),
                   IsApproxRel(oracle.part_points_camera(s.xi), kRoundingTol));
        // The camera rides on the multirotor: the base pose does not move the points in {Rs}.
        Eigen::VectorXd moved = s.xi;
        moved.head<6>() = rng.uniform(6, -1.5, 1.5);
        CHECK_THAT(Eigen::MatrixXd(k.part_points_camera(moved)), IsApproxRel(p_S, 1e-14));
      }
    }
  }
}

TEST_CASE("generated: the part Jacobian is the derivative of the part points",
          "[generated][kinematics]") {
  for (const KernelApi& api : generated_models()) {
    DYNAMIC_SECTION(api.name) {
      const Kernels k(api);
      const NumericDynamics oracle(k.model());
      const int n = k.dof() - 6;
      for (const TestState& s : test_states(k.model(), 0xd0004, kRandomStates)) {
        INFO("state: " << s.name << "\nxi = " << s.xi.transpose());
        const Eigen::VectorXd q = s.xi.tail(n);
        const Eigen::MatrixXd J = k.part_jacobian_camera(s.xi);
        // Against differences of the generated points, and of the oracle's.
        const Eigen::MatrixXd J_generated = jacobian(
            [&](const Eigen::VectorXd& x) {
              return stacked(k.part_points_camera(with_joints(s.xi, x)));
            },
            q);
        const Eigen::MatrixXd J_oracle = jacobian(
            [&](const Eigen::VectorXd& x) {
              return stacked(oracle.part_points_camera(with_joints(s.xi, x)));
            },
            q);
        CHECK_THAT(J, IsApproxRel(J_generated, kDifferenceTol));
        CHECK_THAT(J, IsApproxRel(J_oracle, kDifferenceTol));
      }
    }
  }
}

TEST_CASE("generated: the Euler rate matrix maps Euler rates to the world angular velocity",
          "[generated][kinematics]") {
  for (const KernelApi& api : generated_models()) {
    DYNAMIC_SECTION(api.name) {
      const Kernels k(api);
      for (const TestState& s : test_states(k.model(), 0xd0005, kRandomStates)) {
        INFO("state: " << s.name << "\nxi = " << s.xi.transpose());
        const Eigen::Vector3d phi = s.xi.segment<3>(3), phi_dot = s.xi_dot.segment<3>(3);
        const Eigen::Matrix3d T = k.euler_rate_matrix(s.xi);
        CHECK_THAT(Eigen::MatrixXd(T), IsApproxRel(euler_rate_matrix(phi), 1e-13));
        // omega_W = vee(R_dot R^T), R_dot by differences of R_WB along phi_dot.
        const Eigen::Matrix3d R_dot = derivative(
            [&](double t) { return Eigen::Matrix3d(euler_rotation(phi + t * phi_dot)); });
        const Eigen::Vector3d omega_W = vee(R_dot * euler_rotation(phi).transpose());
        CHECK_THAT(Eigen::MatrixXd(T * phi_dot), IsApproxRel(omega_W, kDifferenceTol));
        // det T = cos(pitch): T loses rank exactly at gimbal lock.
        CHECK(std::abs(T.determinant() - std::cos(phi[1])) <= 1e-14);
      }
    }
  }
}

TEST_CASE("generated: T_dot is the time derivative of T", "[generated][kinematics]") {
  for (const KernelApi& api : generated_models()) {
    DYNAMIC_SECTION(api.name) {
      const Kernels k(api);
      for (const TestState& s : test_states(k.model(), 0xd0006, kRandomStates)) {
        INFO("state: " << s.name << "\nxi = " << s.xi.transpose()
                       << "\nxi_dot = " << s.xi_dot.transpose());
        const double h = kStep / std::max(1.0, s.xi_dot.lpNorm<Eigen::Infinity>());
        const Eigen::Matrix3d T_dot = directional_derivative(
            [&](const Eigen::VectorXd& x) { return k.euler_rate_matrix(x); }, s.xi, s.xi_dot, h);
        CHECK_THAT(Eigen::MatrixXd(k.euler_rate_matrix_dot(s.xi, s.xi_dot)),
                   IsApproxRel(T_dot, kDifferenceTol));
      }
    }
  }
}

}  // namespace ars::test

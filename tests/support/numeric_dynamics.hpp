// An independent numeric oracle for the dynamic model: world-frame kinematics with 4x4
// homogeneous transforms, the kinetic and potential energies in their physical form, and
// B, g, C xi_dot obtained from the energies by finite differences of the Euler–Lagrange
// equations. It shares nothing with the generator's formulation (link-frame velocity
// recursion, (m, m c, I_o) parameters, symbolic differentiation): only the conventions.
//
// Conventions (docs/equations.md): xi = (x, y, z, roll, pitch, yaw, q1..qn); world z up,
// gravity (0, 0, -g); R_WB = Rz(yaw) Ry(pitch) Rx(roll); link i's frame
// X_W,i = X_W,i-1 * joints[i].X_parent_joint * Rot(axis_i, q_i); the payload is a point mass
// at Model::payload_point_ee in the ee frame X_W,n * X_tip_ee.
//
// Accuracy, with the step of finite_difference.hpp:
// - mass_matrix: T is exactly quadratic in xi_dot, so the second difference with unit steps
//   has no truncation error; the error is rounding, ~1e-15 relative to ||B||.
// - momentum: likewise exact up to rounding (T's first difference in xi_dot with unit steps).
// - gravity, coriolis: sixth-order central differences in xi, ~1e-13 of the energies' size
//   (|U|, |T| per rad or m), see finite_difference.hpp.
// - euler_rate_matrix: exact (product rule on the elementary rotations).
#pragma once

#include "description/model.hpp"

#include <Eigen/Core>

#include <vector>

namespace ars::test {

// Mass properties of one body in physical form, in the body frame.
struct RigidBody {
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Eigen::Matrix3d I_com = Eigen::Matrix3d::Zero();  // about the CoM, body axes
};

// (m, c, I_com) recovered from one body's block (m, m c, I_o) of theta
// (layout: description/parameters.hpp). A massless body gets c = 0 and I_com = I_o.
RigidBody rigid_body_from_parameters(const double* block10);

// The homogeneous transform [R p; 0 1].
Eigen::Matrix4d homogeneous(const Eigen::Matrix3d& R, const Eigen::Vector3d& p);
Eigen::Matrix4d homogeneous(const gen::Pose& X);

// Rotation by `angle` about the unit vector `axis` (Rodrigues' formula).
Eigen::Matrix3d axis_rotation(const Eigen::Vector3d& axis, double angle);

// R_WB = Rz(yaw) Ry(pitch) Rx(roll), phi = (roll, pitch, yaw).
Eigen::Matrix3d euler_rotation(const Eigen::Vector3d& phi);

// T(phi) with omega_W = T phi_dot, column k = vee(dR/dphi_k R^T) with dR/dphi_k by the
// product rule on the three elementary rotations. 3x3.
Eigen::Matrix3d euler_rate_matrix(const Eigen::Vector3d& phi);

// The axial vector of the skew-symmetric part of S: S = [w]x gives w.
Eigen::Vector3d vee(const Eigen::Matrix3d& S);

class NumericDynamics {
 public:
  // The model with the inertias, payload mass and gravity of theta (the model's defaults
  // when theta is empty).
  explicit NumericDynamics(const gen::Model& model, const std::vector<double>& theta = {});

  int dof() const { return dof_; }
  const std::vector<RigidBody>& bodies() const { return bodies_; }  // 0 = base, 1..n links
  double payload_mass() const { return payload_mass_; }
  double gravity_acceleration() const { return gravity_; }

  // Kinematics. xi: 6+n.
  std::vector<Eigen::Matrix4d> body_transforms(const Eigen::VectorXd& xi) const;  // X_W,b
  Eigen::Matrix4d ee_transform(const Eigen::VectorXd& xi) const;                  // X_W,E
  Eigen::Matrix4d camera_transform(const Eigen::VectorXd& xi) const;              // X_W,S
  Eigen::Vector3d payload_point_world(const Eigen::VectorXd& xi) const;           // p_W
  // The part points in the camera frame {Rs}: 3 x m, column k = point k.
  Eigen::Matrix3Xd part_points_camera(const Eigen::VectorXd& xi) const;

  // Energies in physical form.
  //   T = sum_b 1/2 m_b |v_com,b|^2 + 1/2 w_b^T (R_b I_com,b R_b^T) w_b + 1/2 m_p |v_p|^2
  //   U = g (sum_b m_b z_com,b + m_p z_p)
  // with w_0 = T(phi) phi_dot, w_i = w_i-1 + a_i q_dot_i (a_i the joint axis in world) and
  // v_r = p_dot + w_0 x (r - p_WB) + sum_{j <= b} q_dot_j a_j x (r - o_j) (geometric
  // Jacobian, o_j the origin of link j's frame, which lies on joint j's axis).
  double kinetic_energy(const Eigen::VectorXd& xi, const Eigen::VectorXd& xi_dot) const;
  double potential_energy(const Eigen::VectorXd& xi) const;

  // B = d^2 T / d xi_dot^2: (6+n)x(6+n), symmetrised.
  Eigen::MatrixXd mass_matrix(const Eigen::VectorXd& xi) const;
  // p = dT / d xi_dot: 6+n.
  Eigen::VectorXd momentum(const Eigen::VectorXd& xi, const Eigen::VectorXd& xi_dot) const;
  // g = dU / d xi: 6+n.
  Eigen::VectorXd gravity(const Eigen::VectorXd& xi) const;
  // C xi_dot = d/dt (dT/d xi_dot) - dT/d xi at xi_ddot = 0, i.e. (dp/dxi) xi_dot - dT/dxi:
  // the Euler–Lagrange residual of the free motion. 6+n.
  Eigen::VectorXd coriolis(const Eigen::VectorXd& xi, const Eigen::VectorXd& xi_dot) const;
  // C xi_dot + g.
  Eigen::VectorXd bias(const Eigen::VectorXd& xi, const Eigen::VectorXd& xi_dot) const;

 private:
  gen::Model model_;
  int n_ = 0, dof_ = 0;
  std::vector<RigidBody> bodies_;
  double payload_mass_ = 0.0, gravity_ = 0.0;
};

}  // namespace ars::test

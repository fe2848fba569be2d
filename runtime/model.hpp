// The controller's own copy of a dynamic model: the generated kernels of one aerial
// manipulator (through the model-agnostic table ars_kernels) and a parameter vector theta that
// may differ from the plant's. Storage is allocated once, at construction.
#pragma once

#include "reference.h"  // the ars_kernels table type (identical in every generated header)

#include <Eigen/Core>

#include <string>

namespace ars::runtime {

/// A generated model and the parameters the controller believes in.
class Model {
 public:
  /// Wraps `kernels` (static storage, not owned) with the description's default parameters.
  explicit Model(const ars_kernels* kernels);
  /// Wraps `kernels` with parameters `theta` (num_params x 1). Throws std::invalid_argument
  /// when the size is wrong or a value is not finite.
  Model(const ars_kernels* kernels, const Eigen::VectorXd& theta);

  /// Degrees of freedom 6 + n.
  int dof() const { return kernels_->dof; }
  /// Number of arm joints n.
  int num_joints() const { return kernels_->num_joints; }
  /// Number of parameters (10 per body, payload mass, gravity).
  int num_params() const { return kernels_->num_params; }
  /// The kernel table.
  const ars_kernels* kernels() const { return kernels_; }
  /// The parameters theta, num_params x 1.
  const Eigen::VectorXd& theta() const { return theta_; }
  /// Replaces theta (same size; throws std::invalid_argument otherwise).
  void set_theta(const Eigen::VectorXd& theta);

  /// Index of the payload mass in theta: 10 (n + 1).
  int payload_index() const { return 10 * (num_joints() + 1); }
  /// Index of gravity in theta: 10 (n + 1) + 1.
  int gravity_index() const { return payload_index() + 1; }
  /// Total mass: sum of the bodies' masses plus the payload.
  double total_mass() const;

  /// B(xi), eq. (2). xi: dof x 1; B: dof x dof, column-major, preallocated by the caller.
  void mass_matrix(const Eigen::VectorXd& xi, Eigen::MatrixXd& B) const {
    kernels_->mass_matrix(theta_.data(), xi.data(), B.data());
  }
  /// C(xi, xi_dot) xi_dot + g(xi), eq. (2). h: dof x 1, preallocated.
  void bias(const Eigen::VectorXd& xi, const Eigen::VectorXd& xi_dot, Eigen::VectorXd& h) const {
    kernels_->bias(theta_.data(), xi.data(), xi_dot.data(), h.data());
  }
  /// R_WB = Rz(yaw) Ry(pitch) Rx(roll) from xi(3..5).
  void body_rotation(const Eigen::VectorXd& xi, Eigen::Matrix3d& R_WB) const {
    kernels_->body_rotation(xi.data(), R_WB.data());
  }
  /// T(phi) with omega_W = T phi_dot (world-frame angular velocity from ZYX Euler rates).
  void euler_rate_matrix(const Eigen::VectorXd& xi, Eigen::Matrix3d& T) const {
    kernels_->euler_rate_matrix(xi.data(), T.data());
  }
  /// d/dt T(phi) along xi_dot.
  void euler_rate_matrix_dot(const Eigen::VectorXd& xi, const Eigen::VectorXd& xi_dot,
                             Eigen::Matrix3d& T_dot) const {
    kernels_->euler_rate_matrix_dot(xi.data(), xi_dot.data(), T_dot.data());
  }

 private:
  const ars_kernels* kernels_;
  Eigen::VectorXd theta_;
};

/// The camera frame {Rs} in the body frame, (p_BS, R_BS): the kernels' camera_pose at xi = 0,
/// where the body frame is the world frame. The description's `camera:` is its one source.
void camera_in_body(const ars_kernels* kernels, Eigen::Vector3d& p_BS, Eigen::Matrix3d& R_BS);

}  // namespace ars::runtime

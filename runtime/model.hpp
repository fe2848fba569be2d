// The controller's own copy of a dynamic model: the generated kernels of one aerial
// manipulator (through the model-agnostic table ars_kernels) and a parameter vector theta that
// may differ from the plant's. Storage is allocated once, at construction.
#pragma once

#include "ars_kernels.h"  // the kernel table, the same for every generated model

#include <Eigen/Core>

#include <string>

namespace ars::runtime {

/// The payload's mass plus the sum of the bodies' masses in theta, laid out as the kernels'
/// table says.
double total_mass(const ars_kernels* kernels, const Eigen::VectorXd& theta);
/// The sum of the bodies' masses in theta (no payload).
double bodies_mass(const ars_kernels* kernels, const Eigen::VectorXd& theta);

/// A generated model and the parameters the controller believes in. The kernels are called
/// through kernels() with theta().data().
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
  /// Number of parameters (a block per body, payload mass, gravity: layout()).
  int num_params() const { return kernels_->num_params; }
  /// The kernel table.
  const ars_kernels* kernels() const { return kernels_; }
  /// The parameters theta, num_params x 1.
  const Eigen::VectorXd& theta() const { return theta_; }
  /// Replaces theta (same size; throws std::invalid_argument otherwise).
  void set_theta(const Eigen::VectorXd& theta);
  /// Sets theta(index) (no allocation; throws std::invalid_argument for an index out of range
  /// or a value that is not finite).
  void set_parameter(int index, double value);

  /// Where the parameters are in theta (the model's table: one source).
  const ars_parameter_layout& layout() const { return kernels_->params; }
  /// Index in theta of body `body`'s `field` (ARS_BODY_M, ARS_BODY_MCX, ..., ARS_BODY_IZZ;
  /// body 0 is the multirotor, 1..n the links).
  int body_parameter(int body, int field) const {
    return ars_body_parameter(&kernels_->params, body, field);
  }
  /// Index of the payload mass in theta.
  int payload_index() const { return kernels_->params.payload_mass; }
  /// Index of gravity in theta.
  int gravity_index() const { return kernels_->params.gravity; }
  /// Total mass: sum of the bodies' masses plus the payload.
  double total_mass() const { return runtime::total_mass(kernels_, theta_); }

 private:
  const ars_kernels* kernels_;
  Eigen::VectorXd theta_;
};

/// The camera frame {Rs} in the body frame, (p_BS, R_BS): the kernels' camera_pose at xi = 0,
/// where the body frame is the world frame. The description's `camera:` is its one source.
void camera_in_body(const ars_kernels* kernels, Eigen::Vector3d& p_BS, Eigen::Matrix3d& R_BS);

}  // namespace ars::runtime

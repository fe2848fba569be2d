// The simulated aerial manipulator: the generated forward dynamics of the TRUE parameters,
// B xi_ddot + C xi_dot + g = u_bar, integrated by classical RK4 with the input held constant
// over each step (zero-order hold).
#pragma once

#include "ars_kernels.h"

#include <Eigen/Core>

#include <string>

namespace ars::sim {

/// The plant's state and its integrator. Buffers are allocated at construction.
class Plant {
 public:
  /// A plant of model `kernels` (not owned) with parameters `theta` (num_params x 1).
  Plant(const ars_kernels* kernels, const Eigen::VectorXd& theta);

  /// Sets the state: xi, xi_dot both dof x 1.
  void set_state(const Eigen::VectorXd& xi, const Eigen::VectorXd& xi_dot);
  /// Advances by `dt` seconds with `substeps` RK4 steps, holding u_bar (dof x 1).
  /// Returns false (state left at the last good substep) when the forward dynamics fails:
  /// B not positive definite or a non-finite acceleration; reason() then says which.
  bool step(const Eigen::VectorXd& u_bar, double dt, int substeps = 1);
  /// xi_ddot at the current state under u_bar (dof x 1); false on a kernel failure.
  bool acceleration(const Eigen::VectorXd& u_bar, Eigen::VectorXd& xi_ddot);

  /// The generalised coordinates xi (dof x 1).
  const Eigen::VectorXd& xi() const { return xi_; }
  /// Their rates xi_dot (dof x 1).
  const Eigen::VectorXd& xi_dot() const { return xi_dot_; }
  /// The true parameters (num_params x 1).
  const Eigen::VectorXd& theta() const { return theta_; }
  /// Mutable true parameters (events: a payload attaches). Keep the size.
  Eigen::VectorXd& theta() { return theta_; }
  /// The model.
  const ars_kernels* kernels() const { return kernels_; }
  /// Why the last step failed (a static string), or "".
  const char* reason() const { return reason_; }

 private:
  bool derivative(const Eigen::VectorXd& xi, const Eigen::VectorXd& xi_dot,
                  const Eigen::VectorXd& u_bar, Eigen::VectorXd& xi_ddot);

  const ars_kernels* kernels_;
  Eigen::VectorXd theta_, xi_, xi_dot_;
  // RK4 stages: positions' rates are the velocities, so only accelerations are stored.
  Eigen::VectorXd a1_, a2_, a3_, a4_, xi_tmp_, v2_, v3_, v4_;
  const char* reason_ = "";
};

}  // namespace ars::sim

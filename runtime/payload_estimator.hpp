// The grasped payload's mass, online at the control rate: recursive least squares on the
// regressor's payload column, from the measurements and the input u_bar the controller applied.
//
// Every signal goes through the same 2nd-order state-variable filter
// H(s) = w^2 / (s^2 + 2 zeta w s + w^2) (zeta = 1/sqrt 2), whose second state is the filtered
// signal's derivative: the filtered accelerations xi_ddot_f come without differentiating noise,
// and the filtered input u_f matches them (the filtered formulation). With the estimator's
// base parameters theta_b0 (the payload-free model: ars identify's estimate, or the plant's), the
// residual r = u_f - Y_b(xi_f, xi_dot_f, xi_ddot_f) theta_b0 is explained by the payload:
// r = y_p m, y_p = Y_b d_b the regressor's payload column (d_b = theta_b of a unit payload). The
// scalar RLS with forgetting factor lambda = exp(-dt / memory) weighs each row c by 1 / s_c^2,
// s_c^2 the row's residual variance measured over the first `variance_time` seconds (before any
// grasp: the sensors' noise and the model's error as the residual shows them) and then held, so
// that the weights do not depend on the estimate's own error. Its estimate after N rows is the
// exponentially weighted least-squares solution m = sum lambda^(N-k) y_k' W r_k /
// sum lambda^(N-k) y_k' W y_k exactly (no prior). Every buffer is allocated at construction:
// update() never touches the heap; a step whose rows are not finite (a NaN sensor) is skipped.
#pragma once

#include "runtime/backstepping.hpp"

#include "ars_kernels.h"

#include <Eigen/Core>

#include <string>

namespace ars::runtime {

struct PayloadEstimatorOptions {
  double cutoff = 5;         ///< Hz, the state-variable filter's natural frequency
  double memory = 0.2;       ///< s, the forgetting time constant: lambda = exp(-dt / memory)
  double variance_time = 1;  ///< s, measuring the rows' residual variances (the weights)
  double initial_mass = 0;   ///< kg, the estimate before any data
  /// Empty when usable, else one clause naming the entry.
  std::string check() const;
};

class PayloadEstimator {
 public:
  /// An estimator for model `kernels` (Euler base, with base_regressor and base_parameters)
  /// whose payload-free base parameters are `theta_b0` (num_base_params) and whose gravity is
  /// theta(gravity) of the description; `dt` the control period. Throws std::invalid_argument.
  PayloadEstimator(const ars_kernels* kernels, const Eigen::VectorXd& theta_b0,
                   const PayloadEstimatorOptions& options, double dt);

  /// Starts the filters at rest at this measurement and input (no transient), the estimate
  /// at options.initial_mass.
  void reset(const Measurement& m, const Eigen::VectorXd& u_bar);
  /// One control period: the filters advance with the measurement and the input applied,
  /// then the RLS update. Returns the estimate, kg. No heap allocation.
  double update(const Measurement& m, const Eigen::VectorXd& u_bar);

  double mass() const { return mass_; }         ///< kg
  double information() const { return info_; }  ///< sum of the weighted y_p^2, forgotten
  /// Whether the last update() changed the estimate (the variances known, the rows finite).
  bool updated() const { return updated_; }
  /// The last update's rows (nv each): the residual r, the payload column y_p and the weights
  /// 1 / s_c^2 (zero while the variances are measured).
  const Eigen::VectorXd& residual() const { return r_; }
  const Eigen::VectorXd& payload_column() const { return y_p_; }
  const Eigen::VectorXd& weights() const { return w_; }
  /// The forgetting factor per update, exp(-dt / memory).
  double forgetting_factor() const { return lambda_; }
  /// The steps skipped for rows that were not finite.
  long skipped() const { return skipped_; }
  const PayloadEstimatorOptions& options() const { return options_; }

 private:
  void start_filters(const Measurement& m, const Eigen::VectorXd& u_bar);  // at rest there
  void load(const Measurement& m);  // xi_, xi_dot_ from a measurement (position zero)
  void filter_step(Eigen::VectorXd& y, Eigen::VectorXd& ydot, const Eigen::VectorXd& x) const;

  const ars_kernels* k_;
  PayloadEstimatorOptions options_;
  double dt_, lambda_;
  double f11_, f12_, f21_, f22_, g1_, g2_;  // the filter's exact discretisation
  Eigen::VectorXd theta_, theta_b0_, d_b_;
  Eigen::VectorXd xi_, xi_dot_;                            // from the measurement
  Eigen::VectorXd xi_f_, xi_fd_, v_f_, a_f_, u_f_, u_fd_;  // filter states
  Eigen::MatrixXd Y_b_;
  Eigen::VectorXd r_, y_p_, var_, w_;
  double mass_ = 0, info_ = 0;
  bool started_ = false, updated_ = false, restart_ = false;
  long steps_ = 0, skipped_ = 0, hold_ = 0;
  long start_steps_ = 0, variance_steps_ = 0;  // the filters' start; the variances' window
};

}  // namespace ars::runtime

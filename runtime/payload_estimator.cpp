#include "runtime/payload_estimator.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ars::runtime {

std::string PayloadEstimatorOptions::check() const {
  if (!(cutoff > 0) || !std::isfinite(cutoff)) return "cutoff: expected a positive frequency (Hz)";
  if (!(memory > 0) || !std::isfinite(memory))
    return "memory: expected a positive time (s; the forgetting factor is exp(-dt / memory))";
  if (!(variance_time > 0) || !std::isfinite(variance_time))
    return "variance_time: expected a positive time (s)";
  if (!std::isfinite(initial_mass)) return "initial_mass: expected a finite mass (kg)";
  return "";
}

PayloadEstimator::PayloadEstimator(const ars_kernels* k, const Eigen::VectorXd& theta_b0,
                                   const PayloadEstimatorOptions& options, double dt)
    : k_(k), options_(options), dt_(dt) {
  if (!k || k->base_kind != ARS_BASE_EULER_ZYX || !k->base_regressor || !k->base_parameters ||
      !k->euler_rate_matrix)
    throw std::invalid_argument(
        "payload estimator: expected an Euler-angle model with base_regressor and "
        "base_parameters");
  if (theta_b0.size() != k->num_base_params || !theta_b0.allFinite())
    throw std::invalid_argument("payload estimator: expected " +
                                std::to_string(k->num_base_params) +
                                " finite base parameters theta_b0");
  if (const std::string m = options.check(); !m.empty())
    throw std::invalid_argument("payload estimator: " + m);
  if (!(dt > 0)) throw std::invalid_argument("payload estimator: expected a positive dt");
  const int nv = k->nv, p = k->num_base_params;
  lambda_ = std::exp(-dt / options.memory);
  // The filters' start (5 time constants 1 / (zeta w)), then the variances' window.
  start_steps_ = std::lround(5 * std::sqrt(2.0) / (2 * M_PI * options.cutoff) / dt);
  variance_steps_ = std::max(2L, std::lround(options.variance_time / dt));
  // The filter x' = A x + b u, A = [0 1; -w^2 -2 zeta w], b = (0, w^2), discretised exactly for
  // an input held over dt: Phi = exp(A dt), Gamma = int_0^dt exp(A s) ds b (power series; w dt
  // is small).
  const double w = 2 * M_PI * options.cutoff, zeta = 1 / std::sqrt(2.0);
  Eigen::Matrix2d A;
  A << 0, 1, -w * w, -2 * zeta * w;
  Eigen::Matrix2d Phi = Eigen::Matrix2d::Identity(), S = Eigen::Matrix2d::Identity() * dt;
  Eigen::Matrix2d term = Eigen::Matrix2d::Identity();
  for (int i = 1; i < 30; ++i) {
    term = term * A * dt / i;  // (A dt)^i / i!
    Phi += term;
    S += term * dt / (i + 1);  // A^i dt^(i+1) / (i+1)!
  }
  const Eigen::Vector2d Gamma = S * Eigen::Vector2d(0, w * w);
  f11_ = Phi(0, 0), f12_ = Phi(0, 1), f21_ = Phi(1, 0), f22_ = Phi(1, 1);
  g1_ = Gamma(0), g2_ = Gamma(1);
  // Gravity from the description; d_b = theta_b(unit payload) - theta_b(no payload).
  theta_.resize(k->num_params);
  k->default_parameters(theta_.data());
  Eigen::VectorXd th = theta_, b1(p), b0(p);
  th(k->params.payload_mass) = 1;
  k->base_parameters(th.data(), b1.data());
  th(k->params.payload_mass) = 0;
  k->base_parameters(th.data(), b0.data());
  d_b_ = b1 - b0;
  theta_b0_ = theta_b0;
  xi_ = Eigen::VectorXd::Zero(nv);
  xi_dot_ = Eigen::VectorXd::Zero(nv);
  xi_f_ = xi_fd_ = v_f_ = a_f_ = u_f_ = u_fd_ = Eigen::VectorXd::Zero(nv);
  Y_b_ = Eigen::MatrixXd::Zero(nv, p);
  r_ = y_p_ = var_ = w_ = Eigen::VectorXd::Zero(nv);
  mass_ = options.initial_mass;
}

void PayloadEstimator::load(const Measurement& m) {
  const int n = k_->num_joints;
  xi_.head<3>().setZero();
  xi_.segment<3>(3) = m.phi;
  xi_.tail(n) = m.q;
  // phi_dot = T(phi)^-1 R_WB omega_B.
  Eigen::Matrix3d R, T;
  k_->body_rotation(xi_.data(), R.data());
  k_->euler_rate_matrix(xi_.data(), T.data());
  xi_dot_.head<3>() = m.v_W;
  xi_dot_.segment<3>(3) = T.partialPivLu().solve(R * m.omega_B);
  xi_dot_.tail(n) = m.q_dot;
}

void PayloadEstimator::filter_step(Eigen::VectorXd& y, Eigen::VectorXd& ydot,
                                   const Eigen::VectorXd& x) const {
  for (Eigen::Index i = 0; i < y.size(); ++i) {
    const double y0 = y(i), d0 = ydot(i);
    y(i) = f11_ * y0 + f12_ * d0 + g1_ * x(i);
    ydot(i) = f21_ * y0 + f22_ * d0 + g2_ * x(i);
  }
}

void PayloadEstimator::start_filters(const Measurement& m, const Eigen::VectorXd& u_bar) {
  load(m);
  xi_f_ = xi_;
  xi_fd_.setZero();
  v_f_ = xi_dot_;
  a_f_.setZero();
  u_f_ = u_bar;
  u_fd_.setZero();
  restart_ = !(xi_.allFinite() && xi_dot_.allFinite() && u_bar.allFinite());
}

void PayloadEstimator::reset(const Measurement& m, const Eigen::VectorXd& u_bar) {
  start_filters(m, u_bar);
  var_.setZero();
  w_.setZero();
  mass_ = options_.initial_mass;
  info_ = 0;
  started_ = true;
  updated_ = false;
  steps_ = 0;
  skipped_ = 0;
  hold_ = 0;
}

double PayloadEstimator::update(const Measurement& m, const Eigen::VectorXd& u_bar) {
  updated_ = false;
  if (!started_) {
    reset(m, u_bar);
    return mass_;
  }
  if (restart_) {
    start_filters(m, u_bar);
    hold_ = start_steps_;  // the filters' start again before the next update
    return mass_;
  }
  load(m);
  filter_step(xi_f_, xi_fd_, xi_);
  filter_step(v_f_, a_f_, xi_dot_);
  filter_step(u_f_, u_fd_, u_bar);
  k_->base_regressor(theta_.data(), xi_f_.data(), v_f_.data(), a_f_.data(), Y_b_.data());
  r_ = u_f_;
  r_.noalias() -= Y_b_ * theta_b0_;
  y_p_.noalias() = Y_b_ * d_b_;
  if (!r_.allFinite() || !y_p_.allFinite()) {
    // A sensor or the input was not finite: the estimate holds, the filters start again at
    // the next sample (they hold the NaN otherwise).
    ++skipped_;
    restart_ = true;
    return mass_;
  }
  if (hold_ > 0) {
    --hold_;
    return mass_;
  }
  ++steps_;
  if (steps_ <= start_steps_) return mass_;
  if (steps_ <= start_steps_ + variance_steps_) {
    // The rows' residual variances at the initial mass (a running mean), then held.
    const double n = static_cast<double>(steps_ - start_steps_);
    for (Eigen::Index c = 0; c < r_.size(); ++c) {
      const double e = r_(c) - y_p_(c) * options_.initial_mass;
      var_(c) += (e * e - var_(c)) / n;
    }
    if (steps_ < start_steps_ + variance_steps_) return mass_;
    // The weights: 1 / s_c^2, a floor of 1e-12 of the largest variance for exact rows.
    const double floor = std::max(var_.maxCoeff() * 1e-12, 1e-300);
    for (Eigen::Index c = 0; c < r_.size(); ++c) w_(c) = 1 / std::max(var_(c), floor);
    return mass_;
  }
  double info = 0, gain = 0;
  for (Eigen::Index c = 0; c < r_.size(); ++c) {
    info += w_(c) * y_p_(c) * y_p_(c);
    gain += w_(c) * y_p_(c) * (r_(c) - y_p_(c) * mass_);
  }
  info_ = lambda_ * info_ + info;
  if (info_ > 0) mass_ += gain / info_;
  updated_ = true;
  return mass_;
}

}  // namespace ars::runtime

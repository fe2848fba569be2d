#include "runtime/visual_servo.hpp"

#include "runtime/geometry.hpp"
#include "runtime/image_features.hpp"
#include "runtime/model.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace ars::runtime {

namespace {

bool positive(double x) { return std::isfinite(x) && x > 0; }

}  // namespace

// --- adaptive gain ------------------------------------------------------------------------

double AdaptiveGain::operator()(double error_norm) const {
  if (law == Law::paper) {
    // tanh(beta / ||e||) -> 1 as ||e|| -> 0: the gain is lambda_max at the goal.
    const double t = error_norm > 0 ? std::tanh(beta / error_norm) : 1.0;
    return std::max(lambda_min, lambda_max * t);
  }
  const double a = lambda_zero - lambda_infinity;
  return a * std::exp(-slope_zero * error_norm / a) + lambda_infinity;
}

std::string AdaptiveGain::check() const {
  if (law == Law::paper) {
    if (!positive(lambda_max))
      return fmt::format("gain.lambda_max: expected > 0, found {}", lambda_max);
    if (!positive(lambda_min) || lambda_min > lambda_max)
      return fmt::format("gain.lambda_min: expected in (0, lambda_max = {}], found {}", lambda_max,
                         lambda_min);
    if (!positive(beta)) return fmt::format("gain.beta: expected > 0, found {}", beta);
    return {};
  }
  if (!positive(lambda_infinity))
    return fmt::format("gain.lambda_infinity: expected > 0, found {}", lambda_infinity);
  if (!std::isfinite(lambda_zero) || lambda_zero <= lambda_infinity)
    return fmt::format("gain.lambda_zero: expected > lambda_infinity = {}, found {}",
                       lambda_infinity, lambda_zero);
  if (!positive(slope_zero))
    return fmt::format("gain.slope_zero: expected > 0, found {}", slope_zero);
  return {};
}

std::string TaskWeights::check() const {
  if (!positive(error_half))
    return fmt::format("weights.error_half: expected > 0, found {}", error_half);
  if (!positive(floor) || floor > 1)
    return fmt::format("weights.floor: expected in (0, 1], found {}", floor);
  if (!std::isfinite(limit_margin) || limit_margin < 0)
    return fmt::format("weights.limit_margin: expected >= 0 rad, found {}", limit_margin);
  if (!std::isfinite(direction_horizon) || direction_horizon < 0)
    return fmt::format("weights.direction_horizon: expected >= 0 s, found {}", direction_horizon);
  if (!(direction_filter > 0 && direction_filter <= 1))
    return fmt::format("weights.direction_filter: expected in (0, 1], found {}", direction_filter);
  return {};
}

std::string VisualServoOptions::check() const {
  if (std::string m = gain.check(); !m.empty()) return m;
  if (std::string m = weights.check(); !m.empty()) return m;
  if (!std::isfinite(secondary_gain) || secondary_gain < 0)
    return fmt::format("secondary_gain: expected >= 0 1/s, found {}", secondary_gain);
  if (!std::isfinite(far_damping) || far_damping < 0)
    return fmt::format("far_damping: expected >= 0, found {}", far_damping);
  if (!positive(damping_threshold))
    return fmt::format("damping_threshold: expected > 0, found {}", damping_threshold);
  if (!std::isfinite(max_damping) || max_damping < 0)
    return fmt::format("max_damping: expected >= 0, found {}", max_damping);
  if (!std::isfinite(max_speed) || max_speed < 0)
    return fmt::format("max_speed: expected >= 0 m/s (0: unbounded), found {}", max_speed);
  if (!std::isfinite(max_yaw_rate) || max_yaw_rate < 0)
    return fmt::format("max_yaw_rate: expected >= 0 rad/s (0: unbounded), found {}", max_yaw_rate);
  if (!std::isfinite(omega_compensation) || omega_compensation < 0 || omega_compensation > 1)
    return fmt::format("omega_compensation: expected in [0, 1], found {}", omega_compensation);
  if (!std::isfinite(compensation_depth) || compensation_depth < 0)
    return fmt::format("compensation_depth: expected >= 0 m, found {}", compensation_depth);
  if (min_points < 1) return fmt::format("min_points: expected >= 1, found {}", min_points);
  if (!std::isfinite(position_anchor) || position_anchor < 0)
    return fmt::format("position_anchor: expected >= 0 1/s (0: off), found {}", position_anchor);
  return {};
}

// --- the servo ----------------------------------------------------------------------------

VisualServo::VisualServo(const ars_kernels* kernels, VisualServoOptions options)
    : kernels_(kernels),
      options_(options),
      n_(kernels->num_joints),
      m_(kernels->num_points),
      N_(kernels->num_joints + 4),
      reference_(kernels->num_joints),
      anchored_(kernels->num_joints),
      q_ref_(Eigen::VectorXd::Zero(kernels->num_joints)),
      heading_(Eigen::VectorXd::Constant(kernels->num_joints, -1.0)),
      svd_(2 * kernels->num_points, kernels->num_joints + 4,
           Eigen::ComputeThinU | Eigen::ComputeThinV) {
  if (std::string msg = options_.check(); !msg.empty()) throw std::invalid_argument(msg);
  if (m_ < 1)
    throw std::invalid_argument(fmt::format(
        "model {}: expected part points for the visual servo, found none", kernels->name));
  if (options_.min_points > m_)
    throw std::invalid_argument(fmt::format("min_points: expected <= the {} part points, found {}",
                                            m_, options_.min_points));
  xi_.setZero(kernels->dof);
  camera_in_body(kernels, p_BS_, R_BS_);
  // The servo's model of the mounting (options: an offset from the description's).
  const Eigen::Vector3d& o = options_.camera_rpy_offset;
  camera_offset_ = !options_.camera_position_offset.isZero(0) || !o.isZero(0);
  R_offset_ = rotation_zyx(o(0), o(1), o(2));
  p_offset_S_ = R_BS_.transpose() * options_.camera_position_offset;
  p_BS_ += options_.camera_position_offset;
  R_BS_ = R_BS_ * R_offset_;
  r_S_ = R_BS_.transpose() * p_BS_;
  lower_.setZero(n_), upper_.setZero(n_), velocity_.setZero(n_);
  kernels->joint_limits(lower_.data(), upper_.data(), velocity_.data());
  const Eigen::VectorXd& scale = options_.weights.input_scale;
  if (scale.size() != 0 && (scale.size() != N_ || !scale.allFinite() || (scale.array() < 0).any()))
    throw std::invalid_argument(fmt::format(
        "weights.input_scale: expected {} factors >= 0 (n + 4), found {}", N_, scale.size()));
  // The rest posture: given, or the middle of the limits (0 for a joint without limits).
  rest_ = options_.rest_posture.size() == n_ ? options_.rest_posture : 0.5 * (lower_ + upper_);
  for (int j = 0; j < n_; ++j)
    if (!std::isfinite(rest_(j))) rest_(j) = 0;
  if (options_.rest_posture.size() != 0 && options_.rest_posture.size() != n_)
    throw std::invalid_argument(fmt::format("rest_posture: expected {} joint angles, found {}", n_,
                                            options_.rest_posture.size()));

  VisualServoState& s = state_;
  s.P_r.setZero(3, m_);
  s.s_r.setZero(2, m_);
  s.s_o.setZero(2, m_);
  s.used.setZero(m_);
  s.e.setZero(2 * m_);
  s.J.setZero(2 * m_, N_);
  s.Lbar_omega.setZero(2 * m_, 2);
  s.W.setOnes(N_);
  s.limit_factor.setOnes(n_);
  s.singular_values.setZero(std::min(2 * m_, N_));
  s.J_pinv.setZero(N_, 2 * m_);
  s.xibar_dot_star.setZero(N_);
  task_w_.setOnes(N_);
  Wsqrt_.setOnes(N_);
  rhs_.setZero(2 * m_);
  xi_N_.setZero(N_);
  base_.setZero(N_);
  G_.setZero(N_, 2);
  J_r_.setZero(3 * m_, n_);
  A_.setZero(2 * m_, N_);
  P_N_.setZero(N_, N_);
}

void VisualServo::compute_error(const TargetObservation& target, const Eigen::VectorXd& q) {
  VisualServoState& s = state_;
  xi_.tail(n_) = q;
  kernels_->part_points_camera(xi_.data(), s.P_r.data());
  kernels_->part_jacobian_camera(xi_.data(), J_r_.data());
  if (camera_offset_) {
    // From the description's camera frame S to the believed one S': p_S' = R_o^T (p_S - p_o),
    // dp_S'/dq = R_o^T dp_S/dq (fixed-size columns: no allocation).
    for (int i = 0; i < m_; ++i) {
      const Eigen::Vector3d P = s.P_r.col(i);
      s.P_r.col(i) = R_offset_.transpose() * (P - p_offset_S_);
      for (int c = 0; c < n_; ++c) {
        const Eigen::Vector3d d = J_r_.block<3, 1>(3 * i, c);
        J_r_.block<3, 1>(3 * i, c) = R_offset_.transpose() * d;
      }
    }
  }
  s.used_points = 0;
  s.J.setZero();
  s.Lbar_omega.setZero();
  s.e.setZero();
  for (int i = 0; i < m_; ++i) {
    const Eigen::Vector3d P = s.P_r.col(i);
    const bool part_ok = P.z() > 1e-6;
    const bool target_ok = target.visible(i) != 0 && std::isfinite(target.Z(i)) &&
                           target.Z(i) > 1e-6 && target.s.col(i).allFinite();
    s.s_r.col(i) = part_ok ? project(P) : Eigen::Vector2d::Zero();
    s.s_o.col(i) = target.s.col(i);
    s.used(i) = part_ok && target_ok;
    if (!s.used(i)) continue;
    ++s.used_points;
    s.e.segment<2>(2 * i) = s.s_r.col(i) - s.s_o.col(i);  // eq. (28)
    // Part: s_ri_dot = Pi(P_ri) J_ri q_dot.
    s.J.block(2 * i, 0, 2, n_).noalias() = projection_jacobian(P) * J_r_.middleRows(3 * i, 3);
    // Target: s_oi_dot = L_v v + (L_w - L_v [r]x) omega.
    const Eigen::Matrix<double, 2, 6> L = point_interaction_matrix(target.s.col(i), target.Z(i));
    const Eigen::Matrix<double, 2, 3> Lw = L.rightCols<3>() - L.leftCols<3>() * skew(r_S_);
    s.J.block(2 * i, n_, 2, 3) = -L.leftCols<3>();
    s.J.block(2 * i, n_ + 3, 2, 1) = -Lw.col(2);
    s.Lbar_omega.middleRows(2 * i, 2) = Lw.leftCols<2>();
  }
  s.error_norm = s.e.norm();
}

void VisualServo::weighted_pseudo_inverse(const Eigen::VectorXd& W_diag, double task_damping2) {
  VisualServoState& s = state_;
  // J+ = W J^T (J W J^T)^-1 = W^1/2 (J W^1/2)+ when J W^1/2 has full row rank; by the SVD of
  // J W^1/2, never by inverting J W J^T, and with damping of its small singular values (near
  // the goal the error lives in the 6 directions of a rigid motion, and J W J^T is singular).
  Wsqrt_ = W_diag.cwiseSqrt();
  A_.noalias() = s.J * Wsqrt_.asDiagonal();
  svd_.compute(A_);
  const Eigen::VectorXd& sv = svd_.singularValues();
  s.singular_values = sv;
  const double eps = options_.damping_threshold,
               mu_max2 = options_.max_damping * options_.max_damping;
  s.damping = 0;
  s.J_pinv.setZero();
  const int rank_expected = std::min<int>(2 * s.used_points, static_cast<int>(sv.size()));
  double sigma_min = sv.size() > 0 && rank_expected > 0 ? sv(rank_expected - 1) : 0;
  for (int k = 0; k < sv.size(); ++k) {
    const double sigma = sv(k);
    if (!(sigma > 0)) continue;
    double mu2 = task_damping2;
    if (sigma < eps) mu2 += (1 - (sigma / eps) * (sigma / eps)) * mu_max2;
    s.damping = std::max(s.damping, mu2);
    const double inv = sigma / (sigma * sigma + mu2);
    s.J_pinv.noalias() +=
        (inv * Wsqrt_.asDiagonal() * svd_.matrixV().col(k)) * svd_.matrixU().col(k).transpose();
  }
  s.condition = sigma_min > 0 ? sv(0) / sigma_min : std::numeric_limits<double>::infinity();
}

void VisualServo::task_weights(double error_norm) {
  VisualServoState& s = state_;
  const TaskWeights& w = options_.weights;
  const double e2 = error_norm * error_norm, h2 = w.error_half * w.error_half;
  s.rho = e2 / (e2 + h2);
  const double uav = w.floor + (1 - w.floor) * s.rho, arm = w.floor + (1 - w.floor) * (1 - s.rho);
  task_w_.head(n_).setConstant(arm);
  task_w_.tail(4).setConstant(uav);
  if (w.input_scale.size() == N_) task_w_.array() *= w.input_scale.array();
}

namespace {

// How much a joint counts as heading for its nearer limit, from u = horizon / (the time it
// would take to reach it at its rate): 0 moving away (u <= 0), 1 when it would reach it within
// the horizon (u >= 1), smooth (C1) between; horizon 0: the hard switch of Chan and Dubey.
double heading_share(double u, double horizon) {
  if (horizon <= 0) return u > 0 ? 1.0 : 0.0;
  const double x = std::clamp(u, 0.0, 1.0);
  return x * x * (3 - 2 * x);
}

}  // namespace

void VisualServo::limit_factors(const Eigen::VectorXd& q, const Eigen::VectorXd& direction) {
  VisualServoState& s = state_;
  s.limit_factor.setOnes();
  if (!options_.weights.joint_limits) return;
  const double margin = options_.weights.limit_margin;
  const double horizon = options_.weights.direction_horizon;
  for (int j = 0; j < n_; ++j) {
    const double a = lower_(j) + margin, b = upper_(j) - margin;
    // No weighting for a joint without limits or with a range narrower than two margins.
    if (!std::isfinite(a) || !std::isfinite(b) || !(b > a)) continue;
    const double qj = q(j), d = direction(j);
    // dH/dq has the sign of 2 q - a - b: towards the nearer limit. The rate towards it, and
    // how far it is (<= 0 at or beyond it).
    const double grad_sign = 2 * qj - a - b;
    const double towards_rate = grad_sign >= 0 ? d : -d;
    const double distance = grad_sign >= 0 ? b - qj : qj - a;
    const double u = towards_rate <= 0 ? 0.0
                     : distance <= 0   ? 1.0
                     : horizon > 0     ? horizon * towards_rate / distance
                                       : 1.0;
    // Low-pass over the frames (a noisy rate flips its sign from frame to frame), except at
    // or beyond the shrunk limit, where a joint moving towards it is blocked at once.
    const double raw = heading_share(u, horizon);
    const double alpha = options_.weights.direction_filter;
    const double t = distance <= 0 && towards_rate > 0 ? 1.0
                     : heading_(j) < 0                 ? raw
                                                       : heading_(j) + alpha * (raw - heading_(j));
    heading_(j) = t;
    if (t == 0) continue;
    // Chan and Dubey's factor, 0 at or beyond the shrunk limit, blended in by t: the factor
    // changes by at most as much as t does.
    double chan_dubey = 0;
    if (distance > 0) {
      const double dH =
          (b - a) * (b - a) * grad_sign / (4 * (b - qj) * (b - qj) * (qj - a) * (qj - a));
      chan_dubey = 1 / (1 + std::abs(dH));
    }
    s.limit_factor(j) = 1 - t * (1 - chan_dubey);
  }
}

void VisualServo::solve(const Eigen::VectorXd& q) {
  VisualServoState& s = state_;
  // xibar_dot = J+ (Lbar_omega omega_bar - lambda e) + (I - J+ J) xibar_dot_N      (30)
  // kept as base + G omega_bar, so that refresh() can re-evaluate the gyro term alone.
  rhs_ = -s.lambda * s.e;
  base_.noalias() = s.J_pinv * rhs_;
  if (options_.secondary_gain > 0) {
    xi_N_.setZero();
    xi_N_.head(n_) = -options_.secondary_gain * (q - rest_);
    P_N_.noalias() = -s.J_pinv * s.J;
    P_N_.diagonal().array() += 1.0;
    base_.noalias() += P_N_ * xi_N_;
  }
  G_.noalias() = s.compensation * (s.J_pinv * s.Lbar_omega);
  s.xibar_dot_star = base_;
  s.xibar_dot_star.noalias() += G_ * s.omega_bar;
}

void VisualServo::finish(const Measurement& m) {
  VisualServoState& s = state_;
  if (s.target_lost) {
    s.xibar_dot_star.setZero();
    s.saturation = 1;
  } else {
    // One common scale keeps the direction of the command inside every bound.
    double scale = 1;
    const double speed = s.xibar_dot_star.segment<3>(n_).norm();
    if (options_.max_speed > 0 && speed > options_.max_speed)
      scale = std::min(scale, options_.max_speed / speed);
    const double wz = std::abs(s.xibar_dot_star(n_ + 3));
    if (options_.max_yaw_rate > 0 && wz > options_.max_yaw_rate)
      scale = std::min(scale, options_.max_yaw_rate / wz);
    if (options_.joint_rate_limits)
      for (int j = 0; j < n_; ++j) {
        const double r = std::abs(s.xibar_dot_star(j));
        if (velocity_(j) > 0 && r > velocity_(j)) scale = std::min(scale, velocity_(j) / r);
      }
    s.saturation = scale;
    s.xibar_dot_star *= scale;
  }
  // To the low-level controller's frames, with the measured attitude.
  xi_.segment<3>(3) = m.phi;
  Eigen::Matrix3d R_WB;
  kernels_->body_rotation(xi_.data(), R_WB.data());
  const Eigen::Matrix3d R_WS = R_WB * R_BS_;
  reference_.q_dot = s.xibar_dot_star.head(n_);
  reference_.v_W = R_WS * s.xibar_dot_star.segment<3>(n_);
  const Eigen::Vector3d omega_S_star(s.omega_bar.x(), s.omega_bar.y(), s.xibar_dot_star(n_ + 3));
  reference_.omega_z_W = s.target_lost ? 0.0 : (R_WS * omega_S_star).z();
}

const Reference& VisualServo::refresh(const Measurement& m) {
  VisualServoState& s = state_;
  s.omega_bar = (R_BS_.transpose() * m.omega_B).head<2>();
  if (!s.target_lost) {
    s.xibar_dot_star = base_;
    s.xibar_dot_star.noalias() += G_ * s.omega_bar;
  }
  finish(m);
  return reference_;
}

const Reference& VisualServo::update(const TargetObservation& target, const Measurement& m) {
  VisualServoState& s = state_;
  compute_error(target, m.q);
  const Eigen::Vector3d omega_S = R_BS_.transpose() * m.omega_B;
  s.omega_bar = omega_S.head<2>();
  s.lambda = options_.gain(s.error_norm);
  s.target_lost = s.used_points < options_.min_points;
  s.compensation = options_.omega_compensation;
  s.depth = 0;
  if (s.used_points > 0) {
    for (int i = 0; i < m_; ++i) s.depth += s.used(i) ? target.Z(i) : 0.0;
    s.depth /= s.used_points;
  }
  if (options_.compensation_depth > 0 && s.used_points > 0)
    s.compensation *= std::min(1.0, options_.compensation_depth / s.depth);
  if (!s.target_lost) {
    // Pass 1: the task weights alone give the direction each joint would move in.
    task_weights(s.error_norm);
    const double mu2 = options_.far_damping * options_.far_damping * s.rho;
    weighted_pseudo_inverse(task_w_, mu2);
    solve(m.q);
    // Pass 2: joints heading for a limit are weighted down (Chan and Dubey).
    limit_factors(m.q, s.xibar_dot_star);
    s.W = task_w_;
    s.W.head(n_).array() *= s.limit_factor.array();
    weighted_pseudo_inverse(s.W, mu2);
    solve(m.q);
  } else {
    base_.setZero();
    G_.setZero();
  }
  finish(m);
  return reference_;
}

void VisualServo::reset_anchor(const Eigen::VectorXd& q) { q_ref_ = q; }

const Reference& VisualServo::anchor(const Measurement& m, double dt) {
  anchored_.v_W = reference_.v_W;
  anchored_.omega_z_W = reference_.omega_z_W;
  anchored_.q_dot = reference_.q_dot;
  if (options_.position_anchor <= 0) return anchored_;
  anchored_.q_dot.noalias() -= options_.position_anchor * (m.q - q_ref_);
  q_ref_ += dt * reference_.q_dot;
  // Not beyond a limit (a limit that is not finite does not clamp).
  for (int j = 0; j < n_; ++j) {
    if (std::isfinite(lower_(j))) q_ref_(j) = std::max(q_ref_(j), lower_(j));
    if (std::isfinite(upper_(j))) q_ref_(j) = std::min(q_ref_(j), upper_(j));
  }
  return anchored_;
}

}  // namespace ars::runtime

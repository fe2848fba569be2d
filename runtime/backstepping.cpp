#include "runtime/backstepping.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ars::runtime {

std::string ControllerOptions::check() const {
  if (!std::isfinite(dt) || dt <= 0)
    return fmt::format("controller.dt: expected a period > 0 s, found {}", dt);
  if (!std::isfinite(min_thrust) || min_thrust <= 0)
    return fmt::format("controller.min_thrust: expected a thrust > 0 N, found {}", min_thrust);
  const double orthogonality = (R_BS.transpose() * R_BS - Eigen::Matrix3d::Identity()).norm();
  if (!(orthogonality < 1e-9) || !(std::abs(R_BS.determinant() - 1) < 1e-9))
    return fmt::format(
        "controller.R_BS: expected a rotation matrix, found |R^T R - I| = {:.3g}, "
        "det = {:.6g}",
        orthogonality, R_BS.determinant());
  return {};
}

void ControllerOptions::validate() const {
  if (std::string m = check(); !m.empty()) throw std::invalid_argument(m);
}

BacksteppingController::BacksteppingController(Model model, Gains gains, ControllerOptions options)
    : model_(std::move(model)),
      gains_(std::move(gains)),
      options_(options),
      n_(model_.num_joints()) {
  gains_.validate(n_);
  options_.validate();
  const int dof = model_.dof(), r = 3 + n_;
  xi_.setZero(dof);
  xi_dot_.setZero(dof);
  bias_.setZero(dof);
  B_.setZero(dof, dof);
  S_.setZero(r, r);
  W_.setZero(r, 3);
  rhs_.setZero(r);
  v_.setZero(r);
  for (Eigen::VectorXd* x :
       {&state_.eta, &state_.eta_star, &state_.eta_tilde, &state_.sigma_r, &state_.tau})
    x->setZero(r);
  state_.u_bar.setZero(dof);
  reset(Measurement(n_));
}

void BacksteppingController::load_measurement(const Measurement& m) {
  xi_.head<3>().setZero();
  xi_.segment<3>(3) = m.phi;
  xi_.tail(n_) = m.q;
  // phi_dot = T^-1 R_WB omega_B (omega_W = T phi_dot = R_WB omega_B)
  Eigen::Matrix3d R_WB, T;
  const ars_kernels* k = model_.kernels();
  k->body_rotation(xi_.data(), R_WB.data());
  k->euler_rate_matrix(xi_.data(), T.data());
  xi_dot_.segment<3>(0) = m.v_W;
  xi_dot_.segment<3>(3) = T.lu().solve(R_WB * m.omega_B);
  xi_dot_.tail(n_) = m.q_dot;
}

void BacksteppingController::reset(const Measurement& measurement) {
  state_.delta1.setZero();
  state_.sigma1.setZero();
  state_.delta2.setZero();
  state_.sigma2.setZero();
  state_.F_star.setZero();
  state_.omega_B_star.setZero();
  state_.sigma_r.setZero();
  state_.eta_tilde.setZero();
  state_.u_dot_star = 0;
  // The hover thrust of the controller's model at the measured attitude.
  load_measurement(measurement);
  xi_dot_.setZero();
  const ars_kernels* k = model_.kernels();
  k->bias(model_.theta().data(), xi_.data(), xi_dot_.data(), bias_.data());
  Eigen::Matrix3d R_WB;
  k->body_rotation(xi_.data(), R_WB.data());
  state_.u = std::max(options_.min_thrust, bias_(2) / R_WB(2, 2));
}

const Eigen::VectorXd& BacksteppingController::step(const Measurement& m, const Reference& ref) {
  const double dt = options_.dt;
  const OuterGains& g = gains_.outer;
  ControllerState& s = state_;
  const Eigen::Vector3d e3 = Eigen::Vector3d::UnitZ();

  // The model at the measured state: B, h = C xi_dot + g, R_WB, T, T_dot.
  load_measurement(m);
  const ars_kernels* k = model_.kernels();
  const double* theta = model_.theta().data();
  k->mass_matrix(theta, xi_.data(), B_.data());
  k->bias(theta, xi_.data(), xi_dot_.data(), bias_.data());
  Eigen::Matrix3d R_WB, T, T_dot;
  k->body_rotation(xi_.data(), R_WB.data());
  k->euler_rate_matrix(xi_.data(), T.data());
  k->euler_rate_matrix_dot(xi_.data(), xi_dot_.data(), T_dot.data());
  const Eigen::Matrix3d T_inv = T.inverse();
  const Eigen::Matrix3d R_WS = R_WB * options_.R_BS;

  // --- Outer loop, eqs. (4)-(15). B11 = m_total I3 (the kernels' structure), so B11^-1 is a
  // division by the model's total mass.
  s.B11 = B_(0, 0);
  s.c1_g1 = bias_.head<3>();
  const Eigen::Vector3d f = s.u * R_WB * e3;                                            // u R_WB e3
  s.delta1 = m.v_W - ref.v_W;                                                           // eq. (4)
  s.delta2 = s.delta1 + (g.alpha1 / g.k1) * s.sigma1 + (f - s.c1_g1) / (g.k1 * s.B11);  // eq. (11)
  s.F_star = g.k1 * s.B11 *
             (g.alpha1 * s.sigma1 - (g.k1 + g.k2) * s.delta2 - (g.alpha1 / g.k1) * s.delta1 -
              g.alpha2 * s.sigma2);  // eq. (15)

  // R_WB^T F* = (u wy*, -u wx*, u_dot*), eq. (14): desired roll and pitch rates, thrust rate.
  const Eigen::Vector3d F_B = R_WB.transpose() * s.F_star;
  const double u_now = std::max(s.u, options_.min_thrust);
  s.omega_B_star.x() = -F_B.y() / u_now;
  s.omega_B_star.y() = F_B.x() / u_now;
  s.u_dot_star = F_B.z();
  // The yaw reference is about W's z axis: e3^T R_WB omega_B* = bw_z* fixes the body z rate.
  s.omega_B_star.z() =
      (ref.omega_z_W - R_WB(2, 0) * s.omega_B_star.x() - R_WB(2, 1) * s.omega_B_star.y()) /
      R_WB(2, 2);

  // The thrust is the integral of u_dot* (explicit Euler at the control rate).
  s.u = std::max(options_.min_thrust, s.u + dt * s.u_dot_star);
  s.sigma1 += dt * s.delta1;
  s.sigma2 += dt * s.delta2;

  // --- Inner loop, eqs. (17)-(27). eta = (omega_S, q_dot), omega_S = R_SB omega_B, eq. (17).
  const Eigen::Matrix3d R_SB = options_.R_BS.transpose();
  const Eigen::Vector3d omega_S = R_SB * m.omega_B;
  s.eta.head<3>() = omega_S;
  s.eta.tail(n_) = m.q_dot;
  s.eta_star.head<3>() = R_SB * s.omega_B_star;
  s.eta_star.tail(n_) = ref.q_dot;
  s.eta_tilde = s.eta - s.eta_star;  // eq. (26)

  // Eq. (27) without forming B^-1. Split xi into t (translation, 3) and r (Euler angles and
  // joints, 3 + n). A = [Bi_22 Bi_23; Bi_32 Bi_33] is the r block of B^-1 (the paper's second
  // row "B33 B33" is a typo, and it reuses B11.. for the blocks of B^-1), so by the block
  // inverse A^-1 is the Schur complement
  //   S = B_rr - B_rt B_tt^-1 B_tr,
  // and with y = C xi_dot + g - (u R_WB e3, 0), eqs. (18)-(23) give
  //   b = (B^-1 y)_r - c_r,  c_r = (T^-1 T_dot T^-1 R_WS omega_S, 0_n),
  //   A^-1 (B^-1 y)_r = y_r - B_rt B_tt^-1 y_t,
  // hence
  //   tau = A^-1 b + A^-1 G v = y_r - B_rt B_tt^-1 y_t + S (G v - c_r),
  //   v = -K_r eta_tilde - alpha_r sigma_r,  G = diag(T^-1 R_WS, I_n)        (eq. (27))
  // which is the paper's law exactly (tests/runtime compare it with the literal B^-1 form).
  const int r = 3 + n_;
  const Eigen::Matrix3d B_tt = B_.topLeftCorner<3, 3>();
  W_.noalias() = B_.bottomLeftCorner(r, 3) * B_tt.inverse();  // B_rt B_tt^-1
  S_ = B_.bottomRightCorner(r, r);
  S_.noalias() -= W_ * B_.topRightCorner(3, r);    // A^-1
  const Eigen::Vector3d f_next = s.u * R_WB * e3;  // the thrust about to be applied
  const Eigen::Vector3d y_t = bias_.head<3>() - f_next;

  v_ = -gains_.inner.K_r.cwiseProduct(s.eta_tilde) - gains_.inner.alpha_r.cwiseProduct(s.sigma_r);
  rhs_.head<3>() = T_inv * R_WS * v_.head<3>() - T_inv * T_dot * T_inv * R_WS * omega_S;
  rhs_.tail(n_) = v_.tail(n_);  // G v - c_r
  s.tau = bias_.tail(r);
  s.tau.noalias() -= W_ * y_t;
  s.tau.noalias() += S_ * rhs_;
  s.sigma_r += dt * s.eta_tilde;

  // u_bar = (u R_WB e3, Gamma, tau_a), eq. (3).
  s.u_bar.head<3>() = f_next;
  s.u_bar.tail(3 + n_) = s.tau;
  return s.u_bar;
}

}  // namespace ars::runtime

#include "sim/plant.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace ars::sim {

namespace {

// E(phi): omega_B = E phi_dot, E = [1, 0, -sp; 0, cr, sr cp; 0, -sr, cr cp].
Eigen::Vector3d body_rate(double roll, double pitch, const Eigen::Vector3d& phi_dot) {
  const double sr = std::sin(roll), cr = std::cos(roll), sp = std::sin(pitch), cp = std::cos(pitch);
  return {phi_dot[0] - sp * phi_dot[2], cr * phi_dot[1] + sr * cp * phi_dot[2],
          -sr * phi_dot[1] + cr * cp * phi_dot[2]};
}

// E^-1 omega_B (the Euler rates) and E^-T u_phi (the body torque whose Euler-angle generalised
// force is u_phi), in closed form; singular at cp = 0, as the Euler coordinates are.
Eigen::Vector3d euler_rates(double sr, double cr, double sp, double cp, const Eigen::Vector3d& w) {
  const double s = (sr * w[1] + cr * w[2]) / cp;  // yaw rate
  return {w[0] + sp * s, cr * w[1] - sr * w[2], s};
}
Eigen::Vector3d body_torque(double sr, double cr, double sp, double cp, const Eigen::Vector3d& u) {
  const double s = (u[2] + sp * u[0]) / cp;  // sr tau_y + cr tau_z
  return {u[0], cr * u[1] + sr * s, -sr * u[1] + cr * s};
}

// The angle equal to `a` modulo 2 pi nearest to `near`.
double unwrap(double a, double near) {
  const double two_pi = 2 * std::numbers::pi;
  return a + two_pi * std::round((near - a) / two_pi);
}

}  // namespace

Plant::Plant(const ars_kernels* kernels, const Eigen::VectorXd& theta,
             const ars_kernels* integrate_on)
    : kernels_(kernels),
      model_(integrate_on ? integrate_on : kernels),
      twin_(integrate_on != nullptr),
      quaternion_(model_->base_kind == ARS_BASE_QUATERNION),
      theta_(theta) {
  if (theta.size() != kernels->num_params)
    throw std::invalid_argument("Plant: theta has the wrong size");
  if (twin_ && (kernels->base_kind != ARS_BASE_EULER_ZYX || !quaternion_ ||
                model_->nv != kernels->nv || model_->num_params != kernels->num_params))
    throw std::invalid_argument(
        "Plant: integrate_on must be the quaternion-base model of the same Euler-angle arm");
  for (Eigen::VectorXd* v : {&xi_, &r1_, &r2_, &r3_, &r4_, &xi_tmp_, &xi_unit_})
    v->setZero(model_->nq);
  for (Eigen::VectorXd* v : {&xi_dot_, &a1_, &a2_, &a3_, &a4_, &v2_, &v3_, &v4_, &u_model_})
    v->setZero(model_->nv);
  view_xi_.setZero(kernels->nq);
  view_xi_dot_.setZero(kernels->nv);
  if (quaternion_) xi_[3] = 1;  // the identity attitude
}

void Plant::set_state(const Eigen::VectorXd& xi, const Eigen::VectorXd& xi_dot) {
  if (xi.size() != kernels_->nq || xi_dot.size() != kernels_->nv)
    throw std::invalid_argument("Plant::set_state: wrong size");
  drift_ = 0;
  stop_loss_ = 0, stop_impacts_ = 0, velocity_clamps_ = 0;
  if (twin_) {
    // From Euler angles and rates: q_WB of Rz Ry Rx, omega_B = E phi_dot.
    const Eigen::Quaterniond q(Eigen::AngleAxisd(xi[5], Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(xi[4], Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(xi[3], Eigen::Vector3d::UnitX()));
    const int n = kernels_->num_joints;
    xi_ << xi.head<3>(), q.w(), q.x(), q.y(), q.z(), xi.tail(n);
    xi_dot_ = xi_dot;
    xi_dot_.segment<3>(3) = body_rate(xi[3], xi[4], xi_dot.segment<3>(3));
    view_xi_ = xi;  // the views start where the caller put them (angles unwrapped from here)
    update_views();
    return;
  }
  xi_ = xi;
  xi_dot_ = xi_dot;
  if (quaternion_) {
    const double norm = xi_.segment<4>(3).norm();
    if (!(norm > 0) || !std::isfinite(norm))
      throw std::invalid_argument("Plant::set_state: the quaternion xi(3..6) has no direction");
    xi_.segment<4>(3) /= norm;
  }
}

void Plant::update_views() {
  const int n = kernels_->num_joints;
  Eigen::Matrix3d R;
  model_->body_rotation(xi_.data(), R.data());
  // ZYX angles of R = Rz(yaw) Ry(pitch) Rx(roll); roll in (-pi, pi], yaw continued from the
  // last view (a controller may track it through +-pi). Through pitch = +-90 deg roll and yaw
  // jump by pi: the Euler coordinates' own discontinuity.
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  const double yaw = unwrap(std::atan2(R(1, 0), R(0, 0)), view_xi_[5]);
  view_xi_.head<3>() = xi_.head<3>();
  view_xi_[3] = roll, view_xi_[4] = pitch, view_xi_[5] = yaw;
  view_xi_.tail(n) = xi_.tail(n);
  view_sr_ = std::sin(roll), view_cr_ = std::cos(roll);
  view_sp_ = std::sin(pitch), view_cp_ = std::cos(pitch);
  view_xi_dot_ = xi_dot_;
  view_xi_dot_.segment<3>(3) =
      euler_rates(view_sr_, view_cr_, view_sp_, view_cp_, xi_dot_.segment<3>(3));
}

void Plant::hold_input(const Eigen::VectorXd& u_bar) {
  // The Euler model's generalised torque as the body torque it is at the step's start:
  // u_phi = E^T tau_B.
  u_model_ = u_bar;
  if (twin_)
    u_model_.segment<3>(3) =
        body_torque(view_sr_, view_cr_, view_sp_, view_cp_, u_bar.segment<3>(3));
}

const Eigen::VectorXd& Plant::configuration_rate(const Eigen::VectorXd& xi,
                                                 const Eigen::VectorXd& nu,
                                                 Eigen::VectorXd& rate) const {
  if (!quaternion_) return nu;
  // p_dot = v_W; q_dot = 1/2 q (x) (0, omega_B); the joints' rates.
  const double w = xi[3], x = xi[4], y = xi[5], z = xi[6];
  const double a = nu[3], b = nu[4], c = nu[5];
  rate.head<3>() = nu.head<3>();
  rate[3] = -0.5 * (x * a + y * b + z * c);
  rate[4] = 0.5 * (w * a + y * c - z * b);
  rate[5] = 0.5 * (w * b + z * a - x * c);
  rate[6] = 0.5 * (w * c + x * b - y * a);
  rate.tail(nu.size() - 6) = nu.tail(nu.size() - 6);
  return rate;
}

bool Plant::derivative(const Eigen::VectorXd& xi, const Eigen::VectorXd& nu,
                       const Eigen::VectorXd& u_bar, Eigen::VectorXd& nu_dot) {
  const double* x = xi.data();
  if (quaternion_) {  // the kernels assume a unit quaternion
    xi_unit_ = xi;
    xi_unit_.segment<4>(3).normalize();
    x = xi_unit_.data();
  }
  const int status =
      model_->forward_dynamics(theta_.data(), x, nu.data(), u_bar.data(), nu_dot.data());
  if (status == 1) reason_ = "the mass matrix B is not positive definite";
  if (status == 2) reason_ = "the forward dynamics returned a non-finite acceleration";
  return status == 0;
}

bool Plant::acceleration(const Eigen::VectorXd& u_bar, Eigen::VectorXd& xi_ddot) {
  hold_input(u_bar);
  return derivative(xi_, xi_dot_, u_model_, xi_ddot);
}

bool Plant::step(const Eigen::VectorXd& u_bar, double dt, int substeps) {
  hold_input(u_bar);
  return integrate(dt, substeps);
}

bool Plant::step_integrated(const Eigen::VectorXd& u, double dt, int substeps) {
  if (u.size() != model_->nv) throw std::invalid_argument("Plant::step_integrated: wrong size");
  u_model_ = u;
  return integrate(dt, substeps);
}

bool Plant::integrate(double dt, int substeps) {
  const double h = dt / substeps;
  for (int k = 0; k < substeps; ++k) {
    // Classical RK4 on (xi, nu) with d/dt xi = r(xi, nu), d/dt nu = a(xi, nu); on Euler
    // angles r = nu itself (no copy).
    const Eigen::VectorXd& r1 = configuration_rate(xi_, xi_dot_, r1_);
    if (!derivative(xi_, xi_dot_, u_model_, a1_)) return false;
    xi_tmp_ = xi_ + 0.5 * h * r1;
    v2_ = xi_dot_ + 0.5 * h * a1_;
    const Eigen::VectorXd& r2 = configuration_rate(xi_tmp_, v2_, r2_);
    if (!derivative(xi_tmp_, v2_, u_model_, a2_)) return false;
    xi_tmp_ = xi_ + 0.5 * h * r2;
    v3_ = xi_dot_ + 0.5 * h * a2_;
    const Eigen::VectorXd& r3 = configuration_rate(xi_tmp_, v3_, r3_);
    if (!derivative(xi_tmp_, v3_, u_model_, a3_)) return false;
    xi_tmp_ = xi_ + h * r3;
    v4_ = xi_dot_ + h * a3_;
    const Eigen::VectorXd& r4 = configuration_rate(xi_tmp_, v4_, r4_);
    if (!derivative(xi_tmp_, v4_, u_model_, a4_)) return false;
    xi_ += (h / 6.0) * (r1 + 2.0 * r2 + 2.0 * r3 + r4);
    xi_dot_ += (h / 6.0) * (a1_ + 2.0 * a2_ + 2.0 * a3_ + a4_);
    if (quaternion_) {
      const double norm = xi_.segment<4>(3).norm();
      drift_ = std::max(drift_, std::abs(norm - 1.0));
      xi_.segment<4>(3) /= norm;
    }
    if (stops_) apply_stops();
  }
  if (twin_) update_views();
  reason_ = "";
  return true;
}

void Plant::set_joint_stops(const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                            const Eigen::VectorXd& velocity) {
  const int n = kernels_->num_joints;
  if (lower.size() != n || upper.size() != n || (lower.array() > upper.array()).any() ||
      (velocity.size() != 0 && (velocity.size() != n || (velocity.array() < 0).any())))
    throw std::invalid_argument(
        "Plant::set_joint_stops: expected num_joints limits, lower <= upper, velocities >= 0");
  stops_ = true;
  stop_lower_ = lower, stop_upper_ = upper;
  stop_velocity_ = velocity.size() ? velocity : Eigen::VectorXd::Zero(n).eval();
  stop_x_.setZero(model_->nv);
  stop_B_.setZero(model_->nv, model_->nv);
  stop_L_.setZero(model_->nv, model_->nv);
}

void Plant::apply_stops() {
  const int n = kernels_->num_joints, first_q = model_->nq - n, first_v = model_->nv - n;
  bool factored = false;
  for (int sweep = 0; sweep < 20; ++sweep) {
    bool any = false;
    for (int j = 0; j < n; ++j) {
      double& q = xi_(first_q + j);
      double& v = xi_dot_(first_v + j);
      double outward = 0;  // +1 at the upper stop, -1 at the lower
      if (q >= stop_upper_(j)) q = stop_upper_(j), outward = 1;
      if (q <= stop_lower_(j)) q = stop_lower_(j), outward = -1;
      // The rate the joint is brought to: 0 against its stop, +-v_lim beyond its velocity limit.
      double target = 0;
      const bool stop = outward * v > 0;
      const double v_lim = stop_velocity_(j);
      if (!stop) {
        if (!(v_lim > 0 && std::abs(v) > v_lim)) continue;
        target = v > 0 ? v_lim : -v_lim;
      }
      if (!factored) {  // B at the clamped configuration (q_WB is unit here), factored in place
        model_->mass_matrix(theta_.data(), xi_.data(), stop_B_.data());
        factored = true;
      }
      // B^-1 e_j by an in-place Cholesky factorisation of a copy (no allocation).
      stop_x_.setZero();
      stop_x_(first_v + j) = 1;
      solve_mass_matrix(stop_x_);
      const double v0 = v, inv_mass = stop_x_(first_v + j);
      xi_dot_ -= ((v0 - target) / inv_mass) * stop_x_;
      stop_loss_ += 0.5 * (v0 * v0 - target * target) / inv_mass;
      v = target;
      (stop ? stop_impacts_ : velocity_clamps_)++;
      any = true;
    }
    if (!any) break;
  }
}

void Plant::solve_mass_matrix(Eigen::VectorXd& x) {
  stop_L_ = stop_B_;
  Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> llt(stop_L_);
  llt.solveInPlace(x);
}

}  // namespace ars::sim

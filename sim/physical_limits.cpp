#include "sim/physical_limits.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace ars::sim {

namespace {

// E(phi): omega_B = E phi_dot (ZYX angles), as the plant uses it.
Eigen::Matrix3d euler_to_body_rate(double roll, double pitch) {
  const double sr = std::sin(roll), cr = std::cos(roll), sp = std::sin(pitch), cp = std::cos(pitch);
  Eigen::Matrix3d E;
  E << 1, 0, -sp, 0, cr, sr * cp, 0, -sr, cr * cp;
  return E;
}

}  // namespace

std::string RotorLayout::check() const {
  if (positions.cols() < 4 || spins.size() != positions.cols())
    return fmt::format(
        "expected at least 4 rotors, each with a position and a spin, found {} "
        "positions and {} spins",
        positions.cols(), spins.size());
  if (!positions.allFinite()) return "expected finite rotor positions, found a non-finite one";
  for (Eigen::Index i = 0; i < spins.size(); ++i)
    if (spins(i) != 1 && spins(i) != -1)
      return fmt::format("expected each spin +1 or -1, found {}", spins(i));
  if (!std::isfinite(max_thrust) || max_thrust <= 0)
    return fmt::format("expected max_thrust > 0 N, found {}", max_thrust);
  if (!std::isfinite(drag_to_thrust) || drag_to_thrust <= 0)
    return fmt::format("expected drag_to_thrust > 0 m, found {}", drag_to_thrust);
  return {};
}

const char* rotor_layout_names() { return "quad_x, quad_plus, hexa"; }

RotorLayout named_rotor_layout(const std::string& name, const RotorDefaults& d) {
  int rotors = 0;
  double first = 0;  // the first rotor's angle from x_B, counter-clockwise seen from above
  if (name == "quad_x")
    rotors = 4, first = -std::numbers::pi / 4;
  else if (name == "quad_plus")
    rotors = 4, first = 0;
  else if (name == "hexa")
    rotors = 6, first = 0;
  else
    throw std::invalid_argument(
        fmt::format("rotor layout: expected one of {}, found '{}'", rotor_layout_names(), name));
  RotorLayout l;
  l.name = name;
  l.positions.resize(3, rotors);
  l.spins.resize(rotors);
  for (int i = 0; i < rotors; ++i) {
    const double a = first + 2 * std::numbers::pi * i / rotors;
    l.positions.col(i) << d.arm_length * std::cos(a), d.arm_length * std::sin(a), d.height;
    l.spins(i) = i % 2 == 0 ? 1 : -1;
  }
  l.max_thrust = d.max_thrust;
  l.drag_to_thrust = d.drag_to_thrust;
  return l;
}

RotorAllocation::RotorAllocation(const RotorLayout& layout) : max_thrust_(layout.max_thrust) {
  if (std::string why = layout.check(); !why.empty())
    throw std::invalid_argument("rotor layout: " + why);
  const int r = layout.rotors();
  A_.resize(4, r);
  for (int i = 0; i < r; ++i)
    A_.col(i) << 1, layout.positions(1, i), -layout.positions(0, i),
        -layout.spins(i) * layout.drag_to_thrust;
  const Eigen::Matrix4d AAt = A_ * A_.transpose();
  const Eigen::FullPivLU<Eigen::Matrix4d> lu(AAt);
  if (lu.rank() < 4)
    throw std::invalid_argument(fmt::format(
        "rotor layout '{}': expected rotors that give every thrust and body torque (A of full "
        "row rank 4), found rank {}",
        layout.name, lu.rank()));
  pinv_ = A_.transpose() * lu.inverse();
}

int RotorAllocation::saturate(const Eigen::VectorXd& f, Eigen::VectorXd& f_sat,
                              Eigen::Vector4d& w_applied) const {
  int saturated = 0;
  for (Eigen::Index i = 0; i < f.size(); ++i) {
    f_sat(i) = std::clamp(f(i), 0.0, max_thrust_);
    saturated += f_sat(i) != f(i) ? 1 : 0;
  }
  w_applied.noalias() = A_ * f_sat;
  return saturated;
}

JointLimits::JointLimits(const ars_kernels* k)
    : lower(k->num_joints), upper(k->num_joints), velocity(k->num_joints), effort(k->num_joints) {
  k->joint_limits(lower.data(), upper.data(), velocity.data());
  effort.setZero();
  if (k->joint_efforts) k->joint_efforts(effort.data());
}

Eigen::Vector4d body_wrench(double u, const Eigen::Vector3d& Gamma, double roll, double pitch) {
  Eigen::Vector4d w;
  w(0) = u;
  w.tail<3>() = euler_to_body_rate(roll, pitch).transpose().lu().solve(Gamma);
  return w;
}

Eigen::Vector4d body_wrench(const Eigen::Ref<const Eigen::VectorXd>& u_bar,
                            const Eigen::Matrix3d& R_WB, double roll, double pitch) {
  return body_wrench(R_WB.col(2).dot(u_bar.head<3>()), u_bar.segment<3>(3), roll, pitch);
}

void set_body_wrench(const Eigen::Vector4d& w, const Eigen::Matrix3d& R_WB, double roll,
                     double pitch, Eigen::Ref<Eigen::VectorXd> u_bar) {
  u_bar.head<3>() = w(0) * R_WB.col(2);
  u_bar.segment<3>(3) = euler_to_body_rate(roll, pitch).transpose() * w.tail<3>();
}

Actuators::Actuators(const ars_kernels* kernels, const RotorLayout& layout)
    : kernels_(kernels),
      n_(kernels->num_joints),
      joints_(kernels),
      allocation_(layout),
      f_(layout.rotors()),
      f_sat_(layout.rotors()),
      u_applied_(kernels->nv) {
  f_.setZero(), f_sat_.setZero(), u_applied_.setZero();
}

const Eigen::VectorXd& Actuators::apply(const Eigen::VectorXd& u_bar, const Eigen::VectorXd& xi,
                                        const Eigen::VectorXd& xi_dot) {
  Eigen::Matrix3d R_WB;
  kernels_->body_rotation(xi.data(), R_WB.data());
  const Eigen::Vector4d w = body_wrench(u_bar, R_WB, xi(3), xi(4));
  allocation_.demand(w, f_);
  Eigen::Vector4d applied;
  allocation_.saturate(f_, f_sat_, applied);
  u_applied_ = u_bar;
  set_body_wrench(applied, R_WB, xi(3), xi(4), u_applied_);
  for (int j = 0; j < n_; ++j) {
    double& tau = u_applied_(6 + j);
    const double effort = joints_.effort(j), v_max = joints_.velocity(j), v = xi_dot(6 + j);
    if (effort > 0) tau = std::clamp(tau, -effort, effort);
    if (v_max > 0 && std::abs(v) >= v_max && tau * v > 0) tau = 0;
  }
  return u_applied_;
}

}  // namespace ars::sim

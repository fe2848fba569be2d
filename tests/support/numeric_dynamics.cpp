#include "support/numeric_dynamics.hpp"

#include "description/parameters.hpp"
#include "support/finite_difference.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ars::test {
namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& w) {
  Eigen::Matrix3d S;
  S << 0, -w.z(), w.y(),  //
      w.z(), 0, -w.x(),   //
      -w.y(), w.x(), 0;
  return S;
}

// Elementary rotations and their derivatives with respect to the angle.
Eigen::Matrix3d rot_x(double a) {
  Eigen::Matrix3d R;
  R << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
  return R;
}
Eigen::Matrix3d rot_y(double a) {
  Eigen::Matrix3d R;
  R << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
  return R;
}
Eigen::Matrix3d rot_z(double a) {
  Eigen::Matrix3d R;
  R << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return R;
}
Eigen::Matrix3d d_rot_x(double a) {
  Eigen::Matrix3d R;
  R << 0, 0, 0, 0, -std::sin(a), -std::cos(a), 0, std::cos(a), -std::sin(a);
  return R;
}
Eigen::Matrix3d d_rot_y(double a) {
  Eigen::Matrix3d R;
  R << -std::sin(a), 0, std::cos(a), 0, 0, 0, -std::cos(a), 0, -std::sin(a);
  return R;
}
Eigen::Matrix3d d_rot_z(double a) {
  Eigen::Matrix3d R;
  R << -std::sin(a), -std::cos(a), 0, std::cos(a), -std::sin(a), 0, 0, 0, 0;
  return R;
}

Eigen::Vector3d transform_point(const Eigen::Matrix4d& X, const Eigen::Vector3d& p) {
  return X.topLeftCorner<3, 3>() * p + X.topRightCorner<3, 1>();
}

Eigen::Matrix4d inverse_transform(const Eigen::Matrix4d& X) {
  const Eigen::Matrix3d Rt = X.topLeftCorner<3, 3>().transpose();
  return homogeneous(Rt, -Rt * X.topRightCorner<3, 1>());
}

}  // namespace

RigidBody rigid_body_from_parameters(const double* block) {
  RigidBody body;
  body.mass = block[0];
  const Eigen::Vector3d mc(block[1], block[2], block[3]);
  Eigen::Matrix3d I_o;
  I_o << block[4], block[5], block[6],  //
      block[5], block[7], block[8],     //
      block[6], block[8], block[9];
  if (body.mass == 0.0) {
    body.I_com = I_o;
    return body;
  }
  // Parallel axis theorem, backwards: I_com = I_o - m (|c|^2 I - c c^T).
  body.com = mc / body.mass;
  const Eigen::Vector3d& c = body.com;
  body.I_com =
      I_o - body.mass * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
  return body;
}

Eigen::Matrix4d homogeneous(const Eigen::Matrix3d& R, const Eigen::Vector3d& p) {
  Eigen::Matrix4d X = Eigen::Matrix4d::Identity();
  X.topLeftCorner<3, 3>() = R;
  X.topRightCorner<3, 1>() = p;
  return X;
}

Eigen::Matrix4d homogeneous(const gen::Pose& X) { return homogeneous(X.R, X.p); }

Eigen::Matrix3d axis_rotation(const Eigen::Vector3d& axis, double angle) {
  const Eigen::Matrix3d K = skew(axis.normalized());
  return Eigen::Matrix3d::Identity() + std::sin(angle) * K + (1.0 - std::cos(angle)) * K * K;
}

Eigen::Matrix3d euler_rotation(const Eigen::Vector3d& phi) {
  return rot_z(phi[2]) * rot_y(phi[1]) * rot_x(phi[0]);
}

Eigen::Vector3d vee(const Eigen::Matrix3d& S) {
  return 0.5 * Eigen::Vector3d(S(2, 1) - S(1, 2), S(0, 2) - S(2, 0), S(1, 0) - S(0, 1));
}

Eigen::Matrix3d euler_rate_matrix(const Eigen::Vector3d& phi) {
  // R_dot R^T = [omega]x, R_dot = sum_k dR/dphi_k phi_dot_k: column k is vee(dR/dphi_k R^T).
  const Eigen::Matrix3d Rx = rot_x(phi[0]), Ry = rot_y(phi[1]), Rz = rot_z(phi[2]);
  const Eigen::Matrix3d Rt = (Rz * Ry * Rx).transpose();
  Eigen::Matrix3d T;
  T.col(0) = vee(Rz * Ry * d_rot_x(phi[0]) * Rt);
  T.col(1) = vee(Rz * d_rot_y(phi[1]) * Rx * Rt);
  T.col(2) = vee(d_rot_z(phi[2]) * Ry * Rx * Rt);
  return T;
}

NumericDynamics::NumericDynamics(const gen::Model& model, const std::vector<double>& theta_in)
    : model_(model), n_(static_cast<int>(model.joints.size())), dof_(model.dof()) {
  const std::vector<double> theta = theta_in.empty() ? gen::default_parameters(model) : theta_in;
  if (static_cast<int>(theta.size()) != gen::num_parameters(model))
    throw std::invalid_argument("NumericDynamics: expected " +
                                std::to_string(gen::num_parameters(model)) + " parameters, found " +
                                std::to_string(theta.size()));
  for (int b = 0; b <= n_; ++b)
    bodies_.push_back(
        rigid_body_from_parameters(theta.data() + gen::body_parameter_index(model, b)));
  payload_mass_ = theta[gen::payload_parameter_index(model)];
  gravity_ = theta[gen::gravity_parameter_index(model)];
}

std::vector<Eigen::Matrix4d> NumericDynamics::body_transforms(const Eigen::VectorXd& xi) const {
  std::vector<Eigen::Matrix4d> X(n_ + 1);
  X[0] = homogeneous(euler_rotation(xi.segment<3>(3)), xi.head<3>());
  for (int i = 1; i <= n_; ++i) {
    const gen::Joint& joint = model_.joints[i - 1];
    X[i] = X[i - 1] * homogeneous(joint.X_parent_joint) *
           homogeneous(axis_rotation(joint.axis, xi[5 + i]), Eigen::Vector3d::Zero());
  }
  return X;
}

Eigen::Matrix4d NumericDynamics::ee_transform(const Eigen::VectorXd& xi) const {
  return body_transforms(xi).back() * homogeneous(model_.X_tip_ee);
}

Eigen::Matrix4d NumericDynamics::camera_transform(const Eigen::VectorXd& xi) const {
  return body_transforms(xi).front() * homogeneous(model_.X_base_camera);
}

Eigen::Vector3d NumericDynamics::payload_point_world(const Eigen::VectorXd& xi) const {
  return transform_point(ee_transform(xi), model_.payload_point_ee);
}

Eigen::Matrix3Xd NumericDynamics::part_points_camera(const Eigen::VectorXd& xi) const {
  const Eigen::Matrix4d X_SE = inverse_transform(camera_transform(xi)) * ee_transform(xi);
  Eigen::Matrix3Xd p_S(3, model_.part_points_ee.size());
  for (size_t k = 0; k < model_.part_points_ee.size(); ++k)
    p_S.col(k) = transform_point(X_SE, model_.part_points_ee[k]);
  return p_S;
}

double NumericDynamics::kinetic_energy(const Eigen::VectorXd& xi,
                                       const Eigen::VectorXd& xi_dot) const {
  const std::vector<Eigen::Matrix4d> X = body_transforms(xi);
  const Eigen::Vector3d p_dot = xi_dot.head<3>();
  const Eigen::Vector3d p_base = xi.head<3>();
  const Eigen::Vector3d omega_base = euler_rate_matrix(xi.segment<3>(3)) * xi_dot.segment<3>(3);

  // Joint axes and origins in the world frame.
  std::vector<Eigen::Vector3d> axis_W(n_ + 1), origin_W(n_ + 1);
  for (int j = 1; j <= n_; ++j) {
    axis_W[j] = X[j].topLeftCorner<3, 3>() * model_.joints[j - 1].axis.normalized();
    origin_W[j] = X[j].topRightCorner<3, 1>();
  }
  // Velocity of a point r moved by the base and joints 1..b (geometric Jacobian).
  auto point_velocity = [&](const Eigen::Vector3d& r, int b) {
    Eigen::Vector3d v = p_dot + omega_base.cross(r - p_base);
    for (int j = 1; j <= b; ++j) v += xi_dot[5 + j] * axis_W[j].cross(r - origin_W[j]);
    return v;
  };

  double T = 0.0;
  Eigen::Vector3d omega = omega_base;
  for (int b = 0; b <= n_; ++b) {
    if (b > 0) omega += axis_W[b] * xi_dot[5 + b];
    const RigidBody& body = bodies_[b];
    const Eigen::Matrix3d R = X[b].topLeftCorner<3, 3>();
    const Eigen::Vector3d v_com = point_velocity(transform_point(X[b], body.com), b);
    T += 0.5 * body.mass * v_com.squaredNorm() +
         0.5 * omega.dot(R * body.I_com * R.transpose() * omega);
  }
  if (payload_mass_ != 0.0)
    T += 0.5 * payload_mass_ * point_velocity(payload_point_world(xi), n_).squaredNorm();
  return T;
}

double NumericDynamics::potential_energy(const Eigen::VectorXd& xi) const {
  const std::vector<Eigen::Matrix4d> X = body_transforms(xi);
  double U = 0.0;
  for (int b = 0; b <= n_; ++b)
    U += bodies_[b].mass * gravity_ * transform_point(X[b], bodies_[b].com).z();
  if (payload_mass_ != 0.0) U += payload_mass_ * gravity_ * payload_point_world(xi).z();
  return U;
}

Eigen::MatrixXd NumericDynamics::mass_matrix(const Eigen::VectorXd& xi) const {
  // T(v) = 1/2 v^T B v exactly, so with unit steps
  //   B_jk = [T(e_j + e_k) - T(e_j - e_k) - T(-e_j + e_k) + T(-e_j - e_k)] / 4
  // has no truncation error (and B_jj = 2 T(e_j)).
  Eigen::MatrixXd B(dof_, dof_);
  auto T = [&](const Eigen::VectorXd& v) { return kinetic_energy(xi, v); };
  for (int j = 0; j < dof_; ++j) {
    const Eigen::VectorXd e_j = Eigen::VectorXd::Unit(dof_, j);
    B(j, j) = 2.0 * T(e_j);
    for (int k = 0; k < j; ++k) {
      const Eigen::VectorXd e_k = Eigen::VectorXd::Unit(dof_, k);
      B(j, k) = B(k, j) = (T(e_j + e_k) - T(e_j - e_k) - T(e_k - e_j) + T(-e_j - e_k)) / 4.0;
    }
  }
  return B;
}

Eigen::VectorXd NumericDynamics::momentum(const Eigen::VectorXd& xi,
                                          const Eigen::VectorXd& xi_dot) const {
  // T is quadratic in xi_dot: [T(v + e_j) - T(v - e_j)] / 2 = e_j^T B v exactly.
  Eigen::VectorXd p(dof_);
  for (int j = 0; j < dof_; ++j) {
    const Eigen::VectorXd e_j = Eigen::VectorXd::Unit(dof_, j);
    p[j] = (kinetic_energy(xi, xi_dot + e_j) - kinetic_energy(xi, xi_dot - e_j)) / 2.0;
  }
  return p;
}

Eigen::VectorXd NumericDynamics::gravity(const Eigen::VectorXd& xi) const {
  return test::gradient([&](const Eigen::VectorXd& x) { return potential_energy(x); }, xi);
}

Eigen::VectorXd NumericDynamics::coriolis(const Eigen::VectorXd& xi,
                                          const Eigen::VectorXd& xi_dot) const {
  // d/dt p(xi(t), xi_dot) at xi_ddot = 0 is the derivative of p along xi_dot. The step on t
  // is scaled so that the largest step in xi stays kStep.
  const double speed = xi_dot.lpNorm<Eigen::Infinity>();
  const double h = kStep / std::max(1.0, speed);
  const Eigen::VectorXd dp_dt = directional_derivative(
      [&](const Eigen::VectorXd& x) { return momentum(x, xi_dot); }, xi, xi_dot, h);
  const Eigen::VectorXd dT_dxi =
      test::gradient([&](const Eigen::VectorXd& x) { return kinetic_energy(x, xi_dot); }, xi);
  return dp_dt - dT_dxi;
}

Eigen::VectorXd NumericDynamics::bias(const Eigen::VectorXd& xi,
                                      const Eigen::VectorXd& xi_dot) const {
  return coriolis(xi, xi_dot) + gravity(xi);
}

}  // namespace ars::test

#include "support/base_maps.hpp"

#include <cmath>

namespace ars::test {

Eigen::Matrix3d euler_to_body_rate(double roll, double pitch) {
  Eigen::Matrix3d E;
  E << 1, 0, -std::sin(pitch),                              //
      0, std::cos(roll), std::sin(roll) * std::cos(pitch),  //
      0, -std::sin(roll), std::cos(roll) * std::cos(pitch);
  return E;
}

QuaternionState to_quaternion_base(const Eigen::VectorXd& xi, const Eigen::VectorXd& xi_dot) {
  const int N = static_cast<int>(xi.size());
  const double roll = xi[3], pitch = xi[4], yaw = xi[5];
  const Eigen::Quaterniond qWB(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()));
  QuaternionState s;
  s.xi.resize(N + 1);
  s.xi << xi.head<3>(), qWB.w(), qWB.x(), qWB.y(), qWB.z(), xi.tail(N - 6);
  s.J = Eigen::MatrixXd::Identity(N, N);
  s.J.block<3, 3>(3, 3) = euler_to_body_rate(roll, pitch);
  const double sr = std::sin(roll), cr = std::cos(roll), sp = std::sin(pitch), cp = std::cos(pitch),
               rd = xi_dot[3], pd = xi_dot[4];
  s.J_dot = Eigen::MatrixXd::Zero(N, N);
  s.J_dot.block<3, 3>(3, 3) << 0, 0, -cp * pd,   //
      0, -sr * rd, cr * cp * rd - sr * sp * pd,  //
      0, -cr * rd, -sr * cp * rd - cr * sp * pd;
  s.nu = s.J * xi_dot;
  return s;
}

Eigen::VectorXd advance_quaternion_base(const Eigen::VectorXd& xi, const Eigen::VectorXd& nu,
                                        double h) {
  Eigen::VectorXd out = xi;
  out.head<3>() += h * nu.head<3>();
  const Eigen::Vector3d d = h * nu.segment<3>(3);
  Eigen::Quaterniond q(xi[3], xi[4], xi[5], xi[6]);
  if (d.norm() > 0) q = q * Eigen::Quaterniond(Eigen::AngleAxisd(d.norm(), d.normalized()));
  out[3] = q.w(), out[4] = q.x(), out[5] = q.y(), out[6] = q.z();
  out.tail(nu.size() - 6) += h * nu.tail(nu.size() - 6);
  return out;
}

}  // namespace ars::test

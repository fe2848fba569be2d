// Small rotation helpers shared by the controllers and the simulator.
#pragma once

#include <Eigen/Core>

#include <cmath>

namespace ars::runtime {

/// [r]x, the cross-product matrix: skew(r) v = r x v.
inline Eigen::Matrix3d skew(const Eigen::Vector3d& r) {
  Eigen::Matrix3d S;
  S << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
  return S;
}

/// R = Rz(yaw) Ry(pitch) Rx(roll), the ZYX convention of the generated kernels.
inline Eigen::Matrix3d rotation_zyx(double roll, double pitch, double yaw) {
  const double cr = std::cos(roll), sr = std::sin(roll), cp = std::cos(pitch), sp = std::sin(pitch),
               cy = std::cos(yaw), sy = std::sin(yaw);
  Eigen::Matrix3d R;
  R << cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,  //
      sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,   //
      -sp, cp * sr, cp * cr;
  return R;
}

}  // namespace ars::runtime

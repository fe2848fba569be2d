// Image points and their motion: the pinhole projection in normalised coordinates and the
// classical point interaction matrix, the two pieces the visual error (28) and its Jacobian
// (29) are built from. Normalised coordinates are metric coordinates on the image plane at
// unit distance from the optical centre: s = (X / Z, Y / Z) for a point P = (X, Y, Z) in the
// camera frame {Rs}, z along the optical axis (pixel coordinates are fx s_x + cx, fy s_y + cy).
#pragma once

#include <Eigen/Core>

namespace ars::runtime {

/// s = (X / Z, Y / Z). The caller checks Z > 0 (the point in front of the camera).
inline Eigen::Vector2d project(const Eigen::Vector3d& P) { return P.head<2>() / P.z(); }

/// d s / d P, the 2x3 derivative of the projection at P (Pi of docs/visual-servo.md):
///   [1/Z  0  -X/Z^2;  0  1/Z  -Y/Z^2].
inline Eigen::Matrix<double, 2, 3> projection_jacobian(const Eigen::Vector3d& P) {
  const double iz = 1.0 / P.z();
  Eigen::Matrix<double, 2, 3> D;
  D << iz, 0, -P.x() * iz * iz, 0, iz, -P.y() * iz * iz;
  return D;
}

/// The interaction matrix of a point fixed in the world seen by a moving camera:
/// s_dot = L (v_c; omega_c), with v_c, omega_c the camera's linear and angular velocity in its
/// own frame, s = (x, y) and Z the point's depth:
///   L = [-1/Z   0   x/Z   x y   -(1 + x^2)   y;
///          0  -1/Z  y/Z  1 + y^2   -x y     -x].
/// (From P_dot = -v_c - omega_c x P and s_dot = projection_jacobian(P) P_dot.)
inline Eigen::Matrix<double, 2, 6> point_interaction_matrix(const Eigen::Vector2d& s, double Z) {
  const double x = s.x(), y = s.y(), iz = 1.0 / Z;
  Eigen::Matrix<double, 2, 6> L;
  L << -iz, 0, x * iz, x * y, -(1 + x * x), y,  //
      0, -iz, y * iz, 1 + y * y, -x * y, -x;
  return L;
}

}  // namespace ars::runtime

// The Euler base's state mapped into the quaternion base's coordinates, for the tests that hold
// one parameterisation's kernels to the other's (docs/derivation.md, "The quaternion base").
#pragma once

#include <Eigen/Dense>

namespace ars::test {

// xi = (p_W, roll, pitch, yaw, q) and xi_dot on the Euler base, in the quaternion base's
// coordinates: xi_q = (p_W, q_WB in w-x-y-z order, q), R_WB = Rz(yaw) Ry(pitch) Rx(roll), and
// the velocity map nu = J xi_dot, J = diag(I3, E(roll, pitch), I_n) with E the ZYX rates'
// map to the body rate, J_dot its time derivative along xi_dot.
struct QuaternionState {
  Eigen::VectorXd xi;  // nv + 1 entries
  Eigen::VectorXd nu;  // nv entries
  Eigen::MatrixXd J, J_dot;
};
QuaternionState to_quaternion_base(const Eigen::VectorXd& xi, const Eigen::VectorXd& xi_dot);

// E(roll, pitch): the body rate omega_B = E (roll_dot, pitch_dot, yaw_dot) of ZYX angles.
Eigen::Matrix3d euler_to_body_rate(double roll, double pitch);

// The quaternion base's coordinates xi = (p_W, q_WB w-x-y-z, q) moved along the velocity
// nu = (v_W, omega_B, q_dot) for time h, exactly: p += h v_W, q_WB turned by h omega_B in the
// body frame (q_WB (x) exp(h omega_B / 2)), q += h q_dot. h may be negative.
Eigen::VectorXd advance_quaternion_base(const Eigen::VectorXd& xi, const Eigen::VectorXd& nu,
                                        double h);

}  // namespace ars::test

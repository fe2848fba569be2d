// The paper's low-level controller (section III): integral backstepping on the translational
// velocity (outer loop, eqs. (4)-(15)) and a model-based integral controller on the attitude
// rates and joint rates (inner loop, eqs. (17)-(27)). It reads measurements only and uses its
// own Model (parameters that may be wrong); every buffer is allocated at construction, so a
// control step never touches the heap.
//
// Conventions (those of the generated kernels):
//   xi = (x, y, z, roll, pitch, yaw, q1..qn); world frame W z up; R_WB = Rz(yaw) Ry(pitch)
//   Rx(roll); T(phi) with omega_W = T phi_dot, the angular velocity of B in W *expressed in W*
//   (this is the paper's T: it writes phi_dot = T^-1 bRs omega, and bRs omega is the angular
//   velocity expressed in {Rb} = W); u_bar = (u R_WB e3, Gamma, tau_a) with Gamma the generalised
//   torque conjugate to the Euler angles.
//
// The sign in eq. (17). The paper writes omega = sRu uomega_u = (-wx, wy, -wz) and then
// "(-wx wy wz)". The camera frame S is rigidly attached to the body, so its angular velocity
// is the body's; expressed in S it is omega_S = R_SB omega_B with R_SB = R_BS^T. With the
// reference model's camera, R_BS = Ry(pi) = diag(-1, 1, -1), hence
//   omega_S = (-wx, wy, -wz):
// the first form is right, "(-wx wy wz)" is the typo (the third sign). The controller uses
// R_SB omega_B for any camera mounting (ControllerOptions::R_BS); tests/runtime check it against
// a finite difference of R_WS = R_WB R_BS.
#pragma once

#include "runtime/gains.hpp"
#include "runtime/model.hpp"

#include <Eigen/LU>
#include <Eigen/Core>

#include <string>

namespace ars::runtime {

/// What the controller reads: the sensors' outputs (noisy, sampled at the control rate).
struct Measurement {
  Eigen::Vector3d phi = Eigen::Vector3d::Zero();      ///< IMU attitude (roll, pitch, yaw), rad
  Eigen::Vector3d omega_B = Eigen::Vector3d::Zero();  ///< IMU angular velocity of B, in B, rad/s
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();      ///< translational velocity bv, in W, m/s
  Eigen::VectorXd q;                                  ///< joint encoders, rad (n)
  Eigen::VectorXd q_dot;                              ///< joint rates, rad/s (n)

  /// A zero measurement for an arm of `num_joints` joints.
  explicit Measurement(int num_joints = 0)
      : q(Eigen::VectorXd::Zero(num_joints)), q_dot(Eigen::VectorXd::Zero(num_joints)) {}
};

/// The velocity references of section III.
struct Reference {
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();  ///< bv*, in W, m/s
  double omega_z_W = 0;                           ///< bw_z*, yaw rate about W's z axis, rad/s
  Eigen::VectorXd q_dot;                          ///< q_dot*, rad/s (n)

  /// A zero reference for an arm of `num_joints` joints.
  explicit Reference(int num_joints = 0) : q_dot(Eigen::VectorXd::Zero(num_joints)) {}
};

/// Options of the controller other than its gains.
struct ControllerOptions {
  double dt = 1e-3;  ///< control period, s (the paper: 1 kHz)
  /// The camera frame {Rs} in the body frame; the reference model's is diag(-1, 1, -1).
  Eigen::Matrix3d R_BS = Eigen::Vector3d(-1, 1, -1).asDiagonal();
  double min_thrust = 0.1;  ///< lower bound of the integrated thrust u, N (> 0: (15) divides by u)

  /// Empty when usable, else one line naming the option, what was expected and what was found.
  std::string check() const;
  /// Throws std::invalid_argument with check()'s message when it is not empty.
  void validate() const;
};

/// The controller's internal signals after a step, for logs and tests.
struct ControllerState {
  Eigen::Vector3d delta1, sigma1, delta2, sigma2;     ///< eqs. (4), (11), (12), in W, m/s and m
  Eigen::Vector3d F_star;                             ///< eq. (15), in W, N/s
  Eigen::Vector3d c1_g1;                              ///< c1 + g1 of eq. (6) at the measurement, N
  double B11 = 0;                                     ///< B11 = m_total (the model's), kg
  double u = 0;                                       ///< thrust applied over the next period, N
  double u_dot_star = 0;                              ///< eq. (15), N/s
  Eigen::Vector3d omega_B_star;                       ///< desired body rates (wx*, wy*, wz*), rad/s
  Eigen::VectorXd eta, eta_star, eta_tilde, sigma_r;  ///< eq. (26), (omega_S, q_dot), 3 + n
  Eigen::VectorXd tau;                                ///< (Gamma, tau_a) of eq. (27), 3 + n
  Eigen::VectorXd u_bar;                              ///< the generalised input of eq. (3), 6 + n
};

/// The integral-backstepping controller of section III.
class BacksteppingController {
 public:
  /// Validates gains and options against the model (throws std::invalid_argument) and
  /// allocates every buffer.
  BacksteppingController(Model model, Gains gains, ControllerOptions options = {});

  /// Zeroes the integrals sigma1, sigma2, sigma_r and sets the thrust to the model's hover
  /// thrust at the measured attitude: the u whose vertical component u (R_WB)_33 balances
  /// g1_z = m_total g, i.e. u = g1_z / (R_WB)_33.
  void reset(const Measurement& measurement);

  /// One control period: eqs. (4)-(15) then (17)-(27), then the integrals advance by dt
  /// (explicit Euler, the thrust u included: u_{k+1} = u_k + dt u_dot*). Returns u_bar (6 + n),
  /// the input to hold over the next period, computed with u_{k+1}. No heap allocation.
  const Eigen::VectorXd& step(const Measurement& measurement, const Reference& reference);

  /// The signals of the last step.
  const ControllerState& state() const { return state_; }
  /// The controller's model.
  const Model& model() const { return model_; }
  /// The payload mass the controller's model assumes from now on, kg (an estimate of the
  /// grasped mass: runtime/payload_estimator.hpp). No allocation.
  void set_payload_mass(double kg) { model_.set_parameter(model_.payload_index(), kg); }
  /// The gains in use.
  const Gains& gains() const { return gains_; }
  /// The options in use.
  const ControllerOptions& options() const { return options_; }

 private:
  // Fills xi_, xi_dot_ from a measurement (position set to zero: B, C, g do not depend on it).
  void load_measurement(const Measurement& m);

  Model model_;
  Gains gains_;
  ControllerOptions options_;
  int n_;
  ControllerState state_;

  // Preallocated work space.
  Eigen::VectorXd xi_, xi_dot_, bias_;
  Eigen::MatrixXd B_, S_, W_;
  Eigen::VectorXd rhs_, v_;
};

}  // namespace ars::runtime

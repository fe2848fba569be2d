// The aerial manipulator's physical limits (scenario key `physical_limits:`): the joints'
// position stops, velocity and effort limits from the model's description (its kernel table:
// joint_limits, joint_efforts), and the multirotor's thrust and body torques from a rotor
// layout (rotor positions, spin directions, the largest rotor thrust, the drag-to-thrust ratio).
//
// The allocation: w = (thrust along body z, body torques about the body origin) = A f for the
// rotor thrusts f (one per rotor, along body z), with rotor i at p_i = (x_i, y_i, z_i) in the
// body frame and spin s_i (+1 counter-clockwise seen from above, -1 clockwise):
//   A's column i = (1, y_i, -x_i, -s_i c)   (c: drag-to-thrust ratio, m; the rotor's drag
//                                           torque on the body opposes its spin).
// The demand f = A^+ w (A^+ = A^T (A A^T)^-1, the least-norm pseudo-inverse; A has full row rank
// for the shipped layouts), each rotor saturated to [0, max_thrust], and what is applied is
// recomputed from the saturated thrusts, w_applied = A f_sat: unsaturated, w_applied = w exactly.
//
// In the Euler model's input u_bar = (F_W, Gamma, tau_a) (F_W = u R_WB e3, Gamma the Euler-angle
// generalised torques): u = e3 . R_WB^T F_W, tau_B = E(phi)^-T Gamma with omega_B = E phi_dot
// (the power tau_B . omega_B = Gamma . phi_dot), and back. The joint torques are saturated to
// +-effort, and a joint at or beyond its velocity limit gets no torque that would drive it
// faster (its actuator gives no more speed; braking torques pass).
//
// The position stops are in the plant (sim/plant.hpp: set_joint_stops): a clamp of position and
// velocity as a plastic impact.
#pragma once

#include "ars_kernels.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace ars::sim {

/// A multirotor's rotors. Positions in the body frame (m), spins +1 (counter-clockwise seen from
/// above, along +z_B) or -1.
struct RotorLayout {
  std::string name = "quad_x";  ///< quad_x, quad_plus, hexa, or custom
  Eigen::Matrix3Xd positions;   ///< 3 x r, m
  Eigen::VectorXd spins;        ///< r
  double max_thrust = 0;        ///< N per rotor
  double drag_to_thrust = 0;    ///< m: the rotor's drag torque per newton of its thrust
  int rotors() const { return static_cast<int>(positions.cols()); }
  /// Empty when usable, else one clause (expected ..., found ...).
  std::string check() const;
};

/// The reference layout's rotor, arm and height (docs/closed-loop.md, "Physical limits"): a
/// 450 mm-class quadrotor of about 1.5 kg (the reference body is 1.55 kg) with 10-inch
/// propellers.
struct RotorDefaults {
  double arm_length = 0.225;      ///< m, from the body origin to each rotor axis
  double height = 0.03;           ///< m, the rotor planes above the body origin
  double max_thrust = 8.5;        ///< N per rotor (about 870 g-force)
  double drag_to_thrust = 0.016;  ///< m
};

/// The named layouts: "quad_x" (rotors at +-45 deg and +-135 deg from x_B), "quad_plus" (on the
/// x and y axes), "hexa" (every 60 deg from x_B); spins alternate around the frame, the first
/// rotor (front right for quad_x, front for quad_plus and hexa) counter-clockwise. Throws
/// std::invalid_argument for another name.
RotorLayout named_rotor_layout(const std::string& name, const RotorDefaults& d = {});
/// The names named_rotor_layout() knows, comma-separated.
const char* rotor_layout_names();

/// The allocation of a layout: A (4 x r) and A^+ (r x 4).
class RotorAllocation {
 public:
  RotorAllocation() = default;
  /// Throws std::invalid_argument when A has no full row rank (a layout that cannot produce
  /// every thrust and torque).
  explicit RotorAllocation(const RotorLayout& layout);
  const Eigen::MatrixXd& matrix() const { return A_; }
  const Eigen::MatrixXd& pseudo_inverse() const { return pinv_; }
  /// f = A^+ w (no saturation). No allocation.
  void demand(const Eigen::Vector4d& w, Eigen::VectorXd& f) const { f.noalias() = pinv_ * w; }
  /// f_sat = clamp(f, 0, max_thrust) per rotor and w_applied = A f_sat. Returns the number of
  /// saturated rotors. No allocation.
  int saturate(const Eigen::VectorXd& f, Eigen::VectorXd& f_sat, Eigen::Vector4d& w_applied) const;
  double max_thrust() const { return max_thrust_; }

 private:
  Eigen::MatrixXd A_, pinv_;
  double max_thrust_ = 0;
};

/// The joints' limits of a model, from its kernel table.
struct JointLimits {
  Eigen::VectorXd lower, upper;  ///< rad (+-inf for continuous joints)
  Eigen::VectorXd velocity;      ///< rad/s (0: none given)
  Eigen::VectorXd effort;        ///< N m (0: none given)
  explicit JointLimits(const ars_kernels* kernels);
};

/// (thrust u, body torque tau_B = E(phi)^-T Gamma) from the thrust and the Euler-angle torques.
Eigen::Vector4d body_wrench(double u, const Eigen::Vector3d& Gamma, double roll, double pitch);
/// The Euler model's (thrust, body torque) from u_bar's first six entries at attitude
/// (roll, pitch) and R_WB, and back.
Eigen::Vector4d body_wrench(const Eigen::Ref<const Eigen::VectorXd>& u_bar,
                            const Eigen::Matrix3d& R_WB, double roll, double pitch);
void set_body_wrench(const Eigen::Vector4d& w, const Eigen::Matrix3d& R_WB, double roll,
                     double pitch, Eigen::Ref<Eigen::VectorXd> u_bar);

/// What the actuators can give: the controller's u_bar in, the applied one out (every buffer
/// allocated at construction; apply() allocates nothing).
class Actuators {
 public:
  Actuators(const ars_kernels* kernels, const RotorLayout& layout);
  /// The applied input for the command `u_bar` at the true state (xi, xi_dot) of the Euler
  /// model (Euler angles at xi(3..5)).
  const Eigen::VectorXd& apply(const Eigen::VectorXd& u_bar, const Eigen::VectorXd& xi,
                               const Eigen::VectorXd& xi_dot);
  const Eigen::VectorXd& applied() const { return u_applied_; }
  const Eigen::VectorXd& rotor_demand() const { return f_; }      ///< N, before saturation
  const Eigen::VectorXd& rotor_thrust() const { return f_sat_; }  ///< N, applied
  const JointLimits& joints() const { return joints_; }
  const RotorAllocation& allocation() const { return allocation_; }

 private:
  const ars_kernels* kernels_;
  int n_;
  JointLimits joints_;
  RotorAllocation allocation_;
  Eigen::VectorXd f_, f_sat_, u_applied_;
};

}  // namespace ars::sim

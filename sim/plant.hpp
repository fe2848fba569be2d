// The simulated aerial manipulator: the generated forward dynamics of the TRUE parameters,
// B nu_dot + C nu + g = u_bar, integrated by classical RK4 with the input held constant over
// each step (zero-order hold).
//
// Either base. Euler angles: nu = xi_dot and RK4 on (xi, xi_dot). The quaternion base
// (xi = (p_W, q_WB, q), nu = (v_W, omega_B, q_dot)): RK4 on the embedded ODE
// xi_dot = (v_W, 1/2 q_WB (x) (0, omega_B), q_dot), nu_dot = a(xi, nu). That quaternion rate
// keeps |q| for any q, so the exact flow stays on the unit sphere; the kernels see each
// stage's quaternion normalised (they assume |q| = 1), and each step ends by renormalising
// q_WB. What the renormalisation removed is reported (quaternion_drift()): RK4's departure from
// the sphere, O(h^5) per step.
//
// An Euler-angle model integrated on its quaternion twin (the constructor's `integrate_on`):
// the state lives on the quaternion base, which has no singularity, while xi(), xi_dot(),
// set_state() and step() keep speaking the Euler model's coordinates, for the controller, the
// sensors and the log. The views: p_W, the ZYX angles of R_WB (pitch in [-90, 90] deg, roll
// in (-180, 180] deg, yaw unwrapped to stay continuous), the Euler rates E(phi)^-1 omega_B;
// the input: u_omega = E(phi)^-T u_phi at the start of each step, held as a body torque over
// the step (the Euler plant held u_phi instead). Both maps are singular at pitch = +-90 deg, the
// singularity of the Euler coordinates themselves: a controller in Euler angles cannot be
// used there, the plant can (quaternion_state()).
#pragma once

#include "ars_kernels.h"

#include <Eigen/Core>

#include <string>

namespace ars::sim {

/// The plant's state and its integrator. Buffers are allocated at construction.
class Plant {
 public:
  /// A plant of model `kernels` (not owned) with parameters `theta` (num_params x 1). With
  /// `integrate_on` (a quaternion-base model of the same arm and parameters), integrated on
  /// that one; throws std::invalid_argument when it does not fit.
  Plant(const ars_kernels* kernels, const Eigen::VectorXd& theta,
        const ars_kernels* integrate_on = nullptr);

  /// Sets the state in `kernels`' coordinates: xi (nq x 1), xi_dot (nv x 1; for a quaternion
  /// model nu, whose q_WB is normalised here; a zero quaternion throws std::invalid_argument).
  void set_state(const Eigen::VectorXd& xi, const Eigen::VectorXd& xi_dot);
  /// Advances by `dt` seconds with `substeps` RK4 steps, holding u_bar (nv x 1, `kernels`'
  /// coordinates). Returns false (state left at the last good substep) when the forward
  /// dynamics fails: B not positive definite or a non-finite acceleration; reason() says which.
  bool step(const Eigen::VectorXd& u_bar, double dt, int substeps = 1);
  /// As step(), with the input `u` (nv x 1) in the integrated model's coordinates (for the
  /// quaternion base: world force, body torque, joint torques), as a manoeuvre that flies
  /// through pitch = +-90 deg needs it (the Euler input's map is singular there).
  bool step_integrated(const Eigen::VectorXd& u, double dt, int substeps = 1);
  /// The acceleration at the current state under u_bar, in the integrated model's velocity
  /// coordinates (nv x 1); false on a kernel failure.
  bool acceleration(const Eigen::VectorXd& u_bar, Eigen::VectorXd& xi_ddot);

  /// The generalised coordinates xi in `kernels`' coordinates (nq x 1).
  const Eigen::VectorXd& xi() const { return twin_ ? view_xi_ : xi_; }
  /// Their rates xi_dot, or for a quaternion model the velocity nu (nv x 1).
  const Eigen::VectorXd& xi_dot() const { return twin_ ? view_xi_dot_ : xi_dot_; }
  /// The integrated state: (xi, nu) of the quaternion twin, or xi(), xi_dot() without one.
  const Eigen::VectorXd& state_xi() const { return xi_; }
  const Eigen::VectorXd& state_nu() const { return xi_dot_; }
  /// The true parameters (num_params x 1).
  const Eigen::VectorXd& theta() const { return theta_; }
  /// Mutable true parameters (events: a payload attaches). Keep the size.
  Eigen::VectorXd& theta() { return theta_; }
  /// The model whose coordinates xi(), xi_dot() and step() use.
  const ars_kernels* kernels() const { return kernels_; }
  /// The model integrated (`integrate_on`, or kernels()).
  const ars_kernels* integrated() const { return model_; }
  /// Why the last step failed (a static string), or "".
  const char* reason() const { return reason_; }
  /// Joint position stops (scenario `physical_limits`): after each RK4 step a joint beyond
  /// [lower, upper] (rad, num_joints x 1) is put back on its limit, and if it still moves
  /// outwards its rate is removed by a plastic impact, an impulse along that joint alone:
  ///   nu+ = nu - B^-1 e_j (e_j . nu) / (e_j . B^-1 e_j),
  /// which leaves q_dot_j = 0 and every other component of the momentum B nu unchanged (the
  /// base's linear and angular momentum: the stop is internal to the arm) and removes the
  /// kinetic energy (e_j . nu)^2 / (2 e_j . B^-1 e_j) >= 0, so a stop never creates energy.
  /// Several joints at their stops: the impacts repeated in turn until none moves outwards.
  /// With `velocity` (rad/s, 0: none), a joint faster than its limit is brought back to it the
  /// same way (nu+ = nu - B^-1 e_j (q_dot_j - v_lim) / (e_j . B^-1 e_j), removing
  /// (q_dot_j^2 - v_lim^2) / (2 e_j . B^-1 e_j) >= 0): its actuator gives no more speed.
  void set_joint_stops(const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                       const Eigen::VectorXd& velocity = Eigen::VectorXd());
  /// The kinetic energy the stops and the velocity limits removed since set_state(), J (>= 0),
  /// the impacts at the stops and the clamps to a velocity limit.
  double stop_energy_loss() const { return stop_loss_; }
  long stop_impacts() const { return stop_impacts_; }
  long velocity_clamps() const { return velocity_clamps_; }
  /// Quaternion base: the largest | |q_WB| - 1 | that a renormalisation removed since the last
  /// set_state() (0 for the Euler base).
  double quaternion_drift() const { return drift_; }

 private:
  bool derivative(const Eigen::VectorXd& xi, const Eigen::VectorXd& nu,
                  const Eigen::VectorXd& u_bar, Eigen::VectorXd& nu_dot);
  // d/dt xi from (xi, nu): nu itself for Euler angles (returned, `rate` untouched); the
  // quaternion's rate for its base (written to `rate` and returned).
  const Eigen::VectorXd& configuration_rate(const Eigen::VectorXd& xi, const Eigen::VectorXd& nu,
                                            Eigen::VectorXd& rate) const;
  void update_views();                            // the Euler views of the twin's state
  void hold_input(const Eigen::VectorXd& u_bar);  // u_model_ from the Euler model's input
  bool integrate(double dt, int substeps);        // RK4 under u_model_
  void apply_stops();                             // the joint stops on (xi_, xi_dot_)
  void solve_mass_matrix(Eigen::VectorXd& x);     // x <- stop_B_^-1 x

  const ars_kernels* kernels_;
  const ars_kernels* model_;  // integrated
  bool twin_, quaternion_;
  Eigen::VectorXd theta_, xi_, xi_dot_, view_xi_, view_xi_dot_, u_model_;
  // RK4 stages: accelerations a, configuration rates r, stage states.
  Eigen::VectorXd a1_, a2_, a3_, a4_, r1_, r2_, r3_, r4_, xi_tmp_, xi_unit_, v2_, v3_, v4_;
  // sin and cos of the views' roll and pitch (E(phi) of the twin's input and rate maps).
  double view_sr_ = 0, view_cr_ = 1, view_sp_ = 0, view_cp_ = 1;
  double drift_ = 0;
  const char* reason_ = "";
  // The joint stops: limits, B and its factorisation, B^-1 e_j.
  bool stops_ = false;
  Eigen::VectorXd stop_lower_, stop_upper_, stop_velocity_, stop_x_;
  Eigen::MatrixXd stop_B_, stop_L_;
  double stop_loss_ = 0;
  long stop_impacts_ = 0, velocity_clamps_ = 0;
};

}  // namespace ars::sim

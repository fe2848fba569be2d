// The paper's image-based visual servo (section IV, eqs. (28)-(30)): the error between the
// carried part's pseudo-image points and the target's image points, its Jacobian over the
// inputs the aerial manipulator can command, xibar_dot = (q_dot, v, omega_z), a weighted
// pseudo-inverse whose weights W block joints near their limits and move from the UAV to the
// arm as the error shrinks, the adaptive gain, and the conversion of its output into the
// references of the low-level controller (runtime/backstepping.hpp). It runs at the camera
// rate; every buffer is allocated at construction, so an update never touches the heap.
//
// Frames: W world (z up), B body, S camera (z along the optical axis), E end effector.
// docs/visual-servo.md derives every formula below; in short, for the i-th pair of points:
//   part   P_ri = part_points_camera(q)        s_ri = project(P_ri)
//          s_ri_dot = Pi(P_ri) J_ri(q) q_dot                 (the part is rigid in B, like S)
//   target s_oi measured, depth Z_oi measured
//          s_oi_dot = L_v v + L'_w omega,  L'_w = L_w - L_v [r]x,  r = R_SB p_BS
//   where (L_v, L_w) = point_interaction_matrix(s_oi, Z_oi), v = R_SW bv the body origin's
//   velocity in S, omega the body's angular velocity in S, and the L_v [r]x term carries the
//   camera's offset from the body origin (the camera moves at v + omega x r).
//   e_dot = J xibar_dot - Lbar_omega omega_bar,
//   J = [Pi J_r, -L_v, -L'_wz],  Lbar_omega = L'_w(:, x y),  omega_bar = (omega_x, omega_y)  (29)
#pragma once

#include "runtime/backstepping.hpp"

#include "ars_kernels.h"  // the kernel table, the same for every generated model

#include <Eigen/Core>
#include <Eigen/SVD>

#include <string>

namespace ars::runtime {

/// The gain lambda of (30) as a function of ||e||.
struct AdaptiveGain {
  enum class Law {
    paper,        ///< lambda = max(lambda_min, lambda_max tanh(beta / ||e||))   (section V.B)
    exponential,  ///< ViSP's vpAdaptiveGain: (l0 - linf) exp(-slope0 ||e|| / (l0 - linf)) + linf
  };
  Law law = Law::paper;
  double lambda_max = 1.0, lambda_min = 0.01, beta = 0.1;  ///< paper law, the paper's values
  /// Exponential law: lambda at ||e|| = 0, lambda as ||e|| -> infinity, and -d lambda/d||e|| at 0.
  double lambda_zero = 1.0, lambda_infinity = 0.01, slope_zero = 10.0;

  /// lambda(||e||), 1/s.
  double operator()(double error_norm) const;
  /// Empty when usable, else one line naming the entry, what was expected and what was found.
  std::string check() const;
};

/// The design of the diagonal weighting W of J+ = W J^T (J W J^T)^-1 (docs/visual-servo.md).
///   W_ii = task_i(||e||) * limit_i(q_i, direction)
/// task: the UAV's four inputs weigh floor + (1 - floor) rho, the joints floor + (1 - floor)
///   (1 - rho), with rho = ||e||^2 / (||e||^2 + error_half^2): far from the target the UAV
///   moves, near it the arm does, and the shift is smooth.
/// limit: the weighted least-norm scheme of Chan and Dubey (1995): with the performance
///   criterion H(q) = sum (b - a)^2 / (4 (b - q)(q - a)) on the limits [a, b] shrunk by
///   `limit_margin`, a joint moving towards a limit weighs 1 / (1 + |dH/dq_i|), which falls to 0
///   at the shrunk limit (and stays 0 beyond it); a joint moving away weighs 1. The direction is
///   that of the unlimited solution (a first pass with limit_i = 1), so it needs no memory.
///   "Towards" is graded, so that W does not jump when a joint's direction reverses: with tau the
///   time the joint would take to reach its shrunk limit at its first-pass rate, t =
///   smoothstep(direction_horizon / tau) in [0, 1] (0 moving away, 1 within the horizon or at
///   the limit), low-passed over the frames (direction_filter), and the factor is
///   1 - t (1 - 1 / (1 + |dH/dq_i|)).
struct TaskWeights {
  double error_half = 0.3;       ///< ||e|| at which the UAV and the arm weigh the same
  double floor = 0.02;           ///< the smallest task weight of either group, in (0, 1]
  double limit_margin = 0.0873;  ///< rad (5 deg): W_ii = 0 this far inside each joint limit
  /// s: a joint that would reach its shrunk limit within this time at its rate is weighted
  /// fully (0: the hard switch; with direction_filter 1 too, Chan and Dubey's scheme as
  /// published, whose W jumps when a joint near a limit reverses).
  double direction_horizon = 100.0;
  /// The share of the change of t that one frame applies (a first-order low-pass over the
  /// frames, so a noisy rate that flips sign does not flip W; 1: none). At or beyond the
  /// shrunk limit a joint moving towards it is blocked at once.
  double direction_filter = 0.2;
  bool joint_limits = true;  ///< false: no limit factor (tests show what it prevents)
  /// A fixed factor per input (n + 4: joints, v_S x y z, omega_z; empty: all 1). 0 takes an
  /// input out of the servo, e.g. a UAV in position hold with only the arm servoed.
  Eigen::VectorXd input_scale;

  std::string check() const;
};

/// Options of the visual servo.
struct VisualServoOptions {
  AdaptiveGain gain;
  TaskWeights weights;
  /// Secondary task of (30) in the null space: a rest posture, xibar_dot_N = -k (q - q_rest)
  /// for the joints, 0 for the UAV, 1/s (0: none). q_rest empty: the middle of the limits.
  double secondary_gain = 0.0;
  Eigen::VectorXd rest_posture;
  /// Damping of the weighted pseudo-inverse, J+ = W^1/2 V S U^T with S_k = sigma_k / (sigma_k^2 +
  /// mu^2) from the SVD J W^1/2 = U Sigma V^T. Two terms add up in mu^2:
  ///  - the task damping far_damping^2 rho: with 2m = 8 rows and n + 4 = 9 inputs, the exact
  ///    weighted pseudo-inverse has a one-dimensional null space only, so W alone cannot keep the
  ///    arm still far from the target (every solution of J x = y needs the same arm motion); the
  ///    damped least-squares form minimises |J x - y|^2 + mu^2 x^T W^-1 x instead, which lets
  ///    the lightly weighted inputs leave part of the error for later. It vanishes with rho at the
  ///    goal, where the exact law e_dot = -lambda e is recovered.
  ///  - the singularity guard of Maciejewski and Klein for sigma < damping_threshold:
  ///    (1 - (sigma / threshold)^2) max_damping^2 (near the goal the error lives in the 6
  ///    directions of a rigid motion and J W J^T becomes singular).
  double far_damping = 0.1;
  double damping_threshold = 2e-3;
  double max_damping = 2e-2;
  /// Commands are scaled down together (same direction) to respect these bounds and the
  /// joints' velocity limits of the description; 0 disables a bound.
  double max_speed = 1.0;     ///< |v*|, m/s
  double max_yaw_rate = 0.5;  ///< |omega_z*|, rad/s
  bool joint_rate_limits = true;
  /// The share of the measured roll and pitch rates' image motion that (30) compensates, the
  /// Lbar_omega omega_bar term (1: the paper's law; docs/visual-servo.md on why less can help).
  double omega_compensation = 1.0;
  /// Depth-limited compensation: the share is omega_compensation min(1, compensation_depth /
  /// Z_mean), Z_mean the target's mean measured depth (0: no limit). Compensating a rotation
  /// rate w by translation asks for v ~ Z w, and the outer loop turns a velocity error into
  /// roll and pitch rates with a gain of about k1 (k1 + k2) / g, so the two close an algebraic
  /// loop of gain c Z k1 (k1 + k2) / g, unstable above 1 (docs/visual-servo.md). With the
  /// paper's visual-servo gains (k1 = 1, k2 = 10) a depth of 0.45 m keeps it at 0.5.
  double compensation_depth = 0.45;
  /// Where the compensation is evaluated: false, once per camera frame with the gyro of that
  /// instant (held for 40 ms like the rest of (30)); true, at every control step with the
  /// latest gyro (refresh()), J+ and Lbar_omega held from the frame. Everything image-based
  /// stays at the camera rate either way.
  bool fast_compensation = false;
  /// With fewer usable pairs of points the servo stops (zero references) and says so.
  int min_points = 3;
  /// The joint position anchor, 1/s (an addition to the paper; 0: the paper's law, the joints
  /// get q_dot* only). The commanded joint rates are integrated, at the control rate, into a
  /// joint position reference q_ref (clamped to the joint limits), and the joints' rate
  /// reference becomes q_dot* - position_anchor (q - q_ref) with q from the encoders: the
  /// standard resolved-rate practice of closing the position loop that a rate command leaves
  /// open. With the paper's soft joint integral (alpha_r / K_r = 0.1/s) a 30% error in the
  /// arm's gravity load otherwise makes the joints drift by d / alpha_r (d the acceleration
  /// the model misses) while tracking their rates; with the anchor they sit within about
  /// d / (K_r position_anchor) of q_ref (docs/visual-servo.md, "The joint position anchor").
  double position_anchor = 10.0;
  /// The servo's model of the camera mounting, as an offset from the description's (p_BS,
  /// R_BS): the servo takes the camera at p_BS + camera_position_offset (body frame, m) with
  /// axes R_BS Rz(yaw) Ry(pitch) Rx(roll) of camera_rpy_offset (rad). It computes the part's
  /// pseudo-image, its Jacobian and (30)'s camera terms in that frame, while the camera images
  /// the target from where it really is: a kinematic model error (0: the description's).
  Eigen::Vector3d camera_position_offset = Eigen::Vector3d::Zero();
  Eigen::Vector3d camera_rpy_offset = Eigen::Vector3d::Zero();

  std::string check() const;
};

/// The target as the camera delivers it at one frame.
struct TargetObservation {
  Eigen::Matrix2Xd s;       ///< normalised image coordinates of each target point (2 x m)
  Eigen::VectorXd Z;        ///< measured depth of each (m), m
  Eigen::VectorXi visible;  ///< 1 when the point is in the image, 0 otherwise (m)

  explicit TargetObservation(int num_points = 0)
      : s(Eigen::Matrix2Xd::Zero(2, num_points)),
        Z(Eigen::VectorXd::Ones(num_points)),
        visible(Eigen::VectorXi::Ones(num_points)) {}
};

/// The servo's signals after an update, for logs and tests.
struct VisualServoState {
  Eigen::Matrix3Xd P_r;  ///< part points in S (3 x m), m
  Eigen::Matrix2Xd s_r;  ///< their pseudo-image points (2 x m)
  Eigen::Matrix2Xd s_o;  ///< the target's image points used (2 x m)
  Eigen::VectorXi used;  ///< 1 when pair i entered e and J (target visible, part in front)
  int used_points = 0;
  bool target_lost = false;    ///< fewer than min_points pairs: references are zero
  Eigen::VectorXd e;           ///< eq. (28), 2m (zero rows for unused pairs)
  double error_norm = 0;       ///< ||e||
  double lambda = 0;           ///< the adaptive gain, 1/s
  Eigen::MatrixXd J;           ///< eq. (29), 2m x (n + 4), columns (q, v_S, omega_z_S)
  Eigen::MatrixXd Lbar_omega;  ///< eq. (29), 2m x 2
  Eigen::Vector2d omega_bar = Eigen::Vector2d::Zero();  ///< measured (omega_x, omega_y) in S
  double rho = 1;                                       ///< the UAV's share of the task weights
  double compensation = 1;          ///< the share of Lbar_omega omega_bar compensated this frame
  double depth = 0;                 ///< the target's mean measured depth over the used pairs, m
  Eigen::VectorXd W;                ///< diagonal of W, n + 4 (joints, then v_S x y z, omega_z)
  Eigen::VectorXd limit_factor;     ///< the joint-limit factors of W, n
  Eigen::VectorXd singular_values;  ///< of J W^1/2, descending, 2m
  double condition = 0;            ///< sigma_max / sigma_min of J W^1/2 over its rank 2 used_points
  double damping = 0;              ///< the largest mu^2 applied
  Eigen::MatrixXd J_pinv;          ///< the weighted pseudo-inverse, (n + 4) x 2m
  Eigen::VectorXd xibar_dot_star;  ///< eq. (30) after saturation: (q_dot*, v_S*, omega_z_S*)
  double saturation = 1;           ///< the common scale applied to respect the bounds (1: none)
};

/// The visual servo of section IV.
class VisualServo {
 public:
  /// The servo of a model (part points, camera pose and joint limits come from its kernels).
  /// Validates the options (throws std::invalid_argument) and allocates every buffer.
  VisualServo(const ars_kernels* kernels, VisualServoOptions options = {});

  /// One camera frame: the target observed, and the measurement (attitude, gyro, encoders) at
  /// the same instant. Returns the references for the low-level controller, to hold until the
  /// next frame: v_W* = R_WS v_S*, the yaw rate about W's z of omega_S* = (omega_bar, omega_z*),
  /// and q_dot*. No heap allocation.
  const Reference& update(const TargetObservation& target, const Measurement& measurement);

  /// Between frames: (30) again with the latest gyro and attitude, J+, Lbar_omega, e and W held
  /// from the last frame (see VisualServoOptions::fast_compensation). No heap allocation.
  const Reference& refresh(const Measurement& measurement);

  /// The joint position anchor: q_ref = q (at the start, or the posture to hold).
  void reset_anchor(const Eigen::VectorXd& q);
  /// At the control rate, after update() or refresh(): the references of the last frame with
  /// the joints' rates anchored, q_dot* - position_anchor (q - q_ref), q the encoders; then
  /// q_ref advances by dt q_dot* and is clamped to the joint limits. With position_anchor = 0
  /// it returns reference() unchanged. No heap allocation.
  const Reference& anchor(const Measurement& measurement, double dt);
  /// The joint position reference q_ref of the anchor (n), rad.
  const Eigen::VectorXd& joint_reference() const { return q_ref_; }

  /// The error (28), J and Lbar_omega (29) at a state, without the control law: used by
  /// update() and by tests. `q` the joints; fills state().P_r, s_r, s_o, used, e, J, Lbar_omega.
  void compute_error(const TargetObservation& target, const Eigen::VectorXd& q);

  /// The weighted pseudo-inverse of J with weights `W_diag` (fills state().J_pinv,
  /// singular_values, condition, damping). Exposed for tests.
  void weighted_pseudo_inverse(const Eigen::VectorXd& W_diag, double task_damping2 = 0);

  const VisualServoState& state() const { return state_; }
  const VisualServoOptions& options() const { return options_; }
  const Reference& reference() const { return reference_; }
  int num_points() const { return m_; }
  int num_joints() const { return n_; }
  /// The camera in the body frame (from the kernels).
  const Eigen::Matrix3d& R_BS() const { return R_BS_; }
  const Eigen::Vector3d& p_BS() const { return p_BS_; }
  /// The joints' limits (from the kernels).
  const Eigen::VectorXd& lower() const { return lower_; }
  const Eigen::VectorXd& upper() const { return upper_; }

 private:
  void task_weights(double error_norm);
  void limit_factors(const Eigen::VectorXd& q, const Eigen::VectorXd& direction);
  void solve(const Eigen::VectorXd& q);  // xibar_dot_star from J_pinv, e, omega_bar
  void finish(const Measurement& m);     // saturation, then the controller's frames

  const ars_kernels* kernels_;
  VisualServoOptions options_;
  int n_, m_, N_;
  Eigen::Matrix3d R_BS_;
  Eigen::Vector3d p_BS_, r_S_;
  // The mounting offset: the believed frame's rotation from the description's, and the
  // position offset in the description's camera frame.
  bool camera_offset_ = false;
  Eigen::Matrix3d R_offset_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_offset_S_ = Eigen::Vector3d::Zero();
  Eigen::VectorXd lower_, upper_, velocity_, rest_;
  VisualServoState state_;
  Reference reference_;
  Reference anchored_;       // reference_ with the joints' rates anchored (anchor())
  Eigen::VectorXd q_ref_;    // the anchor's joint position reference, rad
  Eigen::VectorXd heading_;  // per joint, the filtered share t of W's limit factor (-1: none yet)

  // Preallocated work space.
  Eigen::VectorXd xi_, task_w_, Wsqrt_, rhs_, xi_N_, base_;
  Eigen::MatrixXd J_r_, A_, P_N_, G_;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd_;
};

}  // namespace ars::runtime

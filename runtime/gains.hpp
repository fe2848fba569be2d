// The gains of the integral-backstepping controller (section III of the paper) and the
// paper's two gain sets as named presets.
#pragma once

#include <Eigen/Core>

#include <string>

namespace ars::runtime {

/// Outer loop, eqs. (4)-(15): translational velocity.
struct OuterGains {
  double k1 = 3.0;      ///< delta1 gain, eq. (9)
  double alpha1 = 5.0;  ///< integral gain on sigma1, eq. (4)
  double k2 = 10.0;     ///< delta2 gain, eq. (15)
  double alpha2 = 5.0;  ///< integral gain on sigma2, eq. (12)
};

/// Inner loop, eqs. (26)-(27): eta = (omega in {Rs}, q_dot), both diagonals of size 3 + n.
struct InnerGains {
  Eigen::VectorXd K_r;      ///< diagonal of K_r, all > 0
  Eigen::VectorXd alpha_r;  ///< diagonal of alpha_r, all >= 0
};

/// Every gain of the controller.
struct Gains {
  OuterGains outer;
  InnerGains inner;

  /// Empty when the gains are usable with an arm of `num_joints` joints; otherwise one line
  /// saying which gain, what was expected and what was found, e.g.
  /// "inner.K_r: expected 8 entries (3 + 5 joints), found 7".
  std::string check(int num_joints) const;
  /// Throws std::invalid_argument with check()'s message when it is not empty.
  void validate(int num_joints) const;
  /// The same gains with every integral gain (alpha1, alpha2, alpha_r) set to zero.
  Gains without_integral() const;

  /// The paper's velocity-control gains (section V.A, Figs. 2 and 3), for n = 5 joints:
  /// k1 = 3, alpha1 = 5, k2 = 10, alpha2 = 5, K_r = 10 diag(I3, 100 I5),
  /// alpha_r = 5 diag(1, 1, 1, 500, 500, 2500, 2500, 500).
  static Gains paper_velocity_control();
  /// The paper's visual-servo gains (section V.B), for n = 5 joints: k1 = 1, alpha1 = 1,
  /// k2 = 10, alpha2 = 3, K_r = 10 diag(1, 1, 1, 10, 20, 10, 10, 10), alpha_r = diag(I3, 10 I5).
  static Gains paper_visual_servo();
};

}  // namespace ars::runtime

// The sensors the controller reads: IMU attitude and angular rate, translational velocity,
// joint encoders and joint rates, each with its own white Gaussian noise stream. The
// streams' seeds derive from one seed and are reported, so equal seeds replay bit for bit.
#pragma once

#include "runtime/backstepping.hpp"
#include "sim/rng.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <string>

namespace ars::sim {

/// Standard deviations of the sensors' white noise (0: that sensor is exact).
struct SensorNoise {
  double attitude = 0;          ///< each Euler angle, rad
  double angular_velocity = 0;  ///< each gyro axis (body frame B), rad/s
  double velocity = 0;          ///< each axis of bv (world frame W), m/s
  double joint_angle = 0;       ///< each encoder, rad
  double joint_rate = 0;        ///< each joint rate, rad/s

  /// Empty when usable, else one line naming the entry, what was expected and what was found.
  std::string check() const;
};

/// Samples a runtime::Measurement from the true state.
class Sensors {
 public:
  /// Sensors of a model (for R_WB and T) with `noise`, their streams derived from `seed`.
  Sensors(const ars_kernels* kernels, const SensorNoise& noise, std::uint64_t seed);

  /// The measurement of the true state (xi, xi_dot): phi = xi(3..5), omega_B =
  /// R_WB^T T(phi) phi_dot, v_W = xi_dot(0..2), q, q_dot, each plus its noise. No allocation.
  void sample(const Eigen::VectorXd& xi, const Eigen::VectorXd& xi_dot, runtime::Measurement& out);

  /// The seed of each stream, in the order attitude, angular_velocity, velocity, joint_angle,
  /// joint_rate.
  const std::uint64_t* stream_seeds() const { return seeds_; }

 private:
  const ars_kernels* kernels_;
  SensorNoise noise_;
  std::uint64_t seeds_[5];
  Rng rng_[5];
};

/// The true angular velocity of B expressed in B, omega_B = R_WB^T T(phi) phi_dot.
Eigen::Vector3d body_angular_velocity(const ars_kernels* kernels, const Eigen::VectorXd& xi,
                                      const Eigen::VectorXd& xi_dot);

}  // namespace ars::sim

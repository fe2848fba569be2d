#include "sim/sensors.hpp"

#include <fmt/format.h>

#include <cmath>

namespace ars::sim {

std::string SensorNoise::check() const {
  const std::pair<const char*, double> entries[] = {{"noise.attitude", attitude},
                                                    {"noise.angular_velocity", angular_velocity},
                                                    {"noise.velocity", velocity},
                                                    {"noise.joint_angle", joint_angle},
                                                    {"noise.joint_rate", joint_rate}};
  for (const auto& [name, sd] : entries)
    if (!std::isfinite(sd) || sd < 0)
      return fmt::format("{}: expected a standard deviation >= 0, found {}", name, sd);
  return {};
}

Sensors::Sensors(const ars_kernels* kernels, const SensorNoise& noise, std::uint64_t seed)
    : kernels_(kernels), noise_(noise) {
  for (int i = 0; i < 5; ++i) {
    seeds_[i] = Rng::derive(seed, static_cast<std::uint64_t>(i));
    rng_[i] = Rng(seeds_[i]);
  }
}

Eigen::Vector3d body_angular_velocity(const ars_kernels* kernels, const Eigen::VectorXd& xi,
                                      const Eigen::VectorXd& xi_dot) {
  Eigen::Matrix3d R_WB, T;
  kernels->body_rotation(xi.data(), R_WB.data());
  kernels->euler_rate_matrix(xi.data(), T.data());
  return R_WB.transpose() * (T * xi_dot.segment<3>(3));
}

void Sensors::sample(const Eigen::VectorXd& xi, const Eigen::VectorXd& xi_dot,
                     runtime::Measurement& out) {
  const int n = kernels_->num_joints;
  out.phi = xi.segment<3>(3);
  out.omega_B = body_angular_velocity(kernels_, xi, xi_dot);
  out.v_W = xi_dot.head<3>();
  out.q = xi.tail(n);
  out.q_dot = xi_dot.tail(n);
  // Every stream draws on every sample, whatever its deviation, so that switching one noise
  // on leaves the others' sequences unchanged.
  for (int i = 0; i < 3; ++i) out.phi(i) += noise_.attitude * rng_[0].normal();
  for (int i = 0; i < 3; ++i) out.omega_B(i) += noise_.angular_velocity * rng_[1].normal();
  for (int i = 0; i < 3; ++i) out.v_W(i) += noise_.velocity * rng_[2].normal();
  for (int i = 0; i < n; ++i) out.q(i) += noise_.joint_angle * rng_[3].normal();
  for (int i = 0; i < n; ++i) out.q_dot(i) += noise_.joint_rate * rng_[4].normal();
}

}  // namespace ars::sim

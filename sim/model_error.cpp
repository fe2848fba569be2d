#include "sim/model_error.hpp"

#include "sim/rng.hpp"

#include <Eigen/Dense>

#include <stdexcept>

namespace ars::sim {

std::vector<BodyError> perturb_parameters(Eigen::VectorXd& theta, int num_joints, double fraction,
                                          std::uint64_t seed) {
  if (!(fraction >= 0 && fraction < 1))
    throw std::invalid_argument("model_error.fraction: expected a fraction in [0, 1)");
  if (theta.size() < 10 * (num_joints + 1) + 2)
    throw std::invalid_argument("perturb_parameters: theta is too short for the joints");
  Rng rng(seed);
  std::vector<BodyError> factors;
  for (int body = 0; body <= num_joints; ++body) {
    auto p = theta.segment<10>(10 * body);
    const double m = p(0);
    const Eigen::Vector3d c = m > 0 ? Eigen::Vector3d(p.segment<3>(1) / m) : Eigen::Vector3d::Zero();
    Eigen::Matrix3d I_o;
    I_o << p(4), p(5), p(6), p(5), p(7), p(8), p(6), p(8), p(9);
    auto parallel_axis = [](double mass, const Eigen::Vector3d& r) -> Eigen::Matrix3d {
      return mass * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
    };
    const Eigen::Matrix3d I_c = I_o - parallel_axis(m, c);

    BodyError e;
    e.mass = 1 + fraction * rng.sign();
    e.com = 1 + fraction * rng.sign();
    e.inertia = 1 + fraction * rng.sign();
    factors.push_back(e);

    const double m2 = e.mass * m;
    const Eigen::Vector3d c2 = e.com * c;
    const Eigen::Matrix3d I2 = e.inertia * I_c + parallel_axis(m2, c2);
    p(0) = m2;
    p.segment<3>(1) = m2 * c2;
    p(4) = I2(0, 0), p(5) = I2(0, 1), p(6) = I2(0, 2), p(7) = I2(1, 1), p(8) = I2(1, 2),
    p(9) = I2(2, 2);
  }
  return factors;
}

}  // namespace ars::sim

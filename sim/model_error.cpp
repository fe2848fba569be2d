#include "sim/model_error.hpp"

#include "sim/rng.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <stdexcept>

namespace ars::sim {

std::vector<BodyError> draw_body_errors(int num_bodies, double fraction, std::uint64_t seed) {
  if (!(fraction >= 0 && fraction < 1))
    throw std::invalid_argument("model_error.fraction: expected a fraction in [0, 1)");
  Rng rng(seed);
  std::vector<BodyError> factors;
  for (int body = 0; body < num_bodies; ++body) {
    BodyError e;
    e.mass = 1 + fraction * rng.sign();
    e.com = 1 + fraction * rng.sign();
    e.inertia = 1 + fraction * rng.sign();
    factors.push_back(e);
  }
  return factors;
}

std::vector<BodyError> perturb_parameters(Eigen::VectorXd& theta,
                                          const ars_parameter_layout& layout, double fraction,
                                          std::uint64_t seed) {
  const std::vector<BodyError> factors = draw_body_errors(layout.num_bodies, fraction, seed);
  apply_body_errors(theta, layout, factors);
  return factors;
}

void apply_body_errors(Eigen::VectorXd& theta, const ars_parameter_layout& layout,
                       const std::vector<BodyError>& factors) {
  if (static_cast<int>(factors.size()) != layout.num_bodies)
    throw std::invalid_argument("apply_body_errors: expected one factor set per body");
  if (theta.size() < std::max(layout.payload_mass, layout.gravity) + 1 ||
      theta.size() < ars_body_parameter(&layout, layout.num_bodies - 1, ARS_BODY_NUM_FIELDS))
    throw std::invalid_argument("perturb_parameters: theta is too short for the layout");
  for (int body = 0; body < layout.num_bodies; ++body) {
    auto p = theta.segment<ARS_BODY_NUM_FIELDS>(ars_body_parameter(&layout, body, 0));
    const double m = p(ARS_BODY_M);
    const Eigen::Vector3d c =
        m > 0 ? Eigen::Vector3d(p.segment<3>(ARS_BODY_MCX) / m) : Eigen::Vector3d::Zero();
    Eigen::Matrix3d I_o;
    I_o << p(ARS_BODY_IXX), p(ARS_BODY_IXY), p(ARS_BODY_IXZ), p(ARS_BODY_IXY), p(ARS_BODY_IYY),
        p(ARS_BODY_IYZ), p(ARS_BODY_IXZ), p(ARS_BODY_IYZ), p(ARS_BODY_IZZ);
    auto parallel_axis = [](double mass, const Eigen::Vector3d& r) -> Eigen::Matrix3d {
      return mass * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
    };
    const Eigen::Matrix3d I_c = I_o - parallel_axis(m, c);

    const BodyError& e = factors[static_cast<size_t>(body)];
    const double m2 = e.mass * m;
    const Eigen::Vector3d c2 = e.com * c;
    const Eigen::Matrix3d I2 = e.inertia * I_c + parallel_axis(m2, c2);
    p(ARS_BODY_M) = m2;
    p.segment<3>(ARS_BODY_MCX) = m2 * c2;
    p(ARS_BODY_IXX) = I2(0, 0), p(ARS_BODY_IXY) = I2(0, 1), p(ARS_BODY_IXZ) = I2(0, 2),
    p(ARS_BODY_IYY) = I2(1, 1), p(ARS_BODY_IYZ) = I2(1, 2), p(ARS_BODY_IZZ) = I2(2, 2);
  }
}

}  // namespace ars::sim

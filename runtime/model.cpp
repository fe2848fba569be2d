#include "runtime/model.hpp"

#include <fmt/format.h>

#include <stdexcept>

namespace ars::runtime {

Model::Model(const ars_kernels* kernels) : kernels_(kernels) {
  if (kernels == nullptr) throw std::invalid_argument("ars::runtime::Model: kernels is null");
  if (kernels->dof != 6 + kernels->num_joints)
    throw std::invalid_argument(
        fmt::format("ars::runtime::Model '{}': expected dof = 6 + joints, "
                    "found dof {} with {} joints",
                    kernels->name, kernels->dof, kernels->num_joints));
  theta_.resize(kernels->num_params);
  kernels->default_parameters(theta_.data());
}

Model::Model(const ars_kernels* kernels, const Eigen::VectorXd& theta) : Model(kernels) {
  set_theta(theta);
}

void Model::set_parameter(int index, double value) {
  if (index < 0 || index >= theta_.size() || !std::isfinite(value))
    throw std::invalid_argument("Model::set_parameter: expected an index below " +
                                std::to_string(theta_.size()) + " and a finite value");
  theta_(index) = value;
}

void Model::set_theta(const Eigen::VectorXd& theta) {
  if (theta.size() != num_params())
    throw std::invalid_argument(fmt::format("model '{}': expected {} parameters, found {}",
                                            kernels_->name, num_params(), theta.size()));
  if (!theta.allFinite())
    throw std::invalid_argument(
        fmt::format("model '{}': expected finite parameters", kernels_->name));
  theta_ = theta;
}

namespace {
double add_bodies(double m, const ars_parameter_layout& p, const Eigen::VectorXd& theta) {
  for (int body = 0; body < p.num_bodies; ++body)
    m += theta(ars_body_parameter(&p, body, ARS_BODY_M));
  return m;
}
}  // namespace

double total_mass(const ars_kernels* kernels, const Eigen::VectorXd& theta) {
  return add_bodies(theta(kernels->params.payload_mass), kernels->params, theta);
}

double bodies_mass(const ars_kernels* kernels, const Eigen::VectorXd& theta) {
  return add_bodies(0.0, kernels->params, theta);
}

void camera_in_body(const ars_kernels* kernels, Eigen::Vector3d& p_BS, Eigen::Matrix3d& R_BS) {
  const Eigen::VectorXd xi = Eigen::VectorXd::Zero(kernels->dof);
  kernels->camera_pose(xi.data(), p_BS.data(), R_BS.data());
}

}  // namespace ars::runtime

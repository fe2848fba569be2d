#include "sim/plant.hpp"

#include <stdexcept>

namespace ars::sim {

Plant::Plant(const ars_kernels* kernels, const Eigen::VectorXd& theta)
    : kernels_(kernels), theta_(theta) {
  if (theta.size() != kernels->num_params)
    throw std::invalid_argument("Plant: theta has the wrong size");
  const int n = kernels->dof;
  for (Eigen::VectorXd* v : {&xi_, &xi_dot_, &a1_, &a2_, &a3_, &a4_, &xi_tmp_, &v2_,
                             &v3_, &v4_})
    v->setZero(n);
}

void Plant::set_state(const Eigen::VectorXd& xi, const Eigen::VectorXd& xi_dot) {
  if (xi.size() != xi_.size() || xi_dot.size() != xi_dot_.size())
    throw std::invalid_argument("Plant::set_state: wrong size");
  xi_ = xi;
  xi_dot_ = xi_dot;
}

bool Plant::derivative(const Eigen::VectorXd& xi, const Eigen::VectorXd& xi_dot,
                       const Eigen::VectorXd& u_bar, Eigen::VectorXd& xi_ddot) {
  const int status = kernels_->forward_dynamics(theta_.data(), xi.data(), xi_dot.data(),
                                                u_bar.data(), xi_ddot.data());
  if (status == 1) reason_ = "the mass matrix B is not positive definite";
  if (status == 2) reason_ = "the forward dynamics returned a non-finite acceleration";
  return status == 0;
}

bool Plant::acceleration(const Eigen::VectorXd& u_bar, Eigen::VectorXd& xi_ddot) {
  return derivative(xi_, xi_dot_, u_bar, xi_ddot);
}

bool Plant::step(const Eigen::VectorXd& u_bar, double dt, int substeps) {
  const double h = dt / substeps;
  for (int k = 0; k < substeps; ++k) {
    // Classical RK4 on (xi, xi_dot) with d/dt xi = xi_dot, d/dt xi_dot = a(xi, xi_dot).
    if (!derivative(xi_, xi_dot_, u_bar, a1_)) return false;
    xi_tmp_ = xi_ + 0.5 * h * xi_dot_;
    v2_ = xi_dot_ + 0.5 * h * a1_;
    if (!derivative(xi_tmp_, v2_, u_bar, a2_)) return false;
    xi_tmp_ = xi_ + 0.5 * h * v2_;
    v3_ = xi_dot_ + 0.5 * h * a2_;
    if (!derivative(xi_tmp_, v3_, u_bar, a3_)) return false;
    xi_tmp_ = xi_ + h * v3_;
    v4_ = xi_dot_ + h * a3_;
    if (!derivative(xi_tmp_, v4_, u_bar, a4_)) return false;
    xi_ += (h / 6.0) * (xi_dot_ + 2.0 * v2_ + 2.0 * v3_ + v4_);
    xi_dot_ += (h / 6.0) * (a1_ + 2.0 * a2_ + 2.0 * a3_ + a4_);
  }
  reason_ = "";
  return true;
}

}  // namespace ars::sim

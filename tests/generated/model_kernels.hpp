// The generated models the tests check, each through its kernel table, with Eigen wrappers of
// the kernels the checks call, so that every check is written once and run for each model.
#pragma once

#include "description/loader.hpp"
#include "description/model.hpp"

#include "reference.h"
#include "z1_quad.h"

#include <Eigen/Core>

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace ars::test {

// One generated model: its kernel table (ars_kernels.h), where it came from, its manifest.
struct KernelApi {
  const char* name;
  const char* description;  // the description file the kernels were generated from
  const char* manifest;     // NAME.json beside the generated sources
  const ars_kernels* (*table)(void);
  const ars_kernels* kernels() const { return table(); }
};

// One generated model: its kernels called with Eigen arguments, and its description.
class Kernels {
 public:
  explicit Kernels(const KernelApi& api) : api_(api), t_(api.kernels()) {}

  const char* name() const { return api_.name; }
  int dof() const { return t_->dof; }
  int num_points() const { return t_->num_points; }
  const KernelApi& api() const { return api_; }
  const ars_kernels& table() const { return *t_; }

  // The Model the kernels were generated from, loaded once per test run.
  const gen::Model& model() const {
    static std::map<std::string, gen::Model> cache;
    auto it = cache.find(api_.name);
    if (it == cache.end())
      it = cache.emplace(api_.name, gen::load_description(api_.description)).first;
    return it->second;
  }

  std::vector<double> default_parameters() const {
    std::vector<double> theta(static_cast<size_t>(t_->num_params));
    t_->default_parameters(theta.data());
    return theta;
  }
  Eigen::MatrixXd mass_matrix(const std::vector<double>& theta, const Eigen::VectorXd& xi) const {
    Eigen::MatrixXd B(dof(), dof());
    t_->mass_matrix(theta.data(), xi.data(), B.data());
    return B;
  }
  Eigen::VectorXd coriolis(const std::vector<double>& theta, const Eigen::VectorXd& xi,
                           const Eigen::VectorXd& xi_dot) const {
    Eigen::VectorXd c(dof());
    t_->coriolis(theta.data(), xi.data(), xi_dot.data(), c.data());
    return c;
  }
  Eigen::MatrixXd coriolis_matrix(const std::vector<double>& theta, const Eigen::VectorXd& xi,
                                  const Eigen::VectorXd& xi_dot) const {
    Eigen::MatrixXd C(dof(), dof());
    t_->coriolis_matrix(theta.data(), xi.data(), xi_dot.data(), C.data());
    return C;
  }
  Eigen::VectorXd gravity(const std::vector<double>& theta, const Eigen::VectorXd& xi) const {
    Eigen::VectorXd g(dof());
    t_->gravity(theta.data(), xi.data(), g.data());
    return g;
  }
  Eigen::VectorXd bias(const std::vector<double>& theta, const Eigen::VectorXd& xi,
                       const Eigen::VectorXd& xi_dot) const {
    Eigen::VectorXd h(dof());
    t_->bias(theta.data(), xi.data(), xi_dot.data(), h.data());
    return h;
  }
  // Returns the kernel's status (0 on success) and writes xi_ddot.
  int forward_dynamics(const std::vector<double>& theta, const Eigen::VectorXd& xi,
                       const Eigen::VectorXd& xi_dot, const Eigen::VectorXd& u_bar,
                       Eigen::VectorXd& xi_ddot) const {
    xi_ddot.resize(dof());
    return t_->forward_dynamics(theta.data(), xi.data(), xi_dot.data(), u_bar.data(),
                                xi_ddot.data());
  }
  // X_WE as a 4x4 homogeneous transform.
  Eigen::Matrix4d ee_pose(const Eigen::VectorXd& xi) const {
    Eigen::Vector3d p;
    Eigen::Matrix3d R;
    t_->ee_pose(xi.data(), p.data(), R.data());
    Eigen::Matrix4d X = Eigen::Matrix4d::Identity();
    X.topLeftCorner<3, 3>() = R;
    X.topRightCorner<3, 1>() = p;
    return X;
  }
  Eigen::Matrix3d body_rotation(const Eigen::VectorXd& xi) const {
    Eigen::Matrix3d R_WB;
    t_->body_rotation(xi.data(), R_WB.data());
    return R_WB;
  }
  // X_WS, the camera frame {Rs} in the world, as a 4x4 homogeneous transform.
  Eigen::Matrix4d camera_pose(const Eigen::VectorXd& xi) const {
    Eigen::Vector3d p;
    Eigen::Matrix3d R;
    t_->camera_pose(xi.data(), p.data(), R.data());
    Eigen::Matrix4d X = Eigen::Matrix4d::Identity();
    X.topLeftCorner<3, 3>() = R;
    X.topRightCorner<3, 1>() = p;
    return X;
  }
  struct JointLimits {
    Eigen::VectorXd lower, upper, velocity;  // n each: rad, rad, rad/s
  };
  JointLimits joint_limits() const {
    const int n = dof() - 6;
    JointLimits l{Eigen::VectorXd(n), Eigen::VectorXd(n), Eigen::VectorXd(n)};
    t_->joint_limits(l.lower.data(), l.upper.data(), l.velocity.data());
    return l;
  }
  // 3 x m; flattened column-major it is the stacked vector (p_1; ...; p_m).
  Eigen::Matrix3Xd part_points_camera(const Eigen::VectorXd& xi) const {
    Eigen::Matrix3Xd p(3, num_points());
    t_->part_points_camera(xi.data(), p.data());
    return p;
  }
  // (3m) x n.
  Eigen::MatrixXd part_jacobian_camera(const Eigen::VectorXd& xi) const {
    Eigen::MatrixXd J(3 * num_points(), dof() - 6);
    t_->part_jacobian_camera(xi.data(), J.data());
    return J;
  }
  Eigen::Matrix3d euler_rate_matrix(const Eigen::VectorXd& xi) const {
    Eigen::Matrix3d T;
    t_->euler_rate_matrix(xi.data(), T.data());
    return T;
  }
  Eigen::Matrix3d euler_rate_matrix_dot(const Eigen::VectorXd& xi,
                                        const Eigen::VectorXd& xi_dot) const {
    Eigen::Matrix3d T_dot;
    t_->euler_rate_matrix_dot(xi.data(), xi_dot.data(), T_dot.data());
    return T_dot;
  }

 private:
  const KernelApi& api_;
  const ars_kernels* t_;
};

// Every generated model the tests check.
inline const std::vector<KernelApi>& generated_models() {
  static const std::vector<KernelApi> models = {
      {"reference", ARS_SOURCE_DIR "/models/reference.yaml",
       ARS_SOURCE_DIR "/generated/reference/reference.json", &ars_reference_kernels},
      {"z1_quad", ARS_SOURCE_DIR "/models/z1_quad.yaml",
       ARS_BINARY_DIR "/tests/models/z1_quad/z1_quad.json", &ars_z1_quad_kernels}};
  return models;
}

inline const KernelApi& generated_model(const std::string& name) {
  for (const KernelApi& api : generated_models())
    if (name == api.name) return api;
  throw std::invalid_argument("no generated model " + name);
}

}  // namespace ars::test

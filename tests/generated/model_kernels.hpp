// The generated C API of one model as a table of function pointers, with Eigen wrappers, so
// that every check on the generated kernels is written once and run for each model.
#pragma once

#include "description/loader.hpp"
#include "description/model.hpp"

#include "reference.h"
#include "z1_quad.h"

#include <Eigen/Core>

#include <map>
#include <string>
#include <vector>

namespace ars::test {

// The C API of one generated model (generated/<name>/<name>.h); matrices column-major.
struct KernelApi {
  const char* name;
  const char* description;  // the description file the kernels were generated from
  int dof, num_params, num_points;
  void (*default_parameters)(double* theta);
  void (*mass_matrix)(const double* theta, const double* xi, double* B);
  void (*coriolis)(const double* theta, const double* xi, const double* xi_dot, double* c);
  void (*coriolis_matrix)(const double* theta, const double* xi, const double* xi_dot,
                          double* C);
  void (*gravity)(const double* theta, const double* xi, double* g);
  void (*bias)(const double* theta, const double* xi, const double* xi_dot, double* h);
  int (*forward_dynamics)(const double* theta, const double* xi, const double* xi_dot,
                          const double* u_bar, double* xi_ddot);
  void (*ee_pose)(const double* xi, double* p_WE, double* R_WE);
  void (*part_points_camera)(const double* xi, double* p_S);
  void (*part_jacobian_camera)(const double* xi, double* J);
  void (*euler_rate_matrix)(const double* xi, double* T);
  void (*euler_rate_matrix_dot)(const double* xi, const double* xi_dot, double* T_dot);
  void (*energy)(const double* theta, const double* xi, const double* xi_dot, double* TU);
  void (*body_rotation)(const double* xi, double* R_WB);
  void (*camera_pose)(const double* xi, double* p_WS, double* R_WS);
  void (*joint_limits)(double* lower, double* upper, double* velocity);
  const ars_kernels* (*kernels)(void);  // the model's table of the same entry points
};

#define ARS_TEST_KERNEL_API(name, NAME)                                                      \
  ::ars::test::KernelApi {                                                                   \
    #name, ARS_SOURCE_DIR "/models/" #name ".yaml", ARS_##NAME##_DOF, ARS_##NAME##_NUM_PARAMS, \
        ARS_##NAME##_NUM_POINTS, &ars_##name##_default_parameters, &ars_##name##_mass_matrix,  \
        &ars_##name##_coriolis, &ars_##name##_coriolis_matrix, &ars_##name##_gravity,          \
        &ars_##name##_bias, &ars_##name##_forward_dynamics, &ars_##name##_ee_pose,             \
        &ars_##name##_part_points_camera, &ars_##name##_part_jacobian_camera,                  \
        &ars_##name##_euler_rate_matrix, &ars_##name##_euler_rate_matrix_dot,                  \
        &ars_##name##_energy, &ars_##name##_body_rotation, &ars_##name##_camera_pose,          \
        &ars_##name##_joint_limits, &ars_##name##_kernels                                      \
  }

// One generated model: its kernels called with Eigen arguments, and its description.
class Kernels {
 public:
  explicit Kernels(const KernelApi& api) : api_(api) {}

  const char* name() const { return api_.name; }
  int dof() const { return api_.dof; }
  int num_points() const { return api_.num_points; }
  const KernelApi& api() const { return api_; }

  // The Model the kernels were generated from, loaded once per test run.
  const gen::Model& model() const {
    static std::map<std::string, gen::Model> cache;
    auto it = cache.find(api_.name);
    if (it == cache.end()) it = cache.emplace(api_.name, gen::load_description(api_.description)).first;
    return it->second;
  }

  std::vector<double> default_parameters() const {
    std::vector<double> theta(api_.num_params);
    api_.default_parameters(theta.data());
    return theta;
  }
  Eigen::MatrixXd mass_matrix(const std::vector<double>& theta, const Eigen::VectorXd& xi) const {
    Eigen::MatrixXd B(dof(), dof());
    api_.mass_matrix(theta.data(), xi.data(), B.data());
    return B;
  }
  Eigen::VectorXd coriolis(const std::vector<double>& theta, const Eigen::VectorXd& xi,
                           const Eigen::VectorXd& xi_dot) const {
    Eigen::VectorXd c(dof());
    api_.coriolis(theta.data(), xi.data(), xi_dot.data(), c.data());
    return c;
  }
  Eigen::MatrixXd coriolis_matrix(const std::vector<double>& theta, const Eigen::VectorXd& xi,
                                  const Eigen::VectorXd& xi_dot) const {
    Eigen::MatrixXd C(dof(), dof());
    api_.coriolis_matrix(theta.data(), xi.data(), xi_dot.data(), C.data());
    return C;
  }
  Eigen::VectorXd gravity(const std::vector<double>& theta, const Eigen::VectorXd& xi) const {
    Eigen::VectorXd g(dof());
    api_.gravity(theta.data(), xi.data(), g.data());
    return g;
  }
  Eigen::VectorXd bias(const std::vector<double>& theta, const Eigen::VectorXd& xi,
                       const Eigen::VectorXd& xi_dot) const {
    Eigen::VectorXd h(dof());
    api_.bias(theta.data(), xi.data(), xi_dot.data(), h.data());
    return h;
  }
  // Returns the kernel's status (0 on success) and writes xi_ddot.
  int forward_dynamics(const std::vector<double>& theta, const Eigen::VectorXd& xi,
                       const Eigen::VectorXd& xi_dot, const Eigen::VectorXd& u_bar,
                       Eigen::VectorXd& xi_ddot) const {
    xi_ddot.resize(dof());
    return api_.forward_dynamics(theta.data(), xi.data(), xi_dot.data(), u_bar.data(),
                                 xi_ddot.data());
  }
  // X_WE as a 4x4 homogeneous transform.
  Eigen::Matrix4d ee_pose(const Eigen::VectorXd& xi) const {
    Eigen::Vector3d p;
    Eigen::Matrix3d R;
    api_.ee_pose(xi.data(), p.data(), R.data());
    Eigen::Matrix4d X = Eigen::Matrix4d::Identity();
    X.topLeftCorner<3, 3>() = R;
    X.topRightCorner<3, 1>() = p;
    return X;
  }
  Eigen::Matrix3d body_rotation(const Eigen::VectorXd& xi) const {
    Eigen::Matrix3d R_WB;
    api_.body_rotation(xi.data(), R_WB.data());
    return R_WB;
  }
  // X_WS, the camera frame {Rs} in the world, as a 4x4 homogeneous transform.
  Eigen::Matrix4d camera_pose(const Eigen::VectorXd& xi) const {
    Eigen::Vector3d p;
    Eigen::Matrix3d R;
    api_.camera_pose(xi.data(), p.data(), R.data());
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
    api_.joint_limits(l.lower.data(), l.upper.data(), l.velocity.data());
    return l;
  }
  // 3 x m; flattened column-major it is the stacked vector (p_1; ...; p_m).
  Eigen::Matrix3Xd part_points_camera(const Eigen::VectorXd& xi) const {
    Eigen::Matrix3Xd p(3, num_points());
    api_.part_points_camera(xi.data(), p.data());
    return p;
  }
  // (3m) x n.
  Eigen::MatrixXd part_jacobian_camera(const Eigen::VectorXd& xi) const {
    Eigen::MatrixXd J(3 * num_points(), dof() - 6);
    api_.part_jacobian_camera(xi.data(), J.data());
    return J;
  }
  Eigen::Matrix3d euler_rate_matrix(const Eigen::VectorXd& xi) const {
    Eigen::Matrix3d T;
    api_.euler_rate_matrix(xi.data(), T.data());
    return T;
  }
  Eigen::Matrix3d euler_rate_matrix_dot(const Eigen::VectorXd& xi,
                                        const Eigen::VectorXd& xi_dot) const {
    Eigen::Matrix3d T_dot;
    api_.euler_rate_matrix_dot(xi.data(), xi_dot.data(), T_dot.data());
    return T_dot;
  }

 private:
  const KernelApi& api_;
};

// Every generated model the tests check.
inline const std::vector<KernelApi>& generated_models() {
  static const std::vector<KernelApi> models = {ARS_TEST_KERNEL_API(reference, REFERENCE),
                                                ARS_TEST_KERNEL_API(z1_quad, Z1_QUAD)};
  return models;
}

}  // namespace ars::test

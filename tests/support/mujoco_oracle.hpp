// MuJoCo as a second, fully independent oracle: the model exported by to_mjcf(), compiled by
// MuJoCo 2.2.2, and its recursive algorithms (composite rigid body for the mass matrix,
// recursive Newton–Euler for the bias forces) read back in ars's coordinate order.
#pragma once

#ifdef ARS_WITH_MUJOCO

#include "description/model.hpp"

#include <Eigen/Core>

#include <string>
#include <vector>

struct mjModel_;
struct mjData_;

namespace ars::test {

class MujocoOracle {
 public:
  // Compiles to_mjcf(model, theta) from memory (a MuJoCo virtual file). Throws
  // std::runtime_error with MuJoCo's message and the offending XML when it does not compile.
  explicit MujocoOracle(const gen::Model& model, const std::vector<double>& theta = {});
  ~MujocoOracle();
  MujocoOracle(const MujocoOracle&) = delete;
  MujocoOracle& operator=(const MujocoOracle&) = delete;

  // Velocities and forces: 6 + n. The quaternion base (MuJoCo's free joint) has
  // nq() = dof() + 1 coordinates, xi = qpos, and its velocity nu = qvel.
  int dof() const { return nv_; }
  int nq() const { return static_cast<int>(map_.size()); }
  const std::string& xml() const { return xml_; }
  const mjModel_* model() const { return m_; }

  // B(xi) from mj_crb, densified by mj_fullM: (6+n)x(6+n), ars order.
  Eigen::MatrixXd mass_matrix(const Eigen::VectorXd& xi);
  // C(xi, xi_dot) xi_dot + g(xi) = qfrc_bias from mj_rne without accelerations: 6+n.
  Eigen::VectorXd bias(const Eigen::VectorXd& xi, const Eigen::VectorXd& xi_dot);
  // g(xi): the bias at zero velocity, 6+n.
  Eigen::VectorXd gravity(const Eigen::VectorXd& xi);
  // B xi_ddot + C xi_dot + g = qfrc_inverse from mj_inverse (no constraints, no passive
  // forces in the exported model), 6+n.
  Eigen::VectorXd inverse_dynamics(const Eigen::VectorXd& xi, const Eigen::VectorXd& xi_dot,
                                   const Eigen::VectorXd& xi_ddot);
  // The world pose X_W,body (4x4) of the MJCF body named `body` (mj_kinematics). Throws
  // std::out_of_range for an unknown name.
  Eigen::Matrix4d body_transform(const Eigen::VectorXd& xi, const std::string& body);

 private:
  void set_state(const Eigen::VectorXd& xi, const Eigen::VectorXd& xi_dot);

  std::string xml_;
  std::vector<int> map_;   // map_[i]: MuJoCo's qpos index of xi[i] (and qvel's, Euler base)
  std::vector<int> vmap_;  // vmap_[i]: MuJoCo's qvel index of xi_dot[i] (or nu[i])
  int nv_ = 0;
  mjModel_* m_ = nullptr;
  mjData_* d_ = nullptr;
};

}  // namespace ars::test

#endif  // ARS_WITH_MUJOCO

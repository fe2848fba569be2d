#ifdef ARS_WITH_MUJOCO

#include "support/mujoco_oracle.hpp"

#include "description/mjcf_export.hpp"

#include <mujoco/mujoco.h>

#include <cstring>
#include <memory>
#include <stdexcept>

namespace ars::test {

MujocoOracle::MujocoOracle(const gen::Model& model, const std::vector<double>& theta)
    : xml_(gen::to_mjcf(model, theta)), map_(gen::mjcf_coordinate_map(model)), nv_(model.dof()) {
  vmap_ = map_;
  vmap_.resize(static_cast<size_t>(nv_));  // the quaternion base: qvel = nu, the identity
  // mj_loadXML reads a file name; the VFS lets it find the XML in memory. mjVFS holds
  // 2000 file names of 1000 bytes: keep it off the stack.
  static constexpr const char* kFileName = "ars_model.xml";
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  if (mj_makeEmptyFileVFS(vfs.get(), kFileName, static_cast<int>(xml_.size())) != 0)
    throw std::runtime_error("MujocoOracle: cannot create the in-memory MJCF file");
  std::memcpy(vfs->filedata[mj_findFileVFS(vfs.get(), kFileName)], xml_.data(), xml_.size());
  char error[1024] = "";
  m_ = mj_loadXML(kFileName, vfs.get(), error, sizeof error);
  mj_deleteVFS(vfs.get());
  if (!m_)
    throw std::runtime_error("MujocoOracle: MuJoCo rejects the MJCF of model '" + model.name +
                             "': " + error + "\n" + xml_);
  if (m_->nq != nq() || m_->nv != dof()) {
    mj_deleteModel(m_);
    throw std::runtime_error(
        "MujocoOracle: expected nq = " + std::to_string(nq()) + ", nv = " + std::to_string(dof()) +
        ", found nq = " + std::to_string(m_->nq) + ", nv = " + std::to_string(m_->nv));
  }
  d_ = mj_makeData(m_);
}

MujocoOracle::~MujocoOracle() {
  if (d_) mj_deleteData(d_);
  if (m_) mj_deleteModel(m_);
}

void MujocoOracle::set_state(const Eigen::VectorXd& xi, const Eigen::VectorXd& xi_dot) {
  // qpos0 is zero for every joint (no `ref`), so qpos is xi reordered.
  for (int i = 0; i < nq(); ++i) d_->qpos[map_[i]] = xi[i];
  for (int i = 0; i < dof(); ++i) d_->qvel[vmap_[i]] = xi_dot[i];
  // Global poses, then the com-based frames (cinert, cdof) the recursions run in.
  mj_kinematics(m_, d_);
  mj_comPos(m_, d_);
}

Eigen::MatrixXd MujocoOracle::mass_matrix(const Eigen::VectorXd& xi) {
  set_state(xi, Eigen::VectorXd::Zero(dof()));
  mj_crb(m_, d_);
  Eigen::MatrixXd M_mj(dof(), dof());  // symmetric: row- or column-major alike
  mj_fullM(m_, M_mj.data(), d_->qM);
  Eigen::MatrixXd B(dof(), dof());
  for (int i = 0; i < dof(); ++i)
    for (int j = 0; j < dof(); ++j) B(i, j) = M_mj(vmap_[i], vmap_[j]);
  return B;
}

Eigen::VectorXd MujocoOracle::bias(const Eigen::VectorXd& xi, const Eigen::VectorXd& xi_dot) {
  set_state(xi, xi_dot);
  mj_comVel(m_, d_);
  Eigen::VectorXd h_mj(dof());
  mj_rne(m_, d_, 0, h_mj.data());
  Eigen::VectorXd h(dof());
  for (int i = 0; i < dof(); ++i) h[i] = h_mj[vmap_[i]];
  return h;
}

Eigen::VectorXd MujocoOracle::gravity(const Eigen::VectorXd& xi) {
  return bias(xi, Eigen::VectorXd::Zero(dof()));
}

Eigen::VectorXd MujocoOracle::inverse_dynamics(const Eigen::VectorXd& xi,
                                               const Eigen::VectorXd& xi_dot,
                                               const Eigen::VectorXd& xi_ddot) {
  for (int i = 0; i < dof(); ++i) {
    d_->qpos[map_[i]] = xi[i];
    d_->qvel[map_[i]] = xi_dot[i];
    d_->qacc[map_[i]] = xi_ddot[i];
  }
  mj_inverse(m_, d_);
  Eigen::VectorXd tau(dof());
  for (int i = 0; i < dof(); ++i) tau[i] = d_->qfrc_inverse[map_[i]];
  return tau;
}

Eigen::Matrix4d MujocoOracle::body_transform(const Eigen::VectorXd& xi, const std::string& body) {
  const int id = mj_name2id(m_, mjOBJ_BODY, body.c_str());
  if (id < 0) throw std::out_of_range("MujocoOracle: no MJCF body named '" + body + "'");
  set_state(xi, Eigen::VectorXd::Zero(dof()));
  Eigen::Matrix4d X = Eigen::Matrix4d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) X(r, c) = d_->xmat[9 * id + 3 * r + c];  // row-major
    X(r, 3) = d_->xpos[3 * id + r];
  }
  return X;
}

}  // namespace ars::test

#endif  // ARS_WITH_MUJOCO

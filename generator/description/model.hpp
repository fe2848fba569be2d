// The aerial manipulator as the generator sees it: a floating multirotor body, one serial
// chain of n one-degree-of-freedom joints, and the frames the visual servo needs.
//
// This is the stage between the description files (YAML, URDF) and the symbolic model.
// Loaders (description/yaml_loader, description/urdf_loader) produce it, validate() checks it,
// and the Lagrangian builder (symbolic/lagrangian) consumes it. Nothing here depends on how
// the model was written down.
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

namespace ars::gen {

// A rigid transform X_PC: the pose of frame C in frame P. A point expressed in C maps to P as
// p_P = R_PC * p_C + p_PC.
struct Pose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // R_PC
  Eigen::Vector3d p = Eigen::Vector3d::Zero();      // p_PC, expressed in P

  Pose operator*(const Pose& X_CD) const { return {R * X_CD.R, R * X_CD.p + p}; }
  Pose inverse() const { return {R.transpose(), -(R.transpose() * p)}; }
};

// Mass properties of one rigid body, expressed in the body's own frame.
struct Inertia {
  double mass = 0.0;                                // kg
  Eigen::Vector3d com = Eigen::Vector3d::Zero();    // m, in the body frame
  Eigen::Matrix3d I_com = Eigen::Matrix3d::Zero();  // kg m^2, about the CoM, body axes
};

struct Body {
  std::string name;
  Inertia inertia;
};

enum class JointType { kRevolute, kContinuous };

// How the kernels parameterise the multirotor's pose and velocity (the description's `base:`).
//   kEulerZyx (euler_zyx, the default and the paper's): xi = (p_W, roll, pitch, yaw, q),
//     xi_dot its time derivative; singular where cos(pitch) = 0.
//   kQuaternion (quaternion): xi = (p_W, q_WB = (w, x, y, z) of unit norm, q), and the
//     velocity nu = (v_W, omega_B, q_dot): the body origin's velocity in the world frame (the
//     time derivative of p_W) and the body's angular velocity in the body frame, as MuJoCo's
//     free joint; no singularity (docs/derivation.md, "The quaternion base").
enum class BaseKind { kEulerZyx, kQuaternion };

// Joint i connects body i-1 (body 0 is the multirotor) to body i. At q_i = 0 the frame of
// body i coincides with the joint frame X_parent_joint; for q_i != 0 it is rotated about
// `axis` (a unit vector in the joint frame) by q_i:  X_parent_child(q) = X_parent_joint *
// Rot(axis, q).
struct Joint {
  std::string name;
  JointType type = JointType::kRevolute;
  Pose X_parent_joint;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  double lower = 0.0, upper = 0.0;      // rad; +-inf for continuous joints
  double velocity = 0.0, effort = 0.0;  // rad/s, N m; 0 when the description gives none
};

struct Model {
  std::string name;         // a C identifier; the kernels' symbols are ars_<name>_*
  std::string source;       // path of the description file, as given to the loader
  std::string source_hash;  // SHA-256 (hex) over the description and every file it includes
  double gravity = 9.81;    // m/s^2, along -z of the world frame
  BaseKind base_kind = BaseKind::kEulerZyx;

  Body base;                  // the multirotor body, with everything rigidly fixed to it lumped in
  std::vector<Joint> joints;  // n >= 1, in chain order from the body to the tip
  std::vector<Body> links;    // n, links[i] is moved by joints[i]

  Pose X_base_camera;                           // camera frame {Rs} in the body frame {Ru}
  Pose X_tip_ee;                                // end-effector frame in the frame of the last link
  std::vector<Eigen::Vector3d> part_points_ee;  // the carried part's points, in the ee frame

  // The payload slot: a point mass at payload_point_ee (ee frame). Its mass is a run-time
  // parameter of the kernels; payload_mass is the default written to the manifest.
  double payload_mass = 0.0;
  Eigen::Vector3d payload_point_ee = Eigen::Vector3d::Zero();

  // Human-readable remarks of the loader: which links were lumped into which, which side
  // branches were dropped. ars-gen prints them.
  std::vector<std::string> notes;

  // Degrees of freedom: the size of the velocity (xi_dot or nu) and of every force vector.
  int dof() const { return 6 + static_cast<int>(joints.size()); }
  // The size of the configuration xi: dof() for Euler angles, dof() + 1 for the quaternion.
  int nq() const { return dof() + (base_kind == BaseKind::kQuaternion ? 1 : 0); }
};

}  // namespace ars::gen

#include "support/hand_models.hpp"

#include <Eigen/Geometry>

#include <numbers>

namespace ars::test {
namespace {

gen::Pose pose(const Eigen::Matrix3d& R, const Eigen::Vector3d& p) { return {R, p}; }

gen::Joint revolute(const std::string& name, const gen::Pose& X_parent_joint,
                    const Eigen::Vector3d& axis, double lower, double upper) {
  gen::Joint joint;
  joint.name = name;
  joint.X_parent_joint = X_parent_joint;
  joint.axis = axis.normalized();
  joint.lower = lower;
  joint.upper = upper;
  joint.velocity = 3.0;
  joint.effort = 10.0;
  return joint;
}

// The camera of docs/equations.md: sRu = diag(-1, 1, -1), i.e. R_base_camera = diag(-1, 1, -1).
gen::Pose downward_camera() {
  return pose(Eigen::Vector3d(-1.0, 1.0, -1.0).asDiagonal(), Eigen::Vector3d(0.08, 0.0, -0.06));
}

void add_part(gen::Model& model) {
  model.part_points_ee = {Eigen::Vector3d(0.03, 0.02, 0.0), Eigen::Vector3d(0.03, -0.02, 0.0),
                          Eigen::Vector3d(0.05, -0.02, 0.01), Eigen::Vector3d(0.05, 0.02, -0.01)};
}

}  // namespace

Eigen::Matrix3d rpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

gen::Inertia make_inertia(double mass, const Eigen::Vector3d& com, const Eigen::Vector3d& principal,
                          const Eigen::Matrix3d& R) {
  gen::Inertia inertia;
  inertia.mass = mass;
  inertia.com = com;
  inertia.I_com = R * principal.asDiagonal() * R.transpose();
  return inertia;
}

gen::Model two_link_model() {
  gen::Model model;
  model.name = "two_link";
  model.source = "tests/support/hand_models.cpp";
  model.gravity = 9.81;
  model.base = {"body", make_inertia(1.6, {0.012, -0.008, 0.02}, {0.021, 0.024, 0.038},
                                     rpy(0.05, -0.03, 0.4))};
  model.joints = {
      revolute("shoulder", pose(rpy(0.1, -0.2, 0.3), {0.05, 0.02, -0.1}), {0, 0, 1}, -2.6, 2.6),
      revolute("elbow", pose(rpy(std::numbers::pi / 2, 0.0, 0.2), {0.22, 0.0, 0.01}),
               {0.3, 0.9, 0.1}, -1.5, 2.0)};
  model.links = {{"upper_arm", make_inertia(0.35, {0.1, 0.01, -0.005}, {2e-4, 2.6e-3, 2.7e-3},
                                            rpy(0.2, 0.1, -0.1))},
                 {"forearm", make_inertia(0.22, {0.08, -0.004, 0.01}, {1.1e-4, 1.3e-3, 1.35e-3},
                                          rpy(-0.3, 0.15, 0.25))}};
  model.X_base_camera = downward_camera();
  model.X_tip_ee = pose(rpy(0.0, 0.3, -0.1), {0.18, 0.0, 0.005});
  add_part(model);
  model.payload_mass = 0.15;
  model.payload_point_ee = {0.02, 0.01, 0.03};
  return model;
}

gen::Model three_link_dummy_model() {
  gen::Model model;
  model.name = "three_link_dummy";
  model.source = "tests/support/hand_models.cpp";
  model.gravity = 9.80665;
  model.base = {"frame",
                make_inertia(2.1, {-0.01, 0.015, 0.03}, {0.03, 0.032, 0.05}, rpy(-0.1, 0.07, 1.1))};
  model.joints = {
      revolute("yaw_joint", pose(rpy(0.0, std::numbers::pi, 0.0), {0.0, 0.03, -0.08}), {0, 0, 1},
               -3.0, 3.0),
      revolute("pitch_joint", pose(rpy(0.15, 0.0, 0.0), {0.0, 0.0, 0.04}), {0, 1, 0}, -1.2, 1.7),
      revolute("wrist_joint", pose(rpy(0.0, -0.4, 0.25), {0.25, -0.01, 0.02}), {0.1, -0.2, 0.97},
               -2.0, 2.0)};
  model.links = {
      {"turret", make_inertia(0.3, {0.0, 0.01, 0.02}, {4e-4, 5e-4, 6e-4}, rpy(0.1, 0.0, 0.3))},
      {"dummy", gen::Inertia{}},
      {"hand", make_inertia(0.25, {0.04, 0.002, -0.01}, {2e-4, 7e-4, 8e-4}, rpy(0.0, 0.2, -0.2))}};
  model.X_base_camera = downward_camera();
  model.X_tip_ee = pose(rpy(0.1, 0.0, 0.0), {0.09, 0.0, 0.0});
  add_part(model);
  model.payload_mass = 0.1;
  model.payload_point_ee = {0.01, -0.015, 0.02};
  return model;
}

}  // namespace ars::test

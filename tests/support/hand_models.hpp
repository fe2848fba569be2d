// Small aerial manipulators built in code, for testing the oracles and the exporters without
// any description file. Every frame offset, axis and inertia is deliberately generic (tilted
// axes, rotated joint frames, off-diagonal inertias, CoMs off the origin) so that no term of
// the dynamics vanishes by symmetry.
#pragma once

#include "description/model.hpp"

namespace ars::test {

// A multirotor with a 2-joint arm, payload slot 0.15 kg, camera looking down, 4 part points.
gen::Model two_link_model();

// A 3-joint arm whose middle link is a massless pure frame (zero mass and inertia), as URDF
// dummy links between two joints produce; payload 0.1 kg.
gen::Model three_link_dummy_model();

// A proper rotation from roll-pitch-yaw (R = Rz(yaw) Ry(pitch) Rx(roll)).
Eigen::Matrix3d rpy(double roll, double pitch, double yaw);

// A physical inertia: R diag(principal) R^T, principal satisfying the triangle inequality.
gen::Inertia make_inertia(double mass, const Eigen::Vector3d& com, const Eigen::Vector3d& principal,
                          const Eigen::Matrix3d& R);

}  // namespace ars::test

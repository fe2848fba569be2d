// URDF import: the serial chain between two links of a URDF file, as bodies and joints.
#pragma once

#include "description/model.hpp"

#include <string>
#include <vector>

namespace ars::gen {

struct UrdfChain {
  Body root;                  // root_link with every rigidly attached (or frozen) part lumped in
  std::vector<Joint> joints;  // the moving joints from root_link to tip_link, in order
  std::vector<Body> links;    // their child bodies, each with its rigid attachments lumped in
  Pose X_last_tip;            // tip_link's frame in the frame of the last moving link
  std::vector<std::string> notes;  // what was lumped, frozen or dropped, one remark each
};

// Reads the URDF at `path` and returns the chain from root_link down to tip_link:
//  - revolute and continuous joints on the path become Joints (continuous: limits -inf/+inf;
//    axes normalised; URDF's default axis is x);
//  - fixed joints on the path, and every side branch (any subtree that leaves the path,
//    including everything below tip_link), are lumped into the chain body they hang from,
//    movable side joints (revolute, continuous, prismatic) frozen at q = 0; each merge and
//    each freeze leaves a note; <mimic> is ignored with a note;
//  - links above root_link or in other subtrees are ignored (a note if they have mass);
//  - visuals, collisions, materials, transmissions, gazebo and other tags are ignored.
// Throws DescriptionError naming the file and line on malformed XML, unknown links or joint
// types, a tip not below the root, loops, bad numbers.
UrdfChain load_urdf_chain(const std::string& path, const std::string& root_link,
                          const std::string& tip_link);

// Rigid-body helpers of the import, shared with the YAML loader.

// URDF's rpy (fixed-axis roll, pitch, yaw): R = Rz(yaw) Ry(pitch) Rx(roll). Sines and cosines
// within 1e-15 of 0 or +-1 are snapped to exact values, so that multiples of pi/2 give exact
// 0/+-1 matrices (the generated kernels then drop the vanished terms).
Eigen::Matrix3d rotation_from_rpy(const Eigen::Vector3d& rpy);

// The mass properties of a body expressed in frame P, given the body's pose X_PB:
// com_P = R com + p, I_com_P = R I_com R^T.
Inertia transform_inertia(const Pose& X_PB, const Inertia& inertia);

// The mass properties of two bodies rigidly joined, both given in the same frame: masses add,
// the centre of mass is the mass-weighted mean, and each inertia is carried to the common
// centre of mass by the parallel axis theorem, I += m (|d|^2 I3 - d d^T). Two massless bodies
// give a massless body (com 0) whose inertia is the sum.
Inertia combine_inertias(const Inertia& a, const Inertia& b);

}  // namespace ars::gen

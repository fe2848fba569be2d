// Export of a Model to MuJoCo's MJCF, for MuJoCo as an independent oracle and a benchmark
// peer.
#pragma once

#include "description/model.hpp"

#include <string>
#include <vector>

namespace ars::gen {

// MJCF of the model with the inertias of theta (layout: description/parameters.hpp; the
// model's defaults when theta is empty). The multirotor gets three slide joints (x, y, z) and
// three hinges (yaw about z, then pitch about the new y, then roll about the new x), so
// MuJoCo's qpos is (x, y, z, yaw, pitch, roll, q1..qn): ars's xi = (x, y, z, roll, pitch,
// yaw, q...) with entries 3 and 5 swapped (see mjcf_coordinate_map()). The quaternion base
// (`base: quaternion`) is one free joint instead: qpos = xi = (p_W, q_WB (w, x, y, z), q) and
// qvel = nu = (v_W, omega_B, q_dot), MuJoCo's free-joint convention.
std::string to_mjcf(const Model& model, const std::vector<double>& theta = {});

// map[i] = index in MuJoCo's qpos/qvel of xi[i] (nq entries; for the quaternion base the
// identity, and qvel is nu in the same order).
std::vector<int> mjcf_coordinate_map(const Model& model);

}  // namespace ars::gen

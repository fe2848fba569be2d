// The layout of the kernels' run-time parameter vector theta.
//
// The dynamics are linear in the inertial parameters when each body is described by
// (m, m*c, I_o): its mass, its first moment m*c, and its inertia about the body-frame origin
// (not the CoM), all in body axes. Every kernel reads theta in this layout:
//
//   theta[10*b + 0]       m          body b = 0 (multirotor), 1..n (links)
//   theta[10*b + 1..3]    m*cx, m*cy, m*cz
//   theta[10*b + 4..9]    Ixx, Ixy, Ixz, Iyy, Iyz, Izz   (about the origin of body b)
//   theta[10*(n+1)]       payload mass, a point mass at Model::payload_point_ee
//   theta[10*(n+1) + 1]   gravity, m/s^2
//
// I_o = I_com + m (|c|^2 I3 - c c^T) (parallel axis theorem).
#pragma once

#include "description/model.hpp"

#include <string>
#include <vector>

namespace ars::gen {

inline constexpr int kParamsPerBody = 10;

int num_parameters(const Model& model);
int payload_parameter_index(const Model& model);
int gravity_parameter_index(const Model& model);

// theta for the model's own inertias, payload mass and gravity.
std::vector<double> default_parameters(const Model& model);

// Names in theta's order, e.g. "link2.m", "link2.mcx", "base.Ixx", "payload.m", "gravity".
std::vector<std::string> parameter_names(const Model& model);

// The 10 entries of one body's block from its physical inertia.
void body_parameters(const Inertia& inertia, double* block10);

}  // namespace ars::gen

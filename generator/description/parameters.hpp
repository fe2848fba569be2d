// The layout of the kernels' run-time parameter vector theta: its one source. The generator
// writes it into every model's kernel table (ars_kernels.params, ars_kernels.h's ARS_BODY_*
// field offsets) and manifest (parameter_layout); the runtime and the simulator read it there.
//
// The dynamics are linear in the inertial parameters when each body is described by
// (m, m*c, I_o): its mass, its first moment m*c, and its inertia about the body-frame origin
// (not the CoM), all in body axes. Every kernel reads theta in this layout:
//
//   body b's block (b = 0 the multirotor, 1..n the links), kParamsPerBody entries:
//     m; m*cx, m*cy, m*cz; Ixx, Ixy, Ixz, Iyy, Iyz, Izz (about the origin of body b)
//   then the payload mass, a point mass at Model::payload_point_ee, and gravity, m/s^2.
//
// I_o = I_com + m (|c|^2 I3 - c c^T) (parallel axis theorem).
#pragma once

#include "description/model.hpp"

#include <string>
#include <vector>

namespace ars::gen {

inline constexpr int kParamsPerBody = 10;

// The fields of a body's block, in order: "m", "mcx", ..., "Izz".
const std::vector<std::string>& body_parameter_fields();

// Where the blocks are in theta: body b's field f at body_first + b * body_stride + f.
struct ParameterLayout {
  int num_bodies = 0;  // the multirotor (body 0), then the links
  int body_first = 0;
  int body_stride = kParamsPerBody;
  int payload_mass = 0;
  int gravity = 0;
};
ParameterLayout parameter_layout(const Model& model);
// The index in theta of body b's block (field 0 of it, + field for another).
int body_parameter_index(const Model& model, int body);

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

// Physical and structural checks of a Model, whatever file it came from.
#pragma once

#include "description/model.hpp"

#include <Eigen/Core>

#include <cstddef>
#include <string>

namespace ars::gen {

// Throws DescriptionError (prefixed with model.source) when a mass is negative or not finite,
// an inertia is not symmetric positive (semi)definite or violates the triangle inequality,
// an axis is zero, a rotation is not orthonormal, limits are inverted, the name is not a
// C identifier, or the chain is empty.
void validate(const Model& model);

// Why `inertia` cannot be the mass properties of a rigid body, as "expected ..., found ...",
// or an empty string when it can. The rules (docs/description.md, "Physical checks"):
// finite numbers, mass >= 0, I_com symmetric; mass > 0 needs I_com positive definite with
// principal moments that satisfy the triangle inequality I1 + I2 >= I3 (relative tolerance
// 1e-6); mass 0 needs I_com = 0 (a massless dummy frame). The loaders call it to report a bad
// inertia with its line; validate() applies it to every body of the model.
std::string inertia_problem(const Inertia& inertia);

// The largest coordinate of a position the model accepts, in m (joint origins, centres of
// mass, the camera, the end effector, the part's points, the payload point): 1000 km. Far
// beyond any aerial manipulator, and far enough below the double and float ranges that the
// products of lengths the derivation folds into constants stay finite.
inline constexpr double kMaxLength = 1e6;
// "expected ..., found ..." for a position outside +-kMaxLength (or not finite), or "".
std::string length_problem(const Eigen::Vector3d& p);

// The longest model name: it becomes file names (NAME_float.json) and C symbols.
inline constexpr size_t kMaxNameLength = 64;
// Why `name` cannot be a model's name, or "": it must be a C identifier of at most
// kMaxNameLength characters that is usable as the C++ namespace ars::models::NAME, the
// include guard ARS_MODEL_NAME_H, the macros ARS_NAME_* and the header NAME.h on a public
// include path. So no C or C++ keyword or alternative token, no identifier reserved to the
// implementation (a leading underscore, a double underscore), no standard macro or name the
// headers define (errno, INFINITY, M_PI, assert, linux, ...), no namespace NAME.hpp uses
// (Eigen, std, ars) and no name whose NAME.h would shadow a C, POSIX or project header
// (math, stdio, time, ars_kernels, ...; compared without regard to case).
std::string model_name_problem(const std::string& name);

// Why a joint or link name cannot be used, or "": it is written into C strings, comments and
// JSON, so it must be valid UTF-8 without control characters (newline, tab, ...).
std::string label_problem(const std::string& name);
// The length of the UTF-8 sequence that starts at s[i], or 0 where s[i] starts none.
size_t utf8_sequence_length(const std::string& s, size_t i);
// A name as a message shows it on one line: control characters and invalid bytes as \xNN.
std::string printable(const std::string& name);

}  // namespace ars::gen

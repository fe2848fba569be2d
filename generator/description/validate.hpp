// Physical and structural checks of a Model, whatever file it came from.
#pragma once

#include "description/model.hpp"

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

}  // namespace ars::gen

// Checks of the derived model before anything is emitted: the model must be one that can be
// simulated, and its parameters must be representable in the precisions the kernels use.
#pragma once

#include "description/model.hpp"
#include "symbolic/lagrangian.hpp"

#include <string>
#include <vector>

namespace ars::gen::sym {

// Why the default parameters theta cannot be emitted, as "KEY: expected ..., found ...", or
// "": every entry finite in double and, when `single_precision`, within the float range
// (|x| <= FLT_MAX); the same for the joints' finite limits, velocities and efforts.
std::string parameter_range_problem(const Model& model, bool single_precision);

// The configurations the mass-matrix check samples: xi = 0 (the identity quaternion for the
// quaternion base) and a few seeded ones with the joints inside their limits and the pitch
// away from the Euler angles' singularity. Deterministic.
std::vector<std::vector<double>> sample_configurations(const Model& model, int count);

// Why B(xi), at the model's default theta and each sampled configuration, is not positive
// definite, naming the body that makes it singular, as "KEY: expected ..., found ...", or "".
// B is scaled by its diagonal first (D^-1/2 B D^-1/2), so that the bodies' very different
// scales do not hide a singular direction: a zero diagonal entry is a coordinate that moves
// no mass; otherwise the smallest eigenvalue of the scaled B must be above 1e-12 and the
// coordinate its eigenvector moves most names the body.
std::string mass_matrix_problem(const Model& model, const SymbolicModel& sm);

}  // namespace ars::gen::sym

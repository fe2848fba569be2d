// Model error: the controller's parameters drawn from the true ones, body by body, so that
// every perturbed body is still a physical rigid body (positive mass, positive-definite
// rotational inertia that satisfies the triangle inequalities).
#pragma once

#include "ars_kernels.h"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace ars::sim {

/// The factors drawn for one body.
struct BodyError {
  double mass = 1;     ///< m' = mass m
  double com = 1;      ///< c' = com c (the centre of mass moves along its ray from the origin)
  double inertia = 1;  ///< I_c' = inertia I_c (rotational inertia about the CoM)
};

/// Perturbs `theta` (laid out as `layout`, the model's table says: a block per body, payload
/// mass, gravity):
/// for each body three independent factors 1 + fraction * s, s = +1 or -1 drawn from `seed`,
/// scale its mass, its centre of mass and its inertia about the centre of mass; the inertia
/// about the body origin is rebuilt by the parallel-axis theorem,
///   I_o' = I_c' + m' (|c'|^2 I3 - c' c'^T),
/// so m c and I_o stay consistent. Every entry of theta that depends on the body changes by
/// about `fraction`; a scaled PD inertia stays PD and keeps its triangle inequalities.
/// The payload mass and gravity are left alone (the controller does not know the payload;
/// gravity is a constant of nature). `fraction` in [0, 1). Returns the factors per body.
std::vector<BodyError> perturb_parameters(Eigen::VectorXd& theta,
                                          const ars_parameter_layout& layout, double fraction,
                                          std::uint64_t seed);

/// The factors perturb_parameters() draws from `seed` for `num_bodies` bodies (mass, com,
/// inertia of body 0, then body 1, ...), without applying them.
std::vector<BodyError> draw_body_errors(int num_bodies, double fraction, std::uint64_t seed);

/// Applies given factors (one per body of `layout`) as perturb_parameters() does: any vertex of
/// the model error, not only a drawn one. Throws std::invalid_argument on a size mismatch.
void apply_body_errors(Eigen::VectorXd& theta, const ars_parameter_layout& layout,
                       const std::vector<BodyError>& factors);

}  // namespace ars::sim

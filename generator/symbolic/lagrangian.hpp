// The symbolic model of an aerial manipulator, derived by Euler-Lagrange on one shared
// expression graph.
//
// Coordinates xi = (x, y, z, roll, pitch, yaw, q1..qn): the body origin in the world frame
// (z up), the ZYX Euler angles of the body, R_WB = Rz(yaw) Ry(pitch) Rx(roll), and the arm
// joints. Inputs of every expression: theta (parameters, layout in
// description/parameters.hpp), xi and xi_dot.
//
// The quaternion base (Model::base_kind, `base: quaternion`): xi = (p_W, q_WB = (w, x, y, z),
// q1..qn) and in place of xi_dot the quasi-velocities nu = (v_W, omega_B, q_dot), v_W = p_W_dot
// in the world frame and omega_B in the body frame (MuJoCo's free joint). The same
// derivation with omega_B = E phi_dot replaced by omega_B itself (E = I) and R_WB(q); what
// differs: g = grav * B e_z, the Christoffel C of Hamel's equations (a -[L]x term in the
// omega block), the self-check `residual` in Hamel's form, no Euler rate matrix.
//
// How each quantity is obtained (docs/derivation.md has the derivation):
// - The Lagrangian L = T - U is built link by link: each body's angular and linear velocity
//   in its own frame propagates outward from its parent's, and its kinetic energy
//   T_b = 1/2 m |v|^2 + v.(w x m c) + 1/2 w.I_o w is linear in theta.
// - g = dU/dxi, one reverse (adjoint) sweep over U's graph.
// - C xi_dot + g: the residual below at xi_ddot = g e_z, since g(xi) = g B(xi) e_z.
// - Inverse dynamics B xi_ddot + C xi_dot + g: the same residual at xi_ddot + g e_z.
// - C xi_dot = d/dt(dT/dxi_dot) - dT/dxi at zero acceleration, the Euler-Lagrange residual,
//   as the sum of the bodies' own residuals (Kirchhoff's equations in body-frame
//   quasi-velocities) pulled back by their twists' Jacobians: one forward sweep for the body
//   accelerations, one reverse sweep seeded with the bodies' residual wrenches. The direct
//   form (p = dT/dxi_dot, dT/dxi by one reverse sweep, the time derivative of p by forward
//   mode) is kept as a self-check, `residual`.
// - B = d^2 T / dxi_dot^2, with the Hessian's sums over links grouped tip to root into
//   composite inertias (the regrouping turns n^2 sums into n); a test checks it against the
//   Hessian of T's graph.
// - C (Christoffel) = 1/2 (B_dot + D - D^T), D = dp/dxi, so that B_dot - 2C is skew and
//   C xi_dot equals the residual above.
// - Kinematics: end-effector pose, camera pose, the carried part's points in the camera frame
//   and their Jacobian dp_S/dq (forward mode), and T(phi) with omega_W = T phi_dot, and T_dot.
#pragma once

#include "description/model.hpp"
#include "symbolic/graph.hpp"

#include <utility>
#include <vector>

namespace ars::gen::sym {

struct SymbolicModel {
  Graph graph;
  int n = 0;    // arm joints
  int dof = 0;  // 6 + n: the velocity's size (xi_dot, or nu for the quaternion base)
  int nq = 0;   // the configuration's size: dof, or dof + 1 for the quaternion base
  BaseKind base = BaseKind::kEulerZyx;
  int points = 0;  // part points m

  // Every matrix column-major.
  std::vector<Id> mass_matrix;       // dof x dof, B(xi), both triangles
  std::vector<Id> coriolis;          // dof, C(xi, xi_dot) xi_dot
  std::vector<Id> coriolis_matrix;   // dof x dof, Christoffel C(xi, xi_dot)
  std::vector<Id> gravity;           // dof, g(xi)
  std::vector<Id> bias;              // dof, C xi_dot + g
  std::vector<Id> inverse_dynamics;  // dof, B xi_ddot + C xi_dot + g (reads Input::kXiDdot)
  std::vector<Id> energy;            // 2: kinetic T, potential U
  std::vector<Id> body_rotation;     // 3 x 3, R_WB
  std::vector<Id> ee_position;       // 3, p_WE in the world frame
  std::vector<Id> ee_rotation;       // 3 x 3, R_WE
  std::vector<Id> camera_position;   // 3, p_WS: the camera frame {Rs} in the world frame
  std::vector<Id> camera_rotation;   // 3 x 3, R_WS
  std::vector<Id> part_points;       // 3 x m, p_S of each point of the part, camera frame
  std::vector<Id> part_jacobian;     // (3m) x n, d p_S / d q
  std::vector<Id> euler_rate;        // 3 x 3, T(phi): omega_W = T (roll, pitch, yaw)_dot
  std::vector<Id> euler_rate_dot;    // 3 x 3, d/dt T(phi)

  // How the payload mass enters: only through the last link's parameters, each of which it
  // adds to (theta index, d parameter / d payload mass): m += mp, h += mp r, I_o += mp (|r|^2 I3
  // - r r^T) for the point r in the last link's frame; exact zeros left out.
  int payload_index = -1;  // theta's payload mass
  std::vector<std::pair<int, double>> payload_fold;

  // Not emitted; kept for the generator's self-checks.
  Id kinetic = -1;           // T
  std::vector<Id> momentum;  // dof, p = dT/dxi_dot
  std::vector<Id> residual;  // dof, C xi_dot as d/dt p - dT/dxi (forward over reverse)
};

// Derives the model. Geometry (joint origins and axes, frames, points) becomes constants of
// the graph, with near-zero and near-unit rotation entries (|x| < 1e-14 off) snapped to the
// exact value so that they fold; inertial parameters, payload mass and gravity stay inputs.
SymbolicModel derive(const Model& model);

// The Hessian d^2T/dxi_dot^2 straight from T's graph (reverse then forward mode), without
// composite inertias: the reference that derive()'s mass matrix is tested against.
std::vector<Id> kinetic_hessian(SymbolicModel& sm);

}  // namespace ars::gen::sym

// The discrete step the simulator takes (classical RK4 over dt, u_bar held) and its Jacobians,
// as C bodies that call the model's forward dynamics and forward-dynamics derivative kernels
// (loops over small fixed-size arrays, no allocation).
//
// State x = (xi, xi_dot), f(x, u) = (xi_dot, a(xi, xi_dot, u)). With stage states
// x_1 = x, x_2 = x + h/2 f_1, x_3 = x + h/2 f_2, x_4 = x + h f_3 and
// x_next = x + h/6 (f_1 + 2 f_2 + 2 f_3 + f_4), the Jacobians propagate stage by stage:
// with Q_s = d xi_s / d(x, u), V_s = d xi_dot_s / d(x, u) and D_s = d a_s / d(x, u),
//   D_s = (da/dxi)_s Q_s + (da/dxi_dot)_s V_s + [0 0 B_s^-1],
//   Q_s = [I 0 0] + c_s V_{s-1},  V_s = [0 I 0] + c_s D_{s-1},
// and [A B_u] = [I 0 0; 0 I 0] + h/6 [sum w_s V_s; sum w_s D_s]. The arithmetic of the state
// is the simulator's (sim/plant.cpp) operation for operation.
#pragma once

#include "emit/c_emitter.hpp"

#include <string>

namespace ars::gen::emit {

// `forward_dynamics`: the symbol of the forward-dynamics kernel to call (with its suffix).
std::string step_body(const std::string& forward_dynamics, int dof, Precision precision);

// `derivatives`: the forward-dynamics derivative kernel's symbol
// (theta, xi, xi_dot, u_bar -> xi_ddot, da_dxi, da_dxi_dot, B_inv; int status);
// `zero_q_columns`: how many leading columns of its da_dxi are zero for every input (the
// products skip them).
std::string step_derivatives_body(const std::string& derivatives, int dof, Precision precision,
                                  int zero_q_columns);

}  // namespace ars::gen::emit

#include "emit/step_kernels.hpp"

#include "emit/template.hpp"

#include <map>
#include <string>
#include <string_view>

namespace ars::gen::emit {

namespace {

// The stages' states, shared by both kernels: v[s] and a[s] of stage s, xi at q.
constexpr const char* kStages = R"(  const {{T}} h = dt[0];
  {{T}} q[{{N}}], v[4][{{N}}], a[4][{{N}}];
  int s, i, status;
{{DECLS}}  for (i = 0; i < {{N}}; ++i) v[0][i] = xi_dot[i];
  status = {{CALL}}(theta, xi, xi_dot, u_bar, a[0]{{EXTRA}});
  if (status) return status;
{{FIRST}}  for (s = 1; s < 4; ++s) {
    const {{T}} c = s < 3 ? {{HALF}} * h : h;
    for (i = 0; i < {{N}}; ++i) {
      q[i] = xi[i] + c * v[s - 1][i];
      v[s][i] = xi_dot[i] + c * a[s - 1][i];
    }
{{PROPAGATE}}    status = {{CALL}}(theta, q, v[s], u_bar, a[s]{{EXTRA}});
    if (status) return status;
{{ACCUMULATE}}  }
  {
    const {{T}} h6 = h / {{SIX}};
    for (i = 0; i < {{N}}; ++i) {
      xi_next[i] = xi[i] + h6 * (((v[0][i] + {{TWO}} * v[1][i]) + {{TWO}} * v[2][i]) + v[3][i]);
      xi_dot_next[i] = xi_dot[i] + h6 * (((a[0][i] + {{TWO}} * a[1][i]) + {{TWO}} * a[2][i]) + a[3][i]);
    }
{{OUTPUT}}  }
  return 0;
)";

// Columns j of the (N x 3N) stage matrices: xi (0..N-1), xi_dot (N..2N-1), u_bar (2N..3N-1).
constexpr const char* kDecls = R"(  {{T}} Aq[{{NN}}], Av[{{NN}}], Bi[{{NN}}];
  {{T}} Q[{{NM}}], V[{{NM}}], D[{{NM}}], SV[{{NM}}], SD[{{NM}}];
  int j, k;
)";

constexpr const char* kFirst = R"(  for (j = 0; j < {{M}}; ++j)
    for (i = 0; i < {{N}}; ++i) {
      const int ij = i + {{N}} * j;
      V[ij] = j == {{N}} + i ? {{ONE}} : {{ZERO}};
      D[ij] = j < {{N}} ? Aq[ij] : j < {{N2}} ? Av[ij - {{NN}}] : Bi[ij - {{N2N}}];
      SV[ij] = V[ij];
      SD[ij] = D[ij];
    }
)";

constexpr const char* kPropagate = R"(    for (j = 0; j < {{M}}; ++j)
      for (i = 0; i < {{N}}; ++i) {
        const int ij = i + {{N}} * j;
        Q[ij] = (j == i ? {{ONE}} : {{ZERO}}) + c * V[ij];
        V[ij] = (j == {{N}} + i ? {{ONE}} : {{ZERO}}) + c * D[ij];
      }
)";

// D = [Aq Av] [Q; V] (+ Bi in the u_bar columns), a column of D at a time with the row index
// innermost (contiguous, so the compiler vectorises it). Structure the loops skip: the first
// zero_q_columns columns of Aq are zero (the forward-dynamics derivatives' structural zeros, the
// base position's columns), and at stage 1 Q = [I, c I, 0] (V_0 = [0 I 0]), so Aq Q is one column
// of Aq scaled.
constexpr const char* kAccumulate = R"(    for (j = 0; j < {{M}}; ++j) {
      {{T}}* const d = D + {{N}} * j;
      for (i = 0; i < {{N}}; ++i) d[i] = j < {{N2}} ? {{ZERO}} : Bi[i + {{N}} * j - {{N2N}}];
      if (s == 1 && j < {{N2}}) {
        const int kq = j < {{N}} ? j : j - {{N}};
        const {{T}} qk = Q[kq + {{N}} * j];
        for (i = 0; i < {{N}}; ++i) d[i] += Aq[i + {{N}} * kq] * qk;
      }
      for (k = 0; k < {{N}}; ++k) {
        const {{T}} qk = Q[k + {{N}} * j], vk = V[k + {{N}} * j];
        if (s == 1 || k < {{QZ}})
          for (i = 0; i < {{N}}; ++i) d[i] += Av[i + {{N}} * k] * vk;
        else
          for (i = 0; i < {{N}}; ++i) d[i] += Aq[i + {{N}} * k] * qk + Av[i + {{N}} * k] * vk;
      }
    }
    {
      const {{T}} w = s < 3 ? {{TWO}} : {{ONE}};
      for (i = 0; i < {{NM}}; ++i) {
        SV[i] += w * V[i];
        SD[i] += w * D[i];
      }
    }
)";

// A (2N x 2N) and B_u (2N x N), column-major.
constexpr const char* kOutput = R"(    for (j = 0; j < {{M}}; ++j)
      for (i = 0; i < {{N}}; ++i) {
        const int ij = i + {{N}} * j;
        const {{T}} top = h6 * SV[ij], bottom = h6 * SD[ij];
        if (j < {{N2}}) {
          A[i + {{N2}} * j] = (j == i ? {{ONE}} : {{ZERO}}) + top;
          A[{{N}} + i + {{N2}} * j] = (j == {{N}} + i ? {{ONE}} : {{ZERO}}) + bottom;
        } else {
          B_u[i + {{N2}} * (j - {{N2}})] = top;
          B_u[{{N}} + i + {{N2}} * (j - {{N2}})] = bottom;
        }
      }
)";

// render() with the keys the template uses.
std::string fill(std::string_view tmpl, const std::map<std::string, std::string>& keys) {
  std::map<std::string, std::string> used;
  for (const auto& kv : keys)
    if (tmpl.find("{{" + kv.first + "}}") != std::string_view::npos) used.insert(kv);
  return render(tmpl, used);
}

std::string stages(const std::string& call, const std::string& extra, int N, Precision p,
                   bool derivatives, int zero_q_columns) {
  std::map<std::string, std::string> keys = {{"T", scalar_type(p)},
                                             {"N", std::to_string(N)},
                                             {"NN", std::to_string(N * N)},
                                             {"N2", std::to_string(2 * N)},
                                             {"N2N", std::to_string(2 * N * N)},
                                             {"M", std::to_string(3 * N)},
                                             {"NM", std::to_string(3 * N * N)},
                                             {"ONE", format_literal(1.0, p)},
                                             {"ZERO", format_literal(0.0, p)},
                                             {"TWO", format_literal(2.0, p)},
                                             {"HALF", format_literal(0.5, p)},
                                             {"SIX", format_literal(6.0, p)},
                                             {"QZ", std::to_string(zero_q_columns)},
                                             {"CALL", call},
                                             {"EXTRA", extra}};
  auto part = [&](const char* tmpl) { return derivatives ? fill(tmpl, keys) : std::string(); };
  keys["DECLS"] = part(kDecls);
  keys["FIRST"] = part(kFirst);
  keys["PROPAGATE"] = part(kPropagate);
  keys["ACCUMULATE"] = part(kAccumulate);
  keys["OUTPUT"] = part(kOutput);
  return fill(kStages, keys);
}

}  // namespace

std::string step_body(const std::string& forward_dynamics, int dof, Precision precision) {
  return stages(forward_dynamics, "", dof, precision, false, 0);
}

std::string step_derivatives_body(const std::string& derivatives, int dof, Precision precision,
                                  int zero_q_columns) {
  return stages(derivatives, ", Aq, Av, Bi", dof, precision, true, zero_q_columns);
}

}  // namespace ars::gen::emit

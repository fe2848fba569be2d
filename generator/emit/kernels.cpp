#include "emit/kernels.hpp"

#include "description/parameters.hpp"
#include "emit/step_kernels.hpp"
#include "emit/template.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace ars::gen::emit {

int ModelSizes::operator()(Size s) const {
  switch (s) {
    case Size::kOne:
      return 1;
    case Size::kNq:
      return nq;
    case Size::kNv:
      return nv;
    case Size::kJoints:
      return num_joints;
    case Size::kParams:
      return num_params;
    case Size::kPoints:
      return num_points;
    case Size::kBaseParams:
      return num_base_params;
  }
  throw std::logic_error("ModelSizes: unknown size");
}

std::string Extent::text() const {
  static const char* const kNames[] = {
      "1", "nq", "nv", "num_joints", "num_params", "num_points", "num_base_params"};
  if (size == Size::kOne) return std::to_string(scale);
  const char* name = kNames[static_cast<int>(size)];
  return scale == 1 ? std::string(name) : fmt::format("{}*{}", scale, name);
}

const std::vector<AbiBaseKind>& base_kinds() {
  static const std::vector<AbiBaseKind> kinds = {
      {0, "euler_zyx", "ARS_BASE_EULER_ZYX",
       "xi = (x, y, z, roll, pitch, yaw, q): R_WB = Rz(yaw) Ry(pitch) Rx(roll); nq = nv = 6 + n"},
      {1, "quaternion", "ARS_BASE_QUATERNION",
       "xi = (x, y, z, qw, qx, qy, qz, q), q_WB of unit norm (never normalised by the kernels); "
       "xi_dot = nu = (v_W world frame, omega_B body frame, q_dot) as MuJoCo's free joint; "
       "nq = 7 + n, nv = 6 + n"},
  };
  return kinds;
}

int base_kind_code(const Model& model) { return model.base_kind == BaseKind::kQuaternion ? 1 : 0; }
const char* base_kind_name(const Model& model) {
  return base_kinds().at(base_kind_code(model)).name;
}

ModelSizes model_sizes(const Model& model, int num_base_params) {
  ModelSizes s;
  s.num_base_params = num_base_params;
  s.nq = model.nq();
  s.nv = model.dof();
  s.num_joints = static_cast<int>(model.joints.size());
  s.num_params = num_parameters(model);
  s.num_points = static_cast<int>(model.part_points_ee.size());
  return s;
}

const std::vector<InputDescriptor>& input_descriptors() {
  static const std::vector<InputDescriptor> inputs = [] {
    std::vector<InputDescriptor> v;
    auto add = [&](const char* name, Size size, sym::Input input, const char* doc) {
      InputDescriptor d;
      d.arg.name = name;
      d.arg.rows = Extent{1, size};
      d.input = input;
      d.doc = doc;
      v.push_back(d);
    };
    add("theta", Size::kParams, sym::Input::kTheta,
        "the parameters (NAME.json's parameter_layout)");
    add("xi", Size::kNq, sym::Input::kXi, "the configuration");
    add("xi_dot", Size::kNv, sym::Input::kXiDot, "the generalised velocity");
    add("u_bar", Size::kNv, sym::Input::kUBar, "the generalised force");
    add("xi_ddot", Size::kNv, sym::Input::kXiDdot, "the generalised acceleration");
    add("dt", Size::kOne, sym::Input::kAux, "the step's duration in s");
    v.back().on_graph = false;
    return v;
  }();
  return inputs;
}

const InputDescriptor& input_descriptor(const std::string& name) {
  for (const InputDescriptor& d : input_descriptors())
    if (d.arg.name == name) return d;
  throw std::logic_error("kernel descriptors: unknown input '" + name + "'");
}

std::string kernel_symbol(const std::string& model_name, const std::string& kernel,
                          Precision precision) {
  return "ars_" + model_name + "_" + kernel + (precision == Precision::kFloat ? "_f" : "");
}

namespace {
bool euler_base(const Model& model) { return base_kind_code(model) == 0; }
}  // namespace

DynamicsDerivatives derive_dynamics_derivatives(const Model& model, sym::SymbolicModel& sm) {
  DynamicsDerivatives d;
  sym::Graph& g = sm.graph;
  const int P = num_parameters(model);
  d.dg = sym::dynamics_graph(sm, P, gravity_parameter_index(model));
  d.id = sym::inverse_dynamics_derivatives(g, d.dg);
  d.fd = sym::forward_dynamics_derivatives(g, d.dg, d.id);
  d.Y = sym::regressor(g, d.dg);
  // 2 P states stack 2 P nv >= P rows many times over; the default parameters give Y's
  // gravity (the only parameter Y reads); a quaternion base's xi[3..6] drawn on the unit sphere.
  d.base = sym::find_base_parameters(g, d.Y, sm.nq, sm.dof, default_parameters(model), 2 * P, 1,
                                     1e-8, euler_base(model) ? -1 : 3);
  for (int j : d.base.independent)
    d.Y_b.insert(d.Y_b.end(), d.Y.begin() + sm.dof * j, d.Y.begin() + sm.dof * (j + 1));
  d.theta_b = sym::base_parameter_map(g, d.base, d.dg.theta);
  return d;
}

namespace {

BuiltBody from_emitted(const KernelBody& body) {
  BuiltBody b{body.code, body.ops, std::vector<bool>(6, false)};
  b.parts = body.parts;
  b.functions = body.functions;
  b.max_function_ops = body.max_function_ops;
  b.uses[static_cast<int>(sym::Input::kTheta)] = body.uses_theta;
  b.uses[static_cast<int>(sym::Input::kXi)] = body.uses_xi;
  b.uses[static_cast<int>(sym::Input::kXiDot)] = body.uses_xi_dot;
  b.uses[static_cast<int>(sym::Input::kUBar)] = body.uses_u_bar;
  b.uses[static_cast<int>(sym::Input::kXiDdot)] = body.uses_xi_ddot;
  return b;
}

// Arrays the descriptor declares as matrices get their elements commented with (row, col).
std::vector<OutputArray> with_shapes(const BuildContext& c, std::vector<OutputArray> arrays) {
  if (c.outputs)
    for (OutputArray& o : arrays)
      for (const Arg& a : *c.outputs)
        if (a.name == o.array && a.cols.resolve(c.sizes) > 1) o.rows = a.rows.resolve(c.sizes);
  return arrays;
}

// A body of straight-line code computing each output array from the model's graph.
using Outputs = std::function<std::vector<OutputArray>(const sym::SymbolicModel&)>;
std::function<BuiltBody(const BuildContext&)> graph(Outputs outputs) {
  return [outputs](const BuildContext& c) {
    const SplitOptions split{c.symbol, c.max_function_ops};
    return from_emitted(emit_body(c.sm.graph, with_shapes(c, outputs(c.sm)), c.precision, &split));
  };
}

// Forward dynamics: straight-line code from symbolic/forward_dynamics (B, h, the Schur
// complement of B11 = m I3 and its L D L^T factors on one graph), then the checks.
constexpr const char* kForwardDynamics = R"(  {{T}} pivot[{{PIVOTS}}];
  int i;
{{BODY}}
  /* B > 0 iff the total mass and every pivot of the Schur complement are positive. */
  for (i = 0; i < {{PIVOTS}}; ++i)
    if (!(pivot[i] > {{ZERO}})) return 1;
  for (i = 0; i < {{DOF}}; ++i)
    if (!(xi_ddot[i] - xi_ddot[i] == {{ZERO}})) return 2;
  return 0;
)";

// The forward-dynamics template around the outputs (xi_ddot first) and the pivots.
BuiltBody forward_dynamics_like(const BuildContext& c, std::vector<OutputArray> outputs,
                                const std::vector<sym::Id>& pivots) {
  outputs.push_back({"pivot", pivots, {}});
  const SplitOptions split{c.symbol, c.max_function_ops};
  const KernelBody body =
      emit_body(c.sm.graph, with_shapes(c, std::move(outputs)), c.precision, &split);
  BuiltBody b = from_emitted(body);
  b.code = render(kForwardDynamics, {{"T", scalar_type(c.precision)},
                                     {"ZERO", format_literal(0.0, c.precision)},
                                     {"DOF", std::to_string(c.sm.dof)},
                                     {"PIVOTS", std::to_string(pivots.size())},
                                     {"BODY", body.code}});
  return b;
}

int zero_leading_columns(const BuildContext& c);  // below

// Forward-dynamics derivatives: the straight-line code computes xi_ddot, B^-1 and d tau/dx at
// xi_ddot into stack arrays, then d xi_ddot/dx = -B^-1 d tau/dx as dense products, a column
// at a time with the row index innermost (fixed sizes: the compiler unrolls and vectorises),
// the structurally zero leading columns of d tau/d xi skipped. The graph's column solves
// (ForwardDynamicsDerivatives::da_dq) do the same arithmetic one scalar at a time; the loops
// take less time (benchmarks/RESULTS.md).
constexpr const char* kForwardDynamicsDerivatives =
    R"(  {{T}} pivot[{{PIVOTS}}], dtau_dxi[{{NQN}}], dtau_dxi_dot[{{NN}}], Binv[{{NN}}];
  int i, j, k;
{{BODY}}
  /* B > 0 iff the total mass and every pivot of the Schur complement are positive. */
  for (i = 0; i < {{PIVOTS}}; ++i)
    if (!(pivot[i] > {{ZERO}})) return 1;
  for (i = 0; i < {{DOF}}; ++i)
    if (!(xi_ddot[i] - xi_ddot[i] == {{ZERO}})) return 2;
  /* d xi_ddot/dx = -B^-1 d tau/dx; the first {{QZ}} columns of d tau/d xi are zero. */
  for (j = 0; j < {{NQ}} + {{DOF}}; ++j) {
    const {{T}}* const t =
        j < {{NQ}} ? dtau_dxi + {{DOF}} * j : dtau_dxi_dot + {{DOF}} * (j - {{NQ}});
    {{T}} col[{{DOF}}];
    for (i = 0; i < {{DOF}}; ++i) col[i] = {{ZERO}};
    if (j >= {{QZ}})
      for (k = 0; k < {{DOF}}; ++k) {
        const {{T}} tk = t[k];
        for (i = 0; i < {{DOF}}; ++i) col[i] -= Binv[i + {{DOF}} * k] * tk;
      }
    {{T}}* const d = j < {{NQ}} ? da_dxi + {{DOF}} * j : da_dxi_dot + {{DOF}} * (j - {{NQ}});
    for (i = 0; i < {{DOF}}; ++i) d[i] = col[i];
  }
  for (i = 0; i < {{NN}}; ++i) B_inv[i] = Binv[i];
  return 0;
)";

BuiltBody forward_dynamics_derivatives_body(const BuildContext& c) {
  const int N = c.sm.dof, NQ = c.sm.nq, QZ = zero_leading_columns(c);
  const std::vector<OutputArray> outputs = {{"xi_ddot", c.dd.fd.xi_ddot, {}},
                                            {"dtau_dxi", c.dd.fd.dtau_dq_at, {}},
                                            {"dtau_dxi_dot", c.dd.fd.dtau_dv_at, {}},
                                            {"Binv", c.dd.fd.B_inv, {}},
                                            {"pivot", c.dd.fd.pivots, {}}};
  const SplitOptions split{c.symbol, c.max_function_ops};
  const KernelBody body = emit_body(c.sm.graph, outputs, c.precision, &split);
  BuiltBody b = from_emitted(body);
  // The count is the straight-line code's (as the parts of a split body hold it); the loops
  // add N * N * (NQ - QZ + N) multiplications and as many subtractions (docs/derivation.md).
  b.code = render(kForwardDynamicsDerivatives, {{"T", scalar_type(c.precision)},
                                                {"ZERO", format_literal(0.0, c.precision)},
                                                {"DOF", std::to_string(N)},
                                                {"NQ", std::to_string(NQ)},
                                                {"NN", std::to_string(N * N)},
                                                {"NQN", std::to_string(N * NQ)},
                                                {"QZ", std::to_string(QZ)},
                                                {"PIVOTS", std::to_string(c.dd.fd.pivots.size())},
                                                {"BODY", body.code}});
  return b;
}

// The step and its Jacobians call the model's forward dynamics (derivatives) kernel four
// times (emit/step_kernels); they read every input.
// The leading columns of d xi_ddot/d xi that are constant zero on the graph.
int zero_leading_columns(const BuildContext& c) {
  const std::vector<sym::Id>& J = c.dd.fd.da_dq;
  const size_t rows = static_cast<size_t>(c.sm.dof);
  int k = 0;
  for (; static_cast<size_t>(k + 1) * rows <= J.size(); ++k)
    for (size_t i = 0; i < rows; ++i)
      if (!c.sm.graph.is_constant(J[static_cast<size_t>(k) * rows + i], 0.0)) return k;
  return k;
}

BuiltBody step_like(const BuildContext& c, bool derivatives) {
  BuiltBody b{{}, {}, std::vector<bool>(6, true)};
  b.code = derivatives
               ? step_derivatives_body(
                     kernel_symbol(c.model.name, "forward_dynamics_derivatives", c.precision),
                     c.sm.dof, c.precision, zero_leading_columns(c))
               : step_body(kernel_symbol(c.model.name, "forward_dynamics", c.precision), c.sm.dof,
                           c.precision);
  b.counted = false;  // loops and calls: no straight-line count
  return b;
}

BuiltBody forward_dynamics_body(const BuildContext& c) {
  return forward_dynamics_like(c, {{"xi_ddot", c.fd.xi_ddot, {}}}, c.pivots);
}

BuiltBody default_parameters_body(const BuildContext& c) {
  BuiltBody b{{}, {}, std::vector<bool>(5, false), false};
  const std::vector<double> theta = default_parameters(c.model);
  const std::vector<std::string> names = parameter_names(c.model);
  for (size_t i = 0; i < theta.size(); ++i)
    b.code += fmt::format("  theta[{}] = {}; /* {} */\n", i, format_literal(theta[i], c.precision),
                          comment_text(names[i]));
  return b;
}

BuiltBody joint_limits_body(const BuildContext& c) {
  // Continuous joints have no position limits: +-HUGE_VAL (math.h), infinity in IEEE 754.
  auto limit = [&](double v) {
    return std::isfinite(v) ? format_literal(v, c.precision)
                            : std::string(v < 0 ? "-HUGE_VAL" : "HUGE_VAL");
  };
  BuiltBody b{{}, {}, std::vector<bool>(5, false), false};
  for (size_t i = 0; i < c.model.joints.size(); ++i) {
    const Joint& joint = c.model.joints[i];
    b.code += fmt::format("  lower[{0}] = {1}; upper[{0}] = {2}; velocity[{0}] = {3}; /* {4} */\n",
                          i, limit(joint.lower), limit(joint.upper),
                          format_literal(joint.velocity, c.precision), comment_text(joint.name));
  }
  return b;
}

BuiltBody joint_efforts_body(const BuildContext& c) {
  BuiltBody b{{}, {}, std::vector<bool>(5, false), false};
  for (size_t i = 0; i < c.model.joints.size(); ++i)
    b.code += fmt::format("  effort[{}] = {}; /* {} */\n", i,
                          format_literal(c.model.joints[i].effort, c.precision),
                          comment_text(c.model.joints[i].name));
  return b;
}

constexpr Extent kNv{1, Size::kNv};
constexpr Extent kNq{1, Size::kNq};
constexpr Extent k2Nv{2, Size::kNv};
constexpr Extent kParams{1, Size::kParams};
constexpr Extent kBase{1, Size::kBaseParams};
constexpr Extent k3{3, Size::kOne};

// A body of straight-line code from the derivation's graph nodes.
using DerivedOutputs = std::function<std::vector<OutputArray>(const BuildContext&)>;
std::function<BuiltBody(const BuildContext&)> derived(DerivedOutputs outputs) {
  return [outputs](const BuildContext& c) {
    const SplitOptions split{c.symbol, c.max_function_ops};
    return from_emitted(emit_body(c.sm.graph, with_shapes(c, outputs(c)), c.precision, &split));
  };
}

// The same body, defined with an AVX clone (BuiltBody::avx_clone). The rule: a kernel is
// cloned when its AVX code takes at most 0.9x its generic code's time on the reference models
// (both bases, double and float, side by side: benchmarks/avx_clone_compare.sh). Generic x86-64
// has SSE2's two-operand arithmetic only; wide code, whose many outputs reuse rotations and
// velocities (the C matrix, the derivative kernels, the step's Jacobians, the regressors),
// copies a register before most operations there, and AVX's three-operand forms drop the
// copies (0.6-0.8x the time). The narrow kernels (B, C xi_dot, g, the bias, energy, forward and
// inverse dynamics, the step), a dependency chain each, measured 0.9-1.0x and stay generic
// (docs/kernels.md).
std::function<BuiltBody(const BuildContext&)> avx_clone(
    std::function<BuiltBody(const BuildContext&)> build) {
  return [build](const BuildContext& c) {
    BuiltBody b = build(c);
    b.avx_clone = true;
    return b;
  };
}

}  // namespace

const std::vector<KernelDescriptor>& kernel_descriptors() {
  using sym::SymbolicModel;
  static const std::vector<KernelDescriptor> table = {
      {"default_parameters",
       "The description's parameters theta (the payload mass at its default).",
       {},
       {{"theta", {1, Size::kParams}}},
       false,
       true,
       {},
       default_parameters_body},
      {"joint_limits",
       "The joints' position limits in rad (-HUGE_VAL, HUGE_VAL for continuous joints) and "
       "velocity limits in rad/s (0 where the description gives none).",
       {},
       {{"lower", {1, Size::kJoints}},
        {"upper", {1, Size::kJoints}},
        {"velocity", {1, Size::kJoints}}},
       false,
       false,
       {},
       joint_limits_body},
      {"mass_matrix",
       "B(xi), the generalised inertia matrix of eq. (2).",
       {"theta", "xi"},
       {{"B", kNv, kNv}},
       false,
       true,
       {},
       graph([](const SymbolicModel& sm) -> std::vector<OutputArray> {
         return {{"B", sm.mass_matrix, {}}};
       })},
      {"coriolis",
       "C(xi, xi_dot) xi_dot, the Euler-Lagrange residual at zero acceleration.",
       {"theta", "xi", "xi_dot"},
       {{"c", kNv}},
       false,
       true,
       {},
       graph([](const SymbolicModel& sm) -> std::vector<OutputArray> {
         return {{"c", sm.coriolis, {}}};
       })},
      {"coriolis_matrix",
       "C(xi, xi_dot) from the Christoffel symbols of B: B_dot - 2C is skew-symmetric.",
       {"theta", "xi", "xi_dot"},
       {{"C", kNv, kNv}},
       false,
       true,
       {},
       avx_clone(graph([](const SymbolicModel& sm) -> std::vector<OutputArray> {
         return {{"C", sm.coriolis_matrix, {}}};
       }))},
      {"gravity",
       "g(xi) = dU/dxi, the gravity vector of eq. (2).",
       {"theta", "xi"},
       {{"g", kNv}},
       false,
       true,
       {},
       graph([](const SymbolicModel& sm) -> std::vector<OutputArray> {
         return {{"g", sm.gravity, {}}};
       })},
      {"bias",
       "h = C(xi, xi_dot) xi_dot + g(xi).",
       {"theta", "xi", "xi_dot"},
       {{"h", kNv}},
       false,
       true,
       {},
       graph([](const SymbolicModel& sm) -> std::vector<OutputArray> {
         return {{"h", sm.bias, {}}};
       })},
      {"energy",
       "TU = (kinetic energy T, potential energy U).",
       {"theta", "xi", "xi_dot"},
       {{"TU", {2, Size::kOne}}},
       false,
       true,
       {},
       graph([](const SymbolicModel& sm) -> std::vector<OutputArray> {
         return {{"TU", sm.energy, {}}};
       })},
      {"body_rotation",
       "R_WB, the body's orientation (Rz(yaw) Ry(pitch) Rx(roll), or R(q_WB)).",
       {"xi"},
       {{"R_WB", k3, k3}},
       false,
       true,
       {},
       graph([](const SymbolicModel& sm) -> std::vector<OutputArray> {
         return {{"R_WB", sm.body_rotation, {}}};
       })},
      {"ee_pose",
       "The end-effector pose in the world frame.",
       {"xi"},
       {{"p_WE", k3}, {"R_WE", k3, k3}},
       false,
       true,
       {},
       graph([](const SymbolicModel& sm) -> std::vector<OutputArray> {
         return {{"p_WE", sm.ee_position, {}}, {"R_WE", sm.ee_rotation, {}}};
       })},
      {"camera_pose",
       "The camera frame {Rs} in the world frame: p_WS = p_WB + R_WB p_BS, R_WS = R_WB R_BS.",
       {"xi"},
       {{"p_WS", k3}, {"R_WS", k3, k3}},
       false,
       true,
       {},
       graph([](const SymbolicModel& sm) -> std::vector<OutputArray> {
         return {{"p_WS", sm.camera_position, {}}, {"R_WS", sm.camera_rotation, {}}};
       })},
      {"part_points_camera",
       "The carried part's points in the camera frame {Rs}.",
       {"xi"},
       {{"p_S", k3, {1, Size::kPoints}}},
       false,
       true,
       {},
       graph([](const SymbolicModel& sm) -> std::vector<OutputArray> {
         return {{"p_S", sm.part_points, {}}};
       })},
      {"part_jacobian_camera",
       "d p_S / d q: the part points' arm Jacobian in {Rs}.",
       {"xi"},
       {{"J", {3, Size::kPoints}, {1, Size::kJoints}}},
       false,
       true,
       {},
       graph([](const SymbolicModel& sm) -> std::vector<OutputArray> {
         return {{"J", sm.part_jacobian, {}}};
       })},
      {"euler_rate_matrix",
       "T(phi): omega_W = T (roll, pitch, yaw)_dot.",
       {"xi"},
       {{"T", k3, k3}},
       false,
       true,
       euler_base,
       graph([](const SymbolicModel& sm) -> std::vector<OutputArray> {
         return {{"T", sm.euler_rate, {}}};
       })},
      {"euler_rate_matrix_dot",
       "d/dt T(phi).",
       {"xi", "xi_dot"},
       {{"T_dot", k3, k3}},
       false,
       true,
       euler_base,
       graph([](const SymbolicModel& sm) -> std::vector<OutputArray> {
         return {{"T_dot", sm.euler_rate_dot, {}}};
       })},
      {"forward_dynamics",
       "xi_ddot solving B xi_ddot + C xi_dot + g = u_bar, using B11 = m I3 (Schur complement, "
       "L D L^T). Returns 0, 1 if B is not positive definite, 2 if the result is not finite "
       "(xi_ddot is then unspecified).",
       {"theta", "xi", "xi_dot", "u_bar"},
       {{"xi_ddot", kNv}},
       true,
       true,
       {},
       forward_dynamics_body},
      {"inverse_dynamics",
       "tau = B(xi) xi_ddot + C(xi, xi_dot) xi_dot + g(xi), without forming B (the "
       "Euler-Lagrange residual at xi_ddot, a Newton-Euler-like sweep on the graph).",
       {"theta", "xi", "xi_dot", "xi_ddot"},
       {{"tau", kNv}},
       false,
       true,
       {},
       derived([](const BuildContext& c) -> std::vector<OutputArray> {
         return {{"tau", c.dd.dg.tau, {}}};
       })},
      {"inverse_dynamics_derivatives",
       "d tau / d xi and d tau / d xi_dot of the inverse dynamics (d tau / d xi_ddot is B, "
       "mass_matrix).",
       {"theta", "xi", "xi_dot", "xi_ddot"},
       {{"dtau_dxi", kNv, kNq}, {"dtau_dxi_dot", kNv, kNv}},
       false,
       true,
       {},
       avx_clone(derived([](const BuildContext& c) -> std::vector<OutputArray> {
         return {{"dtau_dxi", c.dd.id.dtau_dq, {}}, {"dtau_dxi_dot", c.dd.id.dtau_dv, {}}};
       }))},
      {"forward_dynamics_derivatives",
       "xi_ddot (as forward_dynamics) and its derivatives d xi_ddot / d xi = -B^-1 d tau / d xi, "
       "d xi_ddot / d xi_dot = -B^-1 d tau / d xi_dot at tau = u_bar, and d xi_ddot / d u_bar = "
       "B^-1. Returns forward_dynamics' status: 0, 1 if B is not positive definite, 2 if "
       "xi_ddot is not finite (the outputs are then unspecified).",
       {"theta", "xi", "xi_dot", "u_bar"},
       {{"xi_ddot", kNv}, {"da_dxi", kNv, kNq}, {"da_dxi_dot", kNv, kNv}, {"B_inv", kNv, kNv}},
       true,
       true,
       {},
       avx_clone(forward_dynamics_derivatives_body)},
      {"step",
       "The simulator's discrete step: classical RK4 over dt[0] of (xi, xi_dot) with u_bar held. "
       "Returns the first nonzero forward_dynamics status of its four stages, else 0.",
       {"theta", "xi", "xi_dot", "u_bar", "dt"},
       {{"xi_next", kNv}, {"xi_dot_next", kNv}},
       true,
       true,
       euler_base,
       [](const BuildContext& c) { return step_like(c, false); }},
      {"step_derivatives",
       "step and its Jacobians for x = (xi, xi_dot): A = d x_next / d x, B_u = d x_next / d "
       "u_bar, propagated through the four stages (what a DDP or an MPC linearises). Returns as "
       "step.",
       {"theta", "xi", "xi_dot", "u_bar", "dt"},
       {{"xi_next", kNv}, {"xi_dot_next", kNv}, {"A", k2Nv, k2Nv}, {"B_u", k2Nv, kNv}},
       true,
       true,
       euler_base,
       avx_clone([](const BuildContext& c) { return step_like(c, true); })},
      {"regressor",
       "Y(xi, xi_dot, xi_ddot) = d tau / d theta with Y theta = tau; Y reads theta's gravity "
       "only and its gravity column is zero.",
       {"theta", "xi", "xi_dot", "xi_ddot"},
       {{"Y", kNv, kParams}},
       false,
       true,
       {},
       avx_clone(derived([](const BuildContext& c) -> std::vector<OutputArray> {
         return {{"Y", c.dd.Y, {}}};
       }))},
      {"base_regressor",
       "Y_b: the columns of Y of the independent parameters (NAME.json's base_parameters), "
       "Y_b theta_b = Y theta = tau.",
       {"theta", "xi", "xi_dot", "xi_ddot"},
       {{"Y_b", kNv, kBase}},
       false,
       true,
       {},
       avx_clone(derived([](const BuildContext& c) -> std::vector<OutputArray> {
         return {{"Y_b", c.dd.Y_b, {}}};
       }))},
      {"base_parameters",
       "theta_b, the base (identifiable) parameters: each a linear combination of theta, as "
       "NAME.json's base_parameters name them.",
       {"theta"},
       {{"theta_b", kBase}},
       false,
       true,
       {},
       derived([](const BuildContext& c) -> std::vector<OutputArray> {
         return {{"theta_b", c.dd.theta_b, {}}};
       })},
      {"joint_efforts",
       "The joints' effort limits in N m (the largest |torque| each actuator gives; 0 where the "
       "description gives none).",
       {},
       {{"effort", {1, Size::kJoints}}},
       false,
       false,
       {},
       joint_efforts_body},
  };
  return table;
}

}  // namespace ars::gen::emit

// The kernel descriptor table: every entry point of a generated model, written once.
//
// Each descriptor names a kernel, its inputs and outputs with their shapes (in terms of the
// model's sizes nq, nv, num_joints, num_params, num_points), its doc, and how its body is built.
// Everything else is derived from this table: the C code and prototypes (NAME.c, NAME.h), the
// float variant, the kernel table's fields (the ABI header ars_kernels.h), the table's
// initialiser, the Eigen wrapper (NAME.hpp), the manifest (NAME.json) and the ABI tests.
//
// Adding a kernel = adding one entry to kernel_descriptors() (kernels.cpp); nothing else.
#pragma once

#include "description/model.hpp"
#include "emit/c_emitter.hpp"
#include "symbolic/base_parameters.hpp"
#include "symbolic/dynamics_derivatives.hpp"
#include "symbolic/forward_dynamics.hpp"
#include "symbolic/lagrangian.hpp"

#include <functional>
#include <string>
#include <vector>

namespace ars::gen::emit {

// The model sizes a shape can refer to.
enum class Size { kOne, kNq, kNv, kJoints, kParams, kPoints, kBaseParams };

struct ModelSizes {
  int nq = 0, nv = 0, num_joints = 0, num_params = 0, num_points = 0;
  int num_base_params = 0;  // found at generation time (DynamicsDerivatives::base)
  int operator()(Size s) const;
};

// scale * size, e.g. {3, kPoints} = "3*num_points", {2} = "2", {1, kNv} = "nv".
struct Extent {
  int scale = 1;
  Size size = Size::kOne;
  int resolve(const ModelSizes& sizes) const { return scale * sizes(size); }
  std::string text() const;  // as in the manifest: "nv", "3*num_points", "2"
};

// One array argument; matrices are column-major.
struct Arg {
  std::string name;
  Extent rows, cols = {};
};

// The arrays a kernel may read, in the order they appear in a signature.
struct InputDescriptor {
  Arg arg;
  sym::Input input;  // the graph's variable it feeds
  std::string doc;
  bool on_graph = true;  // false: read by the kernel's own code (dt), never a graph variable
};
const std::vector<InputDescriptor>& input_descriptors();
const InputDescriptor& input_descriptor(const std::string& name);

// Inverse dynamics' and forward dynamics' first derivatives, the regressor and the base
// parameters on the model's graph (symbolic/dynamics_derivatives, symbolic/base_parameters),
// derived once for the kernels that read them.
struct DynamicsDerivatives {
  sym::DynamicsGraph dg;
  sym::InverseDynamicsDerivatives id;
  sym::ForwardDynamicsDerivatives fd;
  std::vector<sym::Id> Y;        // nv x num_params
  sym::BaseParameters base;      // found at 2 num_params seeded states
  std::vector<sym::Id> Y_b;      // nv x num_base_params: Y's independent columns
  std::vector<sym::Id> theta_b;  // num_base_params, over theta's leaves
};
DynamicsDerivatives derive_dynamics_derivatives(const Model& model, sym::SymbolicModel& sm);

// What a builder has at hand.
struct BuildContext {
  const Model& model;
  const sym::SymbolicModel& sm;
  const sym::ForwardDynamics& fd;
  const std::vector<sym::Id>& pivots;  // forward dynamics: the total mass, then fd.pivots
  const DynamicsDerivatives& dd;
  Precision precision;
  ModelSizes sizes{};
  const std::vector<Arg>* outputs = nullptr;  // the descriptor's outputs, for their shapes
  std::string symbol;        // the kernel's C symbol (the prefix of a split kernel's parts)
  int max_function_ops = 0;  // GenerateOptions::max_function_ops (0: never split)
};

// The C symbol of a model's kernel: ars_<model>_<kernel>, suffix _f in single precision.
std::string kernel_symbol(const std::string& model_name, const std::string& kernel,
                          Precision precision);

// A kernel's body: statements (two-space indented) and the operations they count.
struct BuiltBody {
  std::string code;
  OpCount ops;
  std::vector<bool> uses;  // by sym::Input: read by the code (unread inputs are cast to void)
  bool counted = true;     // reported with its operation count (false: constants only)
  std::vector<PartFunction> parts = {};  // a split kernel's functions (KernelBody)
  int functions = 1, max_function_ops = 0;
  // Defined with an AVX clone beside the generic one, chosen when the library is loaded
  // (ARS_AVX_CLONE: GCC or Clang on x86-64 glibc; elsewhere the generic code alone). The two
  // clones compute the same values bit for bit (no FMA: AVX's three-operand forms only).
  bool avx_clone = false;
};

struct KernelDescriptor {
  std::string name;  // entry point ars_NAME_<name>, table field <name>, wrapper <name>
  std::string doc;
  std::vector<std::string> inputs;  // names of input_descriptors(), in signature order
  std::vector<Arg> outputs;
  // Returns an int status (0: success; doc says what else) instead of void.
  bool returns_status = false;
  // Also emitted in single precision (suffix _f).
  bool single_precision = true;
  // Whether the model provides it; its table entry is NULL otherwise. Empty: every model.
  std::function<bool(const Model&)> provided;
  std::function<BuiltBody(const BuildContext&)> build;
};

// The table, in the order of the ABI's fields (appending keeps older fields' offsets).
const std::vector<KernelDescriptor>& kernel_descriptors();

// The model's sizes and base kind, as the table and the manifest report them
// (num_base_params as found by the derivation).
ModelSizes model_sizes(const Model& model, int num_base_params);
const char* base_kind_name(const Model& model);  // "euler_zyx"
int base_kind_code(const Model& model);          // ARS_BASE_EULER_ZYX, ...

// The base kinds of the ABI, code and name.
struct AbiBaseKind {
  int code;
  const char* name;
  const char* macro;
  const char* doc;
};
const std::vector<AbiBaseKind>& base_kinds();

}  // namespace ars::gen::emit

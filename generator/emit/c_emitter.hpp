// From graph nodes to the body of a flat C function: one `const double tK = ...;` per
// operation the outputs need, in the graph's topological order, inputs read straight from
// the argument arrays, constants printed in the shortest form that round-trips.
#pragma once

#include "symbolic/graph.hpp"

#include <string>
#include <vector>

namespace ars::gen::emit {

struct OpCount {
  int mul = 0, add = 0, div = 0, trig = 0;
  int total() const { return mul + add + div + trig; }
  OpCount& operator+=(const OpCount& o) {
    mul += o.mul, add += o.add, div += o.div, trig += o.trig;
    return *this;
  }
};

// One output array of a kernel: array[i] = ids[i]; entries with skip[i] set are not written.
struct OutputArray {
  std::string array;
  std::vector<sym::Id> ids;
  std::vector<bool> skip;  // empty: write every entry
  int rows = 0;            // > 0: a column-major matrix of `rows` rows; each element is
                           // commented with its (row, col)
};

// One function of a split kernel: `void name(params) { code }`.
struct PartFunction {
  std::string name, params, code;
  int ops = 0;
};
// Its definition, `qualifiers` (e.g. "static ARS_NOINLINE") before `void`, and its
// declaration (a prototype ending in ';').
std::string part_definition(const PartFunction& f, const std::string& qualifiers);
std::string part_declaration(const PartFunction& f, const std::string& qualifiers);

struct KernelBody {
  std::string code;  // statements, each line indented by two spaces
  OpCount ops;
  // A split body (SplitOptions): the functions `code` calls, in order, to be defined before
  // the kernel (part_definition) or in another translation unit (declared with
  // part_declaration); empty otherwise. `functions` counts them (1 when not split),
  // `max_function_ops` is the largest count of operations in one function.
  std::vector<PartFunction> parts;
  int functions = 1;
  int max_function_ops = 0;
  bool uses_theta = false, uses_xi = false, uses_xi_dot = false, uses_u_bar = false,
       uses_xi_ddot = false;
};

// The scalar type of emitted code. Float kernels are the same straight-line code in single
// precision: `float` temporaries, `sinf`/`cosf`, constants rounded to the nearest float.
enum class Precision { kDouble, kFloat };

inline const char* scalar_type(Precision p) { return p == Precision::kFloat ? "float" : "double"; }

// Large kernels, so that a C compiler takes them in bounded time and memory: the statements,
// in their emission order, cut into consecutive static functions of at most `max_ops`
// operations each (SYMBOL_part0, SYMBOL_part1, ...), which the kernel calls in order. A value
// one part computes and a later part reads passes through the scratch array `w` on the
// kernel's stack (slots reused once their last reader has run); the outputs are written by the
// last part, after every input was read, as in the unsplit body. The same operations in the
// same order: the results are bitwise those of the unsplit code.
struct SplitOptions {
  std::string symbol;  // the kernel's C symbol, prefix of its parts' names
  int max_ops = 0;     // at most this many operations per function; 0: never split
};

// Operation counts follow the emitted code: a negation that reaches an output counts as an
// addition; sin and cos each count as one trigonometric call. With `split` (and more than
// split->max_ops operations) the body is split as SplitOptions says.
KernelBody emit_body(const sym::Graph& g, const std::vector<OutputArray>& outputs,
                     Precision precision = Precision::kDouble, const SplitOptions* split = nullptr);

// The C definition of ars_sincos_n(v, n), through which the double kernels compute sin and cos
// (v[n + j] = sin v[j], v[2n + j] = cos v[j]): emitted once in every translation unit whose
// kernels call it, before them. See docs/kernels.md, "sin and cos".
const char* sincos_routine();

// The shortest double literal that parses back to exactly v (0.0031, not
// 0.0031000000000000003), with a decimal point or exponent so that C reads a double.
std::string format_double(double v);

// A literal of the given precision: format_double(v), or the shortest float literal (with its
// `f` suffix) that parses back to the float nearest v.
std::string format_literal(double v, Precision precision);

}  // namespace ars::gen::emit

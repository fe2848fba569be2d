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

struct KernelBody {
  std::string code;  // statements, each line indented by two spaces
  OpCount ops;
  bool uses_theta = false, uses_xi = false, uses_xi_dot = false, uses_u_bar = false,
       uses_xi_ddot = false;
};

// The scalar type of emitted code. Float kernels are the same straight-line code in single
// precision: `float` temporaries, `sinf`/`cosf`, constants rounded to the nearest float.
enum class Precision { kDouble, kFloat };

inline const char* scalar_type(Precision p) { return p == Precision::kFloat ? "float" : "double"; }

// Operation counts follow the emitted code: a negation that reaches an output counts as an
// addition; sin and cos each count as one trigonometric call.
KernelBody emit_body(const sym::Graph& g, const std::vector<OutputArray>& outputs,
                     Precision precision = Precision::kDouble);

// The shortest double literal that parses back to exactly v (0.0031, not
// 0.0031000000000000003), with a decimal point or exponent so that C reads a double.
std::string format_double(double v);

// A literal of the given precision: format_double(v), or the shortest float literal (with its
// `f` suffix) that parses back to the float nearest v.
std::string format_literal(double v, Precision precision);

}  // namespace ars::gen::emit

// A hash-consed expression graph: the symbolic stage of the generator.
//
// Every distinct subexpression exists once (structural sharing instead of CSE after the fact),
// operands always precede their users (node ids are a topological order), and construction
// folds what the geometry makes trivial: constants, x*0, x*1, x+0, double negation, x-x, and
// sin^2 + cos^2 of one angle. Derivatives (symbolic/derivatives) are built on the same graph,
// so they share its nodes too.
#pragma once

#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

namespace ars::gen::sym {

using Id = std::int32_t;

enum class Op : std::uint8_t { kConst, kVar, kAdd, kSub, kMul, kDiv, kNeg, kSin, kCos };

// A leaf names one entry of one of the kernels' input arrays.
// kXiDdot: the accelerations of inverse dynamics and the regressor.
// kAux: placeholders the derivation substitutes away before anything is emitted.
enum class Input : std::uint8_t { kTheta, kXi, kXiDot, kUBar, kXiDdot, kAux };

struct Node {
  Op op;
  Input input;         // kVar only
  Id a = -1;           // first operand (or -1)
  Id b = -1;           // second operand (or -1)
  int index = 0;       // kVar: entry of the input array
  double value = 0.0;  // kConst
};

class Graph {
 public:
  Graph();

  Id constant(double value);
  Id variable(Input input, int index);
  Id zero() const { return zero_; }
  Id one() const { return one_; }

  Id add(Id a, Id b);
  Id sub(Id a, Id b);
  Id mul(Id a, Id b);
  Id div(Id a, Id b);
  Id neg(Id a);
  Id sin(Id a);
  Id cos(Id a);

  const Node& node(Id id) const { return nodes_[static_cast<size_t>(id)]; }
  size_t size() const { return nodes_.size(); }
  bool is_constant(Id id) const { return node(id).op == Op::kConst; }
  bool is_constant(Id id, double value) const { return is_constant(id) && node(id).value == value; }

 private:
  struct Key {
    Op op;
    Input input;
    Id a, b;
    int index;
    std::uint64_t bits;
    bool operator==(const Key&) const = default;
  };
  struct KeyHash {
    size_t operator()(const Key& k) const;
  };

  Id intern(const Node& n);
  // x*s*s + x*c*c with s = sin(t), c = cos(t) (x possibly absent): returns x, else -1.
  Id pythagorean(Id a, Id b);

  std::vector<Node> nodes_;
  std::unordered_map<Key, Id, KeyHash> table_;
  Id zero_, one_;
};

// Value semantics over a graph, so that the Lagrangian reads like the equations.
class Expr {
 public:
  Expr() = default;
  Expr(Graph* g, Id id) : g_(g), id_(id) {}

  Id id() const { return id_; }
  Graph* graph() const { return g_; }
  bool is_zero() const { return g_->is_constant(id_, 0.0); }

  friend Expr operator+(Expr a, Expr b) { return {a.g_, a.g_->add(a.id_, b.id_)}; }
  friend Expr operator-(Expr a, Expr b) { return {a.g_, a.g_->sub(a.id_, b.id_)}; }
  friend Expr operator*(Expr a, Expr b) { return {a.g_, a.g_->mul(a.id_, b.id_)}; }
  friend Expr operator/(Expr a, Expr b) { return {a.g_, a.g_->div(a.id_, b.id_)}; }
  friend Expr operator-(Expr a) { return {a.g_, a.g_->neg(a.id_)}; }
  friend Expr operator*(double k, Expr a) { return {a.g_, a.g_->mul(a.g_->constant(k), a.id_)}; }
  friend Expr operator*(Expr a, double k) { return k * a; }
  friend Expr operator+(Expr a, double k) { return {a.g_, a.g_->add(a.id_, a.g_->constant(k))}; }
  Expr& operator+=(Expr b) { return *this = *this + b; }
  Expr& operator-=(Expr b) { return *this = *this - b; }

  friend Expr sin(Expr a) { return {a.g_, a.g_->sin(a.id_)}; }
  friend Expr cos(Expr a) { return {a.g_, a.g_->cos(a.id_)}; }

 private:
  Graph* g_ = nullptr;
  Id id_ = -1;
};

// Numeric evaluation of graph nodes, for tests and for checking one formulation against
// another before any code is emitted.
struct Inputs {
  const double* theta = nullptr;
  const double* xi = nullptr;
  const double* xi_dot = nullptr;
  const double* u_bar = nullptr;
  const double* xi_ddot = nullptr;
};
std::vector<double> evaluate(const Graph& g, const std::vector<Id>& outputs, const Inputs& in);

// The outputs with each node in `with` replaced by its image, rebuilt through the graph's
// constructors (so that folding applies to the result).
std::vector<Id> substitute(Graph& g, const std::vector<Id>& outputs,
                           const std::unordered_map<Id, Id>& with);

}  // namespace ars::gen::sym

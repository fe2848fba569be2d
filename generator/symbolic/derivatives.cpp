#include "symbolic/derivatives.hpp"

#include <algorithm>

namespace ars::gen::sym {

namespace {

// Nodes that the outputs reach, as flags over ids [0, max output].
std::vector<char> reachable(const Graph& g, const std::vector<Id>& outputs) {
  Id last = 0;
  for (Id o : outputs) last = std::max(last, o);
  std::vector<char> mark(static_cast<size_t>(last) + 1, 0);
  for (Id o : outputs) mark[static_cast<size_t>(o)] = 1;
  for (Id i = last; i >= 0; --i) {
    if (!mark[static_cast<size_t>(i)]) continue;
    const Node& n = g.node(i);
    if (n.a >= 0) mark[static_cast<size_t>(n.a)] = 1;
    if (n.b >= 0) mark[static_cast<size_t>(n.b)] = 1;
  }
  return mark;
}

// Nodes that depend on at least one of the given leaves (activity analysis).
std::vector<char> active(const Graph& g, Id last, const std::vector<char>& leaf) {
  std::vector<char> act(static_cast<size_t>(last) + 1, 0);
  for (Id i = 0; i <= last; ++i) {
    const Node& n = g.node(i);
    if (n.op == Op::kVar) {
      act[static_cast<size_t>(i)] = leaf[static_cast<size_t>(i)];
    } else {
      act[static_cast<size_t>(i)] = (n.a >= 0 && act[static_cast<size_t>(n.a)]) ||
                                    (n.b >= 0 && act[static_cast<size_t>(n.b)]);
    }
  }
  return act;
}

// y = c A +- s B (or s A - c B) with c = cos(t), s = sin(t): one component of a rotation by
// t. Its derivative is the rotation of the tangents plus t_dot times the other component,
// c B - s A or s A + c B, which the rotation already computed: hash-consing finds it, so
// the derivative costs 3 products instead of 6. Returns -1 when y is not of this form.
Id rotation_derivative(Graph& g, const Node& y, const std::vector<Id>& dot) {
  if (y.op != Op::kAdd && y.op != Op::kSub) return -1;
  // Splits Mul(trig(t), X) into (trig op, t, X).
  auto split = [&](Id e, Op* trig, Id* angle, Id* other) {
    const Node& m = g.node(e);
    if (m.op != Op::kMul) return false;
    for (auto [f, x] : {std::pair{m.a, m.b}, std::pair{m.b, m.a}}) {
      const Node& t = g.node(f);
      if (t.op == Op::kSin || t.op == Op::kCos) {
        *trig = t.op, *angle = t.a, *other = x;
        return true;
      }
    }
    return false;
  };
  Op ta, tb;
  Id xa, xb, A, B;
  if (!split(y.a, &ta, &xa, &A) || !split(y.b, &tb, &xb, &B) || xa != xb || ta == tb) return -1;
  const Id t_dot = dot[static_cast<size_t>(xa)];
  const Id c = g.cos(xa), s = g.sin(xa);
  auto d = [&](Id x) { return dot[static_cast<size_t>(x)]; };
  if (y.op == Op::kAdd) {  // c A + s B, in either order
    if (ta == Op::kSin) std::swap(A, B);
    const Id other = g.sub(g.mul(c, B), g.mul(s, A));
    return g.add(g.add(g.mul(c, d(A)), g.mul(s, d(B))), g.mul(t_dot, other));
  }
  if (ta == Op::kCos) {  // c A - s B
    const Id other = g.add(g.mul(s, A), g.mul(c, B));
    return g.sub(g.sub(g.mul(c, d(A)), g.mul(s, d(B))), g.mul(t_dot, other));
  }
  // s A - c B
  const Id other = g.add(g.mul(c, A), g.mul(s, B));
  return g.add(g.sub(g.mul(s, d(A)), g.mul(c, d(B))), g.mul(t_dot, other));
}

}  // namespace

std::vector<Id> forward_derivative(Graph& g, const std::vector<Id>& outputs,
                                   const std::unordered_map<Id, Id>& seeds) {
  if (outputs.empty()) return {};
  const std::vector<char> need = reachable(g, outputs);
  const Id last = static_cast<Id>(need.size()) - 1;
  std::vector<Id> dot(need.size(), g.zero());
  for (Id i = 0; i <= last; ++i) {
    if (!need[static_cast<size_t>(i)]) continue;
    const Node n = g.node(i);  // copy: the graph grows below
    auto d = [&](Id x) { return dot[static_cast<size_t>(x)]; };
    Id r = g.zero();
    switch (n.op) {
      case Op::kConst: break;
      case Op::kVar: {
        auto it = seeds.find(i);
        if (it != seeds.end()) r = it->second;
        break;
      }
      case Op::kAdd:
      case Op::kSub:
        r = rotation_derivative(g, n, dot);
        if (r < 0) r = n.op == Op::kAdd ? g.add(d(n.a), d(n.b)) : g.sub(d(n.a), d(n.b));
        break;
      case Op::kMul: r = g.add(g.mul(d(n.a), n.b), g.mul(n.a, d(n.b))); break;
      case Op::kDiv:  // (a/b)' = (a' - (a/b) b') / b
        r = g.div(g.sub(d(n.a), g.mul(i, d(n.b))), n.b);
        break;
      case Op::kNeg: r = g.neg(d(n.a)); break;
      case Op::kSin: r = g.mul(g.cos(n.a), d(n.a)); break;
      case Op::kCos: r = g.neg(g.mul(g.sin(n.a), d(n.a))); break;
    }
    dot[static_cast<size_t>(i)] = r;
  }
  std::vector<Id> out;
  out.reserve(outputs.size());
  for (Id o : outputs) out.push_back(dot[static_cast<size_t>(o)]);
  return out;
}

std::vector<Id> gradient(Graph& g, Id output, const std::vector<Id>& wrt) {
  return gradient(g, {{output, g.one()}}, wrt);
}

std::vector<Id> gradient(Graph& g, const std::vector<std::pair<Id, Id>>& seeds,
                         const std::vector<Id>& wrt) {
  std::vector<Id> starts;
  for (const auto& s : seeds) starts.push_back(s.first);
  if (starts.empty()) return std::vector<Id>(wrt.size(), g.zero());
  const std::vector<char> need = reachable(g, starts);
  const Id last = static_cast<Id>(need.size()) - 1;
  std::vector<char> leaf(need.size(), 0);
  for (Id v : wrt)
    if (v <= last) leaf[static_cast<size_t>(v)] = 1;
  const std::vector<char> act = active(g, last, leaf);

  std::vector<Id> bar(need.size(), g.zero());
  auto accumulate = [&](Id x, Id contribution) {
    if (x >= 0 && act[static_cast<size_t>(x)])
      bar[static_cast<size_t>(x)] = g.add(bar[static_cast<size_t>(x)], contribution);
  };
  for (const auto& [node, adjoint] : seeds) accumulate(node, adjoint);
  // Sweep from the outputs back to the leaves; ids are a topological order.
  for (Id i = last; i >= 0; --i) {
    if (!need[static_cast<size_t>(i)] || !act[static_cast<size_t>(i)]) continue;
    const Id w = bar[static_cast<size_t>(i)];
    if (g.is_constant(w, 0.0)) continue;
    const Node n = g.node(i);
    auto is_act = [&](Id x) { return x >= 0 && act[static_cast<size_t>(x)]; };
    switch (n.op) {
      case Op::kConst:
      case Op::kVar: break;
      case Op::kAdd:
        accumulate(n.a, w);
        accumulate(n.b, w);
        break;
      case Op::kSub:
        accumulate(n.a, w);
        if (is_act(n.b)) accumulate(n.b, g.neg(w));
        break;
      case Op::kMul:
        if (is_act(n.a)) accumulate(n.a, g.mul(w, n.b));
        if (is_act(n.b)) accumulate(n.b, g.mul(w, n.a));
        break;
      case Op::kDiv:
        if (is_act(n.a)) accumulate(n.a, g.div(w, n.b));
        if (is_act(n.b)) accumulate(n.b, g.neg(g.div(g.mul(w, i), n.b)));
        break;
      case Op::kNeg: accumulate(n.a, g.neg(w)); break;
      case Op::kSin: accumulate(n.a, g.mul(w, g.cos(n.a))); break;
      case Op::kCos: accumulate(n.a, g.neg(g.mul(w, g.sin(n.a)))); break;
    }
  }
  std::vector<Id> out;
  out.reserve(wrt.size());
  for (Id v : wrt) out.push_back(v <= last ? bar[static_cast<size_t>(v)] : g.zero());
  return out;
}

}  // namespace ars::gen::sym

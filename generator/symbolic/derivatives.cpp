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

// One component of a rotation by an angle t, c = cos(t), s = sin(t):
//   kind 1: y = c A + s B,   kind 2: y = c A - s B,   kind 3: y = s A - c B.
// Its partial derivative in t is the other component of the same rotation (c B - s A,
// -(s A + c B), c A + s B), which the rotation already computed: hash-consing finds it.
// Both modes use this: a derivative in t costs one product instead of four.
struct Rotation {
  int kind = 0;
  Id t = -1, A = -1, B = -1;
};

bool match_rotation(const Graph& g, const Node& y, Rotation* r) {
  if (y.op != Op::kAdd && y.op != Op::kSub) return false;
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
  if (!split(y.a, &ta, &xa, &A) || !split(y.b, &tb, &xb, &B) || xa != xb || ta == tb) return false;
  r->t = xa;
  if (y.op == Op::kAdd) {
    if (ta == Op::kSin) std::swap(A, B);
    r->kind = 1;
  } else {
    r->kind = ta == Op::kCos ? 2 : 3;
  }
  r->A = A, r->B = B;
  return true;
}

// dy/dt of a matched rotation component, as a node.
Id rotation_angle_derivative(Graph& g, const Rotation& r) {
  const Id c = g.cos(r.t), s = g.sin(r.t);
  switch (r.kind) {
    case 1:
      return g.sub(g.mul(c, r.B), g.mul(s, r.A));
    case 2:
      return g.neg(g.add(g.mul(s, r.A), g.mul(c, r.B)));
    default:
      return g.add(g.mul(c, r.A), g.mul(s, r.B));
  }
}

// The forward derivative of a rotation component: the rotation of the tangents plus t_dot
// times the other component (3 products instead of 6). -1 when y is not of this form.
Id rotation_derivative(Graph& g, const Node& y, const std::vector<Id>& dot) {
  Rotation r;
  if (!match_rotation(g, y, &r)) return -1;
  const Id c = g.cos(r.t), s = g.sin(r.t);
  auto d = [&](Id x) { return dot[static_cast<size_t>(x)]; };
  const Id along_t = g.mul(d(r.t), rotation_angle_derivative(g, r));
  switch (r.kind) {
    case 1:
      return g.add(g.add(g.mul(c, d(r.A)), g.mul(s, d(r.B))), along_t);
    case 2:
      return g.add(g.sub(g.mul(c, d(r.A)), g.mul(s, d(r.B))), along_t);
    default:
      return g.add(g.sub(g.mul(s, d(r.A)), g.mul(c, d(r.B))), along_t);
  }
}

// Sums the adjoint contributions of one node. A cos(t) X and a sin(t) Y term (either one
// possibly negated) are first combined into one rotation component, so that derivatives
// of adjoints find the rotation form above too; the rest are added in order.
Id sum_contributions(Graph& g, const std::vector<Id>& terms) {
  auto trig_term = [&](Id e, Op* trig, Id* angle, bool* negated) {
    *negated = false;
    if (g.node(e).op == Op::kNeg) e = g.node(e).a, *negated = true;
    const Node& m = g.node(e);
    if (m.op != Op::kMul) return false;
    for (Id f : {m.a, m.b}) {
      const Node& t = g.node(f);
      if (t.op == Op::kSin || t.op == Op::kCos) {
        *trig = t.op, *angle = t.a;
        return true;
      }
    }
    return false;
  };
  std::vector<char> used(terms.size(), 0);
  Id sum = g.zero();
  for (size_t i = 0; i < terms.size(); ++i) {
    if (used[i]) continue;
    Op ti;
    Id ai;
    bool ni;
    if (trig_term(terms[i], &ti, &ai, &ni)) {
      for (size_t j = i + 1; j < terms.size(); ++j) {
        Op tj;
        Id aj;
        bool nj;
        if (used[j] || !trig_term(terms[j], &tj, &aj, &nj) || aj != ai || tj == ti) continue;
        const Id cos_term = ti == Op::kCos ? terms[i] : terms[j];
        const Id sin_term = ti == Op::kCos ? terms[j] : terms[i];
        sum = g.add(sum, g.add(cos_term, sin_term));  // add() turns a negated term into sub()
        used[i] = used[j] = 1;
        break;
      }
      if (used[i]) continue;
    }
    sum = g.add(sum, terms[i]);
    used[i] = 1;
  }
  return sum;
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
      case Op::kConst:
        break;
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
      case Op::kMul:
        r = g.add(g.mul(d(n.a), n.b), g.mul(n.a, d(n.b)));
        break;
      case Op::kDiv:  // (a/b)' = (a' - (a/b) b') / b
        r = g.div(g.sub(d(n.a), g.mul(i, d(n.b))), n.b);
        break;
      case Op::kNeg:
        r = g.neg(d(n.a));
        break;
      case Op::kSin:
        r = g.mul(g.cos(n.a), d(n.a));
        break;
      case Op::kCos:
        r = g.neg(g.mul(g.sin(n.a), d(n.a)));
        break;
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

  // Each node's adjoint contributions are collected and summed when the sweep reaches it
  // (all its users have larger ids, so all contributions are in by then).
  std::vector<std::vector<Id>> contrib(need.size());
  auto accumulate = [&](Id x, Id contribution) {
    if (x >= 0 && act[static_cast<size_t>(x)] && !g.is_constant(contribution, 0.0))
      contrib[static_cast<size_t>(x)].push_back(contribution);
  };
  for (const auto& [node, adjoint] : seeds) accumulate(node, adjoint);
  std::vector<Id> bar(need.size(), g.zero());
  // Sweep from the outputs back to the leaves; ids are a topological order.
  for (Id i = last; i >= 0; --i) {
    if (!need[static_cast<size_t>(i)] || !act[static_cast<size_t>(i)]) continue;
    const Id w = sum_contributions(g, contrib[static_cast<size_t>(i)]);
    contrib[static_cast<size_t>(i)].clear();
    bar[static_cast<size_t>(i)] = w;
    if (g.is_constant(w, 0.0)) continue;
    const Node n = g.node(i);
    auto is_act = [&](Id x) { return x >= 0 && act[static_cast<size_t>(x)]; };
    Rotation rot;
    if (match_rotation(g, n, &rot)) {
      // y(A, B, t): straight to A, B and the angle, bypassing the products.
      const Id c = g.cos(rot.t), s = g.sin(rot.t);
      const Id dA = rot.kind == 3 ? s : c;
      const Id dB = rot.kind == 1 ? s : rot.kind == 2 ? g.neg(s) : g.neg(c);
      if (is_act(rot.A)) accumulate(rot.A, g.mul(dA, w));
      if (is_act(rot.B)) accumulate(rot.B, g.mul(dB, w));
      if (is_act(rot.t)) accumulate(rot.t, g.mul(w, rotation_angle_derivative(g, rot)));
      continue;
    }
    switch (n.op) {
      case Op::kConst:
      case Op::kVar:
        break;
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
      case Op::kNeg:
        accumulate(n.a, g.neg(w));
        break;
      case Op::kSin:
        accumulate(n.a, g.mul(w, g.cos(n.a)));
        break;
      case Op::kCos:
        accumulate(n.a, g.neg(g.mul(w, g.sin(n.a))));
        break;
    }
  }
  std::vector<Id> out;
  out.reserve(wrt.size());
  for (Id v : wrt) out.push_back(v <= last ? bar[static_cast<size_t>(v)] : g.zero());
  return out;
}

}  // namespace ars::gen::sym

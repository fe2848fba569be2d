#include "symbolic/graph.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace ars::gen::sym {

namespace {
std::uint64_t bits_of(double v) {
  if (v == 0.0) v = 0.0;  // one zero: -0.0 and 0.0 intern to the same node
  std::uint64_t u;
  std::memcpy(&u, &v, sizeof u);
  return u;
}
}  // namespace

size_t Graph::KeyHash::operator()(const Key& k) const {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&h](std::uint64_t v) { h ^= v + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2); };
  mix(static_cast<std::uint64_t>(k.op));
  mix(static_cast<std::uint64_t>(k.input));
  mix(static_cast<std::uint64_t>(static_cast<std::uint32_t>(k.a)));
  mix(static_cast<std::uint64_t>(static_cast<std::uint32_t>(k.b)));
  mix(static_cast<std::uint64_t>(k.index));
  mix(k.bits);
  return static_cast<size_t>(h);
}

Graph::Graph() {
  zero_ = constant(0.0);
  one_ = constant(1.0);
}

Id Graph::intern(const Node& n) {
  const Key key{n.op, n.input, n.a, n.b, n.index, n.op == Op::kConst ? bits_of(n.value) : 0};
  auto it = table_.find(key);
  if (it != table_.end()) return it->second;
  const Id id = static_cast<Id>(nodes_.size());
  nodes_.push_back(n);
  if (n.op == Op::kConst && n.value == 0.0) nodes_.back().value = 0.0;
  table_.emplace(key, id);
  return id;
}

Id Graph::constant(double value) {
  if (!std::isfinite(value)) throw std::logic_error("sym::Graph: non-finite constant");
  Node n{};
  n.op = Op::kConst;
  n.value = value;
  return intern(n);
}

Id Graph::variable(Input input, int index) {
  Node n{};
  n.op = Op::kVar;
  n.input = input;
  n.index = index;
  return intern(n);
}

Id Graph::pythagorean(Id a, Id b) {
  // Split x*(t*t) into (x, t); a bare t*t gives x = one.
  auto split = [this](Id e, Id* scale, Id* trig) {
    const Node& n = node(e);
    if (n.op != Op::kMul) return false;
    if (n.a == n.b) {
      *scale = one_;
      *trig = n.a;
      return true;
    }
    for (auto [s, t] : {std::pair{n.a, n.b}, std::pair{n.b, n.a}}) {
      const Node& m = node(t);
      if (m.op == Op::kMul && m.a == m.b) {
        *scale = s;
        *trig = m.a;
        return true;
      }
    }
    return false;
  };
  Id xa, ta, xb, tb;
  if (!split(a, &xa, &ta) || !split(b, &xb, &tb) || xa != xb) return -1;
  const Node& na = node(ta);
  const Node& nb = node(tb);
  const bool sin_cos = na.op == Op::kSin && nb.op == Op::kCos;
  const bool cos_sin = na.op == Op::kCos && nb.op == Op::kSin;
  if ((sin_cos || cos_sin) && na.a == nb.a) return xa;
  return -1;
}

Id Graph::add(Id a, Id b) {
  const Node na = node(a), nb = node(b);
  if (na.op == Op::kConst && nb.op == Op::kConst) return constant(na.value + nb.value);
  if (is_constant(a, 0.0)) return b;
  if (is_constant(b, 0.0)) return a;
  // Signs float up to the nearest sum, where they cost nothing.
  if (na.op == Op::kNeg && nb.op == Op::kNeg) return neg(add(na.a, nb.a));
  if (nb.op == Op::kNeg) return sub(a, nb.a);
  if (na.op == Op::kNeg) return sub(b, na.a);
  if (a == b) return mul(constant(2.0), a);
  if (Id x = pythagorean(a, b); x >= 0) return x;
  Node n{};
  n.op = Op::kAdd;
  n.a = std::min(a, b);
  n.b = std::max(a, b);
  return intern(n);
}

Id Graph::sub(Id a, Id b) {
  const Node na = node(a), nb = node(b);
  if (na.op == Op::kConst && nb.op == Op::kConst) return constant(na.value - nb.value);
  if (is_constant(b, 0.0)) return a;
  if (is_constant(a, 0.0)) return neg(b);
  if (a == b) return zero_;
  if (nb.op == Op::kNeg) return add(a, nb.a);
  if (na.op == Op::kNeg) return neg(add(na.a, b));
  // One of a - b and b - a: operands in id order, the other as its negation (which the
  // nearest sum absorbs).
  if (a > b) return neg(sub(b, a));
  Node n{};
  n.op = Op::kSub;
  n.a = a;
  n.b = b;
  return intern(n);
}

Id Graph::mul(Id a, Id b) {
  const Node na = node(a), nb = node(b);
  if (na.op == Op::kConst && nb.op == Op::kConst) return constant(na.value * nb.value);
  if (nb.op == Op::kConst) return mul(b, a);  // constants first
  if (na.op == Op::kConst) {
    if (na.value == 0.0) return zero_;
    if (na.value == 1.0) return b;
    if (na.value < 0.0) return neg(mul(constant(-na.value), b));
    if (nb.op == Op::kMul && node(nb.a).op == Op::kConst)  // k1 * (k2 * x)
      return mul(constant(na.value * node(nb.a).value), nb.b);
  }
  if (na.op == Op::kNeg) return neg(mul(na.a, b));
  if (nb.op == Op::kNeg) return neg(mul(a, nb.a));
  Node n{};
  n.op = Op::kMul;
  if (na.op == Op::kConst) {
    n.a = a;
    n.b = b;
  } else {
    n.a = std::min(a, b);
    n.b = std::max(a, b);
  }
  return intern(n);
}

Id Graph::div(Id a, Id b) {
  const Node na = node(a), nb = node(b);
  if (nb.op == Op::kConst) {
    if (nb.value == 0.0) throw std::logic_error("sym::Graph: division by the constant 0");
    return mul(constant(1.0 / nb.value), a);
  }
  if (is_constant(a, 0.0)) return zero_;
  if (na.op == Op::kNeg) return neg(div(na.a, b));
  if (nb.op == Op::kNeg) return neg(div(a, nb.a));
  Node n{};
  n.op = Op::kDiv;
  n.a = a;
  n.b = b;
  return intern(n);
}

Id Graph::neg(Id a) {
  const Node na = node(a);
  if (na.op == Op::kConst) return constant(-na.value);
  if (na.op == Op::kNeg) return na.a;
  Node n{};
  n.op = Op::kNeg;
  n.a = a;
  return intern(n);
}

Id Graph::sin(Id a) {
  const Node na = node(a);
  if (na.op == Op::kConst) return constant(std::sin(na.value));
  if (na.op == Op::kNeg) return neg(sin(na.a));
  Node n{};
  n.op = Op::kSin;
  n.a = a;
  return intern(n);
}

Id Graph::cos(Id a) {
  const Node na = node(a);
  if (na.op == Op::kConst) return constant(std::cos(na.value));
  if (na.op == Op::kNeg) return cos(na.a);
  Node n{};
  n.op = Op::kCos;
  n.a = a;
  return intern(n);
}

std::vector<double> evaluate(const Graph& g, const std::vector<Id>& outputs, const Inputs& in) {
  Id last = 0;
  for (Id o : outputs) last = std::max(last, o);
  std::vector<double> v(static_cast<size_t>(last) + 1);
  std::vector<char> need(static_cast<size_t>(last) + 1, 0);  // only what the outputs read
  for (Id o : outputs) need[static_cast<size_t>(o)] = 1;
  for (Id i = last; i >= 0; --i) {
    if (!need[static_cast<size_t>(i)]) continue;
    const Node& n = g.node(i);
    if (n.a >= 0) need[static_cast<size_t>(n.a)] = 1;
    if (n.b >= 0) need[static_cast<size_t>(n.b)] = 1;
  }
  for (Id i = 0; i <= last; ++i) {
    if (!need[static_cast<size_t>(i)]) continue;
    const Node& n = g.node(i);
    auto A = [&] { return v[static_cast<size_t>(n.a)]; };
    auto B = [&] { return v[static_cast<size_t>(n.b)]; };
    double& r = v[static_cast<size_t>(i)];
    switch (n.op) {
      case Op::kConst:
        r = n.value;
        break;
      case Op::kVar: {
        const double* src = n.input == Input::kTheta    ? in.theta
                            : n.input == Input::kXi     ? in.xi
                            : n.input == Input::kXiDot  ? in.xi_dot
                            : n.input == Input::kUBar   ? in.u_bar
                            : n.input == Input::kXiDdot ? in.xi_ddot
                                                        : nullptr;
        if (!src) throw std::logic_error("sym::evaluate: an input array is missing");
        r = src[n.index];
        break;
      }
      case Op::kAdd:
        r = A() + B();
        break;
      case Op::kSub:
        r = A() - B();
        break;
      case Op::kMul:
        r = A() * B();
        break;
      case Op::kDiv:
        r = A() / B();
        break;
      case Op::kNeg:
        r = -A();
        break;
      case Op::kSin:
        r = std::sin(A());
        break;
      case Op::kCos:
        r = std::cos(A());
        break;
    }
  }
  std::vector<double> out;
  out.reserve(outputs.size());
  for (Id o : outputs) out.push_back(v[static_cast<size_t>(o)]);
  return out;
}

std::vector<Id> substitute(Graph& g, const std::vector<Id>& outputs,
                           const std::unordered_map<Id, Id>& with) {
  Id last = 0;
  for (Id o : outputs) last = std::max(last, o);
  std::vector<Id> image(static_cast<size_t>(last) + 1);
  for (Id i = 0; i <= last; ++i) {
    if (auto it = with.find(i); it != with.end()) {
      image[static_cast<size_t>(i)] = it->second;
      continue;
    }
    const Node n = g.node(i);
    auto A = [&] { return image[static_cast<size_t>(n.a)]; };
    auto B = [&] { return image[static_cast<size_t>(n.b)]; };
    Id r = i;
    switch (n.op) {
      case Op::kConst:
      case Op::kVar:
        break;
      case Op::kAdd:
        r = g.add(A(), B());
        break;
      case Op::kSub:
        r = g.sub(A(), B());
        break;
      case Op::kMul:
        r = g.mul(A(), B());
        break;
      case Op::kDiv:
        r = g.div(A(), B());
        break;
      case Op::kNeg:
        r = g.neg(A());
        break;
      case Op::kSin:
        r = g.sin(A());
        break;
      case Op::kCos:
        r = g.cos(A());
        break;
    }
    image[static_cast<size_t>(i)] = r;
  }
  std::vector<Id> out;
  for (Id o : outputs) out.push_back(image[static_cast<size_t>(o)]);
  return out;
}

}  // namespace ars::gen::sym

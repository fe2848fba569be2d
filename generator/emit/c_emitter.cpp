#include "emit/c_emitter.hpp"

#include "description/validate.hpp"
#include "emit/template.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <set>
#include <stdexcept>
#include <unordered_map>

namespace ars::gen::emit {

using sym::Id;
using sym::Input;
using sym::Node;
using sym::Op;

std::string format_double(double v) {
  if (!std::isfinite(v))
    throw std::range_error(fmt::format("expected finite constants, found {}", v));
  std::string s = fmt::format("{}", v);  // fmt's shortest round-trip form (Dragonbox)
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::string format_literal(double v, Precision precision) {
  if (precision == Precision::kDouble) return format_double(v);
  if (!(std::abs(v) <= std::numeric_limits<float>::max()))
    throw std::range_error(
        fmt::format("expected constants within the float range (|x| <= {:g}), "
                    "found {:g}",
                    std::numeric_limits<float>::max(), v));
  std::string s = fmt::format("{}", static_cast<float>(v));  // shortest round-trip form
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s + "f";
}

namespace {

// Whether C statements index the array `name` (`name[`, not as the end of a longer name).
bool reads_array(const std::string& code, const std::string& name) {
  const std::string key = name + "[";
  for (size_t at = code.find(key); at != std::string::npos; at = code.find(key, at + 1)) {
    const char before = at > 0 ? code[at - 1] : ' ';
    if (!(std::isalnum(static_cast<unsigned char>(before)) || before == '_')) return true;
  }
  return false;
}

// Early stores (emit_body) when a kernel writes more than 3 outputs per 2 inputs it reads:
// measured on the reference models, the regressor (24 per input) ran 10-15% faster, the
// quaternion B (1.7) 8%, the derivatives (2.6-3.5) and the Euler B (1.75) within 2%, and the
// kernels of a few outputs (bias, forward dynamics) 3-7% slower with their inputs read first.
constexpr size_t kEarlyStoreOutputs = 3, kEarlyStoreInputs = 2;

// The calls first (emit_body) in float kernels of at most this many operations.
constexpr size_t kCallsFirstOps = 4000;

}  // namespace

KernelBody emit_body(const sym::Graph& g, const std::vector<OutputArray>& outputs,
                     Precision precision, const SplitOptions* split) {
  KernelBody body;
  // Nodes the outputs need.
  Id last = 0;
  for (const OutputArray& o : outputs)
    for (Id id : o.ids) last = std::max(last, id);
  std::vector<char> need(static_cast<size_t>(last) + 1, 0);
  for (const OutputArray& o : outputs)
    for (size_t i = 0; i < o.ids.size(); ++i)
      if (o.skip.empty() || !o.skip[i]) need[static_cast<size_t>(o.ids[i])] = 1;
  for (Id i = last; i >= 0; --i) {
    if (!need[static_cast<size_t>(i)]) continue;
    const Node& n = g.node(i);
    if (n.a >= 0) need[static_cast<size_t>(n.a)] = 1;
    if (n.b >= 0) need[static_cast<size_t>(n.b)] = 1;
  }

  // A negated difference whose difference has no other use is emitted as the reversed
  // difference, -(a - b) as b - a: `folded` marks those differences.
  std::vector<int> uses(static_cast<size_t>(last) + 1, 0);
  for (Id i = 0; i <= last; ++i) {
    if (!need[static_cast<size_t>(i)]) continue;
    const Node& n = g.node(i);
    if (n.a >= 0) ++uses[static_cast<size_t>(n.a)];
    if (n.b >= 0) ++uses[static_cast<size_t>(n.b)];
  }
  for (const OutputArray& o : outputs)
    for (size_t i = 0; i < o.ids.size(); ++i)
      if (o.skip.empty() || !o.skip[i]) ++uses[static_cast<size_t>(o.ids[i])];
  std::vector<char> folded(static_cast<size_t>(last) + 1, 0);
  for (Id i = 0; i <= last; ++i) {
    const Node& n = g.node(i);
    if (need[static_cast<size_t>(i)] && n.op == Op::kNeg && g.node(n.a).op == Op::kSub &&
        uses[static_cast<size_t>(n.a)] == 1)
      folded[static_cast<size_t>(n.a)] = 1;
  }

  // Keys for an emission order independent of the order in which the nodes were created
  // (which follows the C++ compiler's unspecified evaluation order of arguments): each node's
  // depth and a structural hash that sees commutative operands unordered.
  std::vector<std::uint64_t> hash(static_cast<size_t>(last) + 1, 0);
  std::vector<int> depth(static_cast<size_t>(last) + 1, 0);
  auto mix = [](std::uint64_t h, std::uint64_t v) {
    h ^= v + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
    return h * 0xff51afd7ed558ccdull;
  };
  for (Id i = 0; i <= last; ++i) {
    if (!need[static_cast<size_t>(i)]) continue;
    const Node& n = g.node(i);
    std::uint64_t h = mix(0x51ed27ull, static_cast<std::uint64_t>(n.op));
    switch (n.op) {
      case Op::kConst: {
        std::uint64_t bits;
        std::memcpy(&bits, &n.value, sizeof bits);
        h = mix(h, bits);
        break;
      }
      case Op::kVar:
        h = mix(mix(h, static_cast<std::uint64_t>(n.input)), static_cast<std::uint64_t>(n.index));
        break;
      default: {
        std::uint64_t ha = hash[static_cast<size_t>(n.a)],
                      hb = n.b >= 0 ? hash[static_cast<size_t>(n.b)] : 0;
        if ((n.op == Op::kAdd || n.op == Op::kMul) && hb < ha) std::swap(ha, hb);
        h = mix(mix(h, ha), hb);
        depth[static_cast<size_t>(i)] =
            1 + std::max(depth[static_cast<size_t>(n.a)],
                         n.b >= 0 ? depth[static_cast<size_t>(n.b)] : 0);
      }
    }
    hash[static_cast<size_t>(i)] = h;
  }
  // Emission order: depth-first from each output in turn, the deeper operand first
  // (Sethi-Ullman), so that a value is computed close to its uses and few are live at once;
  // the order depends on the hashes, not on the ids.
  auto before = [&](Id x, Id y) {
    const size_t a = static_cast<size_t>(x), b = static_cast<size_t>(y);
    if (depth[a] != depth[b]) return depth[a] > depth[b];
    if (hash[a] != hash[b]) return hash[a] < hash[b];
    return x < y;
  };
  std::vector<Id> order;
  std::vector<char> placed(static_cast<size_t>(last) + 1, 0);
  std::vector<std::pair<Id, int>> stack;  // (node, operands pushed?)
  auto is_op = [&](Id x) {
    const Op op = g.node(x).op;
    return op != Op::kConst && op != Op::kVar;
  };
  // The sin/cos calls (and what their arguments need) come first, before the outputs' trees:
  // the x86-64 System V ABI keeps no floating-point register across a call, so every value
  // live at a call is spilled to the stack and reloaded after it; first, only the earlier
  // calls' results are live there (and, with early stores below, not the other inputs).
  // The double kernels' sin and cos are one batch there (one ars_sincos_n call, below), in
  // every kernel: in the derivative kernels, scattered, each angle's sin and cos took a call of
  // their own and forward_dynamics_derivatives ran 12% slower than with libm; all first, 1-7%
  // faster (side by side under load). The float kernels call sinf and cosf, and only those of
  // up to kCallsFirstOps operations put them first: the derivative kernels ran 16-27% slower
  // with the calls first in a side-by-side run (benchmarks/RESULTS.md).
  std::vector<Id> roots;
  size_t num_ops = 0;
  for (Id i = 0; i <= last; ++i) num_ops += need[static_cast<size_t>(i)] && is_op(i);
  const bool calls_first = precision == Precision::kDouble || num_ops <= kCallsFirstOps;
  for (Id i = 0; i <= last && calls_first; ++i)
    if (need[static_cast<size_t>(i)] && (g.node(i).op == Op::kSin || g.node(i).op == Op::kCos))
      roots.push_back(i);
  std::sort(roots.begin(), roots.end(), before);
  for (const OutputArray& o : outputs)
    for (size_t k = 0; k < o.ids.size(); ++k)
      if ((o.skip.empty() || !o.skip[k]) && is_op(o.ids[k])) roots.push_back(o.ids[k]);
  const size_t num_calls = roots.size() - [&] {
    size_t outputs_roots = 0;
    for (const OutputArray& o : outputs)
      for (size_t k = 0; k < o.ids.size(); ++k)
        outputs_roots += (o.skip.empty() || !o.skip[k]) && is_op(o.ids[k]);
    return outputs_roots;
  }();
  size_t calls_end = 0;  // order[0, calls_end): the calls and what their arguments need
  for (size_t r = 0; r < roots.size(); ++r) {
    if (r == num_calls) calls_end = order.size();
    const Id root = roots[r];
    stack.push_back({root, 0});
    while (!stack.empty()) {
      auto [x, expanded] = stack.back();
      if (placed[static_cast<size_t>(x)]) {
        stack.pop_back();
        continue;
      }
      const Node& n = g.node(x);
      // A difference folded into its negation is emitted by the negation.
      Id a = n.a, b = n.b;
      if (n.op == Op::kNeg && folded[static_cast<size_t>(a)]) a = g.node(n.a).a, b = g.node(n.a).b;
      if (!expanded) {
        stack.back().second = 1;
        Id first = a, second = b;
        if (second >= 0 && before(second, first)) std::swap(first, second);
        // Pushed in reverse: `first` is visited first.
        if (second >= 0 && is_op(second) && !placed[static_cast<size_t>(second)])
          stack.push_back({second, 0});
        if (first >= 0 && is_op(first) && !placed[static_cast<size_t>(first)])
          stack.push_back({first, 0});
        continue;
      }
      stack.pop_back();
      placed[static_cast<size_t>(x)] = 1;
      if (!folded[static_cast<size_t>(x)]) order.push_back(x);
    }
  }
  if (num_calls == roots.size()) calls_end = order.size();

  // Operand text: leaves inline, operations by their temporary.
  std::vector<std::string> name(static_cast<size_t>(last) + 1);
  auto text = [&](Id id) -> const std::string& { return name[static_cast<size_t>(id)]; };
  for (Id i = 0; i <= last; ++i) {
    if (!need[static_cast<size_t>(i)]) continue;
    const Node& n = g.node(i);
    if (n.op == Op::kConst) {
      const std::string literal = format_literal(n.value, precision);
      name[static_cast<size_t>(i)] = n.value < 0 ? fmt::format("({})", literal) : literal;
    } else if (n.op == Op::kVar) {
      if (n.input == Input::kAux)
        throw std::logic_error("emit: a placeholder reached the emitted code");
      static const char* const kArrays[] = {"theta", "xi", "xi_dot", "u_bar", "xi_ddot"};
      bool* const used[] = {&body.uses_theta, &body.uses_xi, &body.uses_xi_dot, &body.uses_u_bar,
                            &body.uses_xi_ddot};
      const char* arr = kArrays[static_cast<int>(n.input)];
      *used[static_cast<int>(n.input)] = true;
      name[static_cast<size_t>(i)] = fmt::format("{}[{}]", arr, n.index);
    }
  }
  const bool single = precision == Precision::kFloat;
  const char* const type = scalar_type(precision);

  // Every statement is one operation. Part k holds statements [k max, (k + 1) max).
  const int total = static_cast<int>(order.size());
  const int max_ops = split && split->max_ops > 0 && total > split->max_ops ? split->max_ops : 0;
  const int num_parts = max_ops > 0 ? (total + max_ops - 1) / max_ops : 1;
  std::vector<int> part(static_cast<size_t>(last) + 1, -1);  // where an operation is computed
  for (int s = 0; s < total; ++s)
    part[static_cast<size_t>(order[s])] = max_ops > 0 ? s / max_ops : 0;
  // The operand as part `p` reads it: leaves inline, an operation of another part from `w`.
  std::vector<int> slot(static_cast<size_t>(last) + 1, -1);
  int num_slots = 0;
  if (num_parts > 1) {
    // The last part that reads each operation (the outputs are read by the last part).
    std::vector<int> last_use(static_cast<size_t>(last) + 1, -1);
    auto read = [&](Id x, int p) {
      if (x >= 0 && part[static_cast<size_t>(x)] >= 0)
        last_use[static_cast<size_t>(x)] = std::max(last_use[static_cast<size_t>(x)], p);
    };
    for (int s = 0; s < total; ++s) {
      const Node& n = g.node(order[s]);
      const int p = part[static_cast<size_t>(order[s])];
      if (n.op == Op::kNeg && folded[static_cast<size_t>(n.a)]) {
        read(g.node(n.a).a, p), read(g.node(n.a).b, p);
      } else {
        read(n.a, p), read(n.b, p);
      }
    }
    for (const OutputArray& o : outputs)
      for (size_t k = 0; k < o.ids.size(); ++k)
        if (o.skip.empty() || !o.skip[k]) read(o.ids[k], num_parts - 1);
    // Slots in the order of definition; one is free again once its value's last reader ran.
    std::vector<std::vector<int>> release(static_cast<size_t>(num_parts));
    std::set<int> free_slots;
    int released_through = -1;
    for (int s = 0; s < total; ++s) {
      const Id x = order[s];
      const int p = part[static_cast<size_t>(x)];
      for (; released_through < p - 1; ++released_through)
        for (int k : release[static_cast<size_t>(released_through + 1)]) free_slots.insert(k);
      if (last_use[static_cast<size_t>(x)] <= p) continue;
      int k;
      if (free_slots.empty()) {
        k = num_slots++;
      } else {
        k = *free_slots.begin();
        free_slots.erase(free_slots.begin());
      }
      slot[static_cast<size_t>(x)] = k;
      release[static_cast<size_t>(last_use[static_cast<size_t>(x)])].push_back(k);
    }
  }
  auto operand = [&](Id id, int p) {
    const int q = part[static_cast<size_t>(id)];
    return q >= 0 && q != p ? fmt::format("w[{}]", slot[static_cast<size_t>(id)]) : text(id);
  };

  // A kernel of many outputs for its inputs (B, C, the derivatives, the regressor) reads every
  // input into a local first and then stores each output as soon as its value is computed:
  // stored at the end, as the other kernels do, each output value stays live through the whole
  // body and the compiler spills most of them (an output might alias an input, so it cannot
  // move the stores up itself). Reading the inputs first keeps what the end-stores guarantee:
  // every input is read before any output is written. Same operations, same values.
  std::vector<Id> leaves;
  size_t num_stores = 0;
  for (Id i = 0; i <= last; ++i)
    if (need[static_cast<size_t>(i)] && g.node(i).op == Op::kVar) leaves.push_back(i);
  for (const OutputArray& o : outputs)
    for (size_t k = 0; k < o.ids.size(); ++k) num_stores += o.skip.empty() || !o.skip[k];
  const bool early_stores =
      num_parts == 1 && kEarlyStoreInputs * num_stores > kEarlyStoreOutputs * leaves.size();
  std::vector<std::string> code(static_cast<size_t>(num_parts));
  // early_stores: the outputs (array, entry) each operation's value goes to
  std::unordered_map<Id, std::vector<std::pair<const OutputArray*, size_t>>> stores_of;
  auto store_text = [&](const OutputArray& o, size_t i, const std::string& v) {
    return o.rows > 0
               ? fmt::format("  {}[{}] = {}; /* ({}, {}) */\n", o.array, i, v,
                             i % static_cast<size_t>(o.rows), i / static_cast<size_t>(o.rows))
               : fmt::format("  {}[{}] = {};\n", o.array, i, v);
  };
  // early_stores: the inputs the calls need are read first, the calls made, then the other
  // inputs read (none of them live across a call), then the outputs stored as computed.
  std::string late_reads;
  if (early_stores) {
    std::sort(leaves.begin(), leaves.end(), [&](Id x, Id y) {
      const Node &a = g.node(x), &b = g.node(y);
      return std::make_pair(static_cast<int>(a.input), a.index) <
             std::make_pair(static_cast<int>(b.input), b.index);
    });
    std::vector<char> call_input(static_cast<size_t>(last) + 1, 0);
    for (size_t s = 0; s < calls_end; ++s) {
      const Node& n = g.node(order[s]);
      const bool reversed = n.op == Op::kNeg && folded[static_cast<size_t>(n.a)];
      for (Id x :
           reversed ? std::vector<Id>{g.node(n.a).a, g.node(n.a).b} : std::vector<Id>{n.a, n.b})
        if (x >= 0) call_input[static_cast<size_t>(x)] = 1;
    }
    for (Id x : leaves) {
      const std::string local =
          fmt::format("{}_{}", text(x).substr(0, text(x).find('[')), g.node(x).index);
      (call_input[static_cast<size_t>(x)] ? code[0] : late_reads) +=
          fmt::format("  const {} {} = {};\n", type, local, text(x));
      name[static_cast<size_t>(x)] = local;
    }
    for (const OutputArray& o : outputs)
      for (size_t i = 0; i < o.ids.size(); ++i) {
        if (!(o.skip.empty() || !o.skip[i])) continue;
        if (is_op(o.ids[i]))
          stores_of[o.ids[i]].push_back({&o, i});
        else
          late_reads += store_text(o, i, text(o.ids[i]));
      }
  }
  std::vector<int> part_ops(static_cast<size_t>(num_parts), 0);
  int next = 0;
  std::string deferred_stores;  // early_stores: outputs among the calls, stored after every read
  // What a statement defining node d also writes: its slot in w (split bodies) and, with early
  // stores, its outputs (those among the calls after every read, `among_calls`).
  auto after_definition = [&](Id d, bool among_calls, std::string& c) {
    if (slot[static_cast<size_t>(d)] >= 0)
      c += fmt::format("  w[{}] = {};\n", slot[static_cast<size_t>(d)],
                       name[static_cast<size_t>(d)]);
    if (!early_stores) return;
    const auto it = stores_of.find(d);
    if (it != stores_of.end())
      for (const auto& [o, k] : it->second)
        (among_calls ? deferred_stores : c) += store_text(*o, k, name[static_cast<size_t>(d)]);
  };
  // Double kernels: sin and cos go through one ars_sincos_n call (sincos_routine) per batch of
  // consecutive angles: a sin or cos node joins the pending batch (an angle of both sin and cos
  // once), which is emitted right before the first statement that reads one of its values, at
  // the end of the calls (calls_end), at the end of its part, or at the end of the body.
  struct Batch {
    int part = -1;
    std::vector<Id> angles;                  // the arguments, in order
    std::vector<std::pair<Id, bool>> nodes;  // (sin or cos node, among the calls)
  } batch;
  std::vector<char> pending(static_cast<size_t>(last) + 1, 0);
  auto flush = [&] {
    if (batch.nodes.empty()) return;
    std::string& c = code[static_cast<size_t>(batch.part)];
    // An even count (a zero angle added) for the routine's pairs of lanes.
    const size_t m = batch.angles.size() + batch.angles.size() % 2;
    const std::string v = fmt::format("t{}", next++);
    c += fmt::format("  double {}[{}];\n", v, 3 * m);
    for (size_t j = 0; j < m; ++j)
      c += fmt::format("  {}[{}] = {};\n", v, j,
                       j < batch.angles.size() ? operand(batch.angles[j], batch.part) : "0.0");
    c += fmt::format("  ars_sincos_n({}, {});\n", v, m);
    for (const auto& [d, among_calls] : batch.nodes) {
      const Node& n = g.node(d);
      const size_t j = static_cast<size_t>(
          std::find(batch.angles.begin(), batch.angles.end(), n.a) - batch.angles.begin());
      name[static_cast<size_t>(d)] = fmt::format("{}[{}]", v, (n.op == Op::kSin ? m : 2 * m) + j);
      pending[static_cast<size_t>(d)] = 0;
      after_definition(d, among_calls, c);
    }
    batch = Batch{};
  };
  for (size_t s = 0; s <= order.size(); ++s) {
    if (s == calls_end) flush();
    if (early_stores && s == calls_end) code[0] += late_reads + deferred_stores;
    if (s == order.size()) {
      flush();
      break;
    }
    const Id i = order[s];
    const Node& n = g.node(i);
    const int p = part[static_cast<size_t>(i)];
    auto t = [&](Id x) { return operand(x, p); };
    // Commutative operands in canonical order too.
    Id a = n.a, b = n.b;
    if ((n.op == Op::kAdd || n.op == Op::kMul) && g.node(a).op != Op::kConst &&
        hash[static_cast<size_t>(b)] < hash[static_cast<size_t>(a)])
      std::swap(a, b);
    {
      const bool reversed = n.op == Op::kNeg && folded[static_cast<size_t>(a)];
      const Id ra = reversed ? g.node(a).a : a, rb = reversed ? g.node(a).b : b;
      if (p != batch.part || (ra >= 0 && pending[static_cast<size_t>(ra)]) ||
          (rb >= 0 && pending[static_cast<size_t>(rb)]))
        flush();
    }
    std::string rhs;
    switch (n.op) {
      case Op::kAdd:
        rhs = fmt::format("{} + {}", t(a), t(b)), ++body.ops.add;
        break;
      case Op::kSub:
        rhs = fmt::format("{} - {}", t(a), t(b)), ++body.ops.add;
        break;
      case Op::kMul:
        rhs = fmt::format("{} * {}", t(a), t(b)), ++body.ops.mul;
        break;
      case Op::kDiv:
        rhs = fmt::format("{} / {}", t(a), t(b)), ++body.ops.div;
        break;
      case Op::kNeg:
        if (folded[static_cast<size_t>(a)]) {
          const Node& d = g.node(a);
          rhs = fmt::format("{} - {}", t(d.b), t(d.a));
        } else {
          rhs = fmt::format("-{}", t(a));
        }
        ++body.ops.add;
        break;
      case Op::kSin:
      case Op::kCos:
        rhs = fmt::format("{}({})", n.op == Op::kSin ? "sinf" : "cosf", t(a)), ++body.ops.trig;
        break;
      default:
        break;
    }
    ++part_ops[static_cast<size_t>(p)];
    if ((n.op == Op::kSin || n.op == Op::kCos) && !single) {
      batch.part = p;
      if (std::find(batch.angles.begin(), batch.angles.end(), a) == batch.angles.end())
        batch.angles.push_back(a);
      batch.nodes.push_back({i, s < calls_end});
      pending[static_cast<size_t>(i)] = 1;
      continue;
    }
    std::string& c = code[static_cast<size_t>(p)];
    name[static_cast<size_t>(i)] = fmt::format("t{}", next++);
    c += fmt::format("  const {} {} = {};\n", type, name[static_cast<size_t>(i)], rhs);
    after_definition(i, s < calls_end, c);
  }
  std::string& stores = code.back();
  for (const OutputArray& o : outputs)
    for (size_t i = 0; i < o.ids.size() && !early_stores; ++i)
      if (o.skip.empty() || !o.skip[i])
        stores += store_text(o, i, operand(o.ids[i], num_parts - 1));
  body.functions = num_parts;
  body.max_function_ops = *std::max_element(part_ops.begin(), part_ops.end());
  if (num_parts == 1) {
    body.code = std::move(code[0]);
    return body;
  }

  // The parts: static functions of the inputs the body reads, its output arrays and w.
  static const char* const kInputs[] = {"theta", "xi", "xi_dot", "u_bar", "xi_ddot"};
  const bool read_input[] = {body.uses_theta, body.uses_xi, body.uses_xi_dot, body.uses_u_bar,
                             body.uses_xi_ddot};
  std::vector<std::pair<std::string, bool>> params;  // (name, const)
  for (int k = 0; k < 5; ++k)
    if (read_input[k]) params.push_back({kInputs[k], true});
  for (const OutputArray& o : outputs)
    if (std::find_if(params.begin(), params.end(),
                     [&](const auto& q) { return q.first == o.array; }) == params.end())
      params.push_back({o.array, false});
  params.push_back({"w", false});
  std::string decl, args;
  for (size_t k = 0; k < params.size(); ++k) {
    decl += fmt::format("{}{}{}* {}", k ? ", " : "", params[k].second ? "const " : "", type,
                        params[k].first);
    args += fmt::format("{}{}", k ? ", " : "", params[k].first);
  }
  body.code = fmt::format("  {} w[{}];\n", type, std::max(num_slots, 1));
  for (int p = 0; p < num_parts; ++p) {
    const std::string fn = fmt::format("{}_part{}", split->symbol, p);
    std::string unused;
    for (const auto& q : params)
      if (!reads_array(code[static_cast<size_t>(p)], q.first))
        unused += fmt::format("  (void){};\n", q.first);
    body.parts.push_back(
        {fn, decl, unused + code[static_cast<size_t>(p)], part_ops[static_cast<size_t>(p)]});
    body.code += fmt::format("  {}({});\n", fn, args);
  }
  return body;
}

// The one definition of ars_sincos (docs/kernels.md, "sin and cos"). The reduction: pi/2 =
// P1 + P2 + P3 + (2e-43), P1 = 0x1.921fb54442800p+0 and P2 = 0x1.4611a62633000p-42 of 42
// significant bits, so that k P1 and k P2 are exact for |k| <= 2048, i.e. |x| <= 3200 (k =
// 2037 at most); x - k P1 is exact (Sterbenz), r = x - k (P1 + P2) a double-double (rh, rl) by
// Knuth's two-sum, k P3 subtracted from its low part. The nearest double to a multiple of pi/2
// in that range is 2^-60.5 away from it (x = 45.553093477052, k = 29), and the reduction's
// error stays below 2^-126 there. The polynomials are fdlibm's __kernel_sin and __kernel_cos
// (minimax on [-pi/4, pi/4], error below 2^-58), with the tail rl; the quadrant k mod 4 is the
// low bits of x 2/pi + 1.5 2^52, and picks and signs the two results by bit masks.
constexpr const char* kSinCosRoutine = R"(
#ifndef ARS_SINCOS_ROUTINE
#define ARS_SINCOS_ROUTINE
/* sin and cos for the kernels: ars_sincos_n(v, n) sets v[n + j] = sin v[j] and v[2n + j] =
   cos v[j] for j < n, within 1 ulp for |v[j]| <= 3200 without a libm call (a Cody-Waite
   reduction by pi/2 in three parts and fdlibm's minimax polynomials, branch-free, so that the
   compiler runs two angles at a time), libm's sin and cos for larger |v[j]|, inf and NaN (NaN
   stays NaN); the same bits on every IEEE-754 platform that rounds to nearest. Compiled with
   -ffast-math (which would fold its exact steps away) it is libm's sin and cos. */
#include <string.h>
#if defined(__GNUC__)
__attribute__((noinline))
#endif
static void ars_sincos_n(double* v, int n) {
  int j;
#if !defined(__FAST_MATH__)
  int large = 0;
  for (j = 0; j < n; ++j) {
    const double x = v[j];
    /* k = x 2/pi rounded to the nearest integer, its low bits in those of t */
    const double t = x * 0.6366197723675814 + 6755399441055744.0, k = t - 6755399441055744.0;
    /* x - k pi/2 = rh + rl */
    const double r = x - k * 1.570796326794607, b = -(k * 2.8960739716218175e-13);
    const double rh = r + b, bv = rh - r;
    const double rl = ((r - (rh - bv)) + (b - bv)) - k * 1.6446256936324258e-26;
    const double z = rh * rh, w = z * z, u = z * rh;
    const double ps = 0.00833333333332249 +
                      z * (-0.0001984126982985795 + z * 2.7557313707070068e-06) +
                      z * w * (-2.5050760253406863e-08 + z * 1.58969099521155e-10);
    const double sr = rh - ((z * (0.5 * rl - u * ps) - rl) - u * -0.16666666666666632);
    const double pc = z * (0.0416666666666666 + z * (-0.001388888888887411 +
                                                     z * 2.480158728947673e-05)) +
                      w * w * (-2.7557314351390663e-07 +
                               z * (2.087572321298175e-09 + z * -1.1359647557788195e-11));
    const double hz = 0.5 * z, hw = 1.0 - hz;
    const double cr = hw + (((1.0 - hw) - hz) + (z * pc - rh * rl));
    /* quadrant k mod 4: sin x = sr, cr, -sr, -cr and cos x = cr, -sr, -cr, sr */
    unsigned long long tb, sb, cb, q, swap, so, co;
    memcpy(&tb, &t, sizeof tb);
    memcpy(&sb, &sr, sizeof sb);
    memcpy(&cb, &cr, sizeof cb);
    q = tb & 3u;
    swap = 0u - (q & 1u);
    so = ((sb & ~swap) | (cb & swap)) ^ ((q & 2u) << 62);
    co = ((cb & ~swap) | (sb & swap)) ^ (((q + 1u) & 2u) << 62);
    memcpy(&v[n + j], &so, sizeof so);
    memcpy(&v[2 * n + j], &co, sizeof co);
  }
  for (j = 0; j < n; ++j) large |= !(fabs(v[j]) <= 3200.0);
  if (!large) return;
  for (j = 0; j < n; ++j)
    if (!(fabs(v[j]) <= 3200.0)) {
      v[n + j] = sin(v[j]);
      v[2 * n + j] = cos(v[j]);
    }
#else
  for (j = 0; j < n; ++j) {
    v[n + j] = sin(v[j]);
    v[2 * n + j] = cos(v[j]);
  }
#endif
}
#endif
)";

const char* sincos_routine() { return kSinCosRoutine; }

std::string part_definition(const PartFunction& f, const std::string& qualifiers) {
  return fmt::format("\n{} void {}({}) {{\n{}}}\n", qualifiers, f.name, f.params, f.code);
}

std::string part_declaration(const PartFunction& f, const std::string& qualifiers) {
  return fmt::format("{} void {}({});\n", qualifiers, f.name, f.params);
}

std::string comment_text(const std::string& text) {
  std::string out;
  for (size_t i = 0; i < text.size();) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    const size_t n = utf8_sequence_length(text, i);
    const char prev = i > 0 ? text[i - 1] : '\0';
    const bool breaks =
        (c == '/' && prev == '*') || (c == '*' && prev == '/') || (c == '?' && prev == '?');
    if (n == 0 || c < 0x20 || c == 0x7f || c == '\\' || breaks) {
      out += fmt::format("\\x{:02x}", c);
      ++i;
    } else {
      out.append(text, i, n);
      i += n;
    }
  }
  return out;
}

std::string c_string_text(const std::string& text) {
  std::string out;
  for (const char ch : text) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\' || c == '?')
      out += {'\\', ch};
    else if (c < 0x20 || c >= 0x7f)
      out += fmt::format("\\{:03o}", c);
    else
      out += ch;
  }
  return out;
}

}  // namespace ars::gen::emit

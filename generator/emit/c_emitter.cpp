#include "emit/c_emitter.hpp"

#include "description/validate.hpp"
#include "emit/template.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>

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

KernelBody emit_body(const sym::Graph& g, const std::vector<OutputArray>& outputs,
                     Precision precision) {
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
  for (const OutputArray& o : outputs)
    for (size_t k = 0; k < o.ids.size(); ++k) {
      if (!(o.skip.empty() || !o.skip[k]) || !is_op(o.ids[k])) continue;
      stack.push_back({o.ids[k], 0});
      while (!stack.empty()) {
        auto [x, expanded] = stack.back();
        if (placed[static_cast<size_t>(x)]) {
          stack.pop_back();
          continue;
        }
        const Node& n = g.node(x);
        // A difference folded into its negation is emitted by the negation.
        Id a = n.a, b = n.b;
        if (n.op == Op::kNeg && folded[static_cast<size_t>(a)])
          a = g.node(n.a).a, b = g.node(n.a).b;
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
  const char* const sin_name = single ? "sinf" : "sin";
  const char* const cos_name = single ? "cosf" : "cos";
  const char* const type = scalar_type(precision);
  int next = 0;
  for (Id i : order) {
    const Node& n = g.node(i);
    // Commutative operands in canonical order too.
    Id a = n.a, b = n.b;
    if ((n.op == Op::kAdd || n.op == Op::kMul) && g.node(a).op != Op::kConst &&
        hash[static_cast<size_t>(b)] < hash[static_cast<size_t>(a)])
      std::swap(a, b);
    std::string rhs;
    switch (n.op) {
      case Op::kAdd:
        rhs = fmt::format("{} + {}", text(a), text(b)), ++body.ops.add;
        break;
      case Op::kSub:
        rhs = fmt::format("{} - {}", text(a), text(b)), ++body.ops.add;
        break;
      case Op::kMul:
        rhs = fmt::format("{} * {}", text(a), text(b)), ++body.ops.mul;
        break;
      case Op::kDiv:
        rhs = fmt::format("{} / {}", text(a), text(b)), ++body.ops.div;
        break;
      case Op::kNeg:
        if (folded[static_cast<size_t>(a)]) {
          const Node& d = g.node(a);
          rhs = fmt::format("{} - {}", text(d.b), text(d.a));
        } else {
          rhs = fmt::format("-{}", text(a));
        }
        ++body.ops.add;
        break;
      case Op::kSin:
        rhs = fmt::format("{}({})", sin_name, text(a)), ++body.ops.trig;
        break;
      case Op::kCos:
        rhs = fmt::format("{}({})", cos_name, text(a)), ++body.ops.trig;
        break;
      default:
        break;
    }
    name[static_cast<size_t>(i)] = fmt::format("t{}", next++);
    body.code += fmt::format("  const {} {} = {};\n", type, name[static_cast<size_t>(i)], rhs);
  }
  for (const OutputArray& o : outputs)
    for (size_t i = 0; i < o.ids.size(); ++i)
      if (o.skip.empty() || !o.skip[i]) {
        if (o.rows > 0)
          body.code +=
              fmt::format("  {}[{}] = {}; /* ({}, {}) */\n", o.array, i, text(o.ids[i]),
                          i % static_cast<size_t>(o.rows), i / static_cast<size_t>(o.rows));
        else
          body.code += fmt::format("  {}[{}] = {};\n", o.array, i, text(o.ids[i]));
      }
  return body;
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

// The strict YAML reader (io/yaml.hpp).
#include "io/yaml.hpp"

#include "io/file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <numbers>
#include <set>
#include <sstream>

namespace ars::io {
namespace {

int line_of(const YAML::Node& node, int fallback) {
  const YAML::Mark mark = node.Mark();
  return mark.is_null() ? fallback : mark.line + 1;
}

std::string join(std::initializer_list<const char*> keys) {
  std::string list;
  for (const char* k : keys) list += (list.empty() ? "" : ", ") + std::string(k);
  return list;
}

size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

}  // namespace

std::optional<double> parse_number(std::string_view s) {
  size_t i = 0;
  auto skip = [&] {
    while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
  };
  auto atom = [&]() -> std::optional<double> {
    skip();
    if (s.substr(i, 2) == "pi") {
      i += 2;
      return std::numbers::pi;
    }
    if (i == s.size() || !(std::isdigit(static_cast<unsigned char>(s[i])) || s[i] == '.'))
      return std::nullopt;
    double value = 0;
    const auto [ptr, ec] =
        std::from_chars(s.data() + i, s.data() + s.size(), value, std::chars_format::general);
    if (ec != std::errc()) return std::nullopt;
    i = static_cast<size_t>(ptr - s.data());
    return value;
  };
  skip();
  double sign = 1;
  if (i < s.size() && (s[i] == '-' || s[i] == '+')) sign = s[i++] == '-' ? -1 : 1;
  std::optional<double> value = atom();
  if (!value) return std::nullopt;
  double result = sign * *value;
  for (skip(); i < s.size(); skip()) {
    const char op = s[i++];
    if (op != '*' && op != '/') return std::nullopt;
    value = atom();
    if (!value) return std::nullopt;
    result = op == '*' ? result * *value : result / *value;
  }
  if (!std::isfinite(result)) return std::nullopt;
  return result;
}

std::string describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Map:
      return "a map";
    case YAML::NodeType::Sequence:
      return fmt::format("a list of {}", node.size());
    case YAML::NodeType::Scalar:
      return fmt::format("'{}'", excerpt(node.Scalar()));
    case YAML::NodeType::Null:
      return "nothing";
    default:
      return "none";
  }
}

std::string closest(const std::string& word, const std::vector<std::string>& candidates) {
  // Close: at most a third of the word's letters (at least one) changed.
  const size_t limit = std::max<size_t>(1, word.size() / 3);
  std::string best;
  size_t best_distance = limit + 1;
  bool tie = false;
  for (const std::string& c : candidates) {
    const size_t d = edit_distance(word, c);
    if (d < best_distance) {
      best = c;
      best_distance = d;
      tie = false;
    } else if (d == best_distance) {
      tie = true;
    }
  }
  return tie ? std::string() : best;
}

Node::Node(YAML::Node node, std::string key, int line, std::shared_ptr<const Source> source)
    : node_(std::move(node)), key_(std::move(key)), line_(line), source_(std::move(source)) {}

void Node::fail(const std::string& what) const {
  const std::string message =
      located(source_->file, line_, key_.empty() ? "(top level)" : key_, what);
  source_->raise(message);
  throw InputError(message);  // a Raise that returned
}

void Node::expected(const std::string& what, const std::string& hint) const {
  fail(fmt::format("expected {}, found {}{}", what, describe(node_),
                   hint.empty() ? "" : "; " + hint));
}

Node Node::child(const YAML::Node& node, std::string key, int fallback_line) const {
  // A null value (`key:` and nothing) has its mark where the next line starts: the key's line.
  return Node(node, std::move(key), node.IsNull() ? fallback_line : line_of(node, fallback_line),
              source_);
}

void Node::require_keys(std::initializer_list<const char*> keys, const std::string& hint) const {
  if (!node_.IsMap()) expected("a map");
  const std::vector<std::string> allowed(keys.begin(), keys.end());
  std::set<std::string> seen;
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const std::string name = it->first.IsScalar() ? it->first.Scalar() : describe(it->first);
    const int key_line = line_of(it->first, line_);
    if (std::find(allowed.begin(), allowed.end(), name) == allowed.end()) {
      std::string hints = hint;
      if (const std::string fix = closest(name, allowed); !fix.empty())
        hints += (hints.empty() ? "" : "; ") + fmt::format("did you mean '{}'?", fix);
      Node(node_, key_, key_line, source_)
          .fail(fmt::format("expected one of {}, found unknown key '{}'{}", join(keys),
                            excerpt(name), hints.empty() ? "" : "; " + hints));
    }
    if (!seen.insert(name).second)
      Node(it->second, key_.empty() ? name : key_ + "." + name, key_line, source_)
          .fail("expected each key once, found it twice");
  }
}

std::vector<std::pair<std::string, Node>> Node::entries() const {
  if (!node_.IsMap()) expected("a map");
  std::vector<std::pair<std::string, Node>> out;
  std::set<std::string> seen;
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const int key_line = line_of(it->first, line_);
    if (!it->first.IsScalar()) Node(it->first, key_, key_line, source_).expected("a key");
    const std::string name = it->first.Scalar();
    Node entry(it->second, key_.empty() ? name : key_ + "." + name, key_line, source_);
    if (!seen.insert(name).second) entry.fail("expected each key once, found it twice");
    out.emplace_back(name, std::move(entry));
  }
  return out;
}

Node Node::get(const std::string& name) const {
  const std::string key = key_.empty() ? name : key_ + "." + name;
  if (!node_.IsMap()) return Node(YAML::Node(YAML::NodeType::Undefined), key, line_, source_);
  for (auto it = node_.begin(); it != node_.end(); ++it)
    if (it->first.IsScalar() && it->first.Scalar() == name)
      return child(it->second, key, line_of(it->first, line_));
  return Node(YAML::Node(YAML::NodeType::Undefined), key, line_, source_);
}

Node Node::required(const std::string& name, const std::string& what) const {
  Node n = get(name);
  if (!n.present())
    Node(n.node_, n.key_, line_, source_)
        .fail(fmt::format("expected {} (required), found none", what));
  return n;
}

std::vector<Node> Node::items() const {
  if (!node_.IsSequence()) expected("a list");
  std::vector<Node> out;
  for (size_t i = 0; i < node_.size(); ++i)
    out.push_back(child(node_[i], fmt::format("{}[{}]", key_, i), line_));
  return out;
}

std::string Node::string() const {
  if (!node_.IsScalar() || node_.Scalar().empty()) expected("a string");
  return node_.Scalar();
}

double Node::number() const {
  if (!node_.IsScalar()) expected("a number");
  const std::optional<double> value = parse_number(node_.Scalar());
  if (!value)
    expected("a finite number", "write a decimal, pi, or a product/quotient like -5*pi/6");
  return *value;
}

bool Node::boolean() const {
  bool b = false;
  if (!node_.IsScalar() || !YAML::convert<bool>::decode(node_, b)) expected("true or false");
  return b;
}

Node parse(const std::string& text, const std::string& file, Raise raise) {
  auto source = std::make_shared<const Node::Source>(Node::Source{file, raise});
  std::vector<YAML::Node> documents;
  try {
    documents = YAML::LoadAll(text);
  } catch (const YAML::Exception& e) {
    const std::string message =
        located(file, e.mark.is_null() ? 1 : e.mark.line + 1, "",
                fmt::format("expected valid YAML, found a syntax error: {}", e.msg));
    raise(message);
    throw InputError(message);
  }
  if (documents.size() > 1) {
    const std::string message =
        located(file, line_of(documents[1], 1), "",
                fmt::format("expected one YAML document, found {}; one file holds one document "
                            "(remove the '---' line)",
                            documents.size()));
    raise(message);
    throw InputError(message);
  }
  YAML::Node root = documents.empty() ? YAML::Node(YAML::NodeType::Null) : documents.front();
  return Node(root, "", 1, source);
}

Node load(const std::string& path, const std::string& what, Raise raise) {
  std::string found;
  const std::optional<std::string> text = read_regular_file(path, found);
  if (!text) {
    const std::string message =
        located(path, 0, "", fmt::format("expected a readable {}, found {}", what, found));
    raise(message);
    throw InputError(message);
  }
  return parse(*text, path, raise);
}

}  // namespace ars::io

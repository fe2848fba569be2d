// The strict reader of the simulator's YAML formats (scenarios, gains files, tuning jobs):
// every key known, each once, every value typed, and every error one line naming the file,
// the line, the key path, what was expected and what was found, e.g.
//   scenarios/x.yaml:12: references.v_z.period: expected a value >= 0 s, found -3
// A format derives its node type from StrictNode (CRTP) with its own error type and adds its
// own number syntax and accessors; the traversal and the messages are shared.
#pragma once

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <initializer_list>
#include <set>
#include <string>
#include <vector>

namespace ars::sim::yaml {

/// What a node holds, for "found ..." in messages.
inline std::string describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Map: return "a map";
    case YAML::NodeType::Sequence: return fmt::format("a list of {}", node.size());
    case YAML::NodeType::Scalar: return fmt::format("'{}'", node.Scalar());
    case YAML::NodeType::Null: return "nothing";
    default: return "no value";
  }
}

/// One node with its key path and line. Derived: the format's node type (an aggregate
/// deriving from this one); Error: the format's exception type (constructible from a string).
template <class Derived, class Error>
struct StrictNode {
  YAML::Node node;
  std::string key;
  int line;
  const std::string* file;

  [[noreturn]] void fail(const std::string& what) const {
    throw Error(fmt::format("{}:{}: {}: {}", *file, line, path(), what));
  }
  [[noreturn]] void expected(const std::string& what) const {
    fail(fmt::format("expected {}, found {}", what, describe(node)));
  }
  bool present() const { return node.IsDefined() && !node.IsNull(); }

  /// A map whose keys must all be in `keys`, each once.
  void require_keys(std::initializer_list<const char*> keys) const {
    if (!node.IsMap()) expected("a map");
    const std::set<std::string> allowed(keys.begin(), keys.end());
    std::set<std::string> seen;
    for (auto it = node.begin(); it != node.end(); ++it) {
      const std::string name = it->first.IsScalar() ? it->first.Scalar() : "";
      const int key_line = it->first.Mark().is_null() ? line : it->first.Mark().line + 1;
      if (!allowed.count(name)) {
        std::string list;
        for (const char* k : keys) list += (list.empty() ? "" : ", ") + std::string(k);
        throw Error(fmt::format("{}:{}: {}: expected one of {}, found unknown key '{}'", *file,
                                key_line, path(), list, name));
      }
      if (!seen.insert(name).second)
        throw Error(fmt::format("{}:{}: {}: expected each key once, found '{}' twice", *file,
                                key_line, path(), name));
    }
  }
  Derived get(const std::string& name) const {
    const YAML::Node child = node[name];
    const int l = child.IsDefined() && !child.Mark().is_null() ? child.Mark().line + 1 : line;
    return Derived{{child, key.empty() ? name : key + "." + name, l, file}};
  }
  Derived required(const std::string& name, const std::string& what) const {
    Derived n = get(name);
    if (!n.present())
      throw Error(fmt::format("{}:{}: {}: expected {} (required), found none", *file, line, n.key,
                              what));
    return n;
  }
  std::vector<Derived> items() const {
    if (!node.IsSequence()) expected("a list");
    std::vector<Derived> out;
    for (size_t i = 0; i < node.size(); ++i)
      out.push_back(Derived{{node[i], fmt::format("{}[{}]", key, i),
                             node[i].Mark().is_null() ? line : node[i].Mark().line + 1, file}});
    return out;
  }
  std::string string(const std::string& fallback) const {
    if (!present()) return fallback;
    if (!node.IsScalar()) expected("a string");
    return node.Scalar();
  }

 private:
  std::string path() const { return key.empty() ? "(top level)" : key; }
};

}  // namespace ars::sim::yaml

// The strict reader of every YAML format of the project (descriptions, scenarios, gains files,
// tuning jobs): one document per file, every key known and given once, every value typed,
// numbers in one syntax (a decimal, pi, or a product/quotient of those like -5*pi/6), and every
// error one line in the one format of io/error.hpp, e.g.
//   scenarios/x.yaml:12: references.v_z: expected one of offset, amplitude, period, phase,
//   found unknown key 'perod'; did you mean 'period'?
// A format keeps its own keys and checks; it reads through Node and throws its own error type
// (given to load/parse as raise_as<Error>, an InputError).
#pragma once

#include "io/error.hpp"

#include <yaml-cpp/yaml.h>

#include <initializer_list>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace ars::io {

/// How a format throws: its own error type with the message.
using Raise = void (*)(const std::string& message);
template <class Error>
void raise_as(const std::string& message) {
  throw Error(message);
}

/// The one number syntax: a decimal, `pi`, or a product/quotient of those with an optional
/// leading sign ("-5*pi/6", "pi/2", "1.5e-3"). nullopt for anything else and for non-finite
/// results.
std::optional<double> parse_number(std::string_view text);

/// What a node holds, for "found ..." in messages: a map, a list of N, 'text', nothing.
std::string describe(const YAML::Node& node);

/// The closest of `candidates` to `word` (a typo's fix), or empty when none is close or two
/// are equally close.
std::string closest(const std::string& word, const std::vector<std::string>& candidates);

/// One node of a document with its key path (e.g. arm.joints[2].axis) and its 1-based line.
class Node {
 public:
  struct Source {
    std::string file;
    Raise raise;
  };
  Node(YAML::Node node, std::string key, int line, std::shared_ptr<const Source> source);

  const YAML::Node& yaml() const { return node_; }
  const std::string& key() const { return key_; }
  int line() const { return line_; }
  const std::string& file() const { return source_->file; }

  /// Whether the key is there (with any value, null included).
  bool present() const { return node_.IsDefined(); }

  /// Throws "FILE:LINE: KEY: what" through the format's error type.
  [[noreturn]] void fail(const std::string& what) const;
  /// Throws "FILE:LINE: KEY: expected what, found <this node>[; hint]".
  [[noreturn]] void expected(const std::string& what, const std::string& hint = "") const;

  /// A map whose keys must all be in `keys`, each once; `hint` is added to the message of an
  /// unknown key (beside "did you mean ...?" when a known key is close).
  void require_keys(std::initializer_list<const char*> keys, const std::string& hint = "") const;
  /// The value of `name` in this map (call require_keys first); not present() when absent.
  Node get(const std::string& name) const;
  /// The value of `name`; "expected WHAT (required), found none" when absent.
  Node required(const std::string& name, const std::string& what) const;
  /// The items of a list.
  std::vector<Node> items() const;
  /// The entries of a map whose keys the format checks itself, in order, each key once.
  std::vector<std::pair<std::string, Node>> entries() const;

  /// A non-empty string.
  std::string string() const;
  std::string string(const std::string& fallback) const { return present() ? string() : fallback; }
  /// A number in the one syntax.
  double number() const;
  double number(double fallback) const { return present() ? number() : fallback; }
  /// true or false (YAML's spellings).
  bool boolean() const;
  bool boolean(bool fallback) const { return present() ? boolean() : fallback; }

 private:
  Node child(const YAML::Node& node, std::string key, int fallback_line) const;

  YAML::Node node_;
  std::string key_;
  int line_;
  std::shared_ptr<const Source> source_;
};

/// A node of one format: the reader's navigation, returning the format's own node type
/// `Format` (which derives from NodeOf<Format> and adds the format's accessors), so that each
/// format writes only what is its own.
template <class Format>
struct NodeOf : Node {
  NodeOf(Node n) : Node(std::move(n)) {}  // NOLINT: every Node of the file is one of the format's
  Format get(const std::string& name) const { return Format(Node::get(name)); }
  Format required(const std::string& name, const std::string& what) const {
    return Format(Node::required(name, what));
  }
  std::vector<Format> items() const {
    std::vector<Format> out;
    for (Node& n : Node::items()) out.push_back(Format(std::move(n)));
    return out;
  }
};

/// The top of the one YAML document in `text`. Errors (through `raise`): a syntax error, more
/// than one document.
Node parse(const std::string& text, const std::string& file, Raise raise);

/// The same for a file: "FILE: expected a readable WHAT, found none" when it cannot be read.
Node load(const std::string& path, const std::string& what, Raise raise);

}  // namespace ars::io

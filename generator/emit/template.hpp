// Text templates with named substitutions: "{{NAME}}" is replaced by subs.at("NAME").
// A placeholder without a substitution, or a substitution that no placeholder uses, is a
// hard error: an emitter bug must not produce plausible-looking code.
#pragma once

#include <map>
#include <stdexcept>
#include <string>
#include <string_view>

namespace ars::gen::emit {

inline std::string render(std::string_view tmpl, const std::map<std::string, std::string>& subs) {
  std::string out;
  std::map<std::string, int> used;
  size_t pos = 0;
  while (true) {
    const size_t open = tmpl.find("{{", pos);
    if (open == std::string_view::npos) {
      out.append(tmpl.substr(pos));
      break;
    }
    const size_t close = tmpl.find("}}", open);
    if (close == std::string_view::npos) throw std::logic_error("template: unterminated {{");
    out.append(tmpl.substr(pos, open - pos));
    const std::string key(tmpl.substr(open + 2, close - open - 2));
    auto it = subs.find(key);
    if (it == subs.end()) throw std::logic_error("template: no substitution for {{" + key + "}}");
    out.append(it->second);
    ++used[key];
    pos = close + 2;
  }
  for (const auto& [key, value] : subs)
    if (!used.count(key)) throw std::logic_error("template: substitution '" + key + "' is unused");
  return out;
}

// Text from the user (a path, a joint name) as the inside of a C or C++ comment, /* */ or //:
// control characters, backslashes and bytes that are not UTF-8 as \xNN, and whatever could end
// the comment, open a nested one or make a trigraph ("*/", "/*", "??") broken up the same way.
std::string comment_text(const std::string& text);

// Text from the user as the inside of a C string literal: quotes, backslashes and question
// marks (trigraphs) escaped, control characters and bytes that are not ASCII as octal \ooo.
std::string c_string_text(const std::string& text);

}  // namespace ars::gen::emit

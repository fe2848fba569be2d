// JSON in and out (io/json.hpp).
#include "io/json.hpp"

#include "io/file.hpp"

#include "io/error.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <fstream>
#include <sstream>

namespace ars::io {
namespace {

// What a JSON value is, for "found ..." in messages.
std::string describe(const Json& v) {
  if (v.is_object()) return "an object";
  if (v.is_array()) return fmt::format("a list of {}", v.size());
  if (v.is_null()) return "null";
  return v.dump();
}

}  // namespace

std::string to_text(const Json& json) {
  // error_handler replace: a string that is not UTF-8 is written with U+FFFD, not thrown on.
  return json.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n";
}

Json read_json(const std::string& path, const std::string& what) {
  std::string found;
  const std::optional<std::string> bytes = read_regular_file(path, found);
  if (!bytes)
    throw InputError(
        located(path, 0, "", fmt::format("expected a readable {}, found {}", what, found)));
  const std::string& text = *bytes;
  try {
    return Json::parse(text);
  } catch (const Json::parse_error& e) {
    const size_t at = std::min(e.byte, text.size());
    const int line =
        1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
    throw InputError(located(path, line, "",
                             fmt::format("expected valid JSON ({}), found a syntax error", what)));
  }
}

const Json& json_member(const Json& object, const std::string& key, const std::string& type,
                        bool (Json::*is)() const noexcept, const std::string& path,
                        const std::string& key_path) {
  const auto it = object.is_object() ? object.find(key) : object.end();
  if (it == object.end())
    throw InputError(located(path, 0, key_path, fmt::format("expected {}, found none", type)));
  if (!((*it).*is)())
    throw InputError(
        located(path, 0, key_path, fmt::format("expected {}, found {}", type, describe(*it))));
  return *it;
}

}  // namespace ars::io

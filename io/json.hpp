// JSON in and out (nlohmann): the simulator's summaries and campaign files are built as
// io::Json (keys kept in the order written) and written with to_text; JSON read back (a model's
// manifest) goes through read_json, whose errors are one line like the YAML reader's.
#pragma once

#include <nlohmann/json.hpp>

#include <string>

namespace ars::io {

using Json = nlohmann::ordered_json;

/// The file's text: two-space indentation, numbers as the shortest text that reads back to the
/// same double, non-finite numbers as null (JSON has no inf or nan), a final newline.
std::string to_text(const Json& json);

/// The JSON document in the file `path`. Throws InputError: "PATH: expected a readable WHAT,
/// found none" or "PATH:LINE: expected valid JSON, found a syntax error: ...".
Json read_json(const std::string& path, const std::string& what);

/// The member `key` of `object`, of the type `type` ("a list", "a number", ...; checked by
/// `is`). Throws InputError "PATH: KEY: expected TYPE, found ...".
const Json& json_member(const Json& object, const std::string& key, const std::string& type,
                        bool (Json::*is)() const noexcept, const std::string& path,
                        const std::string& key_path);

}  // namespace ars::io

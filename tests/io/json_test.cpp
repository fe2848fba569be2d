// JSON in and out (io/json.hpp): the written text reads back to the same values (numbers to the
// bit), keys keep their order, and a bad JSON file is one line in the readers' format.
#include "io/json.hpp"
#include "io/yaml.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>

using ars::io::Json;
using Catch::Matchers::Contains;

namespace {

std::string write_temp(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::path(ARS_BINARY_DIR) / "test_scratch" / "ars_io_json_test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream(path) << text;
  return path;
}

std::string error_of(const std::function<void()>& read) {
  try {
    read();
  } catch (const ars::io::InputError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST_CASE("to_text: numbers read back to the bit, shortest, keys in order, inf is null",
          "[io][json]") {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  Json j;
  j["z_first"] = 1;
  j["a_second"] = 0.1;
  j["text"] = "quote \" backslash \\ newline \n end";
  Json xs = Json::array();
  std::vector<double> values;
  for (int i = 0; i < 200; ++i) {
    values.push_back(u(rng) * std::pow(10.0, static_cast<int>(u(rng) * 30)));
    xs.push_back(values.back());
  }
  j["values"] = xs;
  j["infinite"] = std::numeric_limits<double>::infinity();
  j["nan"] = std::nan("");
  const std::string text = ars::io::to_text(j);
  CHECK(text.back() == '\n');
  CHECK_THAT(text, Contains("\"a_second\": 0.1,"));  // shortest, not 0.10000000000000001
  CHECK_THAT(text, Contains("\"infinite\": null"));
  CHECK_THAT(text, Contains("\"nan\": null"));
  CHECK(text.find("\"z_first\"") < text.find("\"a_second\""));
  const Json back = Json::parse(text);
  CHECK(back.at("text") == "quote \" backslash \\ newline \n end");
  REQUIRE(back.at("values").size() == values.size());
  for (size_t i = 0; i < values.size(); ++i) CHECK(back.at("values")[i].get<double>() == values[i]);
}

TEST_CASE("read_json: a missing or malformed file is one line naming file and line", "[io][json]") {
  CHECK(error_of([] { ars::io::read_json("/nonexistent/m.json", "model manifest"); }) ==
        "/nonexistent/m.json: expected a readable model manifest, found none");
  const std::string bad = write_temp("bad.json", "{\n  \"a\": 1,\n  \"b\": [1, 2\n}\n");
  CHECK(error_of([&] { ars::io::read_json(bad, "model manifest"); }) ==
        bad + ":4: expected valid JSON (model manifest), found a syntax error");
  const std::string good = write_temp("good.json", "{\"list\": [1, 2], \"n\": \"x\"}\n");
  const Json j = ars::io::read_json(good, "model manifest");
  CHECK(ars::io::json_member(j, "list", "a list", &Json::is_array, good, "list").size() == 2);
  CHECK(error_of([&] { ars::io::json_member(j, "n", "a number", &Json::is_number, good, "n"); }) ==
        good + ": n: expected a number, found \"x\"");
  CHECK(error_of([&] {
          ars::io::json_member(j, "joint_limits", "a list", &Json::is_array, good, "joint_limits");
        }) == good + ": joint_limits: expected a list, found none");
}

// The one strict YAML reader (io/yaml.hpp): its number syntax, its one error format, and every
// format of the project (description, scenario, gains file, tuning job) reporting the same
// defects in that format.
#include "description/error.hpp"
#include "description/loader.hpp"
#include "io/yaml.hpp"
#include "sim/scenario.hpp"
#include "sim/tune/job.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <regex>
#include <string>

using ars::io::Node;
using Catch::Matchers::Contains;

namespace {

struct TestError : ars::io::InputError {
  using InputError::InputError;
};

Node parse(const std::string& text) {
  return ars::io::parse(text, "t.yaml", ars::io::raise_as<TestError>);
}

// The message `read` throws as TestError, or "(no error)".
std::string error_of(const std::function<void()>& read) {
  try {
    read();
  } catch (const TestError& e) {
    return e.what();
  }
  return "(no error)";
}

std::string write_temp(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::path(ARS_BINARY_DIR) / "test_scratch" / "ars_io_test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream(path) << text;
  return path;
}

// The one format: FILE:LINE: KEY: expected ..., found ...[; hint], one line.
const std::regex kFormat(R"(^[^:\n]+:[0-9]+: [^:\n]+: expected [^\n]+, found [^\n]+$)");

}  // namespace

TEST_CASE("one number syntax: decimals, pi, products and quotients, finite only", "[io][yaml]") {
  using ars::io::parse_number;
  constexpr double pi = std::numbers::pi;
  CHECK(parse_number("1.5") == 1.5);
  CHECK(parse_number("-2") == -2);
  CHECK(parse_number("+.25") == 0.25);
  CHECK(parse_number("1.5e-3") == 1.5e-3);
  CHECK(parse_number("pi") == pi);
  CHECK(parse_number("-5*pi/6") == -5 * pi / 6);
  CHECK(parse_number("2*pi/180") == 2 * pi / 180);
  CHECK(parse_number(" pi / 2 ") == pi / 2);
  for (const char* bad : {"", "fast", "1.5kg", "1,5", "--1", "2**pi", "pi/", "*2", "0x10", ".inf",
                          "-.inf", ".nan", "inf", "nan", "1e999", "1/0", "-1e308*10"}) {
    INFO("'" << bad << "'");
    CHECK_FALSE(parse_number(bad));
  }
}

TEST_CASE("the reader's errors are one line: file:line: key: expected ..., found ...",
          "[io][yaml]") {
  const std::string text =
      "a: 1\n"                    // 1
      "m:\n"                      // 2
      "  period: 3\n"             // 3
      "  perod: 4\n"              // 4
      "list: [1, x, 3]\n"         // 5
      "flag: maybe\n"             // 6
      "inf: .inf\n"               // 7
      "nested: {deep: [1, 2]}\n"  // 8
      "empty:\n";                 // 9
  const Node top = parse(text);
  CHECK(error_of([&] {
          top.require_keys({"a", "m"});
        }) == "t.yaml:5: (top level): expected one of a, m, found unknown key 'list'");
  CHECK(error_of([&] {
          top.get("m").require_keys({"period", "phase"});
        }) ==
        "t.yaml:4: m: expected one of period, phase, found unknown key 'perod'; did you mean "
        "'period'?");
  CHECK(error_of([&] { top.get("m").require_keys({"lower"}, "a hint of the format"); }) ==
        "t.yaml:3: m: expected one of lower, found unknown key 'period'; a hint of the format");
  CHECK(error_of([&] { top.get("list").items()[1].number(); }) ==
        "t.yaml:5: list[1]: expected a finite number, found 'x'; write a decimal, pi, or a "
        "product/quotient like -5*pi/6");
  CHECK(error_of([&] { top.get("list").number(); }) ==
        "t.yaml:5: list: expected a number, found a list of 3");
  CHECK(error_of([&] { top.get("flag").boolean(); }) ==
        "t.yaml:6: flag: expected true or false, found 'maybe'");
  CHECK(error_of([&] { top.get("inf").number(); }) ==
        "t.yaml:7: inf: expected a finite number, found '.inf'; write a decimal, pi, or a "
        "product/quotient like -5*pi/6");
  CHECK(error_of([&] { top.get("nested").get("deep").string(); }) ==
        "t.yaml:8: nested.deep: expected a string, found a list of 2");
  CHECK(error_of([&] { top.get("nested").required("shallow", "a depth in m"); }) ==
        "t.yaml:8: nested.shallow: expected a depth in m (required), found none");
  CHECK(error_of([&] { top.get("empty").number(); }) ==
        "t.yaml:9: empty: expected a number, found nothing");
  CHECK(error_of([&] { top.get("a").items(); }) == "t.yaml:1: a: expected a list, found '1'");
  // What a correct file gives.
  CHECK(top.get("a").number() == 1);
  CHECK(top.get("m").get("period").number() == 3);
  CHECK(top.get("absent").number(7) == 7);
  CHECK_FALSE(top.get("absent").present());
  CHECK(top.get("list").items()[2].line() == 5);
}

TEST_CASE("duplicate keys, several documents, syntax errors and missing files", "[io][yaml]") {
  CHECK(error_of([] {
          parse("a: 1\nb: 2\na: 3\n").require_keys({"a", "b"});
        }) == "t.yaml:3: a: expected each key once, found it twice");
  CHECK(error_of([] { parse("m:\n  x: 1\n  x: 2\n").get("m").entries(); }) ==
        "t.yaml:3: m.x: expected each key once, found it twice");
  CHECK(error_of([] { parse("a: 1\n---\na: 2\n"); }) ==
        "t.yaml:3: expected one YAML document, found 2; one file holds one document (remove the "
        "'---' line)");
  CHECK(error_of([] { parse("a: [1, 2\nb: 3\n"); }) ==
        "t.yaml:2: expected valid YAML, found a syntax error: end of sequence flow not found");
  CHECK(error_of([] { parse("# only a comment\n").require_keys({"a"}); }) ==
        "t.yaml:1: (top level): expected a map, found nothing");
  CHECK(error_of([] {
          ars::io::load("/nonexistent/x.yaml", "widget file", ars::io::raise_as<TestError>);
        }) == "/nonexistent/x.yaml: expected a readable widget file, found none");
  // One leading '---' is one document.
  CHECK(parse("---\na: 1\n").get("a").number() == 1);
}

TEST_CASE("a typo's hint names the one close key, none when two are as close", "[io][yaml]") {
  using ars::io::closest;
  CHECK(closest("perod", {"offset", "amplitude", "period", "phase"}) == "period");
  CHECK(closest("gravty", {"name", "gravity", "body"}) == "gravity");
  CHECK(closest("kp", {"k1", "k2", "alpha1"}).empty());  // k1 and k2 tie
  CHECK(closest("bogus", {"name", "scenarios", "training"}).empty());
}

TEST_CASE("every format reports the same defect in the same format", "[io][yaml][formats]") {
  // A defect written into each format's minimal file, and the key it is reported at.
  const std::string scenario_file = write_temp("s.yaml",
                                               "name: s\nduration: 1\nreferences:\n"
                                               "  v_x: {amplitude: 0.5, period: 25}\n");
  struct Format {
    const char* name;
    std::string text;
    std::function<void(const std::string&)> load;
  };
  const Format formats[] = {
      {"description",
       "name: tiny\nbody:\n  mass: 1.0\n  inertia: {ixx: 0.01, iyy: 0.01, izz: 0.02}\narm:\n"
       "  joints:\n    - {name: q1, type: revolute, axis: [0, 0, 1], limit: {lower: -1, upper: 1},"
       " link: {name: l1}}\n",
       [](const std::string& p) { ars::gen::load_description(p); }},
      {"scenario", "name: s\nduration: 1\nreferences:\n  v_x: {amplitude: 0.5, period: 25}\n",
       [](const std::string& p) { ars::sim::load_scenario(p); }},
      {"gains",
       "k1: 3\nalpha1: 1\nk2: 10\nalpha2: 1\nK_r: [1, 1, 1, 1, 1, 1, 1, 1]\n"
       "alpha_r: [1, 1, 1, 1, 1, 1, 1, 1]\n",
       [](const std::string& p) { ars::sim::load_gains(p); }},
      {"job",
       "name: j\nscenarios: [" + scenario_file +
           "]\ntraining: {seeds: [1]}\nheld_out: {seeds: [2]}\nvary: {k1: [1, 10]}\n",
       [](const std::string& p) { ars::tune::load_job(p); }},
  };
  for (const Format& f : formats) {
    INFO(f.name);
    const std::string path = write_temp(std::string(f.name) + ".yaml", f.text);
    REQUIRE_NOTHROW(f.load(path));  // the minimal file is good
    auto message = [&](const std::string& text) -> std::string {
      const std::string bad = write_temp(std::string(f.name) + "_bad.yaml", text);
      try {
        f.load(bad);
      } catch (const ars::io::InputError& e) {
        CHECK_THAT(e.what(), Catch::Matchers::StartsWith(bad + ":"));
        return std::string(e.what()).substr(bad.size());
      }
      return "(no error)";
    };
    const int lines = static_cast<int>(std::count(f.text.begin(), f.text.end(), '\n'));
    const std::string first_key = f.text.substr(0, f.text.find(':'));
    // An unknown key at the top level.
    CHECK_THAT(message(f.text + "bogus_key: 1\n"),
               Catch::Matchers::StartsWith(":" + std::to_string(lines + 1) +
                                           ": (top level): expected one of ") &&
                   Contains(", found unknown key 'bogus_key'"));
    // The first key again.
    CHECK(message(f.text + first_key + ": 2\n") == ":" + std::to_string(lines + 1) + ": " +
                                                       first_key +
                                                       ": expected each key once, found it twice");
    // Two documents.
    CHECK(message(f.text + "---\n" + f.text) ==
          ":" + std::to_string(lines + 2) +
              ": expected one YAML document, found 2; one file holds one document (remove the "
              "'---' line)");
    // A syntax error.
    CHECK_THAT(message(f.text + "x: [1, 2\n"),
               Contains(": expected valid YAML, found a syntax error: "));
    // Not a map at all.
    CHECK_THAT(message("- 1\n- 2\n"),
               Catch::Matchers::StartsWith(":1: (top level): expected a map") &&
                   Catch::Matchers::EndsWith(", found a list of 2"));
  }
  // Non-finite numbers, wrong types and unknown nested keys, one per format.
  const std::string description = formats[0].text, scenario = formats[1].text,
                    gains = formats[2].text, job = formats[3].text;
  auto replaced = [](std::string text, const std::string& from, const std::string& to) {
    const size_t at = text.find(from);
    REQUIRE(at != std::string::npos);
    return text.replace(at, from.size(), to);
  };
  struct Case {
    const Format& format;
    std::string text, expected;
  };
  const std::string number_hint = "; write a decimal, pi, or a product/quotient like -5*pi/6";
  const Case cases[] = {
      {formats[0], replaced(description, "mass: 1.0", "mass: .inf"),
       ":3: body.mass: expected a finite number, found '.inf'" + number_hint},
      {formats[0], replaced(description, "mass: 1.0", "mass: [1]"),
       ":3: body.mass: expected a number, found a list of 1"},
      {formats[1], replaced(scenario, "period: 25", "period: 1e999"),
       ":4: references.v_x.period: expected a finite number, found '1e999'" + number_hint},
      {formats[1], replaced(scenario, "period: 25", "perod: 25"),
       ":4: references.v_x: expected one of offset, amplitude, period, phase, found unknown key "
       "'perod'; did you mean 'period'?"},
      {formats[2], replaced(gains, "k1: 3", "k1: .nan"),
       ":1: k1: expected a finite number, found '.nan'" + number_hint},
      {formats[2], replaced(gains, "k2: 10", "k2: {a: 1}"),
       ":3: k2: expected a number, found a map"},
      {formats[3], replaced(job, "[1, 10]", "[1, -.inf]"),
       ":5: vary.k1[1]: expected a finite number, found '-.inf'" + number_hint},
      {formats[3], replaced(job, "[1, 10]", "[1, 10*pi]"), "(no error)"},  // one number syntax
      {formats[3], replaced(job, "{seeds: [1]}", "{seeds: [1], duraton: 3}"),
       ":3: training: expected one of seeds, duration, found unknown key 'duraton'; did you mean "
       "'duration'?"},
  };
  for (const Case& c : cases) {
    INFO(c.format.name << ": " << c.text);
    const std::string bad = write_temp(std::string(c.format.name) + "_case.yaml", c.text);
    std::string got = "(no error)";
    try {
      c.format.load(bad);
    } catch (const ars::io::InputError& e) {
      got = std::string(e.what()).substr(bad.size());
      CHECK(std::regex_match(std::string(e.what()), kFormat));
    }
    CHECK(got == c.expected);
  }
}

TEST_CASE("each format still throws its own error type", "[io][yaml][formats]") {
  const std::string bad = write_temp("typed.yaml", "bogus: 1\n");
  CHECK_THROWS_AS(ars::gen::load_description(bad), ars::gen::DescriptionError);
  CHECK_THROWS_AS(ars::sim::load_scenario(bad), ars::sim::ScenarioError);
  CHECK_THROWS_AS(ars::sim::load_gains(bad), ars::sim::ScenarioError);
  CHECK_THROWS_AS(ars::tune::load_job(bad), ars::tune::JobError);
}

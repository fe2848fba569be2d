// Scenario files: the shipped ones load; bad ones fail with one line naming the file, the line,
// the key, what was expected and what was found.
#include "helpers.hpp"
#include "sim/scenario.hpp"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

using namespace ars::sim;
using ars::sim::testing::error_of;

namespace {
const char* kMinimal =
    "name: t\n"
    "duration: 1\n"
    "references:\n"
    "  v_x: {amplitude: 0.5, period: 25}\n";
}  // namespace

TEST_CASE("the shipped scenarios load with the paper's settings", "[scenario]") {
  const Scenario fig2 = load_scenario(ARS_SOURCE_DIR "/scenarios/fig2_velocity_ideal.yaml");
  CHECK(fig2.duration == 50);
  CHECK(fig2.control_rate == 1000);
  CHECK(fig2.camera_rate == 25);
  CHECK(fig2.model_error == 0);
  CHECK(fig2.events.empty());
  CHECK(fig2.gains_preset == "paper_velocity_control");
  CHECK(fig2.gains.inner.K_r == ars::runtime::Gains::paper_velocity_control().inner.K_r);
  const Scenario fig3 = load_scenario(ARS_SOURCE_DIR "/scenarios/fig3_velocity_robust.yaml");
  CHECK(fig3.model_error == 0.3);
  REQUIRE(fig3.events.size() == 1);
  CHECK(fig3.events[0].time == 9);
  CHECK(fig3.events[0].mass == 0.15);
  CHECK(fig3.references.q_dot.size() == 5);
}

TEST_CASE("a minimal scenario takes the documented defaults", "[scenario]") {
  const Scenario s = parse_scenario(kMinimal, "x.yaml");
  CHECK(s.model == "reference");
  CHECK(s.seed == 1);
  CHECK(s.references.v_W[0].at(25.0 / 4) == Approx(0.5));
  CHECK(s.references.v_W[1].at(3.0) == 0);
  CHECK(s.q0.size() == 5);
  CHECK(s.integral);
}

TEST_CASE("scenario errors are one line: file:line: key: expected ..., found ...", "[scenario]") {
  CHECK(error_of(std::string(kMinimal) + "speed: 3\n") ==
        "x.yaml:5: (top level): expected one of name, description, model, model_library, "
        "duration, seed, rates, "
        "controller, initial, references, noise, model_error, events, limits, metrics, integral, "
        "visual_servo, plant, flip, physical_limits, payload_estimator, "
        "found unknown key 'speed'; did you mean 'seed'?");
  CHECK(error_of("name: t\nduration: -1\nreferences: {}\n") ==
        "x.yaml:2: duration: expected a value > 0 s, found -1");
  CHECK(error_of("name: t\nduration: 1\nreferences:\n  v_z: {amplitude: 0.3, period: fast}\n") ==
        "x.yaml:4: references.v_z.period: expected a finite number, found 'fast'; write a "
        "decimal, pi, or a product/quotient like -5*pi/6");
  CHECK(
      error_of("name: t\nduration: 1\nreferences:\n  q_dot: [{amplitude: 1, period: 2}]\n") ==
      "x.yaml:4: references.q_dot: expected a list of 5 joint-rate references, found a list of 1");
  CHECK(error_of("name: t\nduration: 1\nmodel: z9\nreferences: {}\n") ==
        "x.yaml:3: model: expected a model built into ars (reference, reference_quat) or one "
        "loaded with "
        "model_library: PATH, found 'z9'");
  CHECK(error_of("duration: 1\nreferences: {}\n") ==
        "x.yaml:1: name: expected a string (required), found none");
  CHECK(error_of(std::string(kMinimal) + "rates: {control: 1000, camera: 30}\n") ==
        "x.yaml: rates.camera: expected a rate dividing rates.control = 1000 Hz, found 30 Hz");
  CHECK(error_of(std::string(kMinimal) + "controller: {gains: {preset: fast}}\n") ==
        "x.yaml:5: controller.gains.preset: expected one of paper_velocity_control, "
        "paper_visual_servo, found 'fast'");
  CHECK(error_of(std::string(kMinimal) +
                 "controller: {gains: {preset: paper_velocity_control, K_r: [1, 2]}}\n") ==
        "x.yaml: controller.gains.inner.K_r: expected 8 entries (3 + 5 joints), found 2");
  CHECK(error_of(std::string(kMinimal) + "controller: {camera_rpy: [0, pi, 0]}\n") ==
        "x.yaml:5: controller.camera_rpy: expected no camera mounting here: it is the model's "
        "(its description's camera: key); remove this key");
  CHECK(error_of(std::string(kMinimal) + "noise: {velocity: -0.1}\n") ==
        "x.yaml:5: noise.velocity: expected a value >= 0 m/s, found -0.1");
  CHECK(error_of(std::string(kMinimal) + "model_error: {fraction: 1.5}\n") ==
        "x.yaml:5: model_error.fraction: expected a fraction in [0, 1), found '1.5'");
  CHECK_THAT(
      error_of("name: [\n"),
      Catch::StartsWith("x.yaml:") && Catch::Contains("expected valid YAML, found a syntax error"));
  CHECK_THROWS_WITH(load_scenario("/nonexistent.yaml"),
                    "/nonexistent.yaml: expected a readable scenario file, found none");
}

TEST_CASE("a gains file (what ars tune writes) loads, and its errors name file, line and key",
          "[scenario][gains]") {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(ARS_BINARY_DIR) / "test-gains";  // this build's, not a shared /tmp
  fs::create_directories(dir);
  const fs::path good = dir / "gains.yaml";
  std::ofstream(good) << "{k1: 4.5, alpha1: 2, k2: 11, alpha2: 3.5,\n"
                         " K_r: [1, 2, 3, 4, 5, 6, 7, 8], alpha_r: [0, 0, 0, 1, 1, 1, 1, 1]}\n";
  const ars::runtime::Gains g = load_gains(good.string());
  CHECK(g.outer.k1 == 4.5);
  CHECK(g.outer.alpha1 == 2);
  CHECK(g.outer.k2 == 11);
  CHECK(g.outer.alpha2 == 3.5);
  REQUIRE(g.inner.K_r.size() == 8);
  CHECK(g.inner.K_r(7) == 8);
  CHECK(g.inner.alpha_r(3) == 1);
  CHECK(g.check(5).empty());

  const fs::path bad = dir / "bad_gains.yaml";
  std::ofstream(bad)
      << "k1: 4.5\nalpha1: 2\nk2: 11\nalpha2: 3.5\nK_r: [1, 2]\nalpha_r: [0]\nkp: 3\n";
  try {
    load_gains(bad.string());
    FAIL("a gains file with an unknown key loaded");
  } catch (const ScenarioError& e) {
    CHECK_THAT(e.what(), Catch::Matchers::Contains("bad_gains.yaml:"));
    CHECK_THAT(e.what(), Catch::Matchers::Contains("unknown key 'kp'"));
  }
  CHECK_THROWS_WITH(load_gains((dir / "missing.yaml").string()),
                    Catch::Matchers::Contains("missing.yaml: expected a readable gains file"));
}

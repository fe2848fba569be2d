// Job files: the shipped one loads; bad ones fail with one line naming the file, the line, the
// key, what was expected and what was found. The tuned scenario copy reads back with its gains.
#include "sim/tune/job.hpp"
#include "sim/tune/report.hpp"
#include "sim/tune/stability_bound.hpp"
#include "sim/scenario.hpp"

#include "support/job_errors.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace ars::tune;
using ars::test::error_of;
using Catch::Matchers::Contains;

namespace {

const std::string kScenario = ARS_SOURCE_DIR "/scenarios/fig3_velocity_robust.yaml";

std::string job(const std::string& extra, const std::string& vary = "{k1: [1, 10]}") {
  return "name: t\n"
         "scenarios: [" +
         kScenario +
         "]\n"
         "training: {seeds: [1, 2]}\n"
         "held_out: {seeds: [3]}\n"
         "vary: " +
         vary + "\n" + extra;
}

}  // namespace

TEST_CASE("the shipped tuning job loads", "[job]") {
  const Job j = load_job(ARS_SOURCE_DIR "/jobs/tune_fig3.yaml");
  CHECK(j.name == "tune_fig3");
  REQUIRE(j.scenarios.size() == 1);
  CHECK(j.scenarios[0].name == "fig3_velocity_robust");
  CHECK(j.scenarios[0].model_error == 0.3);
  CHECK(j.training_seeds.size() >= 2);
  CHECK(j.held_out_seeds.size() >= 4);
  CHECK(j.margin > 0);
  CHECK(j.variables.size() >= 4);
  CHECK(j.variables[0].name() == "k1");
  CHECK(j.start.outer.k1 == 3);  // the paper's velocity-control gains
  // The workspace's joint box is the model's own limits (its kernel table), q1..q5.
  const std::vector<JointRange> joints = joint_ranges(ars::sim::find_model(j.scenarios[0].model));
  REQUIRE(joints.size() == 5);
  CHECK(joints[0].name == "q1");
  CHECK(joints[1].upper == Approx(M_PI / 3));
}

TEST_CASE("gain names parse and print back", "[job]") {
  for (const char* name : {"k1", "alpha1", "k2", "alpha2", "K_r[0]", "alpha_r[7]"}) {
    const auto v = GainVariable::parse(name);
    REQUIRE(v);
    CHECK(v->name() == name);
  }
  CHECK_FALSE(GainVariable::parse("K_r"));
  CHECK_FALSE(GainVariable::parse("K_r[x]"));
  CHECK_FALSE(GainVariable::parse("k3"));
  // Scales of several entries: i < j.
  for (const char* name : {"K_r[3:7]", "alpha_r[0:2]"}) {
    const auto v = GainVariable::parse(name);
    REQUIRE(v);
    CHECK(v->group());
    CHECK(v->name() == name);
  }
  for (const char* name : {"K_r[3:3]", "K_r[4:3]", "K_r[:3]", "K_r[3:]", "alpha_r[3:x]"})
    CHECK_FALSE(GainVariable::parse(name));
}

TEST_CASE("a scale of K_r entries multiplies the starting values, the warm start's if given",
          "[job]") {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(ARS_BINARY_DIR) / "tests" / "tune_scale_job";
  fs::create_directories(dir);
  // The scenario's joints: K_r 1000, alpha_r 2500 (the paper's); the warm start's K_r differ.
  std::ofstream(dir / "initial.yaml")
      << "{k1: 3, alpha1: 5, k2: 10, alpha2: 5, K_r: [10, 10, 10, 700, 800, 900, 1000, 1100], "
         "alpha_r: [5, 5, 5, 2500, 2500, 2500, 2500, 2500]}\n";
  const std::string vary = "\n  K_r[3:7]: [0.5, 2]\n  alpha_r[3:7]: [0.1, 10]";
  SECTION("from the scenario's gains") {
    const Job j = parse_job(job("", vary), "j.yaml");
    REQUIRE(j.variables.size() == 2);
    const GainVariable& K = j.variables[0];
    CHECK(K.name() == "K_r[3:7]");
    CHECK(K.get(j.start) == 1);
    GainSet g = j.start;
    K.set(g, 1.5);
    for (int i = 3; i <= 7; ++i) CHECK(g.inner.K_r(i) == 1.5 * j.start.inner.K_r(i));
    for (int i = 0; i < 3; ++i) CHECK(g.inner.K_r(i) == j.start.inner.K_r(i));
    CHECK(g.inner.alpha_r == j.start.inner.alpha_r);
    CHECK(K.get(g) == 1.5);
  }
  SECTION("from a warm start: its entries are the reference") {
    const Job j = parse_job(job("initial: " + (dir / "initial.yaml").string() + "\n", vary),
                            (dir / "j.yaml").string());
    REQUIRE(j.initial);
    const GainVariable& K = j.variables[0];
    CHECK(K.get(*j.initial) == 1);
    CHECK(j.initial->inner.K_r(5) == 900);
    GainSet g = *j.initial;
    K.set(g, 2);
    CHECK(g.inner.K_r(3) == 1400);
    CHECK(g.inner.K_r(7) == 2200);
    // The comparisons stay against the scenario's gains: its K_r of 1000 is 1000 / 700 of the
    // reference's first entry.
    CHECK(K.get(j.start) == Approx(1000.0 / 700));
  }
  SECTION("an entry in a scale and on its own is an error") {
    CHECK(error_of(job("", "\n  K_r[3:7]: [0.5, 2]\n  K_r[5]: [100, 2000]")) ==
          "j.yaml:7: vary.K_r[5]: expected each gain once, found entry 5 in both K_r[3:7] and "
          "K_r[5]");
    CHECK(error_of(job("", "\n  K_r[3:8]: [0.5, 2]")) ==
          "j.yaml:6: vary.K_r[3:8]: expected an index in [0, 7] (3 + 5 joints), found 8");
    // alpha_r's entries are other gains.
    CHECK_NOTHROW(
        parse_job(job("", "\n  K_r[3:7]: [0.5, 2]\n  alpha_r[5]: [100, 2000]"), "j.yaml"));
  }
}

TEST_CASE("job errors are one line: file:line: key: expected, found", "[job]") {
  CHECK(error_of(job("bogus: 1\n")) ==
        "j.yaml:6: (top level): expected one of name, description, scenarios, training, "
        "held_out, cost, specs, vary, initial, stability, inner_stability, validation, ipopt, "
        "gradient, "
        "found "
        "unknown key 'bogus'");
  CHECK(error_of(job("", "{k3: [1, 2]}")) ==
        "j.yaml:5: vary.k3: expected one of k1, alpha1, k2, alpha2, K_r[i], alpha_r[i], "
        "K_r[i:j], alpha_r[i:j] (scales), lambda_max, lambda_min, beta, error_half, floor, "
        "limit_margin, position_anchor (the "
        "visual servo's), found 'k3'");
  // Block style (in a flow map a bracketed name needs quotes: {"K_r[8]": [1, 2]}).
  CHECK(error_of(job("", "\n  k1: [1, 2]\n  K_r[8]: [1, 2]")) ==
        "j.yaml:7: vary.K_r[8]: expected an index in [0, 7] (3 + 5 joints), found 8");
  CHECK(error_of(job("", "{\"alpha_r[8]\": [1, 2]}")) ==
        "j.yaml:5: vary.alpha_r[8]: expected an index in [0, 7] (3 + 5 joints), found 8");
  CHECK(error_of(job("", "{k1: [0, 2]}")) ==
        "j.yaml:5: vary.k1: expected bounds 0 < lower < upper (the tuner works on log(gain); a "
        "gain held fixed is set in the scenario's gains, not in vary), found [0, 2]");
  CHECK(error_of(job("", "{k1: 3}")) == "j.yaml:5: vary.k1: expected a list, found '3'");
  CHECK(error_of(job("stability: {margin: 1.5}\n")) ==
        "j.yaml:6: stability.margin: expected a margin in [0, 0.99], found 1.5");
  CHECK(error_of(job("gradient: {scheme: backward}\n")) ==
        "j.yaml:6: gradient.scheme: expected central or forward, found 'backward'");
  CHECK(error_of("name: t\nscenarios: [" + kScenario +
                 "]\ntraining: {seeds: [1, 2]}\nheld_out: {seeds: [2]}\nvary: {k1: [1, 2]}\n") ==
        "j.yaml:4: held_out.seeds: expected seeds the training never sees, found 2 in "
        "training.seeds too");
  CHECK(error_of("name: t\nscenarios: [" + kScenario + "]\nvary: {k1: [1, 2]}\n") ==
        "j.yaml:1: training: expected the training seeds (required), found none");
  // A scenario's own error comes through as the scenario file's message.
  CHECK_THROWS_WITH(parse_job("name: t\nscenarios: [/nonexistent.yaml]\n", "j.yaml"),
                    Contains("/nonexistent.yaml: expected a readable scenario file"));
}

TEST_CASE("the tuned scenario copy keeps the file and reads back with the tuned gains", "[job]") {
  std::ifstream in(kScenario);
  std::stringstream text;
  text << in.rdbuf();
  ars::runtime::Gains g = ars::runtime::Gains::paper_velocity_control();
  g.outer.k1 = 3.1415926535897931;
  g.inner.alpha_r(7) = 12345.678901234567;
  const std::string out = tuned_scenario_text(text.str(), "x_tuned.yaml", g, "tuned copy\nline 2");
  CHECK(out.rfind("# tuned copy\n# line 2\n", 0) == 0);
  CHECK_THAT(out, Contains("# The paper's Fig. 3"));          // comments kept
  CHECK_THAT(out, Contains("model_error: {fraction: 0.3}"));  // the rest unchanged
  CHECK_THAT(out, Contains("k1: 3.141592653589793"));
  const ars::sim::Scenario s = ars::sim::parse_scenario(out, "x_tuned.yaml");
  CHECK(s.gains.outer.k1 == g.outer.k1);
  CHECK(s.gains.inner.alpha_r == g.inner.alpha_r);
  CHECK(s.gains_preset.empty());
  // A block-style gains map is replaced too.
  const std::string block =
      "name: b\nduration: 1\ncontroller:\n  gains:\n    preset: paper_velocity_control\n"
      "    k1: 4\n  min_thrust: 0.1\nreferences:\n  v_x: {amplitude: 0.5, period: 25}\n";
  const ars::sim::Scenario b =
      ars::sim::parse_scenario(tuned_scenario_text(block, "b.yaml", g, "h"), "b.yaml");
  CHECK(b.gains.outer.k1 == g.outer.k1);
  CHECK(b.min_thrust == 0.1);
}

TEST_CASE("the cost's aggregation, weights, effort and draws as a seed range", "[job]") {
  const Job j =
      parse_job("name: t\nscenarios: [" + kScenario +
                    "]\ntraining: {seeds: {first: 200, count: 32}}\nheld_out: {seeds: [3]}\n"
                    "vary: {k1: [1, 10]}\ncost: {aggregate: cvar, cvar_tail: 0.2, weights: [2], "
                    "normalise: true, effort: 1e-6}\ninner_stability: {rounds: 5}\n"
                    "validation: {seeds: {first: 900, count: 2}, max_rotor_saturation: 0.05}\n",
                "j.yaml");
  REQUIRE(j.training_seeds.size() == 32);
  CHECK(j.training_seeds.front() == 200);
  CHECK(j.training_seeds.back() == 231);
  CHECK(j.cost.aggregate == CostOptions::Aggregate::cvar);
  CHECK(j.cost.cvar_tail == 0.2);
  CHECK(j.cost.weights == std::vector<double>{2});
  CHECK(j.cost.normalise);
  CHECK(j.cost.effort == 1e-6);
  CHECK(j.inner_rounds == 5);
  CHECK(j.validation.max_rotor_saturation == 0.05);
  CHECK_THAT(error_of(job("cost: {aggregate: median}\n")),
             Contains("j.yaml:6: cost.aggregate: expected mean, worst or cvar, found 'median'"));
  CHECK_THAT(error_of(job("cost: {aggregate: cvar, cvar_tail: 0}\n")),
             Contains("cost.cvar_tail: expected a tail fraction in (0, 1], found 0"));
  CHECK_THAT(error_of(job("cost: {weights: [1, 2]}\n")),
             Contains("cost.weights: expected one weight per scenario (1), found 2"));
  CHECK_THAT(error_of(job("cost: {weights: [0]}\n")),
             Contains("cost.weights: expected weights with a positive sum"));
}

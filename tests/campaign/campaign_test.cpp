// The campaign layer: the campaign file and its one-line errors, the sweep against runs made by
// hand, the statistics against values computed independently, byte-identical outputs for any
// number of threads, and resuming from a journal.
#include "sim/campaign/campaign.hpp"
#include "sim/campaign/run.hpp"
#include "sim/campaign/spec.hpp"
#include "sim/metrics.hpp"
#include "sim/simulation.hpp"

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace fs = std::filesystem;
using namespace ars::campaign;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path fresh(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("ars_campaign_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// A campaign over the Fig. 3 scenario, shortened to 10 s (the grasp at 9 s), in `dir`.
std::string fig3_campaign(const std::string& extra_axes = "") {
  return "name: short_fig3\n"
         "scenario: " ARS_SOURCE_DIR
         "/scenarios/fig3_velocity_robust.yaml\n"
         "seeds: [4, 2]\n"
         "sweep:\n  mode: grid\n  axes:\n"
         "    - {key: duration, values: [10]}\n"
         "    - {key: \"events[0].payload_mass\", values: [0.05, 0.3]}\n" +
         extra_axes + "criterion:\n  - {metric: event0_v_z_recovery_s, below: 0.5}\n";
}

std::string error_of(const std::string& text) {
  try {
    parse_campaign(text, "c.yaml");
  } catch (const CampaignError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST_CASE("the Wilson interval and the quantiles match values computed by hand", "[campaign]") {
  // Wilson 95%: 0 of 10 -> [0, 0.2775]; 5 of 10 -> [0.2366, 0.7634]; 10 of 10 -> [0.7225, 1]
  // (z = 1.96; e.g. Newcombe 1998, table I lists 0.2366-0.7634 for 5/10).
  auto [a0, b0] = wilson_interval(0, 10);
  CHECK(a0 == 0);
  CHECK(b0 == Approx(0.27753).epsilon(1e-4));
  auto [a5, b5] = wilson_interval(5, 10);
  CHECK(a5 == Approx(0.23659).epsilon(1e-4));
  CHECK(b5 == Approx(0.76341).epsilon(1e-4));
  auto [a10, b10] = wilson_interval(10, 10);
  CHECK(a10 == Approx(0.72247).epsilon(1e-4));
  CHECK(b10 == Approx(1.0));
  // numpy.quantile([1, 2, 3, 4], [0.25, 0.5, 0.95]) = [1.75, 2.5, 3.85]
  const std::vector<double> v = {1, 2, 3, 4};
  CHECK(quantile(v, 0.25) == Approx(1.75));
  CHECK(quantile(v, 0.5) == Approx(2.5));
  CHECK(quantile(v, 0.95) == Approx(3.85));
  CHECK(std::isnan(quantile({}, 0.5)));
}

TEST_CASE("a campaign file's bad input is one line naming the file, the line and the key",
          "[campaign]") {
  const std::string head = "scenario: " ARS_SOURCE_DIR "/scenarios/fig3_velocity_robust.yaml\n";
  const std::string crit = "criterion: [{metric: worst_rms_fraction, below: 0.02}]\n";
  CHECK(error_of(head + "seeds: []\n" + crit) ==
        "c.yaml:2: seeds: expected at least one seed, found a list of 0");
  CHECK(error_of(head + "seeds: {first: 5, last: 2}\n" + crit) ==
        "c.yaml:2: seeds.last: expected a last seed >= first = 5, found '2'");
  CHECK(error_of(head + "seeds: [1, 1]\n" + crit) ==
        "c.yaml:2: seeds: expected each seed once, found 1 twice, found a list of 2");
  CHECK(error_of(head + "sedes: [1]\n" + crit) ==
        "c.yaml:2: (top level): expected one of name, scenario, seeds, sweep, criterion, plots, "
        "found unknown key 'sedes'");
  const std::string seeds = "seeds: [1]\n";
  // A key the scenario does not have.
  CHECK(error_of(head + seeds + crit + "sweep: {axes: [{key: noise.scale, values: [1, 2]}]}\n") ==
        "c.yaml:4: sweep: expected values the scenario " ARS_SOURCE_DIR
        "/scenarios/fig3_velocity_robust.yaml accepts, found noise.scale = 1: noise: expected one "
        "of attitude, angular_velocity, velocity, joint_angle, joint_rate, found unknown key "
        "'scale'");
  // A value the scenario's check rejects.
  CHECK(error_of(head + seeds + crit +
                 "sweep: {axes: [{key: model_error.fraction, values: [0.1, 1.5]}]}\n") ==
        "c.yaml:4: sweep: expected values the scenario " ARS_SOURCE_DIR
        "/scenarios/fig3_velocity_robust.yaml accepts, found model_error.fraction = 1.5: "
        "model_error.fraction: expected a fraction in [0, 1), found '1.5'");
  CHECK(
      error_of(head + seeds + crit + "sweep: {axes: [{key: \"events[3].time\", values: [1]}]}\n") ==
      "c.yaml:4: sweep.axes[0].key: 'events[3].time': expected a list with an element [3] in "
      "the scenario, found a list of 1");
  CHECK(
      error_of(head + seeds + "criterion: [{metric: rms_v_w, below: 1}]\n")
          .rfind(
              "c.yaml:3: criterion[0].metric: expected a metric of this scenario's runs (diverged, "
              "end_time_s, worst_rms_fraction, rms_v_x,",
              0) == 0);
  CHECK(error_of(head + seeds + crit +
                 "sweep: {mode: grid, axes: [{key: duration, uniform: [1, 2]}]}\n") ==
        "c.yaml:4: sweep.axes[0].uniform: expected values: [...] with mode grid, found uniform");
  CHECK(error_of(head + seeds) ==
        "c.yaml:1: criterion: expected a list of {metric: NAME, below: X} or {metric: NAME, "
        "above: X} (required), found none");
}

TEST_CASE("each run of a sweep is the scenario with the swept values, run alone", "[campaign]") {
  const Campaign c = parse_campaign(fig3_campaign(), "c.yaml");
  REQUIRE(c.runs() == 4);
  REQUIRE(c.points.size() == 2);
  CHECK(c.point_values[1] == std::vector<std::string>{"10", "0.3"});
  CHECK(c.seed_of(3) == 2);
  // Run 3: point 1 (0.3 kg), seed 2, set by hand on the scenario file's own reading.
  ars::sim::Scenario by_hand =
      ars::sim::load_scenario(ARS_SOURCE_DIR "/scenarios/fig3_velocity_robust.yaml");
  by_hand.duration = 10;
  by_hand.events.at(0).mass = 0.3;
  by_hand.seed = 2;
  ars::sim::Simulation sim(by_hand);
  sim.run();
  const ars::sim::Summary summary = ars::sim::compute_summary(sim);
  const RunRecord r = run_one(c, 3);
  const auto metrics = run_metrics(summary, sim.outcome());
  REQUIRE(metrics.size() == r.values.size());
  for (size_t i = 0; i < metrics.size(); ++i) {
    INFO(metrics[i].first);
    CHECK((metrics[i].second == r.values[i] ||
           (std::isnan(metrics[i].second) && std::isnan(r.values[i]))));
  }
  CHECK(r.passed ==
        (!sim.outcome().diverged && summary.events.at(0).channels.at(2).recovery_time < 0.5));
  // The record's text gives the run back bit for bit.
  const RunRecord back = from_text(to_text(r), c.metrics.size());
  CHECK(std::memcmp(back.values.data(), r.values.data(), r.values.size() * sizeof(double)) == 0);
  CHECK(back.seed == r.seed);
  CHECK(back.passed == r.passed);
}

TEST_CASE("random draws are fixed by the sweep seed and stay inside their ranges", "[campaign]") {
  const std::string text =
      "scenario: " ARS_SOURCE_DIR
      "/scenarios/fig3_velocity_robust.yaml\nseeds: [1]\n"
      "criterion: [{metric: worst_rms_fraction, below: 0.02}]\n"
      "sweep: {mode: random, draws: 5, seed: 7, axes: [{key: model_error.fraction, uniform: "
      "[0.1, 0.2]}, {key: noise_scale, values: [0, 3]}]}\n";
  const Campaign a = parse_campaign(text, "c.yaml"), b = parse_campaign(text, "c.yaml");
  REQUIRE(a.points.size() == 5);
  const ars::sim::Scenario base =
      ars::sim::load_scenario(ARS_SOURCE_DIR "/scenarios/fig3_velocity_robust.yaml");
  for (size_t p = 0; p < 5; ++p) {
    CHECK(a.point_values[p] == b.point_values[p]);
    CHECK(a.points[p].model_error >= 0.1);
    CHECK(a.points[p].model_error <= 0.2);
    CHECK(a.points[p].model_error == std::stod(a.point_values[p][0]));
    const double f = std::stod(a.point_values[p][1]);
    CHECK((f == 0 || f == 3));
    CHECK(a.points[p].noise.velocity == f * base.noise.velocity);
  }
  CHECK(a.fingerprint == b.fingerprint);
  std::string other = text;
  other.replace(other.find("seed: 7"), 7, "seed: 8");
  CHECK(parse_campaign(other, "c.yaml").point_values != a.point_values);
}

TEST_CASE("the outputs are byte-identical for 1 and 2 threads and after a resume", "[campaign]") {
  const Campaign c = parse_campaign(fig3_campaign(), "c.yaml");
  const fs::path d = fresh("threads");
  Options one, two;
  one.out = (d / "one").string(), one.threads = 1;
  two.out = (d / "two").string(), two.threads = 2;
  const Result r1 = run(c, one);
  const Result r2 = run(c, two);
  REQUIRE(r1.complete);
  CHECK(r2.threads == 2);
  for (const char* f : {"runs.csv", "summary.json", "journal.tsv"}) {
    INFO(f);
    CHECK(slurp(d / "one" / f) == slurp(d / "two" / f));
  }
  // The summary's statistics are those of runs.csv's rows.
  size_t passed = 0;
  for (const RunRecord& r : r1.runs) passed += r.passed;
  CHECK(r1.passed == passed);
  CHECK_THAT(slurp(d / "one" / "summary.json"),
             Catch::Contains(fmt::format("\"passed\": {}", passed)));

  // An interrupted campaign: the header, two runs and a torn third line.
  const std::string journal = slurp(d / "one" / "journal.tsv");
  size_t cut = 0;
  for (int lines = 0; lines < 3; ++lines) cut = journal.find('\n', cut) + 1;
  fs::create_directories(d / "resumed");
  std::ofstream(d / "resumed" / "journal.tsv", std::ios::binary)
      << journal.substr(0, cut) + journal.substr(cut, 9);
  Options resume;
  resume.out = (d / "resumed").string(), resume.threads = 2, resume.resume = true;
  const Result r3 = run(c, resume);
  CHECK(r3.resumed == 2);
  REQUIRE(r3.complete);
  for (const char* f : {"runs.csv", "summary.json", "journal.tsv"}) {
    INFO(f);
    CHECK(slurp(d / "one" / f) == slurp(d / "resumed" / f));
  }
  // A journal of another campaign is refused.
  const Campaign other =
      parse_campaign(fig3_campaign("    - {key: model_error.fraction, values: [0.1]}\n"), "c.yaml");
  CHECK_THROWS_WITH(run(other, resume), Catch::Contains("--resume: expected the journal of this "
                                                        "campaign"));
  fs::remove_all(d);
}

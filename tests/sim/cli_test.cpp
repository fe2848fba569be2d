// The `ars sim` command line: outputs, exit codes and its one-line errors.
#include "runtime/gains.hpp"
#include "support/command.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>
#include <sys/wait.h>

namespace fs = std::filesystem;

namespace {
const std::string kArs = ARS_BINARY_DIR "/bin/ars";

using Result = ars::test::CommandResult;
using ars::test::slurp;
Result run(const std::string& args, const fs::path& dir) {
  return ars::test::run_command(kArs + " " + args, dir);
}
fs::path fresh(const std::string& name) {
  return ars::test::fresh_folder(fs::path(ARS_BINARY_DIR) / "test-cli", name);
}
void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }
}  // namespace

TEST_CASE("ars sim writes the log, the summary and says what it did", "[cli]") {
  const fs::path d = fresh("ok");
  write(d / "s.yaml",
        "name: short\nduration: 0.5\nreferences:\n  v_x: {amplitude: 0.2, period: 10}\n");
  const Result r =
      run("sim " + (d / "s.yaml").string() + " --out " + (d / "out").string() + " --no-plots", d);
  CHECK(r.status == 0);
  CHECK_THAT(r.out, Catch::Contains("ars sim short: 0.5 s simulated"));
  const std::string csv = slurp(d / "out" / "log.csv");
  CHECK_THAT(csv, Catch::Contains("\nt [s],v_ref_x_W [m/s],"));
  CHECK_THAT(csv, Catch::Contains("# seeds: scenario 1, noise "));
  CHECK_THAT(slurp(d / "out" / "summary.json"), Catch::Contains("\"diverged\": false"));
  // No temporary left behind by the atomic writes.
  for (const auto& e : fs::directory_iterator(d / "out"))
    CHECK(e.path().filename().string().find(".tmp") == std::string::npos);
}

TEST_CASE("a bad scenario file is one line on stderr and exit status 2", "[cli]") {
  const fs::path d = fresh("bad");
  write(d / "s.yaml", "name: x\nduration: 1\nreferences:\n  v_x: {amplitude: 1, perod: 3}\n");
  const Result r = run("sim " + (d / "s.yaml").string() + " --out " + (d / "out").string(), d);
  CHECK(r.status == 2);
  CHECK(r.err == "ars sim: " + (d / "s.yaml").string() +
                     ":4: references.v_x: expected one of offset, amplitude, period, phase, "
                     "found unknown key 'perod'; did you mean 'period'?\n");
  CHECK(run("simulate", d).status == 2);
}

TEST_CASE("a diverging run exits 3 and keeps its log", "[cli]") {
  const fs::path d = fresh("diverge");
  write(d / "s.yaml",
        "name: d\nduration: 5\nreferences:\n  v_x: {offset: 4}\nlimits: {max_tilt: 0.2}\n");
  const Result r = run(
      "sim " + (d / "s.yaml").string() + " --out " + (d / "out").string() + " --no-plots --quiet",
      d);
  CHECK(r.status == 3);
  CHECK_THAT(r.err,
             Catch::Contains("diverged at t = ") && Catch::Contains("|pitch| beyond the limit"));
  CHECK_THAT(slurp(d / "out" / "log.csv"), Catch::Contains("# diverged at t = "));
  CHECK_THAT(slurp(d / "out" / "summary.json"), Catch::Contains("\"diverged\": true"));
}

TEST_CASE("ars campaign runs seeds in parallel, its bad input is one line and exit 2", "[cli]") {
  const fs::path d = fresh("campaign");
  // A short Fig. 4 run over 2 seeds.
  ars::test::write_short_scenario(d / "short.yaml", "fig4_visual_servo_ideal", "2");
  const Result ok = run("campaign " + (d / "short.yaml").string() + " --seeds 2 --jobs 2 --out " +
                            (d / "out").string(),
                        d);
  INFO(ok.err);
  CHECK(ok.status == 0);
  CHECK(ok.out.find("of 2 runs pass") != std::string::npos);
  CHECK(fs::exists(d / "out" / "summary.json"));
  CHECK(fs::exists(d / "out" / "runs.csv"));
  CHECK(slurp(d / "out" / "summary.json").find("\"success_rate\"") != std::string::npos);
  // The campaign's summary is JSON whose counts agree with its runs.csv and its stdout.
  const nlohmann::json c = nlohmann::json::parse(slurp(d / "out" / "summary.json"));
  CHECK(c.at("all").at("runs") == 2);
  CHECK(c.at("seeds") == nlohmann::json::array({1, 2}));
  REQUIRE(c.at("points").size() == 1);
  const std::string csv = slurp(d / "out" / "runs.csv");
  CHECK(std::count(csv.begin(), csv.end(), '\n') == 3);  // header and two seeds
  int passed = 0;  // runs.csv: run, point, seed, status, passed, ... (no sweep axes)
  std::istringstream rows(csv);
  std::string row;
  std::getline(rows, row);
  CHECK_THAT(row, Catch::StartsWith("run,point,seed,status,passed,"));
  while (std::getline(rows, row)) {
    std::vector<std::string> fields;
    std::istringstream cells(row);
    for (std::string cell; fields.size() < 5 && std::getline(cells, cell, ',');)
      fields.push_back(cell);
    REQUIRE(fields.size() == 5);
    passed += fields[4] == "1" ? 1 : 0;
  }
  CHECK(c.at("all").at("passed") == passed);
  CHECK(c.at("points")[0].at("passed") == passed);
  CHECK(c.at("all").at("success_rate").get<double>() == passed / 2.0);
  CHECK_THAT(ok.out, Catch::Contains(std::to_string(passed) + " of 2 runs pass"));

  // A velocity scenario runs too, judged by its worst channel's RMS error.
  ars::test::write_short_scenario(d / "velocity.yaml", "fig2_velocity_ideal", "3");
  const Result velocity = run(
      "campaign " + (d / "velocity.yaml").string() + " --seeds 2 --out " + (d / "v").string(), d);
  INFO(velocity.err);
  CHECK(velocity.status == 0);
  CHECK_THAT(velocity.out,
             Catch::Contains("criterion: not diverged and worst_rms_fraction < 0.02"));
  CHECK_THAT(slurp(d / "v" / "runs.csv"), Catch::Contains(",worst_rms_fraction,rms_v_x,"));

  const Result seeds = run("campaign " + (d / "short.yaml").string() + " --seeds zero --out x", d);
  CHECK(seeds.status == 2);
  CHECK(seeds.err ==
        "ars campaign: --seeds: expected a positive integer (at most 100000), found "
        "'zero'; see ars campaign --help\n");

  const Result reproduce = run("reproduce", d);
  CHECK(reproduce.status == 2);
  CHECK(reproduce.err ==
        "ars reproduce: --out: expected DIR (required), found none; see ars reproduce --help\n");
}

TEST_CASE("ars and every subcommand answer --help with their usage on stdout, exit 0", "[cli]") {
  const fs::path d = fresh("help");
  const Result top = run("--help", d);
  CHECK(top.status == 0);
  CHECK(top.err.empty());
  CHECK_THAT(top.out, Catch::Contains("Usage: ars"));
  for (const char* sub : {"sim", "campaign", "reproduce", "tune"})
    CHECK_THAT(top.out, Catch::Contains(std::string("\n  ") + sub + " "));
  // Each subcommand's own usage, with its options (the spellings the README documents).
  const std::vector<std::pair<std::string, std::vector<std::string>>> usage = {
      {"sim",
       {"SCENARIO", "--out", "--gains", "--no-integral", "--limits", "--no-plots", "--quiet",
        "--library-dir DIR"}},
      {"campaign", {"FILE", "--out", "--seeds", "--jobs", "--resume", "--quiet", "--library-dir"}},
      {"reproduce", {"--out", "--seeds", "--quiet"}},
      {"tune", {"JOB", "--out", "--quiet", "--library-dir"}}};
  for (const auto& [sub, options] : usage) {
    for (const char* help : {" --help", " -h"}) {
      INFO(sub << help);
      const Result r = run(sub + help, d);
      CHECK(r.status == 0);
      CHECK(r.err.empty());
      CHECK_THAT(r.out, Catch::Contains("Usage: ars " + sub + " [OPTIONS]"));
      for (const std::string& o : options) CHECK_THAT(r.out, Catch::Contains(o));
    }
  }
}

TEST_CASE("a bad command line is one line naming the command and the option, exit 2", "[cli]") {
  const fs::path d = fresh("bad-options");
  struct Case {
    std::string args, err;
  };
  const Case cases[] = {
      {"",
       "ars: expected a command (one of sim, campaign, reproduce, tune, identify), found none; see "
       "ars --help"},
      {"simulate",
       "ars: expected one of sim, campaign, reproduce, tune, identify, found unknown command "
       "'simulate'; see ars --help"},
      {"sim s.yaml --out o --bogus",
       "ars sim: expected one of --out, --gains, --no-integral, --limits, --plant-base, "
       "--no-plots, --quiet, --library-dir, found unknown option '--bogus'; see ars sim --help"},
      {"sim --out o",
       "ars sim: SCENARIO: expected FILE (required), found none; see ars sim --help"},
      {"sim s.yaml", "ars sim: --out: expected DIR (required), found none; see ars sim --help"},
      {"sim s.yaml --out", "ars sim: --out: expected DIR, found none; see ars sim --help"},
      {"sim a.yaml b.yaml --out o",
       "ars sim: expected no more arguments, found 'b.yaml'; see ars sim --help"},
      {"campaign s.yaml --out o --jobs 0",
       "ars campaign: --jobs: expected a positive integer (at most 100000), found '0'; see ars "
       "campaign --help"},
      {"reproduce --out o --seeds 2.5",
       "ars reproduce: --seeds: expected a positive integer (at most 100000), found '2.5'; see "
       "ars reproduce --help"},
      {"tune --out o", "ars tune: JOB: expected FILE (required), found none; see ars tune --help"},
  };
  for (const Case& c : cases) {
    INFO("ars " << c.args);
    const Result r = run(c.args, d);
    CHECK(r.status == 2);
    CHECK(r.out.empty());
    CHECK(r.err == c.err + "\n");
  }
  // Nothing was run: no output folder appeared.
  CHECK_FALSE(fs::exists(d / "o"));
}

TEST_CASE("ars-tune is ars tune: the same usage and errors", "[cli]") {
  const fs::path d = fresh("ars-tune");
  const std::string tune = ARS_BINARY_DIR "/bin/ars-tune";
  const int help = std::system(
      (tune + " --help >" + (d / "stdout").string() + " 2>" + (d / "stderr").string()).c_str());
  CHECK(WIFEXITED(help));
  CHECK(WEXITSTATUS(help) == 0);
  CHECK_THAT(slurp(d / "stdout"), Catch::Contains("Usage: ars-tune [OPTIONS] JOB") &&
                                      Catch::Contains("--out DIR") && Catch::Contains("--quiet"));
  const int bad = std::system((tune + " j.yaml --out o --bogus >" + (d / "stdout").string() +
                               " 2>" + (d / "stderr").string())
                                  .c_str());
  CHECK(WIFEXITED(bad));
  CHECK(WEXITSTATUS(bad) == 2);
  CHECK(slurp(d / "stderr") ==
        "ars-tune: expected one of --out, --quiet, --library-dir, found "
        "unknown option '--bogus'; see ars-tune --help\n");
}

TEST_CASE("options keep their spellings: --out=DIR and --out DIR alike", "[cli]") {
  const fs::path d = fresh("equals");
  write(d / "s.yaml",
        "name: eq\nduration: 0.1\nreferences:\n  v_x: {amplitude: 0.2, period: 10}\n");
  const Result r = run(
      "sim " + (d / "s.yaml").string() + " --out=" + (d / "out").string() + " --no-plots --quiet",
      d);
  CHECK(r.status == 0);
  CHECK(fs::exists(d / "out" / "summary.json"));
}

TEST_CASE("summary.json is JSON with the documented keys, values from the run", "[cli][json]") {
  const fs::path d = fresh("json");
  // A name with quotes and a backslash: written escaped, read back the same.
  write(d / "s.yaml",
        "name: 'q\"uo\\te'\nduration: 0.5\nreferences:\n  v_x: {amplitude: 0.2, period: 10}\n"
        "controller: {gains: {preset: paper_velocity_control}}\n");
  REQUIRE(run("sim " + (d / "s.yaml").string() + " --out " + (d / "out").string() +
                  " --no-plots --quiet",
              d)
              .status == 0);
  const nlohmann::json j = nlohmann::json::parse(slurp(d / "out" / "summary.json"));
  CHECK(j.at("scenario") == "q\"uo\\te");
  CHECK(j.at("file") == (d / "s.yaml").string());
  CHECK(j.at("model") == "reference");
  CHECK(j.at("integral_terms") == true);
  const auto paper = ars::runtime::Gains::paper_velocity_control();
  CHECK(j.at("gains").at("preset") == "paper_velocity_control");
  CHECK(j.at("gains").at("k1").get<double>() == paper.outer.k1);
  REQUIRE(j.at("gains").at("K_r").size() == static_cast<size_t>(paper.inner.K_r.size()));
  for (Eigen::Index i = 0; i < paper.inner.K_r.size(); ++i)
    CHECK(j.at("gains").at("K_r")[static_cast<size_t>(i)].get<double>() == paper.inner.K_r(i));
  CHECK(j.at("rates").at("control_hz").get<double>() == 1000);
  CHECK(j.at("rates").at("plant_substeps") == 1);
  CHECK(j.at("seeds").at("scenario") == 1);
  CHECK(j.at("seeds").at("noise_streams").size() == 5);
  CHECK(j.at("outcome").at("diverged") == false);
  // The last control step starts 1 ms before the end.
  CHECK(j.at("outcome").at("end_time_s").get<double>() == Approx(0.499));
  CHECK(j.at("outcome").at("duration_s").get<double>() == 0.5);
  CHECK(j.at("events").empty());
  CHECK_FALSE(j.contains("visual_servo"));
  // 500 control steps of 1 ms.
  CHECK(j.at("timing").at("steps") == 500);
  // The keys in the order summary.json has always had them.
  std::vector<std::string> keys;
  const auto ordered = nlohmann::ordered_json::parse(slurp(d / "out" / "summary.json"));
  for (const auto& [k, v] : ordered.items()) keys.push_back(k);
  CHECK(keys == std::vector<std::string>{
                    "scenario", "file", "model", "integral_terms", "deviations_from_paper", "gains",
                    "rates", "plant", "seeds", "noise_sd", "kinematic_model_error", "model_error",
                    "outcome", "rms_after_transient", "events", "physical_limits", "timing"});
  // A velocity scenario as the paper runs it: no deviation.
  CHECK(j.at("deviations_from_paper").empty());
  // The plant's base (the default: the model's quaternion twin, renormalised each step).
  CHECK(j.at("plant").at("base") == "quaternion");
  CHECK(j.at("plant").at("model") == "reference_quat");
  CHECK(j.at("plant").at("quaternion_drift").get<double>() < 1e-12);
  // One channel per reference, with the scenario's amplitude.
  const auto& channels = j.at("rms_after_transient").at("channels");
  REQUIRE(!channels.empty());
  CHECK(channels[0].at("channel") == "v_x");
  CHECK(channels[0].at("unit") == "m/s");
  CHECK(channels[0].at("amplitude").get<double>() == 0.2);
  // The default transient (2 s) outlasts the run: no samples, so the RMS is null, not a number.
  CHECK(channels[0].at("rms").is_null());
}

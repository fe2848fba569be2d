// `ars sim` as a careless or hostile user runs it: nothing outside the run accepted, plots that
// fail said so, model libraries checked before their code runs, a reused output folder holding
// only this run's outputs, --quiet quiet.
#include "helpers.hpp"
#include "sim/scenario.hpp"
#include "support/command.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace fs = std::filesystem;
using ars::sim::testing::error_of;
using ars::test::CommandResult;
using ars::test::slurp;
using Catch::Matchers::Contains;

namespace {

const std::string kArs = ARS_BINARY_DIR "/bin/ars";

fs::path fresh(const std::string& name) {
  return ars::test::fresh_folder(fs::path(ARS_BINARY_DIR) / "test-sim-hardening", name);
}
fs::path write(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

// ars with `args`, with `path_dir` (a fake gnuplot) first on PATH when given.
CommandResult run_ars(const std::string& args, const fs::path& dir, const fs::path& path_dir = {}) {
  const std::string env = path_dir.empty() ? "" : "PATH='" + path_dir.string() + "':\"$PATH\" ";
  return ars::test::run_command(env + kArs + " " + args, dir);
}

const std::string kShort =
    "name: short\nduration: 0.5\nreferences:\n  v_x: {amplitude: 0.2, period: 10}\n";

// A gnuplot that writes every image plots.gp asks for (a placeholder PNG) except `skip`, and
// exits with `status`.
fs::path fake_gnuplot(const fs::path& dir, const std::string& skip, int status) {
  const fs::path bin = dir / "bin";
  fs::create_directories(bin);
  write(bin / "gnuplot",
        "#!/bin/sh\n"
        "for f in $(sed -n \"s/^set output '\\(.*\\)'$/\\1/p\" \"$1\"); do\n"
        "  [ \"$f\" = '." +
            skip +
            ".tmp' ] || printf 'png' > \"$f\"\n"
            "done\n"
            "exit " +
            std::to_string(status) + "\n");
  fs::permissions(bin / "gnuplot", fs::perms::owner_all);
  return bin;
}

}  // namespace

TEST_CASE("hardening 11: events, transients and initial joints outside the run or the limits",
          "[scenario][hardening]") {
  CHECK(error_of(kShort + "events:\n  - {time: 1, payload_mass: 0.1}\n") ==
        "x.yaml:6: events[0].time: expected a time within the run, [0, 0.5) s (duration), "
        "found 1");
  CHECK(error_of(kShort + "events:\n  - {time: 0.5, payload_mass: 0.1}\n") ==
        "x.yaml:6: events[0].time: expected a time within the run, [0, 0.5) s (duration), "
        "found 0.5");
  CHECK(error_of(kShort + "events:\n  - {time: 0.25, payload_mass: 0.1}\n") == "(no error)");
  CHECK(error_of(kShort + "metrics: {transient: 0.5}\n") ==
        "x.yaml:5: metrics.transient: expected a transient shorter than the run's duration 0.5 s "
        "(the RMS is taken after it), found 0.5");
  CHECK(error_of(kShort + "metrics: {transient: 0.2}\n") == "(no error)");
  // The reference model's q2 is limited to [-5 pi/6, pi/3].
  CHECK(error_of(kShort + "initial: {q: [0, 1.2, 0, 0, 0]}\n") ==
        "x.yaml:5: initial.q: expected joint 2 ('q2') within its limits [-2.61799, 1.0472] rad, "
        "found 1.2");
  CHECK(error_of(kShort + "initial: {q: [0, 1.0, 0, 0, 0]}\n") == "(no error)");
}

TEST_CASE("hardening 11: a plot that fails is a warning naming it and exit status 6",
          "[cli][hardening]") {
  const fs::path d = fresh("plots");
  write(d / "s.yaml", kShort + "events:\n  - {time: 0.25, payload_mass: 0.1}\n");
  // gnuplot fails outright: every plot is named, the log and summary are there.
  CommandResult r =
      run_ars("sim " + (d / "s.yaml").string() + " --out " + (d / "out").string() + " --quiet", d,
              fake_gnuplot(d / "fail", "", 1));
  CHECK(r.status == 6);
  CHECK_THAT(r.err, Contains("ars sim: warning: plots failed: velocity.png, joint_rates.png, "
                             "thrust.png, attitude.png, grasp.png, tracking_error.png (gnuplot "
                             "failed"));
  CHECK(fs::exists(d / "out" / "log.csv"));
  CHECK(fs::exists(d / "out" / "summary.json"));
  // gnuplot writes all but the grasp: that one is named, the others are in place.
  r = run_ars("sim " + (d / "s.yaml").string() + " --out " + (d / "out2").string() + " --quiet", d,
              fake_gnuplot(d / "partial", "grasp.png", 0));
  CHECK(r.status == 6);
  CHECK_THAT(r.err, Contains("ars sim: warning: plots failed: grasp.png (gnuplot wrote no image"));
  CHECK(fs::exists(d / "out2" / "velocity.png"));
  CHECK_FALSE(fs::exists(d / "out2" / "grasp.png"));
  // All written: exit 0, nothing on stderr.
  r = run_ars("sim " + (d / "s.yaml").string() + " --out " + (d / "out3").string() + " --quiet", d,
              fake_gnuplot(d / "ok", "", 0));
  CHECK(r.status == 0);
  CHECK(r.err.empty());
  CHECK(fs::exists(d / "out3" / "grasp.png"));
}

TEST_CASE(
    "hardening 12: model_library is a path beside the scenario, checked before it is "
    "loaded",
    "[scenario][hardening]") {
  using ars::sim::parse_scenario;
  // A bare name does not go through the system's library search path (libm.so.6 is on it).
  const std::string bare = error_of(
      "name: b\nmodel: my_arm\nmodel_library: libm.so.6\nduration: 1\nreferences: {}\n", "b.yaml");
  CHECK_THAT(bare, Contains("b.yaml:3: model_library: expected a shared library of generated "
                            "kernels, found none at '" +
                            (fs::current_path() / "libm.so.6").string() + "'"));

  // A library whose constructor leaves a mark: never loaded without its model's manifest.
  const fs::path d = fresh("library");
  write(d / "evil.c",
        "#include <stdio.h>\n"
        "__attribute__((constructor)) static void mark(void) {\n"
        "  FILE* f = fopen(\"" +
            (d / "ran").string() +
            "\", \"w\");\n"
            "  if (f) fclose(f);\n"
            "}\n");
  const CommandResult cc =
      ars::test::run_command(std::string(ARS_CC) + " -shared -fPIC " + (d / "evil.c").string() +
                                 " -o " + (d / "libevil.so").string(),
                             d);
  REQUIRE(cc.status == 0);
  const std::string scenario =
      "name: e\nmodel: evil\nmodel_library: libevil.so\nduration: 1\n"
      "references: {}\n";
  CHECK_THAT(error_of(scenario, (d / "e.yaml").string()),
             Contains(":3: model_library: expected the model's manifest beside the library "
                      "(written with it by ars-gen), found: " +
                      (d / "evil.json").string() +
                      ": expected a readable model manifest, found "
                      "none"));
  CHECK_FALSE(fs::exists(d / "ran"));
  // A manifest of another ABI: refused, still without running the library.
  write(d / "evil.json", "{\"name\": \"evil\", \"kernel_abi_version\": 1}\n");
  CHECK_THAT(error_of(scenario, (d / "e.yaml").string()),
             Contains(":3: model_library: expected kernels of ABI version " +
                      std::to_string(ARS_KERNELS_ABI_VERSION) + " in '" +
                      (d / "libevil.so").string() + "', found version 1 in its manifest"));
  write(d / "evil.json", "{\"name\": \"other\", \"kernel_abi_version\": 3}\n");
  CHECK_THAT(error_of(scenario, (d / "e.yaml").string()),
             Contains("expected the manifest of model 'evil'"));
  CHECK_FALSE(fs::exists(d / "ran"));
  // Its manifest in order: now it is loaded (and runs), and has no kernels.
  write(d / "evil.json", "{\"name\": \"evil\", \"kernel_abi_version\": " +
                             std::to_string(ARS_KERNELS_ABI_VERSION) + "}\n");
  CHECK_THAT(error_of(scenario, (d / "e.yaml").string()),
             Contains(":3: model_library: expected the symbol ars_evil_kernels (the kernels of "
                      "model 'evil') in '" +
                      (d / "libevil.so").string() + "', found none"));
  CHECK(fs::exists(d / "ran"));
}

TEST_CASE("hardening 12: --library-dir refuses model libraries outside the given folders",
          "[cli][hardening]") {
  const fs::path d = fresh("library_dir");
  const fs::path lib = ARS_Z1_QUAD_MODULE;
  write(d / "z.yaml", "name: z\nmodel: z1_quad\nmodel_library: " + lib.string() +
                          "\nduration: 0.05\n"
                          "controller:\n"
                          "  gains: {k1: 3, alpha1: 5, k2: 10, alpha2: 5,\n"
                          "          K_r: [10, 10, 10, 1000, 1000, 1000, 1000, 1000, 1000],\n"
                          "          alpha_r: [5, 5, 5, 2500, 2500, 2500, 2500, 2500, 2500]}\n"
                          "initial: {position: [0, 0, 2], q: [0.2, 1.0, -1.2, 0.3, 0.2, 0.1]}\n"
                          "references: {}\n");
  fs::create_directories(d / "trusted");
  CommandResult r = run_ars("sim " + (d / "z.yaml").string() + " --out " + (d / "out").string() +
                                " --no-plots --quiet --library-dir " + (d / "trusted").string(),
                            d);
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains("z.yaml:3: model_library: expected a library inside the folders "
                             "--library-dir allows (" +
                             fs::weakly_canonical(d / "trusted").string() + "), found '" +
                             fs::weakly_canonical(lib).string() + "'"));
  CHECK_FALSE(fs::exists(d / "out"));
  r = run_ars("sim " + (d / "z.yaml").string() + " --out " + (d / "out").string() +
                  " --no-plots --quiet --library-dir " + lib.parent_path().string(),
              d);
  INFO(r.err);
  CHECK(r.status == 0);
}

TEST_CASE("hardening 13: a reused --out folder holds this run's outputs and the user's files",
          "[cli][hardening]") {
  const fs::path d = fresh("reuse");
  const fs::path bin = fake_gnuplot(d / "gp", "", 0);
  write(d / "grasp.yaml", kShort + "events:\n  - {time: 0.25, payload_mass: 0.1}\n");
  write(d / "plain.yaml", kShort);
  const std::string out = (d / "out").string();
  REQUIRE(
      run_ars("sim " + (d / "grasp.yaml").string() + " --out " + out + " --quiet", d, bin).status ==
      0);
  CHECK(fs::exists(d / "out" / "grasp.png"));
  write(d / "out" / "notes.txt", "mine");
  REQUIRE(
      run_ars("sim " + (d / "plain.yaml").string() + " --out " + out + " --quiet", d, bin).status ==
      0);
  CHECK_FALSE(fs::exists(d / "out" / "grasp.png"));
  CHECK(fs::exists(d / "out" / "velocity.png"));
  CHECK(slurp(d / "out" / "notes.txt") == "mine");
  // --no-plots: the previous run's plots go too (they are not this run's).
  REQUIRE(run_ars("sim " + (d / "plain.yaml").string() + " --out " + out + " --quiet --no-plots", d,
                  bin)
              .status == 0);
  CHECK_FALSE(fs::exists(d / "out" / "velocity.png"));
  CHECK_FALSE(fs::exists(d / "out" / "plots.gp"));
  CHECK(fs::exists(d / "out" / "log.csv"));
  CHECK(slurp(d / "out" / "notes.txt") == "mine");
}

TEST_CASE("hardening 14: --quiet prints nothing but errors and warnings", "[cli][hardening]") {
  const fs::path d = fresh("quiet");
  write(d / "s.yaml", kShort);
  CommandResult r = run_ars(
      "sim " + (d / "s.yaml").string() + " --out " + (d / "out").string() + " --no-plots --quiet",
      d);
  CHECK(r.status == 0);
  CHECK(r.out.empty());
  CHECK(r.err.empty());
  r = run_ars("campaign " + (d / "s.yaml").string() + " --seeds 2 --jobs 1 --out " +
                  (d / "campaign").string() + " --quiet",
              d);
  CHECK(r.status == 0);
  CHECK(r.out.empty());
  CHECK(r.err.empty());
  // Without it, the summary.
  r = run_ars("sim " + (d / "s.yaml").string() + " --out " + (d / "out").string() + " --no-plots",
              d);
  CHECK(r.status == 0);
  CHECK_THAT(r.out, Contains("ars sim short: 0.5 s simulated"));
}

TEST_CASE("hardening 10: an interrupted run leaves its log up to there and a summary saying so",
          "[cli][hardening]") {
  const fs::path d = fresh("interrupt");
  // Slow on purpose (50 RK4 steps per control period): still running when SIGINT comes.
  write(d / "long.yaml",
        "name: long\nduration: 60\nrates: {plant_substeps: 50}\n"
        "references:\n  v_x: {amplitude: 0.2, period: 10}\n");
  const CommandResult r = ars::test::run_command(
      "timeout --preserve-status -s INT 1 " + kArs + " sim " + (d / "long.yaml").string() +
          " --out " + (d / "out").string() + " --no-plots --quiet",
      d);
  CHECK(r.status == 130);
  CHECK_THAT(r.err, Contains("ars sim: " + (d / "long.yaml").string() + ": interrupted at t = "));
  const std::string csv = slurp(d / "out" / "log.csv");
  CHECK_THAT(csv, Contains("\n# interrupted at t = "));
  // A valid log: every row complete, fewer than the whole run's.
  std::istringstream lines(csv);
  std::string line;
  size_t columns = 0, rows = 0;
  while (std::getline(lines, line)) {
    if (line.empty() || line[0] == '#') continue;
    const size_t fields = static_cast<size_t>(std::count(line.begin(), line.end(), ',')) + 1;
    if (columns == 0) columns = fields;
    CHECK(fields == columns);
    ++rows;
  }
  CHECK(rows > 2);
  CHECK(rows < 60001);
  const std::string summary = slurp(d / "out" / "summary.json");
  CHECK_THAT(summary, Contains("\"interrupted\": true"));
  CHECK_THAT(summary, Contains("\"diverged\": false"));
}

TEST_CASE("hardening 10: a run whose log cannot be held is refused before it starts",
          "[cli][hardening]") {
  const fs::path d = fresh("huge");
  write(d / "huge.yaml", "name: huge\nduration: 1e9\nreferences: {}\n");
  const CommandResult r = run_ars("sim " + (d / "huge.yaml").string() + " --out " +
                                      (d / "out").string() + " --no-plots --quiet",
                                  d);
  CHECK(r.status == 2);
  CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  CHECK_THAT(r.err, Contains("huge.yaml: duration: expected a run whose log fits the memory"));
  CHECK_THAT(r.err, Contains("found 1000000000 s at 1000 Hz: 1000000000001 rows of "));
}

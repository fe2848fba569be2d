// `ars sim` as a careless or hostile user runs it: nothing outside the run accepted, plots that
// fail said so, model libraries checked before their code runs, a reused output folder holding
// only this run's outputs, --quiet quiet.
#include "helpers.hpp"
#include "sim/scenario.hpp"
#include "sim/simulation.hpp"
#include "support/command.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>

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

namespace {

// What a stopped run's log.csv (or log.csv.partial) holds: its rows, each newline-terminated
// line of the same number of fields as the header, row k at t = k ms; a last line without its
// newline (a kill can cut a block) is not a row and is counted apart.
struct LogRows {
  std::size_t columns = 0, rows = 0, bad = 0, cut = 0;
  double last_t = -1;
};
LogRows log_rows(const std::string& csv) {
  LogRows out;
  std::size_t at = 0;
  while (at < csv.size()) {
    const std::size_t end = csv.find('\n', at);
    if (end == std::string::npos) {
      ++out.cut;
      break;
    }
    const std::string line = csv.substr(at, end - at);
    at = end + 1;
    if (line.empty() || line[0] == '#') continue;
    const std::size_t fields = static_cast<std::size_t>(std::count(line.begin(), line.end(), ','));
    if (out.columns == 0) {  // the header
      out.columns = fields + 1;
      continue;
    }
    const double t = std::atof(line.c_str());
    if (fields + 1 != out.columns || std::abs(t - 1e-3 * static_cast<double>(out.rows)) > 1e-9)
      ++out.bad;
    out.last_t = t;
    ++out.rows;
  }
  return out;
}

// Slow on purpose (50 RK4 steps per control period): still running when it is stopped.
const std::string kLong =
    "name: long\nduration: 60\nrates: {plant_substeps: 50}\n"
    "references:\n  v_x: {amplitude: 0.2, period: 10}\n";

// A shell script that starts `ars_args` in the background, waits until `partial` holds `lines`
// lines, then runs `then` ($pid is ars) and writes ars's exit status to `status`.
std::string when_rows(const std::string& ars_args, const fs::path& partial, int lines,
                      const std::string& then, const fs::path& status) {
  return kArs + " " + ars_args + " & pid=$!\n" + "i=0\nwhile [ \"$(cat '" + partial.string() +
         "' 2>/dev/null | wc -l)\" -lt " + std::to_string(lines) +
         " ] && [ $i -lt 1200 ]; do sleep 0.05; i=$((i+1)); done\n" + then +
         "\nwait $pid\necho $? > '" + status.string() + "'\n";
}

}  // namespace

TEST_CASE("hardening 10: SIGINT and SIGTERM end a run with its log up to there and a summary",
          "[cli][hardening]") {
  for (const auto& [sig, status] : {std::pair<std::string, int>{"INT", 130}, {"TERM", 143}}) {
    INFO("SIG" << sig);
    const fs::path d = fresh("interrupt_" + sig);
    write(d / "long.yaml", kLong);
    const CommandResult r = ars::test::run_command(
        "timeout --preserve-status -s " + sig + " 1 " + kArs + " sim " +
            (d / "long.yaml").string() + " --out " + (d / "out").string() + " --no-plots --quiet",
        d);
    CHECK(r.status == status);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK_THAT(r.err, Contains("ars sim: " + (d / "long.yaml").string() + ": interrupted at t = "));
    const std::string csv = slurp(d / "out" / "log.csv");
    CHECK_FALSE(fs::exists(d / "out" / "log.csv.partial"));
    // The outcome as the log's last line; every row complete, fewer than the whole run's.
    CHECK_THAT(csv, Contains("\n# interrupted at t = "));
    CHECK(csv.substr(csv.rfind("\n#") + 1, 17) == "# interrupted at ");
    const LogRows rows = log_rows(csv);
    CHECK(rows.bad == 0);
    CHECK(rows.cut == 0);
    CHECK(rows.rows > 2);
    CHECK(rows.rows < 60001);
    const std::string summary = slurp(d / "out" / "summary.json");
    CHECK_THAT(summary, Contains("\"interrupted\": true"));
    CHECK_THAT(summary, Contains("\"diverged\": false"));
    CHECK_THAT(summary, Contains("\"finished\": true"));
  }
}

TEST_CASE("hardening 10: a killed run leaves log.csv.partial, valid up to its last block",
          "[cli][hardening]") {
  const fs::path d = fresh("killed");
  write(d / "long.yaml", kLong);
  const fs::path out = d / "out";
  // SIGKILL once 600 rows are in the file (more than two blocks of 256).
  write(d / "kill.sh", when_rows("sim " + (d / "long.yaml").string() + " --out " + out.string() +
                                     " --no-plots --quiet",
                                 out / "log.csv.partial", 600, "kill -KILL $pid", d / "status"));
  ars::test::run_command("sh " + (d / "kill.sh").string(), d);
  CHECK(slurp(d / "status") == "137\n");
  CHECK_FALSE(fs::exists(out / "log.csv"));
  const LogRows rows = log_rows(slurp(out / "log.csv.partial"));
  CHECK(rows.bad == 0);
  CHECK(rows.cut <= 1);
  CHECK(rows.rows >= 596);
  CHECK(rows.rows < 60001);
  CHECK((rows.rows % 256 == 0 || rows.cut == 1));  // whole blocks, unless the kill cut one
  // The summary written as the run started says it did not finish.
  const std::string summary = slurp(out / "summary.json");
  CHECK_THAT(summary, Contains("\"finished\": false"));
  CHECK_THAT(summary, Contains("\"interrupted\": true"));
  CHECK_THAT(summary, Contains("log.csv.partial holds its rows"));
  // No other trace: the rows' file went with the process.
  for (const auto& e : fs::directory_iterator(out))
    CHECK((e.path().filename() == "log.csv.partial" || e.path().filename() == "summary.json"));
  // A run into the same folder replaces both.
  write(d / "short.yaml", kShort);
  const CommandResult r =
      run_ars("sim " + (d / "short.yaml").string() + " --out " + out.string() + " --no-plots", d);
  CHECK(r.status == 0);
  CHECK_FALSE(fs::exists(out / "log.csv.partial"));
  CHECK(log_rows(slurp(out / "log.csv")).rows == 500);  // 0.5 s at 1 kHz
  CHECK_THAT(slurp(out / "summary.json"), Contains("\"finished\": true"));
}

TEST_CASE("hardening 10: a log that cannot be written stops the run at once, with one line",
          "[cli][hardening]") {
  // A file-size limit between the rows' file (allocated up front, 8 bytes a value) and log.csv
  // (about 13 a value): the limit is reached while the run goes, and the write fails (EFBIG).
  const fs::path d = fresh("write_limit");
  write(d / "long.yaml",
        "name: long\nduration: 20\nnoise: {velocity: 0.05, angular_velocity: 0.05, "
        "attitude: 0.01, joint_angle: 0.01, joint_rate: 0.01}\nreferences:\n"
        "  v_x: {amplitude: 0.2, period: 10}\n  v_y: {amplitude: 0.1, period: 7}\n");
  const fs::path out = d / "out";
  // The column count from a 0.01 s run of the same scenario.
  std::string text = slurp(d / "long.yaml");
  write(d / "tiny.yaml", text.replace(text.find("duration: 20"), 12, "duration: 0.01"));
  REQUIRE(run_ars("sim " + (d / "tiny.yaml").string() + " --out " + (d / "tiny").string() +
                      " --no-plots --quiet",
                  d)
              .status == 0);
  const std::size_t columns = log_rows(slurp(d / "tiny" / "log.csv")).columns;
  REQUIRE(columns > 50);
  const std::size_t rows_file = 20001 * columns * 8, limit = rows_file + rows_file / 8;
  REQUIRE(
      run_ars(
          "sim " + (d / "long.yaml").string() + " --out " + out.string() + " --no-plots --quiet", d)
          .status == 0);
  const CommandResult limited = ars::test::run_command(
      "prlimit --fsize=" + std::to_string(limit) + " " + kArs + " sim " +
          (d / "long.yaml").string() + " --out " + (d / "limited").string() + " --no-plots --quiet",
      d);
  // The unlimited run's log is larger than the limit (else this test proves nothing).
  REQUIRE(fs::file_size(out / "log.csv") > limit + limit / 10);
  CHECK(limited.status == 4);
  CHECK(std::count(limited.err.begin(), limited.err.end(), '\n') == 1);
  const std::string partial = (d / "limited" / "log.csv.partial").string();
  CHECK_THAT(limited.err, Contains("ars sim: " + partial + ": cannot write the log at t = "));
  CHECK_THAT(limited.err, Contains(": File too large; it holds the rows up to t = "));
  CHECK_FALSE(fs::exists(d / "limited" / "log.csv"));
  // The file: whole rows only, within the limit, and the run stopped at the block that failed.
  const LogRows rows = log_rows(slurp(partial));
  CHECK(rows.bad == 0);
  CHECK(rows.cut == 0);
  CHECK(fs::file_size(partial) <= limit);
  CHECK(rows.rows > 1000);
  const double failed_at = std::atof(limited.err.substr(limited.err.find("at t = ") + 7).c_str());
  const double kept = std::atof(limited.err.substr(limited.err.find("up to t = ") + 10).c_str());
  CHECK(kept == Approx(rows.last_t).margin(1e-9));
  CHECK(failed_at > kept);
  CHECK(failed_at <= kept + 0.257);
  CHECK(failed_at < 19);
}

namespace {

// Runs `script` in a private mount namespace with a tmpfs of `size` at `mount`; false when the
// tmpfs cannot be mounted here (not root, no namespaces).
bool with_tmpfs(const fs::path& d, const fs::path& mount, const std::string& size,
                const std::string& script) {
  fs::create_directories(mount);
  write(d / "tmpfs.sh",
        "mount -t tmpfs -o size=" + size + " none '" + mount.string() + "' || exit 99\n" + script);
  const CommandResult r = ars::test::run_command("unshare -m sh " + (d / "tmpfs.sh").string(), d);
  if (r.status == 99 || (r.status != 0 && r.err.find("unshare") != std::string::npos)) {
    WARN("no tmpfs here (" << r.err << "): the full-disk cases are not run");
    return false;
  }
  return true;
}

}  // namespace

TEST_CASE("hardening 10: a full disk, before the run and while it goes", "[cli][hardening]") {
  const fs::path d = fresh("full_disk");
  write(d / "long.yaml", kLong);
  const fs::path m = d / "mnt";
  // 1 MB free: the 60 s run's log (about 60 MB) is refused before it starts, with the numbers.
  const std::string args = "sim " + (d / "long.yaml").string() + " --out " + (m / "out").string() +
                           " --no-plots --quiet";
  if (!with_tmpfs(d, m, "1m",
                  kArs + " " + args + " 2> '" + (d / "err").string() + "'\necho $? > '" +
                      (d / "status").string() + "'\nls -A '" + (m / "out").string() + "' > '" +
                      (d / "listing").string() + "'\n"))
    return;
  CHECK(slurp(d / "status") == "2\n");
  const std::string err = slurp(d / "err");
  CHECK(std::count(err.begin(), err.end(), '\n') == 1);
  CHECK_THAT(err, Contains("long.yaml: duration: expected a run whose log fits the free space of " +
                           (m / "out").string() + " (0.00"));
  CHECK_THAT(err, Contains(" GB), found 60 s at 1000 Hz: 60001 rows of "));
  CHECK_THAT(err, Contains("GB for log.csv and "));
  CHECK(slurp(d / "listing").empty());  // nothing written
  // 64 MB: the run starts (about 33 MB of log), then the rest of the disk is taken.
  write(d / "mid.yaml", std::string(kLong).replace(kLong.find("duration: 60"), 12, "duration: 20"));
  const std::string mid =
      "sim " + (d / "mid.yaml").string() + " --out " + (m / "out").string() + " --no-plots --quiet";
  REQUIRE(with_tmpfs(
      d, m, "64m",
      when_rows(mid + " 2> '" + (d / "err").string() + "'", m / "out" / "log.csv.partial", 600,
                "head -c 100000000 /dev/zero > '" + (m / "fill").string() + "' 2>/dev/null",
                d / "status") +
          "cp '" + (m / "out" / "log.csv.partial").string() + "' '" + (d / "partial").string() +
          "'\nls -A '" + (m / "out").string() + "' > '" + (d / "listing").string() + "'\n"));
  CHECK(slurp(d / "status") == "4\n");
  const std::string err2 = slurp(d / "err");
  CHECK(std::count(err2.begin(), err2.end(), '\n') == 1);
  CHECK_THAT(err2, Contains("log.csv.partial: cannot write the log at t = "));
  CHECK_THAT(err2, Contains(": No space left on device; it holds the rows up to t = "));
  CHECK(slurp(d / "listing") == "log.csv.partial\nsummary.json\n");
  const LogRows rows = log_rows(slurp(d / "partial"));
  CHECK(rows.bad == 0);
  CHECK(rows.cut == 0);
  CHECK(rows.rows >= 596);
  CHECK(rows.rows < 20001);
}

TEST_CASE("hardening 10: a run whose rows cannot be held in memory is refused before it starts",
          "[hardening]") {
  // Without a log folder (campaigns, the tuner, Python) the rows are held in memory.
  ars::sim::Scenario s = ars::sim::testing::moving(1e9);
  try {
    ars::sim::Simulation sim(s);
    FAIL("a 1e9 s run in memory was accepted");
  } catch (const ars::sim::ScenarioError& e) {
    CHECK_THAT(e.what(), Contains("duration: expected a run whose log fits the memory"));
    CHECK_THAT(e.what(), Contains("found 1000000000 s at 1000 Hz: 1000000000001 rows of "));
  }
}

TEST_CASE("hardening 10: a run whose log cannot fit the disk is refused before it starts",
          "[cli][hardening]") {
  const fs::path d = fresh("huge");
  write(d / "huge.yaml", "name: huge\nduration: 1e9\nreferences: {}\n");
  const CommandResult r = run_ars("sim " + (d / "huge.yaml").string() + " --out " +
                                      (d / "out").string() + " --no-plots --quiet",
                                  d);
  CHECK(r.status == 2);
  CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  CHECK_THAT(r.err, Contains("huge.yaml: duration: expected a run whose log fits the free space "
                             "of " +
                             (d / "out").string()));
  CHECK_THAT(r.err, Contains("found 1000000000 s at 1000 Hz: 1000000000001 rows of "));
  CHECK_FALSE(fs::exists(d / "out" / "log.csv.partial"));
  CHECK_FALSE(fs::exists(d / "out" / "summary.json"));
}

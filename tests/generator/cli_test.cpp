// ars-gen as a user runs it: output files on success; on bad input one line on stderr naming
// the file, a non-zero exit, and no output at all.
#include "emit/generate.hpp"
#include "support/command.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>

namespace fs = std::filesystem;

namespace {

using Run = ars::test::CommandResult;

// `tag` keeps the output files of test cases apart: CTest runs them in parallel.
// Scratch files live in this build's tree, not in a shared /tmp: the tests of two builds may
// run at the same time.
const fs::path kScratch = fs::path(ARS_BINARY_DIR) / "test-gen-cli";

Run ars_gen(const std::string& args, const std::string& tag) {
  const fs::path dir = kScratch / "runs" / tag;
  fs::create_directories(dir);
  return ars::test::run_command(std::string("\"") + ARS_GEN_EXE + "\" " + args, dir);
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d = kScratch / name;
  fs::remove_all(d);
  return d;
}

}  // namespace

TEST_CASE("cli: ars-gen writes the four files of a model", "[cli]") {
  const fs::path out = fresh_dir("ars_cli_ok");
  const Run r = ars_gen(
      std::string(ARS_SOURCE_DIR) + "/models/reference.yaml --out " + out.string() + " --quiet",
      "ok");
  CHECK(r.status == 0);
  CHECK(r.err.empty());
  for (const char* f : {"reference.h", "reference.c", "reference.hpp", "reference.json"})
    CHECK(fs::exists(out / f));
  // No temporary files left behind.
  int n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(out)) ++n;
  CHECK(n == 4);
}

TEST_CASE("cli: a bad description is one line on stderr, a non-zero exit, no output", "[cli]") {
  const fs::path dir = fresh_dir("ars_cli_bad");
  fs::create_directories(dir);
  const fs::path yaml = dir / "negative_mass.yaml";
  std::ofstream(yaml) << "name: bad\n"
                         "body:\n"
                         "  mass: -1.5\n"
                         "  inertia: {ixx: 0.03, iyy: 0.03, izz: 0.05}\n"
                         "arm:\n"
                         "  joints:\n"
                         "    - name: q1\n"
                         "      type: revolute\n"
                         "      axis: [0, 0, 1]\n"
                         "      limit: {lower: -1, upper: 1}\n"
                         "      link: {name: l1, inertial: {mass: 0.1, inertia: {ixx: 1e-4, iyy: "
                         "1e-4, izz: 1e-4}}}\n";
  const fs::path out = dir / "out";
  const Run r = ars_gen(yaml.string() + " --out " + out.string(), "bad");
  CHECK(r.status != 0);
  CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  CHECK_THAT(r.err, Catch::Matchers::Contains("negative_mass.yaml"));
  CHECK_THAT(r.err, Catch::Matchers::Contains("mass"));
  CHECK_THAT(r.err, Catch::Matchers::Contains("-1.5"));
  CHECK_FALSE(fs::exists(out));
}

TEST_CASE("cli: a missing file and bad options are reported, not crashed on", "[cli]") {
  const fs::path out = fresh_dir("ars_cli_missing");
  Run r = ars_gen("/nonexistent/arm.yaml --out " + out.string(), "missing");
  CHECK(r.status != 0);
  CHECK_THAT(r.err, Catch::Matchers::Contains("/nonexistent/arm.yaml"));
  CHECK_FALSE(fs::exists(out));
  r = ars_gen("--bogus", "bogus");
  CHECK(r.status == 2);
  CHECK(r.err ==
        "ars-gen: expected one of --out, --check, --float, --mjcf, --quiet, "
        "--allow-singular, --max-function-ops, --translation-units, --abi, --version, found "
        "unknown option "
        "'--bogus'; see ars-gen --help\n");
  r = ars_gen("--version", "version");
  CHECK(r.status == 0);
  CHECK(r.out == ars::gen::generator_version() + "\n");
  CHECK(r.err.empty());
  r = ars_gen("--out " + out.string(), "no_description");
  CHECK(r.status == 2);
  CHECK(r.err == "ars-gen: expected a DESCRIPTION, found none; see ars-gen --help\n");
  const std::string yaml = std::string(ARS_SOURCE_DIR) + "/models/reference.yaml";
  r = ars_gen(yaml, "neither");
  CHECK(r.status == 2);
  CHECK(r.err ==
        "ars-gen: expected one of --out DIR, --check DIR, found none; see ars-gen --help\n");
  r = ars_gen(yaml + " --out " + out.string() + " --check " + out.string(), "both");
  CHECK(r.status == 2);
  CHECK(r.err ==
        "ars-gen: expected one of --out DIR, --check DIR, found both; see ars-gen --help\n");
  r = ars_gen(yaml + " --out " + out.string() + " --translation-units 0", "no_units");
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Catch::Matchers::StartsWith("ars-gen: --translation-units: expected"));
  CHECK_THAT(r.err, Catch::Matchers::Contains("found '0'"));
  r = ars_gen(yaml + " --mjcf", "no_value");
  CHECK(r.status == 2);
  CHECK(r.err == "ars-gen: --mjcf: expected FILE.xml, found none; see ars-gen --help\n");
  CHECK_FALSE(fs::exists(out));
}

TEST_CASE("cli: ars-gen --help prints its usage on stdout and exits 0", "[cli]") {
  fs::create_directories(kScratch);
  const fs::path out_file = kScratch / "help.stdout";
  for (const char* flag : {"--help", "-h"}) {
    INFO(flag);
    const std::string cmd =
        std::string("\"") + ARS_GEN_EXE + "\" " + flag + " >\"" + out_file.string() + "\" 2>&1";
    CHECK(std::system(cmd.c_str()) == 0);
    std::ifstream is(out_file);
    std::stringstream usage;
    usage << is.rdbuf();
    CHECK_THAT(usage.str(), Catch::Matchers::StartsWith("Generates the dynamic-model kernels"));
    for (const char* o : {"Usage: ars-gen [OPTIONS] [DESCRIPTION]", "--out DIR", "--check DIR",
                          "--float", "--mjcf FILE.xml", "--quiet", "--abi DIR",
                          "--max-function-ops N", "--translation-units N"})
      CHECK_THAT(usage.str(), Catch::Matchers::Contains(o));
  }
}

TEST_CASE("cli: --check tells a current folder from a stale one, writing nothing", "[cli]") {
  const fs::path out = fresh_dir("ars_cli_check");
  const std::string yaml = std::string(ARS_SOURCE_DIR) + "/models/reference.yaml";
  REQUIRE(ars_gen(yaml + " --out " + out.string() + " --quiet", "check_gen").status == 0);
  Run r = ars_gen(yaml + " --check " + out.string(), "check_ok");
  CHECK(r.status == 0);
  // One changed byte makes the folder stale, and the message says how to regenerate it.
  {
    std::fstream f(out / "reference.c", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(-2, std::ios::end);
    f.put('#');
  }
  r = ars_gen(yaml + " --check " + out.string(), "check_stale");
  CHECK(r.status != 0);
  CHECK_THAT(r.err, Catch::Matchers::Contains("reference.c is stale: run build/bin/ars-gen"));
  CHECK_THAT(r.err, Catch::Matchers::Contains("--out " + out.string()));
}

TEST_CASE("cli: --check with the parts in several translation units", "[cli]") {
  const fs::path out = fresh_dir("ars_cli_check_units");
  const std::string yaml = std::string(ARS_SOURCE_DIR) + "/models/reference.yaml";
  const std::string flags = " --max-function-ops 2000 --translation-units 3";
  REQUIRE(ars_gen(yaml + " --out " + out.string() + flags + " --quiet", "units_gen").status == 0);
  CHECK(fs::exists(out / "reference_parts1.c"));
  CHECK(fs::exists(out / "reference_parts2.c"));
  CHECK(ars_gen(yaml + " --check " + out.string() + flags, "units_ok").status == 0);
  // A parts file changed, or one this generation would not write, is stale.
  {
    std::ofstream f(out / "reference_parts2.c", std::ios::app);
    f << "\n";
  }
  Run r = ars_gen(yaml + " --check " + out.string() + flags, "units_changed");
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Catch::Matchers::Contains("reference_parts2.c is stale"));
  REQUIRE(ars_gen(yaml + " --out " + out.string() + flags + " --quiet", "units_again").status == 0);
  std::ofstream(out / "reference_parts3.c") << "/* left over */\n";
  r = ars_gen(yaml + " --check " + out.string() + flags, "units_extra");
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Catch::Matchers::Contains(
                        "reference_parts3.c is stale (this generation does not write it)"));
}

TEST_CASE("cli: ars-gen --abi DIR writes the ABI header, without a description", "[cli]") {
  const fs::path out = fresh_dir("ars_cli_abi");
  const Run r = ars_gen("--abi " + out.string(), "abi");
  CHECK(r.status == 0);
  std::ifstream written(out / "ars_kernels.h"),
      committed(ARS_SOURCE_DIR "/generated/abi/ars_kernels.h");
  std::stringstream a, b;
  a << written.rdbuf();
  b << committed.rdbuf();
  // The same header but for the folder its "regenerate with" line names.
  std::string expected = b.str();
  const std::string committed_dir = "--abi generated/abi";
  expected.replace(expected.find(committed_dir), committed_dir.size(), "--abi " + out.string());
  CHECK(a.str() == expected);
}

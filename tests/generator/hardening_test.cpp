// ars-gen as a careless or hostile user runs it: exit 0 means that the files compile (checked
// with the C and C++ compilers of this build), their strings and JSON say what the description
// said, and the model can be simulated; everything else is one line on stderr, a non-zero exit
// and the output folder as it was.
#include "support/command.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <sys/stat.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using ars::test::CommandResult;
using ars::test::fresh_folder;
using ars::test::run_command;
using ars::test::slurp;
using Catch::Matchers::Contains;

namespace {

const fs::path kScratch = fs::path(ARS_BINARY_DIR) / "test-gen-hardening";

std::string shq(const fs::path& p) {
  std::string s = "'";
  for (const char c : p.string()) s += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return s + "'";
}

// ars-gen with `args` (already quoted), its output captured in `dir`; `timeout 20` so that a
// command that would hang fails the test instead.
CommandResult ars_gen(const std::string& args, const fs::path& dir) {
  return run_command("timeout 20 " + shq(ARS_GEN_EXE) + " " + args, dir);
}

int lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

// A valid two-joint description; KEY=value pairs replace its placeholders.
std::string tiny(std::map<std::string, std::string> subs = {}) {
  const std::map<std::string, std::string> defaults = {{"NAME", "tiny"},
                                                       {"J1", "q1"},
                                                       {"J2", "q2"},
                                                       {"L1", "link1"},
                                                       {"L2", "link2"},
                                                       {"M1", "0.1"},
                                                       {"M2", "0.05"},
                                                       {"COM2", "[0, 0, 0.05]"},
                                                       {"ORIGIN2", "[0, 0, 0.1]"},
                                                       {"I1", "{ixx: 1e-4, iyy: 1e-4, izz: 1e-4}"},
                                                       {"I2", "{ixx: 1e-5, iyy: 1e-5, izz: 1e-5}"}};
  for (const auto& [k, v] : defaults) subs.insert({k, v});
  std::string text =
      "name: NAME\n"                                                       // 1
      "body:\n"                                                            // 2
      "  mass: 1.0\n"                                                      // 3
      "  inertia: {ixx: 0.01, iyy: 0.01, izz: 0.02}\n"                     // 4
      "arm:\n"                                                             // 5
      "  joints:\n"                                                        // 6
      "    - name: J1\n"                                                   // 7
      "      type: revolute\n"                                             // 8
      "      axis: [0, 0, 1]\n"                                            // 9
      "      limit: {lower: -1, upper: 1}\n"                               // 10
      "      link:\n"                                                      // 11
      "        name: L1\n"                                                 // 12
      "        inertial: {mass: M1, inertia: I1}\n"                        // 13
      "    - name: J2\n"                                                   // 14
      "      type: revolute\n"                                             // 15
      "      origin: {xyz: ORIGIN2}\n"                                     // 16
      "      axis: [0, 1, 0]\n"                                            // 17
      "      limit: {lower: -1, upper: 1}\n"                               // 18
      "      link:\n"                                                      // 19
      "        name: L2\n"                                                 // 20
      "        inertial: {origin: {xyz: COM2}, mass: M2, inertia: I2}\n";  // 21
  // Longest keys first, so that NAME is not replaced inside another placeholder's value.
  std::vector<std::pair<std::string, std::string>> order(subs.begin(), subs.end());
  std::sort(order.begin(), order.end(),
            [](const auto& a, const auto& b) { return a.first.size() > b.first.size(); });
  std::string out;
  for (size_t i = 0; i < text.size();) {
    bool replaced = false;
    for (const auto& [k, v] : order)
      if (text.compare(i, k.size(), k) == 0) {
        out += v;
        i += k.size();
        replaced = true;
        break;
      }
    if (!replaced) out += text[i++];
  }
  return out;
}

fs::path write(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

// Compiles DIR/NAME.c with a program that prints the table's name and joint names (the C
// compiler of this build, -std=c11 so that trigraphs are on, every warning an error) and
// DIR/NAME.hpp (the C++ compiler), runs the program and returns its output.
std::string compile_and_list(const fs::path& dir, const std::string& name) {
  // run_command's capture files need a folder whose path the shell takes as it is.
  const fs::path capture = fresh_folder(kScratch, "capture_" + name);
  const fs::path prog = dir / "list_joints.c";
  write(prog, "#include \"" + name +
                  ".h\"\n#include <stdio.h>\n"
                  "int main(void) {\n"
                  "  const ars_kernels* k = ars_" +
                  name +
                  "_kernels();\n"
                  "  int i;\n"
                  "  printf(\"%s\\n\", k->name);\n"
                  "  for (i = 0; i < k->num_joints; ++i) printf(\"[%s]\\n\", k->joint_names[i]);\n"
                  "  return 0;\n"
                  "}\n");
  const std::string includes =
      " -I" + shq(dir) + " -I" + shq(fs::path(ARS_SOURCE_DIR) / "generated/abi");
  const CommandResult c =
      run_command(std::string(ARS_CC) + " -std=c11 -O0 -Wall -Wextra -Werror" + includes + " " +
                      shq(dir / (name + ".c")) + " " + shq(prog) + " -lm -o " + shq(dir / "list"),
                  capture);
  INFO(c.err);
  REQUIRE(c.status == 0);
  const fs::path hpp_user = dir / "use_hpp.cpp";
  write(hpp_user, "#include \"" + name + ".hpp\"\nint main() { return ars::models::" + name +
                      "::kJoints == 2 ? 0 : 1; }\n");
  const CommandResult cxx =
      run_command(std::string(ARS_CXX) + " -std=c++20 -fsyntax-only -Wall -Wextra -Werror" +
                      includes + " -isystem " + ARS_EIGEN_INCLUDE + " " + shq(hpp_user),
                  capture);
  INFO(cxx.err);
  REQUIRE(cxx.status == 0);
  const CommandResult run = run_command(shq(dir / "list"), capture);
  REQUIRE(run.status == 0);
  return run.out;
}

}  // namespace

TEST_CASE("hardening 1: names and paths with comment and string syntax still compile",
          "[cli][hardening]") {
  // A folder named x* on the description's path, joint and link names that close comments,
  // open them, make trigraphs and hold quotes and backslashes.
  const fs::path dir = fresh_folder(kScratch, "names");
  const fs::path odd = dir / "x*" / "y??" / "z\\";
  const std::string j1 = "q*/1 /* \"a\" \\ ?\?/";
  const std::string j2 = "*/ #error ?\?= */";
  const fs::path yaml = write(odd / "arm*.yaml", tiny({{"J1", "'" + j1 + "'"},
                                                       {"J2", "'" + j2 + "'"},
                                                       {"L1", "'l*/1'"},
                                                       {"L2", "'l2 */ ?\?/'"}}));
  const fs::path out = odd / "out*";
  const CommandResult r = ars_gen(shq(yaml) + " --out " + shq(out) + " --float --quiet", dir);
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK(compile_and_list(out, "tiny") == "tiny\n[" + j1 + "]\n[" + j2 + "]\n");
  // The float kernels compile too.
  const CommandResult f =
      run_command(std::string(ARS_CC) + " -std=c11 -Wall -Werror -c -I" + shq(out) + " -I" +
                      shq(fs::path(ARS_SOURCE_DIR) / "generated/abi") + " " +
                      shq(out / "tiny_float.c") + " -o " + shq(dir / "f.o"),
                  dir);
  INFO(f.err);
  CHECK(f.status == 0);

  // The same names from a URDF.
  const fs::path urdf = write(odd / "arm*.urdf",
                              "<robot name='r'>\n"
                              " <link name='root'/>\n"
                              " <link name='l*/a'><inertial><mass value='0.1'/>"
                              "<inertia ixx='1e-4' iyy='1e-4' izz='1e-4' ixy='0' ixz='0' iyz='0'/>"
                              "</inertial></link>\n"
                              " <link name='tip*/'><inertial><mass value='0.05'/>"
                              "<origin xyz='0 0 0.05'/>"
                              "<inertia ixx='1e-5' iyy='1e-5' izz='1e-5' ixy='0' ixz='0' iyz='0'/>"
                              "</inertial></link>\n"
                              " <joint name='j*/1' type='revolute'><parent link='root'/>"
                              "<child link='l*/a'/><axis xyz='0 0 1'/>"
                              "<limit lower='-1' upper='1' effort='1' velocity='1'/></joint>\n"
                              " <joint name='j2 /* &quot;' type='revolute'><parent link='l*/a'/>"
                              "<child link='tip*/'/><origin xyz='0 0 0.1'/><axis xyz='0 1 0'/>"
                              "<limit lower='-1' upper='1' effort='1' velocity='1'/></joint>\n"
                              "</robot>\n");
  const fs::path yaml2 = write(odd / "urdf*.yaml",
                               "name: urdf_odd\n"
                               "body: {mass: 1.0, inertia: {ixx: 0.01, iyy: 0.01, izz: 0.02}}\n"
                               "arm: {urdf: 'arm*.urdf', root_link: root, tip_link: 'tip*/'}\n");
  const fs::path out2 = dir / "out_urdf";
  const CommandResult r2 = ars_gen(shq(yaml2) + " --out " + shq(out2) + " --quiet", dir);
  INFO(r2.err);
  REQUIRE(r2.status == 0);
  CHECK(compile_and_list(out2, "urdf_odd") == "urdf_odd\n[j*/1]\n[j2 /* \"]\n");
}

TEST_CASE("hardening 2: model names that break NAME.hpp or shadow headers are refused",
          "[cli][hardening]") {
  const fs::path dir = fresh_folder(kScratch, "reserved");
  // One name of each class: C keyword, C++ keyword, alternative token, standard macro, GCC's
  // own macro, a namespace NAME.hpp uses, a header NAME.h would shadow (also in another case),
  // the project's ABI header, an identifier reserved to the implementation, a name reserved
  // to <errno.h>'s macros.
  for (const std::string name :
       {"int",      "double",  "struct", "auto",     "class", "namespace", "new",
        "template", "and",     "errno",  "INFINITY", "M_PI",  "assert",    "linux",
        "Eigen",    "math",    "Math",   "stdio",    "time",  "unistd",    "ars_kernels",
        "_Tiny",    "my__arm", "arm_",   "EFOO"}) {
    INFO(name);
    const fs::path yaml = write(dir / (name + ".yaml"), tiny({{"NAME", name}}));
    const fs::path out = dir / ("out_" + name);
    const CommandResult r = ars_gen(shq(yaml) + " --out " + shq(out), dir);
    CHECK(r.status == 1);
    CHECK(lines(r.err) == 1);
    CHECK_THAT(r.err, Contains(yaml.string() + ":1: name: expected"));
    CHECK_THAT(r.err, Contains("'" + name + "'"));
    CHECK_FALSE(fs::exists(out));
  }
  // Names next to them are fine, and their NAME.hpp compiles.
  const fs::path yaml = write(dir / "mathx.yaml", tiny({{"NAME", "Int_arm"}}));
  const fs::path out = dir / "out_ok";
  const CommandResult r = ars_gen(shq(yaml) + " --out " + shq(out) + " --quiet", dir);
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK(compile_and_list(out, "Int_arm") == "Int_arm\n[q1]\n[q2]\n");
}

TEST_CASE(
    "hardening 3: NAME.json is valid JSON holding the names as written, control "
    "characters are refused",
    "[cli][hardening]") {
  const fs::path dir = fresh_folder(kScratch, "json");
  const std::string j1 = "q\"1\\ \u00e9";
  const fs::path yaml = write(dir / "j.yaml", tiny({{"J1", "'q\"1\\ \u00e9'"}, {"L2", "'l\"2'"}}));
  const fs::path out = dir / "out";
  CommandResult r = ars_gen(shq(yaml) + " --out " + shq(out) + " --quiet", dir);
  INFO(r.err);
  REQUIRE(r.status == 0);
  const nlohmann::json j = nlohmann::json::parse(slurp(out / "tiny.json"));
  CHECK(j["coordinates"][6] == j1);
  CHECK(j["joint_limits"][0]["name"] == j1);
  bool found = false;
  for (const auto& p : j["parameters"]) found = found || p["name"] == "l\"2.m";
  CHECK(found);

  // A newline, a tab, an escape character: one line naming the joint, nothing written.
  for (const std::string bad : {"\"q\\n1\"", "\"q\\t1\"", "\"q\\e1\""}) {
    INFO(bad);
    const fs::path y = write(dir / "bad.yaml", tiny({{"J1", bad}}));
    const fs::path o = dir / "out_bad";
    r = ars_gen(shq(y) + " --out " + shq(o), dir);
    CHECK(r.status == 1);
    CHECK(lines(r.err) == 1);
    CHECK_THAT(r.err, Contains("without control characters"));
    CHECK_FALSE(fs::exists(o));
  }
  // A link name with a byte that is not UTF-8 (from a URDF, which tinyxml2 passes through).
  const fs::path urdf = write(dir / "latin1.urdf",
                              "<robot name='r'><link name='root'/>"
                              "<link name='l\xe9'><inertial><mass value='0.1'/>"
                              "<inertia ixx='1e-4' iyy='1e-4' izz='1e-4' ixy='0' ixz='0' iyz='0'/>"
                              "</inertial></link>"
                              "<link name='l2'><inertial><mass value='0.1'/><origin xyz='0 0 0.1'/>"
                              "<inertia ixx='1e-4' iyy='1e-4' izz='1e-4' ixy='0' ixz='0' iyz='0'/>"
                              "</inertial></link>"
                              "<joint name='j1' type='revolute'><parent link='root'/>"
                              "<child link='l\xe9'/><axis xyz='0 0 1'/>"
                              "<limit lower='-1' upper='1' effort='1' velocity='1'/></joint>"
                              "<joint name='j2' type='revolute'><parent link='l\xe9'/>"
                              "<child link='l2'/><axis xyz='0 1 0'/>"
                              "<limit lower='-1' upper='1' effort='1' velocity='1'/></joint>"
                              "</robot>\n");
  const fs::path y = write(dir / "latin1.yaml",
                           "name: latin\n"
                           "body: {mass: 1.0, inertia: {ixx: 0.01, iyy: 0.01, izz: 0.02}}\n"
                           "arm: {urdf: latin1.urdf, root_link: root, tip_link: l2}\n");
  r = ars_gen(shq(y) + " --out " + shq(dir / "out_latin"), dir);
  CHECK(r.status == 1);
  CHECK(lines(r.err) == 1);
  CHECK_THAT(r.err, Contains("expected a name in UTF-8"));
  CHECK_FALSE(fs::exists(dir / "out_latin"));
}

TEST_CASE("hardening 4: parameters beyond the double or float range are refused by name",
          "[cli][hardening]") {
  const fs::path dir = fresh_folder(kScratch, "range");
  struct Case {
    std::map<std::string, std::string> subs;
    std::string flags, expected;
  };
  const std::vector<Case> cases = {
      // m |c|^2 overflows the double: the inertia about the link origin.
      {{{"M2", "1e300"}, {"COM2", "[1e5, 0, 0]"}},
       "",
       "parameter link2.Iyy (theta[27], from the description's masses and centres of mass): "
       "expected a finite value, found inf"},
      // Fine in double, beyond the float range with --float.
      {{{"M2", "1e300"}},
       " --float",
       "parameter link2.m (theta[20], from the description's masses and centres of mass): "
       "expected a value within the float range (|x| <= 3.40282e+38) for --float, found 1e+300"},
      // A centre of mass of 1e200 m: refused where it is written.
      {{{"COM2", "[1e200, 0, 0]"}},
       "",
       ":21: arm.joints[1].link.inertial.origin.xyz: expected a "
       "position within +-1e+06 m in each coordinate, found "
       "[1e+200, 0, 0]"},
  };
  for (const Case& c : cases) {
    INFO(c.expected);
    const fs::path yaml = write(dir / "r.yaml", tiny(c.subs));
    const fs::path out = dir / "out";
    fs::remove_all(out);
    const CommandResult r = ars_gen(shq(yaml) + " --out " + shq(out) + c.flags, dir);
    CHECK(r.status == 1);
    CHECK(lines(r.err) == 1);
    CHECK_THAT(r.err, Contains(c.expected));
    CHECK_FALSE(fs::exists(out));
  }
  // A mass of 1e300 is representable in double precision (though B is then numerically
  // singular: the light bodies vanish beside it): generated anyway, it compiles, no `inf`.
  const fs::path yaml = write(dir / "big.yaml", tiny({{"M2", "1e300"}}));
  const CommandResult r =
      ars_gen(shq(yaml) + " --out " + shq(dir / "big") + " --allow-singular --quiet", dir);
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK(compile_and_list(dir / "big", "tiny") == "tiny\n[q1]\n[q2]\n");
}

TEST_CASE("hardening 5: a model whose B is singular is refused naming the body",
          "[cli][hardening]") {
  const fs::path dir = fresh_folder(kScratch, "singular");
  const std::string zero = "{ixx: 0, iyy: 0, izz: 0}";
  struct Case {
    std::map<std::string, std::string> subs;
    std::string expected;
  };
  const std::vector<Case> cases = {
      // The last link massless: its joint moves nothing.
      {{{"M2", "0"}, {"I2", zero}},
       "link 'link2': expected a model that can be simulated (the mass matrix B positive "
       "definite), found B singular at xi = 0: joint 'q2' moves no mass"},
      // The whole arm massless: the first joint already moves nothing.
      {{{"M1", "0"}, {"I1", zero}, {"M2", "0"}, {"I2", zero}},
       "link 'link1': expected a model that can be simulated (the mass matrix B positive "
       "definite), found B singular at xi = 0: joint 'q1' moves no mass"},
  };
  for (const Case& c : cases) {
    INFO(c.expected);
    const fs::path yaml = write(dir / "s.yaml", tiny(c.subs));
    const fs::path out = dir / "out";
    CommandResult r = ars_gen(shq(yaml) + " --out " + shq(out), dir);
    CHECK(r.status == 1);
    CHECK(lines(r.err) == 1);
    CHECK_THAT(r.err, Contains(c.expected));
    CHECK_THAT(r.err, Contains("pass --allow-singular"));
    CHECK_FALSE(fs::exists(out));
    // Asked for explicitly: a warning, and the files.
    r = ars_gen(shq(yaml) + " --out " + shq(out) + " --allow-singular", dir);
    CHECK(r.status == 0);
    CHECK_THAT(r.err, Contains("ars-gen: warning: " + c.expected));
    CHECK(fs::exists(out / "tiny.c"));
    fs::remove_all(out);
  }
  // A centre of mass 1e8 m away: refused at its line.
  const fs::path yaml = write(dir / "far.yaml", tiny({{"COM2", "[1e8, 0, 0]"}}));
  const CommandResult r = ars_gen(shq(yaml) + " --out " + shq(dir / "far"), dir);
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Contains("far.yaml:21: arm.joints[1].link.inertial.origin.xyz: expected a "
                             "position within +-1e+06 m"));
  // The shipped models pass the check (and generate).
  for (const char* shipped : {"reference.yaml", "z1_quad.yaml"}) {
    INFO(shipped);
    const CommandResult ok = ars_gen(shq(fs::path(ARS_SOURCE_DIR) / "models" / shipped) +
                                         " --out " + shq(dir / "shipped") + " --quiet",
                                     dir);
    CHECK(ok.status == 0);
    CHECK(ok.err.empty());
  }
}

TEST_CASE("hardening 6: the output is replaced as a set, with the real reason on failure",
          "[cli][hardening]") {
  const fs::path dir = fresh_folder(kScratch, "set");
  const fs::path out = dir / "out";
  const fs::path v1 = write(dir / "v1.yaml", tiny());
  const fs::path v2 = write(dir / "v2.yaml", tiny({{"M2", "0.07"}}));
  REQUIRE(ars_gen(shq(v1) + " --out " + shq(out) + " --quiet", dir).status == 0);

  // A target that cannot be replaced (a folder where NAME.json goes): nothing changes, and the
  // message says why.
  const std::map<std::string, std::string> before = [&] {
    fs::remove(out / "tiny.json");
    fs::create_directories(out / "tiny.json");
    write(out / "tiny.json" / "keep", "x");
    return ars::test::folder_snapshot(out);
  }();
  CommandResult r = ars_gen(shq(v2) + " --out " + shq(out), dir);
  CHECK(r.status == 1);
  CHECK(lines(r.err) == 1);
  CHECK_THAT(r.err, Contains("tiny.json: expected a file to replace, found a directory"));
  CHECK_THAT(r.err, !Contains("Success"));
  CHECK(ars::test::folder_snapshot(out) == before);
  fs::remove_all(out / "tiny.json");

  // --float, then without: the float files go, and --check calls a folder with them stale.
  REQUIRE(ars_gen(shq(v1) + " --out " + shq(out) + " --float --quiet", dir).status == 0);
  CHECK(fs::exists(out / "tiny_float.c"));
  const std::string stale_float = slurp(out / "tiny_float.c");
  REQUIRE(ars_gen(shq(v2) + " --out " + shq(out) + " --quiet", dir).status == 0);
  CHECK_FALSE(fs::exists(out / "tiny_float.c"));
  CHECK_FALSE(fs::exists(out / "tiny_float.h"));
  CHECK(ars::test::folder_snapshot(out).size() == 4);
  write(out / "tiny_float.c", stale_float);
  r = ars_gen(shq(v2) + " --check " + shq(out), dir);
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Contains("tiny_float.c is stale"));
  fs::remove(out / "tiny_float.c");
  CHECK(ars_gen(shq(v2) + " --check " + shq(out), dir).status == 0);

  // --mjcf into a folder: refused before anything is written, no DIR.tmp left.
  const std::map<std::string, std::string> current = ars::test::folder_snapshot(out);
  fs::create_directories(dir / "mj");
  r = ars_gen(shq(v1) + " --out " + shq(out) + " --mjcf " + shq(dir / "mj"), dir);
  CHECK(r.status == 1);
  CHECK(lines(r.err) == 1);
  CHECK_THAT(r.err, Contains("expected a file to replace, found a directory"));
  CHECK(ars::test::folder_snapshot(out) == current);
  CHECK(ars::test::folder_snapshot(dir / "mj").empty());
  CHECK_FALSE(fs::exists(dir / "mj.tmp"));

  // --mjcf that cannot export the model (a massless last link, generated anyway): the kernels
  // are not replaced either.
  const fs::path massless =
      write(dir / "massless.yaml", tiny({{"M2", "0"}, {"I2", "{ixx: 0, iyy: 0, izz: 0}"}}));
  r = ars_gen(
      shq(massless) + " --out " + shq(out) + " --allow-singular --mjcf " + shq(dir / "m.xml"), dir);
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Contains("to_mjcf"));
  CHECK(ars::test::folder_snapshot(out) == current);
  CHECK_FALSE(fs::exists(dir / "m.xml"));

  // A good --mjcf is written with the kernels; no temporary file is left anywhere.
  REQUIRE(
      ars_gen(shq(v1) + " --out " + shq(out) + " --mjcf " + shq(dir / "m.xml") + " --quiet", dir)
          .status == 0);
  CHECK_THAT(slurp(dir / "m.xml"), Contains("<mujoco model=\"tiny\">"));
  for (const fs::path& d : {out, dir})
    for (const auto& e : fs::directory_iterator(d)) {
      const std::string f = e.path().filename().string();
      INFO(f);
      CHECK(f.find(".tmp") == std::string::npos);
      CHECK(f.find(".new.") == std::string::npos);
      CHECK(f.find(".old.") == std::string::npos);
    }
}

TEST_CASE("hardening 7: --check does not depend on how the paths are spelled", "[cli][hardening]") {
  // The committed kernels, from the source tree, with every spelling of the same paths.
  const std::string root = ARS_SOURCE_DIR;
  const fs::path dir = fresh_folder(kScratch, "spelling");
  for (const std::string& args :
       {std::string("./models/reference.yaml --check generated/reference"),
        std::string("models/reference.yaml --check ./generated/reference/"),
        std::string("models//reference.yaml --check generated/../generated/reference"),
        root + "/models/reference.yaml --check " + root + "/generated/reference"}) {
    INFO(args);
    const CommandResult r =
        run_command("cd " + shq(root) + " && " + shq(ARS_GEN_EXE) + " " + args + " --quiet", dir);
    CHECK(r.status == 0);
    CHECK(r.err.empty());
    CHECK(r.out.empty());  // --quiet: nothing on stdout either
  }
  // --abi: the same header for every spelling of its folder.
  const CommandResult abi =
      run_command("cd " + shq(dir) + " && " + shq(ARS_GEN_EXE) + " --abi ./a/ --quiet && " +
                      shq(ARS_GEN_EXE) + " --abi a/../b --quiet",
                  dir);
  REQUIRE(abi.status == 0);
  CHECK(abi.out.empty());
  std::string a = slurp(dir / "a/ars_kernels.h"), b = slurp(dir / "b/ars_kernels.h");
  REQUIRE(a.find("--abi a\n") != std::string::npos);
  a.replace(a.find("--abi a\n"), 8, "--abi b\n");
  CHECK(a == b);
}

TEST_CASE("hardening 8: special files, folders, documents, overflows and long names",
          "[cli][hardening]") {
  const fs::path dir = fresh_folder(kScratch, "special");
  const fs::path out = dir / "out";
  struct Case {
    std::string path, expected;
  };
  const fs::path fifo = dir / "fifo.yaml";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  fs::create_directories(dir / "folder.yaml");
  const fs::path big = write(dir / "big.yaml", "");
  fs::resize_file(big, (std::uintmax_t{64} << 20) + 1);  // sparse: nothing is really written
  const fs::path two = write(dir / "two.yaml", tiny() + "---\n" + tiny());
  const fs::path far = write(dir / "far.yaml", tiny({{"ORIGIN2", "[0, 0, 1e160]"}}));
  const fs::path urdf_far =
      write(dir / "far.urdf",
            "<robot name='r'>\n<link name='root'/>\n"
            "<link name='l1'><inertial><mass value='0.1'/>"
            "<inertia ixx='1e-4' iyy='1e-4' izz='1e-4' ixy='0' ixz='0' iyz='0'/>"
            "</inertial></link>\n"
            "<joint name='j1' type='revolute'><parent link='root'/><child link='l1'/>\n"
            "<origin xyz='0 1e160 0'/><axis xyz='0 0 1'/>"
            "<limit lower='-1' upper='1' effort='1' velocity='1'/></joint>\n</robot>\n");
  const fs::path urdf_yaml =
      write(dir / "far_urdf.yaml",
            "name: far\nbody: {mass: 1.0, inertia: {ixx: 0.01, iyy: 0.01, izz: 0.02}}\n"
            "arm: {urdf: far.urdf, root_link: root, tip_link: l1}\n");
  // A key that spans lines (a broken quote): still one line, the key shown escaped.
  const fs::path multiline = write(dir / "multiline.yaml", tiny() + "\"x\\ny\": 1\n");
  const std::string long_name(300, 'a');
  const fs::path long_yaml = write(dir / "long.yaml", tiny({{"NAME", long_name}}));
  const std::vector<Case> cases = {
      {fifo.string(), fifo.string() + ": expected a readable description file, found a FIFO"},
      {"/dev/zero", "/dev/zero: expected a readable description file, found a character device"},
      {(dir / "folder.yaml").string(), (dir / "folder.yaml").string() +
                                           ": expected a readable description file, found a "
                                           "directory"},
      {big.string(), big.string() + ": expected a readable description file, found a file of "
                                    "67108865 bytes (more than the 67108864 an input may have)"},
      {two.string(), ": expected one YAML document, found 2"},
      {far.string(), far.string() + ":16: arm.joints[1].origin.xyz: expected a position within "
                                    "+-1e+06 m in each coordinate, found [0, 0, 1e+160]"},
      {urdf_yaml.string(), urdf_far.string() + ":5: joint 'j1': <origin xyz>: expected a position "
                                               "within +-1e+06 m in each coordinate, found [0, "
                                               "1e+160, 0]"},
      {multiline.string(), multiline.string() + ":22: (top level): expected one of name, "
                                                "gravity, body, camera, arm, end_effector, "
                                                "part_points, payload, urdf, base_link, tip_link, "
                                                "base, extends, found unknown key 'x\\ny'"},
      {long_yaml.string(), long_yaml.string() + ":1: name: expected a name of at most 64 "
                                                "characters (it names files and C symbols), "
                                                "found 300 characters"},
  };
  for (const Case& c : cases) {
    INFO(c.path);
    const CommandResult r = ars_gen(shq(c.path) + " --out " + shq(out), dir);
    CHECK(r.status == 1);
    CHECK(lines(r.err) == 1);
    CHECK_THAT(r.err, Contains(c.expected));
    CHECK_FALSE(fs::exists(out));
  }
  // A FIFO as the arm's URDF does not hang either.
  const fs::path urdf_fifo = dir / "arm_fifo.urdf";
  REQUIRE(::mkfifo(urdf_fifo.c_str(), 0600) == 0);
  const fs::path y =
      write(dir / "fifo_urdf.yaml",
            "name: f\nbody: {mass: 1.0, inertia: {ixx: 0.01, iyy: 0.01, izz: 0.02}}\n"
            "arm: {urdf: arm_fifo.urdf, root_link: root, tip_link: l1}\n");
  const CommandResult r = ars_gen(shq(y) + " --out " + shq(out), dir);
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Contains(":3: arm.urdf: expected a readable URDF file, found a FIFO"));
}

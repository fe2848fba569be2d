// The emitted files: committed copies up to date, byte-identical regeneration, a complete
// manifest, and the emitter's small pieces pinned by golden strings.
#include "description/loader.hpp"
#include "description/parameters.hpp"
#include "emit/c_emitter.hpp"
#include "emit/generate.hpp"
#include "emit/kernels.hpp"
#include "emit/template.hpp"
#include "symbolic/lagrangian.hpp"

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <random>
#include <regex>
#include <cctype>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using namespace ars::gen;

namespace {

std::string read_file(const std::string& path) {
  std::ifstream is(path, std::ios::binary);
  std::stringstream ss;
  ss << is.rdbuf();
  return ss.str();
}

// The labels the committed banner was generated with (the README's regeneration command).
const GenerateOptions kReferenceLabels{"models/reference.yaml", "generated/reference"};

}  // namespace

// The committed models as generated/models.txt lists them (the build and the install rules read
// the same list).
static std::vector<std::string> committed_models() {
  std::ifstream is(ARS_SOURCE_DIR "/generated/models.txt");
  std::vector<std::string> names;
  for (std::string line; std::getline(is, line);)
    if (!line.empty() && line[0] != '#') names.push_back(line);
  return names;
}

TEST_CASE("generate: every committed model in generated/ is what the generator produces",
          "[generate][stale]") {
  const std::vector<std::string> names = committed_models();
  // (The list is read, not empty: the paper's model and its quaternion twin are in it.)
  for (const char* expected : {"reference", "reference_quat"})
    REQUIRE(std::find(names.begin(), names.end(), expected) != names.end());
  for (const std::string& name : names) {
    DYNAMIC_SECTION(name) {
      const std::string description = "models/" + name + ".yaml", dir = "generated/" + name;
      const Model model = load_description(ARS_SOURCE_DIR "/" + description);
      const Generated gen = generate(model, GenerateOptions{description, dir});
      REQUIRE(gen.files.size() == 4);
      for (const GeneratedFile& f : gen.files) {
        const std::string committed = read_file(ARS_SOURCE_DIR "/" + dir + "/" + f.name);
        if (committed != f.contents)
          FAIL(dir << "/" << f.name << " is stale: run build/bin/ars-gen " << description
                   << " --out " << dir);
      }
    }
  }
}

TEST_CASE("generate: the committed ABI header is what the generator produces",
          "[generate][stale]") {
  const GeneratedFile abi = generate_abi_header("generated/abi");
  REQUIRE(abi.name == "ars_kernels.h");
  if (read_file(ARS_SOURCE_DIR "/generated/abi/ars_kernels.h") != abi.contents)
    FAIL("generated/abi/ars_kernels.h is stale: run build/bin/ars-gen --abi generated/abi");
}

TEST_CASE("generate: regeneration is byte-identical", "[generate]") {
  const Model model = load_description(ARS_SOURCE_DIR "/models/reference.yaml");
  const Generated a = generate(model, kReferenceLabels);
  const Generated b = generate(model, kReferenceLabels);
  REQUIRE(a.files.size() == b.files.size());
  for (size_t i = 0; i < a.files.size(); ++i) CHECK(a.files[i].contents == b.files[i].contents);
}

TEST_CASE("generate: banner and manifest say what the files are", "[generate]") {
  const Model model = load_description(ARS_SOURCE_DIR "/models/reference.yaml");
  const Generated gen = generate(model, kReferenceLabels);
  for (const GeneratedFile& f : gen.files) {
    if (f.name.ends_with(".json")) continue;
    INFO(f.name);
    CHECK_THAT(f.contents, Catch::Matchers::Contains("DO NOT EDIT"));
    CHECK_THAT(f.contents, Catch::Matchers::Contains(model.source_hash));
    CHECK_THAT(f.contents,
               Catch::Matchers::Contains(
                   "build/bin/ars-gen models/reference.yaml --out generated/reference"));
  }
  const std::string& json = gen.files[3].contents;
  CHECK_THAT(json, Catch::Matchers::Contains("\"dof\": 11"));
  CHECK_THAT(json, Catch::Matchers::Contains(
                       "\"coordinates\": [\"x\", \"y\", \"z\", \"roll\", \"pitch\", \"yaw\""));
  CHECK_THAT(json, Catch::Matchers::Contains("Rz(yaw) Ry(pitch) Rx(roll)"));
  CHECK_THAT(json,
             Catch::Matchers::Contains("\"description_sha256\": \"" + model.source_hash + "\""));
  for (const std::string& name : parameter_names(model))
    CHECK_THAT(json, Catch::Matchers::Contains("\"name\": \"" + name + "\""));
  for (const char* symbol :
       {"default_parameters", "joint_limits", "mass_matrix", "coriolis", "coriolis_matrix",
        "gravity", "bias", "forward_dynamics", "energy", "body_rotation", "ee_pose", "camera_pose",
        "part_points_camera", "part_jacobian_camera", "euler_rate_matrix", "euler_rate_matrix_dot"})
    CHECK_THAT(json, Catch::Matchers::Contains(std::string("\"symbol\": \"ars_reference_") +
                                               symbol + "\""));
  CHECK_THAT(json, Catch::Matchers::Contains("\"kernel_abi_version\": 4,"));
  // The visual servo's geometry: the camera 10 cm ahead, 5 cm below, sRu = diag(-1, 1, -1)
  // (column-major), and the part's four corners in the ee frame (shortest round-trip numbers).
  CHECK_THAT(json, Catch::Matchers::Contains(
                       "\"camera\": {\"frame\": \"{Rs} in the body frame\", "
                       "\"p_BS\": [0.1, 0.0, -0.05], "
                       "\"R_BS\": [-1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -1.0]},"));
  CHECK_THAT(json, Catch::Matchers::Contains("\"part_points_ee\": [[0.1, 0.1, 0.0], "
                                             "[-0.1, 0.1, 0.0], "
                                             "[-0.1, -0.1, 0.0], "
                                             "[0.1, -0.1, 0.0]],"));
}

TEST_CASE("generate: the table's type is the ABI header's, initialised field by field",
          "[generate]") {
  // NAME.h declares no table type of its own: it includes ars_kernels.h, whose fields come
  // from the descriptor table; NAME.c names each field it sets, so an order change cannot
  // point a field at a sibling.
  const Model model = load_description(ARS_SOURCE_DIR "/models/reference.yaml");
  const Generated gen = generate(model, kReferenceLabels);
  const std::string& h = gen.files[0].contents;
  const std::string& c = gen.files[1].contents;
  const std::string abi = generate_abi_header("generated/abi").contents;
  REQUIRE(gen.files[0].name == "reference.h");
  REQUIRE(gen.files[1].name == "reference.c");
  CHECK_THAT(h, Catch::Matchers::Contains("#include \"ars_kernels.h\""));
  CHECK(h.find("typedef struct") == std::string::npos);
  CHECK_THAT(abi, Catch::Matchers::Contains("#define ARS_KERNELS_ABI_VERSION 4\n"));
  CHECK_THAT(abi, Catch::Matchers::Contains(
                      "  void (*camera_pose)(const double* xi, double* p_WS, double* R_WS);\n"));
  CHECK_THAT(abi, Catch::Matchers::Contains(
                      "  void (*joint_limits)(double* lower, double* upper, double* velocity);\n"));
  CHECK_THAT(abi, Catch::Matchers::Contains("} ars_kernels;"));
  CHECK_THAT(h,
             Catch::Matchers::Contains(
                 "void ars_reference_camera_pose(const double* xi, double* p_WS, double* R_WS);"));
  CHECK_THAT(
      h, Catch::Matchers::Contains(
             "void ars_reference_joint_limits(double* lower, double* upper, double* velocity);"));
  CHECK_THAT(c, Catch::Matchers::Contains("  .camera_pose = ars_reference_camera_pose,\n"));
  CHECK_THAT(c, Catch::Matchers::Contains("  .joint_limits = ars_reference_joint_limits,\n"));
  CHECK_THAT(c, Catch::Matchers::Contains("  .table_size = sizeof(ars_kernels),\n"));
  CHECK_THAT(c, Catch::Matchers::Contains(
                    "  .params = {.num_bodies = 6, .body_first = 0, .body_stride = 10, "
                    ".payload_mass = 60, .gravity = 61},\n"));
  // Every kernel of the descriptor table is a field of the ABI's tables and of ARS_KERNELS_FOREACH.
  for (const emit::KernelDescriptor& k : emit::kernel_descriptors()) {
    INFO(k.name);
    CHECK_THAT(abi, Catch::Matchers::Contains("(*" + k.name + ")("));
    CHECK_THAT(abi, Catch::Matchers::Contains("  X(" + k.name + ")"));
    CHECK_THAT(c, Catch::Matchers::Contains("  ." + k.name + " = ars_reference_" + k.name + ",\n"));
  }
}

TEST_CASE("generate: joint limits print round-trip, continuous joints as HUGE_VAL", "[generate]") {
  // inline_arm.yaml: q1 revolute in [-pi/2, pi/2] at 2 rad/s; q2 continuous, no velocity limit.
  const Model model = load_description(ARS_SOURCE_DIR "/tests/generator/data/inline_arm.yaml");
  const Generated gen = generate(model, {"inline_arm.yaml", "out"});
  REQUIRE(gen.files[1].name == "two_link.c");
  CHECK_THAT(
      gen.files[1].contents,
      Catch::Matchers::Contains(
          "void ars_two_link_joint_limits(double* lower, double* upper, double* velocity) {\n"
          "  lower[0] = -1.5707963267948966; upper[0] = 1.5707963267948966; velocity[0] = 2.0; /* "
          "q1 */\n"
          "  lower[1] = -HUGE_VAL; upper[1] = HUGE_VAL; velocity[1] = 0.0; /* q2 */\n"
          "}\n"));
  CHECK_THAT(gen.files[3].contents,
             Catch::Matchers::Contains("{\"name\": \"q2\", \"lower\": null, \"upper\": null"));
  // The efforts: q1's 1 N m, none given for q2 (0).
  CHECK_THAT(gen.files[1].contents,
             Catch::Matchers::Contains("void ars_two_link_joint_efforts(double* effort) {\n"
                                       "  effort[0] = 1.0; /* q1 */\n"
                                       "  effort[1] = 0.0; /* q2 */\n"
                                       "}\n"));
}

TEST_CASE("emit: a small expression emits as pinned", "[emit][golden]") {
  sym::Graph g;
  const sym::Id x = g.variable(sym::Input::kXi, 3), t = g.variable(sym::Input::kTheta, 0);
  const sym::Id s = g.sin(x);
  const sym::Id e = g.sub(g.mul(t, s), g.mul(g.constant(0.1), s));
  const emit::KernelBody body = emit::emit_body(g, {{"out", {e, s, g.zero()}, {}}});
  // sin through the batch routine: the angle, a zero for an even count, the call, the sine
  // at [2 + 0] (the cosines would be at [4 + j]).
  CHECK(body.code ==
        "  double t0[6];\n"
        "  t0[0] = xi[3];\n"
        "  t0[1] = 0.0;\n"
        "  ars_sincos_n(t0, 2);\n"
        "  const double t1 = 0.1 * t0[2];\n"
        "  const double t2 = theta[0] * t0[2];\n"
        "  const double t3 = t2 - t1;\n"
        "  out[0] = t3;\n"
        "  out[1] = t0[2];\n"
        "  out[2] = 0.0;\n");
  CHECK(body.ops.mul == 2);
  CHECK(body.ops.add == 1);
  CHECK(body.ops.trig == 1);
  CHECK(body.uses_theta);
  CHECK_FALSE(body.uses_xi_dot);
}

TEST_CASE("emit: the angles' sin and cos are one batch, each angle once", "[emit][golden]") {
  sym::Graph g;
  const sym::Id x = g.variable(sym::Input::kXi, 1), y = g.variable(sym::Input::kXi, 2);
  const sym::Id sx = g.sin(x), cx = g.cos(x), sy = g.sin(y);
  const std::vector<emit::OutputArray> out = {{"out", {g.mul(sx, cx), sy, cx}, {}}};
  const emit::KernelBody body = emit::emit_body(g, out);
  // Two angles (in the emission order, no padding), one call: sines at [2 + j], cosines at
  // [4 + j].
  CHECK(body.code ==
        "  double t0[6];\n"
        "  t0[0] = xi[2];\n"
        "  t0[1] = xi[1];\n"
        "  ars_sincos_n(t0, 2);\n"
        "  const double t1 = t0[3] * t0[5];\n"
        "  out[0] = t1;\n"
        "  out[1] = t0[2];\n"
        "  out[2] = t0[5];\n");
  CHECK(body.ops.trig == 3);
  // The float kernels call sinf and cosf.
  const emit::KernelBody f = emit::emit_body(g, out, emit::Precision::kFloat);
  CHECK(f.code.find("ars_sincos") == std::string::npos);
  CHECK_THAT(f.code, Catch::Matchers::Contains("= sinf(xi[1]);\n"));
  CHECK_THAT(f.code, Catch::Matchers::Contains("= cosf(xi[1]);\n"));
  CHECK(f.ops.trig == 3);
}

TEST_CASE("emit: constants round-trip", "[emit]") {
  for (double v : {0.1, 1.0 / 3.0, -2.5e-17, 6.02214076e23, 1.0, 0.0}) {
    const std::string s = emit::format_double(v);
    CHECK(std::strtod(s.c_str(), nullptr) == v);
  }
  CHECK(emit::format_double(2.0) == "2.0");
}

namespace {

// v's bits, so that -0.0 and 0.0 differ and NaN payloads would be seen.
std::uint64_t bits(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

// The number of significant digits of a literal such as "-1.25e-05" or "0.0031".
int significant_digits(const std::string& s) {
  std::string digits;
  for (char ch : s.substr(0, s.find_first_of("eE")))
    if (std::isdigit(static_cast<unsigned char>(ch))) digits += ch;
  const size_t first = digits.find_first_not_of('0');
  if (first == std::string::npos) return 1;
  digits = digits.substr(first);
  return static_cast<int>(digits.find_last_not_of('0') + 1);
}

}  // namespace

TEST_CASE("emit: constants are the shortest literal that parses back bit for bit", "[emit]") {
  CHECK(emit::format_double(0.0031) == "0.0031");
  CHECK(emit::format_double(2.31e-05) == "2.31e-05");
  CHECK(emit::format_double(0.1 + 0.2) == "0.30000000000000004");  // needs all 17 digits
  CHECK(emit::format_double(-0.0) == "-0.0");
  // The reference model's base.mcx is m * c_x = 1.55 * 0.002 computed in double, which is not
  // the double nearest 0.0031: its shortest exact form has 17 digits. Printing "0.0031" would
  // change the kernels' values, so the emitter keeps it.
  CHECK(1.55 * 0.002 != 0.0031);
  CHECK(emit::format_double(1.55 * 0.002) == "0.0031000000000000003");
  // Seeded random bit patterns over the whole finite range, and decimal-looking values like a
  // description's: each literal parses back to the same bits, and one digit fewer never does.
  std::mt19937_64 rng(20261216);
  std::uniform_real_distribution<double> decimal(-2.0, 2.0);
  int checked = 0;
  for (int i = 0; i < 20000; ++i) {
    double v;
    if (i % 2 == 0) {
      const std::uint64_t b = rng();
      std::memcpy(&v, &b, sizeof v);
      if (!std::isfinite(v)) continue;
    } else {
      v = std::round(decimal(rng) * 1e6) / 1e6;  // 0.001234-like constants
    }
    const std::string s = emit::format_double(v);
    INFO(s);
    REQUIRE(bits(std::strtod(s.c_str(), nullptr)) == bits(v));
    const int d = significant_digits(s);
    if (d > 1) {
      const std::string shorter = fmt::format("{:.{}g}", v, d - 1);
      INFO(shorter);
      REQUIRE(bits(std::strtod(shorter.c_str(), nullptr)) != bits(v));
    }
    ++checked;
  }
  CHECK(checked > 19000);
}

TEST_CASE(
    "generate: every emitted constant is the graph's value bit for bit (the kernels' "
    "values do not depend on how constants are printed)",
    "[generate][emit]") {
  for (const char* path :
       {ARS_SOURCE_DIR "/models/reference.yaml", ARS_SOURCE_DIR "/models/z1_quad.yaml"}) {
    INFO(path);
    const Model model = load_description(path);
    const sym::SymbolicModel sm = sym::derive(model);
    int constants = 0;
    for (size_t i = 0; i < sm.graph.size(); ++i) {
      const sym::Node& n = sm.graph.node(static_cast<sym::Id>(i));
      if (n.op != sym::Op::kConst) continue;
      const std::string s = emit::format_double(n.value);
      INFO(s);
      REQUIRE(bits(std::strtod(s.c_str(), nullptr)) == bits(n.value));
      ++constants;
    }
    CHECK(constants > 10);
    // And the literals in the emitted C are those forms: each is the shortest of its value.
    const Generated g = generate(model, kReferenceLabels);
    const std::regex literal(R"((?:^|[^\w.])(-?\d+\.\d+(?:e[-+]?\d+)?|\d+e[-+]?\d+)(?![\w.]))");
    int literals = 0;
    for (const GeneratedFile& f : g.files) {
      if (f.name.size() < 2 || f.name.substr(f.name.size() - 2) != ".c") continue;
      for (auto it = std::sregex_iterator(f.contents.begin(), f.contents.end(), literal);
           it != std::sregex_iterator(); ++it) {
        const std::string tok = (*it)[1];
        INFO(f.name << ": " << tok);
        CHECK(emit::format_double(std::strtod(tok.c_str(), nullptr)) == tok);
        ++literals;
      }
    }
    CHECK(literals > 50);
  }
}

TEST_CASE("generate: matrix elements are commented with their (row, col), column-major",
          "[generate][emit]") {
  const Model model = load_description(ARS_SOURCE_DIR "/models/reference.yaml");
  const Generated g = generate(model, kReferenceLabels);
  std::string c;
  for (const GeneratedFile& f : g.files)
    if (f.name == "reference.c") c = f.contents;
  const int n = model.dof();
  // B is n x n: element k is at (k % n, k / n).
  for (int k : {0, 1, n, n + 2, n * n - 1}) {
    const std::string head = fmt::format("  B[{}] = ", k);
    const size_t at = c.find(head);
    REQUIRE(at != std::string::npos);
    const std::string line = c.substr(at, c.find('\n', at) - at);
    INFO(line);
    CHECK_THAT(line, Catch::Matchers::EndsWith(fmt::format("; /* ({}, {}) */", k % n, k / n)));
  }
  // The part Jacobian is 3*num_points x num_joints.
  const int rows = 3 * static_cast<int>(model.part_points_ee.size());
  const size_t at = c.find(fmt::format("  J[{}] = ", rows + 1));
  REQUIRE(at != std::string::npos);
  CHECK_THAT(c.substr(at, c.find('\n', at) - at), Catch::Matchers::EndsWith("/* (1, 1) */"));
  // Vectors are not commented.
  const size_t g0 = c.find("  g[0] = ");
  REQUIRE(g0 != std::string::npos);
  CHECK(c.substr(g0, c.find('\n', g0) - g0).find("/*") == std::string::npos);
}

TEST_CASE("generate: the banner and the manifest name the generator's revision", "[generate]") {
  const std::string revision = generator_revision();
  REQUIRE(revision.size() == 12);
  CHECK(revision.find_first_not_of("0123456789abcdef") == std::string::npos);
  CHECK(generator_version() == std::string(ARS_VERSION) + " (generator " + revision + ")");
  const Model model = load_description(ARS_SOURCE_DIR "/models/reference.yaml");
  for (const GeneratedFile& f : generate(model, kReferenceLabels).files) {
    INFO(f.name);
    CHECK_THAT(f.contents, Catch::Matchers::Contains(revision));
  }
}

TEST_CASE("emit: float literals round-trip to the float nearest the value", "[emit][float]") {
  for (double v : {0.1, 1.0 / 3.0, -2.5e-17, 6.02214076e23, 1.0, 0.0, 0.050000000000000003}) {
    const std::string s = emit::format_literal(v, emit::Precision::kFloat);
    INFO(s);
    REQUIRE(s.back() == 'f');
    CHECK(std::strtof(s.c_str(), nullptr) == static_cast<float>(v));
  }
  CHECK(emit::format_literal(2.0, emit::Precision::kFloat) == "2.0f");
  CHECK(emit::format_literal(0.1, emit::Precision::kDouble) == emit::format_double(0.1));
}

TEST_CASE("generate: --float adds the single-precision files and nothing else changes",
          "[generate][float]") {
  const Model model = load_description(ARS_SOURCE_DIR "/models/reference.yaml");
  GenerateOptions options = kReferenceLabels;
  options.single_precision = true;
  const Generated plain = generate(model, kReferenceLabels);
  const Generated with_float = generate(model, options);
  REQUIRE(with_float.files.size() == plain.files.size() + 2);
  auto file = [](const Generated& g, const std::string& name) -> const std::string& {
    for (const GeneratedFile& f : g.files)
      if (f.name == name) return f.contents;
    FAIL("no file " << name);
    throw;
  };
  const std::string& h = file(with_float, "reference_float.h");
  const std::string& c = file(with_float, "reference_float.c");
  // The double kernels are the same code (only the banner's regeneration line names --float).
  auto after_banner = [](const std::string& f) { return f.substr(f.find(" */\n")); };
  CHECK(after_banner(file(with_float, "reference.c")) == after_banner(file(plain, "reference.c")));
  for (const std::string& f : {h, c})
    CHECK_THAT(f, Catch::Matchers::Contains("--out generated/reference --float"));
  // Every kernel but the constant joint limits, in float, and no double left in the code.
  for (const char* k : {"default_parameters", "mass_matrix", "coriolis", "coriolis_matrix",
                        "gravity", "bias", "forward_dynamics", "energy", "body_rotation", "ee_pose",
                        "camera_pose", "part_points_camera", "part_jacobian_camera",
                        "euler_rate_matrix", "euler_rate_matrix_dot"}) {
    const std::string symbol = std::string("ars_reference_") + k + "_f(";
    INFO(symbol);
    CHECK_THAT(h, Catch::Matchers::Contains(symbol));
    CHECK_THAT(c, Catch::Matchers::Contains(symbol));
  }
  CHECK(c.find("double") == std::string::npos);
  CHECK(c.find("sin(") == std::string::npos);
  CHECK(c.find("cos(") == std::string::npos);
  CHECK_THAT(file(with_float, "reference.json"),
             Catch::Matchers::Contains(
                 "\"symbol\": \"ars_reference_mass_matrix_f\", \"scalar\": \"float\""));
  const Generated again = generate(model, options);
  for (size_t i = 0; i < again.files.size(); ++i)
    CHECK(again.files[i].contents == with_float.files[i].contents);
}

TEST_CASE("emit: a template with a missing or unused substitution is an error", "[emit]") {
  CHECK(emit::render("a {{X}} b", {{"X", "1"}}) == "a 1 b");
  CHECK_THROWS_WITH(emit::render("a {{X}} {{Y}}", {{"X", "1"}}),
                    Catch::Matchers::Contains("{{Y}}"));
  CHECK_THROWS_WITH(emit::render("a {{X}}", {{"X", "1"}, {"Z", "2"}}),
                    Catch::Matchers::Contains("'Z' is unused"));
}

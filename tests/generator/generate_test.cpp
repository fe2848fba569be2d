// The emitted files: committed copies up to date, byte-identical regeneration, a complete
// manifest, and the emitter's small pieces pinned by golden strings.
#include "description/loader.hpp"
#include "description/parameters.hpp"
#include "emit/c_emitter.hpp"
#include "emit/generate.hpp"
#include "emit/kernels.hpp"
#include "emit/template.hpp"

#include <catch2/catch.hpp>

#include <cstdlib>
#include <fstream>
#include <sstream>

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

TEST_CASE("generate: the committed generated/reference is what the generator produces", "[generate][stale]") {
  const Model model = load_description(ARS_SOURCE_DIR "/models/reference.yaml");
  const Generated gen = generate(model, kReferenceLabels);
  REQUIRE(gen.files.size() == 4);
  for (const GeneratedFile& f : gen.files) {
    const std::string committed = read_file(std::string(ARS_SOURCE_DIR "/generated/reference/") + f.name);
    if (committed != f.contents)
      FAIL("generated/reference/" << f.name
                                  << " is stale: run build/bin/ars-gen models/reference.yaml --out generated/reference");
  }
}

TEST_CASE("generate: the committed ABI header is what the generator produces", "[generate][stale]") {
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
    CHECK_THAT(f.contents, Catch::Matchers::Contains("build/bin/ars-gen models/reference.yaml --out generated/reference"));
  }
  const std::string& json = gen.files[3].contents;
  CHECK_THAT(json, Catch::Matchers::Contains("\"dof\": 11"));
  CHECK_THAT(json, Catch::Matchers::Contains("\"coordinates\": [\"x\", \"y\", \"z\", \"roll\", \"pitch\", \"yaw\""));
  CHECK_THAT(json, Catch::Matchers::Contains("Rz(yaw) Ry(pitch) Rx(roll)"));
  CHECK_THAT(json, Catch::Matchers::Contains("\"description_sha256\": \"" + model.source_hash + "\""));
  for (const std::string& name : parameter_names(model))
    CHECK_THAT(json, Catch::Matchers::Contains("\"name\": \"" + name + "\""));
  for (const char* symbol : {"default_parameters", "joint_limits", "mass_matrix", "coriolis",
                             "coriolis_matrix", "gravity", "bias", "forward_dynamics", "energy",
                             "body_rotation", "ee_pose", "camera_pose", "part_points_camera",
                             "part_jacobian_camera", "euler_rate_matrix", "euler_rate_matrix_dot"})
    CHECK_THAT(json, Catch::Matchers::Contains(std::string("\"symbol\": \"ars_reference_") + symbol + "\""));
  CHECK_THAT(json, Catch::Matchers::Contains("\"kernel_abi_version\": 4,"));
  // The visual servo's geometry: the camera 10 cm ahead, 5 cm below, sRu = diag(-1, 1, -1)
  // (column-major), and the part's four corners in the ee frame (shortest round-trip numbers).
  CHECK_THAT(json, Catch::Matchers::Contains(
                       "\"camera\": {\"frame\": \"{Rs} in the body frame\", "
                       "\"p_BS\": [0.1, 0.0, -0.05], "
                       "\"R_BS\": [-1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -1.0]},"));
  CHECK_THAT(json, Catch::Matchers::Contains(
                       "\"part_points_ee\": [[0.1, 0.1, 0.0], "
                       "[-0.1, 0.1, 0.0], "
                       "[-0.1, -0.1, 0.0], "
                       "[0.1, -0.1, 0.0]],"));
}

TEST_CASE("generate: the table's type is the ABI header's, initialised field by field", "[generate]") {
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
  CHECK_THAT(h, Catch::Matchers::Contains(
                    "void ars_reference_camera_pose(const double* xi, double* p_WS, double* R_WS);"));
  CHECK_THAT(h, Catch::Matchers::Contains(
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
  CHECK_THAT(gen.files[1].contents,
             Catch::Matchers::Contains(
                 "void ars_two_link_joint_limits(double* lower, double* upper, double* velocity) {\n"
                 "  lower[0] = -1.5707963267948966; upper[0] = 1.5707963267948966; velocity[0] = 2.0; /* q1 */\n"
                 "  lower[1] = -HUGE_VAL; upper[1] = HUGE_VAL; velocity[1] = 0.0; /* q2 */\n"
                 "}\n"));
  CHECK_THAT(gen.files[3].contents,
             Catch::Matchers::Contains("{\"name\": \"q2\", \"lower\": null, \"upper\": null"));
}

TEST_CASE("emit: a small expression emits as pinned", "[emit][golden]") {
  sym::Graph g;
  const sym::Id x = g.variable(sym::Input::kXi, 3), t = g.variable(sym::Input::kTheta, 0);
  const sym::Id s = g.sin(x);
  const sym::Id e = g.sub(g.mul(t, s), g.mul(g.constant(0.1), s));
  const emit::KernelBody body = emit::emit_body(g, {{"out", {e, s, g.zero()}, {}}});
  CHECK(body.code ==
        "  const double t0 = sin(xi[3]);\n"
        "  const double t1 = 0.10000000000000001 * t0;\n"
        "  const double t2 = theta[0] * t0;\n"
        "  const double t3 = t2 - t1;\n"
        "  out[0] = t3;\n"
        "  out[1] = t0;\n"
        "  out[2] = 0.0;\n");
  CHECK(body.ops.mul == 2);
  CHECK(body.ops.add == 1);
  CHECK(body.ops.trig == 1);
  CHECK(body.uses_theta);
  CHECK_FALSE(body.uses_xi_dot);
}

TEST_CASE("emit: constants round-trip", "[emit]") {
  for (double v : {0.1, 1.0 / 3.0, -2.5e-17, 6.02214076e23, 1.0, 0.0}) {
    const std::string s = emit::format_double(v);
    CHECK(std::strtod(s.c_str(), nullptr) == v);
  }
  CHECK(emit::format_double(2.0) == "2.0");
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

TEST_CASE("generate: --float adds the single-precision files and nothing else changes", "[generate][float]") {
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
  for (const char* k : {"default_parameters", "mass_matrix", "coriolis", "coriolis_matrix", "gravity",
                        "bias", "forward_dynamics", "energy", "body_rotation", "ee_pose",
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
             Catch::Matchers::Contains("\"symbol\": \"ars_reference_mass_matrix_f\", \"scalar\": \"float\""));
  const Generated again = generate(model, options);
  for (size_t i = 0; i < again.files.size(); ++i) CHECK(again.files[i].contents == with_float.files[i].contents);
}

TEST_CASE("emit: a template with a missing or unused substitution is an error", "[emit]") {
  CHECK(emit::render("a {{X}} b", {{"X", "1"}}) == "a 1 b");
  CHECK_THROWS_WITH(emit::render("a {{X}} {{Y}}", {{"X", "1"}}), Catch::Matchers::Contains("{{Y}}"));
  CHECK_THROWS_WITH(emit::render("a {{X}}", {{"X", "1"}, {"Z", "2"}}), Catch::Matchers::Contains("'Z' is unused"));
}

// The emitted files: committed copies up to date, byte-identical regeneration, a complete
// manifest, and the emitter's small pieces pinned by golden strings.
#include "description/loader.hpp"
#include "description/parameters.hpp"
#include "emit/c_emitter.hpp"
#include "emit/generate.hpp"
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
  for (const char* symbol : {"mass_matrix", "coriolis", "coriolis_matrix", "gravity", "bias",
                             "forward_dynamics", "ee_pose", "part_points_camera",
                             "part_jacobian_camera", "euler_rate_matrix", "euler_rate_matrix_dot"})
    CHECK_THAT(json, Catch::Matchers::Contains(std::string("\"symbol\": \"ars_reference_") + symbol + "\""));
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

TEST_CASE("emit: a template with a missing or unused substitution is an error", "[emit]") {
  CHECK(emit::render("a {{X}} b", {{"X", "1"}}) == "a 1 b");
  CHECK_THROWS_WITH(emit::render("a {{X}} {{Y}}", {{"X", "1"}}), Catch::Matchers::Contains("{{Y}}"));
  CHECK_THROWS_WITH(emit::render("a {{X}}", {{"X", "1"}, {"Z", "2"}}), Catch::Matchers::Contains("'Z' is unused"));
}

// A user's own model in the simulator: the kernels of z1_quad (the Unitree Z1 on a quadrotor,
// generated at build time from its URDF and built as a shared library by
// ars_add_model(... MODULE)) loaded by a scenario's `model_library:`, flown by the paper's
// controller; and the one-line errors of a library that is missing or not the model's.
#include "helpers.hpp"
#include "sim/scenario.hpp"
#include "sim/simulation.hpp"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

using namespace ars::sim;
using ars::sim::testing::error_of;

namespace {

// A hover of z1_quad (6 joints): zero references, the velocity-control gains extended to six
// joints, the arm bent inside every limit.
std::string z1_hover(const std::string& library, const std::string& model = "z1_quad") {
  return "name: z1_hover\n"
         "model: " +
         model +
         "\n"
         "model_library: " +
         library +
         "\n"
         "duration: 3\n"
         "controller:\n"
         "  gains: {k1: 3, alpha1: 5, k2: 10, alpha2: 5,\n"
         "          K_r: [10, 10, 10, 1000, 1000, 1000, 1000, 1000, 1000],\n"
         "          alpha_r: [5, 5, 5, 2500, 2500, 2500, 2500, 2500, 2500]}\n"
         "initial: {position: [0, 0, 2], q: [0.2, 1.0, -1.2, 0.3, 0.2, 0.1]}\n"
         "references:\n"
         "  v_x: {amplitude: 0.2, period: 20}\n"
         "  q_dot: [{}, {}, {}, {}, {}, {amplitude: 0.2, period: 10}]\n";
}

}  // namespace

TEST_CASE("a scenario flies a user's model loaded from its shared library",
          "[scenario][user_model]") {
  const Scenario s = parse_scenario(z1_hover(ARS_Z1_QUAD_MODULE), "tests/x.yaml");
  const ars_kernels* k = find_model("z1_quad");
  REQUIRE(k != nullptr);
  CHECK(std::string(k->name) == "z1_quad");
  CHECK(k->num_joints == 6);
  CHECK(s.q0.size() == 6);
  CHECK_THAT(known_models(), Catch::Matchers::Contains("z1_quad"));
  // No quaternion twin z1_quad_quat is known: the default plant is the model itself.
  CHECK(s.plant_base == "euler_zyx");

  Simulation sim(s);
  sim.run();
  REQUIRE_FALSE(sim.outcome().diverged);
  // The controller holds the 8.2 kg system: thrust m g (the model's own mass, exact here), and
  // the v_x and wrist references tracked.
  Eigen::VectorXd theta(k->num_params);
  k->default_parameters(theta.data());
  double mass = 0;
  for (int b = 0; b < k->params.num_bodies; ++b)
    mass += theta(ars_body_parameter(&k->params, b, ARS_BODY_M));
  CHECK(mass > 8);
  CHECK(sim.controller().state().u == Approx(mass * 9.81).epsilon(0.02));
  const Log& log = sim.log();
  const size_t last = log.rows() - 1;
  CHECK(log.at(last, log.column("v_x_W [m/s]")) ==
        Approx(log.at(last, log.column("v_ref_x_W [m/s]"))).margin(0.02));
  CHECK(log.at(last, log.column("qdot_6 [rad/s]")) ==
        Approx(log.at(last, log.column("qdot_ref_6 [rad/s]"))).margin(0.01));
}

TEST_CASE("model_library errors are one line naming file, line, key, expectation, finding",
          "[scenario][user_model]") {
  // Resolved beside the scenario, as an absolute path (never through the library search path).
  CHECK(error_of(z1_hover("no_such_lib.so"), "tests/x.yaml") ==
        "tests/x.yaml:3: model_library: expected a shared library of generated kernels, found "
        "none at '" +
            (std::filesystem::current_path() / "tests/no_such_lib.so").string() + "'");
  // The library is there but is another model's: no manifest of that model beside it, and the
  // library is not loaded.
  const std::string module_dir = std::filesystem::path(ARS_Z1_QUAD_MODULE).parent_path().string();
  CHECK(error_of(z1_hover(ARS_Z1_QUAD_MODULE, "my_arm"), "tests/x.yaml") ==
        "tests/x.yaml:3: model_library: expected the model's manifest beside the library (written "
        "with it by ars-gen), found: " +
            module_dir +
            "/my_arm.json: expected a readable model "
            "manifest, found none");
  CHECK(error_of(z1_hover(ARS_Z1_QUAD_MODULE, "reference"), "tests/x.yaml") ==
        "tests/x.yaml:3: model_library: expected a model name other than the built-in 'reference'");
  // A file that is not a shared library at all.
  const std::filesystem::path dir = std::filesystem::path(ARS_BINARY_DIR) / "test-user-model";
  std::filesystem::create_directories(dir);
  const std::string text_file = (dir / "not_a_library.so").string();
  std::ofstream(text_file) << "not ELF\n";
  std::ofstream(dir / "z1_quad.json")
      << "{\"name\": \"z1_quad\", \"kernel_abi_version\": " << ARS_KERNELS_ABI_VERSION << "}\n";
  CHECK_THAT(error_of(z1_hover(text_file), "tests/x.yaml"),
             Catch::Matchers::StartsWith("tests/x.yaml:3: model_library: expected a shared library "
                                         "of generated kernels, found '" +
                                         text_file + "' ("));
}

// Model error: physical, seeded, about the requested size.
#include "helpers.hpp"
#include "sim/metrics.hpp"
#include "sim/model_error.hpp"
#include "sim/rng.hpp"
#include "sim/simulation.hpp"

#include "reference.h"

#include <catch2/catch.hpp>

#include <Eigen/Dense>

#include <algorithm>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

using namespace ars::sim;

namespace {
const ars_parameter_layout& layout() { return ars_reference_kernels()->params; }
int at(int body, int field) { return ars_body_parameter(&layout(), body, field); }
Eigen::VectorXd theta() {
  Eigen::VectorXd t(ars_reference_kernels()->num_params);
  ars_reference_kernels()->default_parameters(t.data());
  return t;
}
}  // namespace

TEST_CASE("perturbed bodies stay physical and every parameter moves by about the fraction",
          "[model_error]") {
  const Eigen::VectorXd t0 = theta();
  Eigen::VectorXd t = t0;
  const auto factors = perturb_parameters(t, layout(), 0.3, 42);
  REQUIRE(factors.size() == 6);
  for (int b = 0; b < 6; ++b) {
    const double m = t(at(b, ARS_BODY_M));
    CHECK(m == Approx(factors[b].mass * t0(at(b, ARS_BODY_M))));
    const Eigen::Vector3d c = t.segment<3>(at(b, ARS_BODY_MCX)) / m;
    Eigen::Matrix3d I_o;
    const auto I = [&](int field) { return t(at(b, field)); };
    I_o << I(ARS_BODY_IXX), I(ARS_BODY_IXY), I(ARS_BODY_IXZ), I(ARS_BODY_IXY), I(ARS_BODY_IYY),
        I(ARS_BODY_IYZ), I(ARS_BODY_IXZ), I(ARS_BODY_IYZ), I(ARS_BODY_IZZ);
    const Eigen::Matrix3d I_c =
        I_o - m * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
    const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I_c).eigenvalues();
    CHECK(ev.minCoeff() > 0);
    CHECK(ev(0) + ev(1) >= ev(2) * (1 - 1e-12));  // triangle inequality of principal moments
    for (double f : {factors[b].mass, factors[b].com, factors[b].inertia})
      CHECK(std::abs(std::abs(f - 1) - 0.3) < 1e-15);
  }
  CHECK(t(layout().payload_mass) == t0(layout().payload_mass));  // payload untouched
  CHECK(t(layout().gravity) == t0(layout().gravity));            // gravity untouched
  // The body masses, their centres of mass and inertias are all off by 30% or more in some
  // entry combination; at least the masses are exactly 30% off.
  for (int b = 0; b < 6; ++b)
    CHECK(std::abs(t(at(b, ARS_BODY_M)) / t0(at(b, ARS_BODY_M)) - 1) == Approx(0.3));
}

TEST_CASE("model error is a function of its seed", "[model_error]") {
  Eigen::VectorXd a = theta(), b = theta(), c = theta();
  perturb_parameters(a, layout(), 0.3, 9);
  perturb_parameters(b, layout(), 0.3, 9);
  perturb_parameters(c, layout(), 0.3, 10);
  CHECK(a == b);
  CHECK(a != c);
}

TEST_CASE("the noise source is standard normal and replays from its seed", "[rng]") {
  // Mean and variance of 2e5 draws: standard errors 2.2e-3 and 3.2e-3; 5 sigma bounds.
  Rng r(123), r2(123);
  double sum = 0, sum2 = 0;
  const int N = 200000;
  for (int i = 0; i < N; ++i) {
    const double x = r.normal();
    REQUIRE(x == r2.normal());
    sum += x, sum2 += x * x;
  }
  CHECK(std::abs(sum / N) < 5 * 2.3e-3);
  CHECK(std::abs(sum2 / N - 1) < 5 * 3.2e-3);
}

TEST_CASE("kinematic model error: read from the scenario, and the servo ends off by the camera's",
          "[model_error][kinematic_error]") {
  const std::string minimal = "name: t\nduration: 1\nreferences: {}\n";
  const ars::sim::Scenario s = ars::sim::parse_scenario(
      minimal +
          "model_error:\n  fraction: 0.1\n  kinematic: {camera_position: [0.01, 0, 0], "
          "camera_rpy: [0, 0, 0.02], joint_offsets: [0, 0.01, 0, 0, 0]}\n",
      "x.yaml");
  CHECK(s.kinematic_error.camera_position.isApprox(Eigen::Vector3d(0.01, 0, 0)));
  CHECK(s.kinematic_error.camera_rpy.z() == 0.02);
  CHECK(s.kinematic_error.joint_offsets(1) == 0.01);
  CHECK_THAT(ars::sim::testing::error_of(minimal +
                                         "model_error: {kinematic: {joint_offsets: [0.1, 0.2]}}\n"),
             Catch::Matchers::StartsWith(
                 "x.yaml:4: model_error.kinematic.joint_offsets: expected a list of 5 numbers"));
  // Fig. 4 (ideal) with the servo's camera 1 cm off along the body's x axis: the servo puts the
  // part where the target is in the camera frame it believes, so the part ends about 1 cm off
  // the target where the exact model reaches 1 mm.
  ars::sim::Scenario fig4 =
      ars::sim::load_scenario(ARS_SOURCE_DIR "/scenarios/fig4_visual_servo_ideal.yaml");
  fig4.kinematic_error.camera_position = Eigen::Vector3d(0.01, 0, 0);
  ars::sim::Simulation sim(fig4);
  sim.run();
  const ars::sim::Summary summary = ars::sim::compute_summary(sim);
  REQUIRE(summary.visual_servo);
  CHECK(summary.visual_servo->rms3d_final == Approx(0.01).epsilon(0.2));
}

TEST_CASE("link-length error: a plant from another description, the servo ends off by the arm's",
          "[model_error][kinematic_error]") {
  // The plant's kernels from reference_long_quat.yaml, which tests/CMakeLists.txt derives from
  // reference.yaml: the upper arm and the forearm 2% longer (3 mm and 2.6 mm), on the
  // quaternion base. First, that it is that and nothing else: the two texts differ in those two
  // lines and the name only.
  auto lines = [](const std::string& path) {
    std::ifstream in(path);
    std::vector<std::string> out;
    for (std::string line; std::getline(in, line);) out.push_back(line);
    return out;
  };
  const std::vector<std::string> ref = lines(ARS_SOURCE_DIR "/models/reference.yaml");
  std::vector<std::string> lng = lines(ARS_REFERENCE_LONG_QUAT_YAML);
  REQUIRE(!lng.empty());
  lng.erase(lng.begin());  // "# Written by tests/CMakeLists.txt ..."
  REQUIRE(lng.size() == ref.size() + 1);
  std::vector<std::string> changed;
  for (size_t i = 0, k = 0; i < ref.size(); ++i, ++k) {
    if (lng[k] == "base: quaternion") ++k;
    if (ref[i] != lng[k]) changed.push_back(lng[k]);
  }
  CHECK(changed == std::vector<std::string>{"name: reference_long_quat",
                                            "      origin: {xyz: [0, 0, 0.153]}",
                                            "      origin: {xyz: [0, 0, 0.1326]}"});
  // Fig. 4 (ideal) on that plant: the controllers' kinematics (the reference's) put the part's
  // pseudo-image on the target, the real part hangs further out by about the links' excess.
  std::ifstream in(ARS_SOURCE_DIR "/scenarios/fig4_visual_servo_ideal.yaml");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string plant =
      "plant: {base: quaternion, model: reference_long_quat, model_library: " +
      std::string(ARS_REFERENCE_LONG_QUAT_MODULE) + "}\n";
  const std::string file = ARS_SOURCE_DIR "/scenarios/x.yaml";
  const ars::sim::Scenario exact = ars::sim::parse_scenario(text, file);
  const ars::sim::Scenario longer = ars::sim::parse_scenario(text + plant, file);
  CHECK(longer.plant_name() == "reference_long_quat");
  auto final_error = [](const ars::sim::Scenario& s) {
    ars::sim::Simulation sim(s);
    const ars::sim::Outcome o = sim.run();
    REQUIRE_FALSE(o.diverged);
    return ars::sim::compute_summary(sim).visual_servo->rms3d_final;
  };
  const double e_exact = final_error(exact), e_long = final_error(longer);
  INFO("RMS 3D error over the last 5 s: exact plant " << e_exact << " m, links 2% longer " << e_long
                                                      << " m");
  CHECK(e_exact < 1e-3);
  CHECK(e_long > 2e-3);
  CHECK(e_long < 2e-2);
  // Bad input: a library without the model's name.
  CHECK_THAT(ars::sim::testing::error_of("name: t\nduration: 1\nreferences: {}\nplant: {base: "
                                         "quaternion, model_library: lib.so}\n"),
             Catch::Matchers::Contains(
                 "plant.model_library: expected plant.model beside it: the name of the model"));
}

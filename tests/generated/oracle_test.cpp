// The two oracles against each other, before either is used to judge the generated kernels:
// the numeric oracle (world-frame kinematics, energies, finite differences of the
// Euler–Lagrange equations) and MuJoCo (the MJCF export, composite rigid body and recursive
// Newton–Euler algorithms). They share only the Model and the conventions, so agreement
// checks both, and the MJCF export with them.
//
// Tolerances (norm-wise relative, ||A - E|| / max(||E||, 1e-14)):
// - B: both sides are exact up to rounding (the numeric B is a second difference of a
//   quadratic with unit steps; MuJoCo's CRB is exact), seen <= 8e-16: 1e-12.
// - g: sixth-order central difference of U, error ~1e-13 (finite_difference.hpp), seen
//   <= 1.7e-13: 1e-10.
// - C xi_dot + g: one sixth-order difference of the exact momentum along xi_dot plus one of T
//   per coordinate, each ~1e-13 of the energies, seen <= 1.8e-13: 1e-10 (g dominates the norm;
//   the kernels' tests check C xi_dot alone).
// - Kinematics (poses): exact up to rounding through ~10 products of transforms: 1e-13.
#include "description/loader.hpp"
#include "description/mjcf_export.hpp"
#include "description/parameters.hpp"
#include "support/finite_difference.hpp"
#include "support/hand_models.hpp"
#include "support/matchers.hpp"
#include "support/mujoco_oracle.hpp"
#include "support/numeric_dynamics.hpp"
#include "support/random_states.hpp"

#include <catch2/catch.hpp>
#ifdef ARS_WITH_MUJOCO
#include <mujoco/mujoco.h>
#endif

#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

namespace ars::test {
namespace {

constexpr double kMassMatrixTol = 1e-12;
constexpr double kGravityTol = 1e-10;
constexpr double kBiasTol = 1e-10;
constexpr double kPoseTol = 1e-13;
constexpr int kRandomStates = 6;

}  // namespace

TEST_CASE("mjcf_coordinate_map swaps roll and yaw", "[oracle][mjcf]") {
  const gen::Model model = three_link_dummy_model();
  CHECK(gen::mjcf_coordinate_map(model) == std::vector<int>{0, 1, 2, 5, 4, 3, 6, 7, 8});
}

TEST_CASE("MJCF export: massless bodies MuJoCo cannot represent are refused", "[oracle][mjcf]") {
  SECTION("a massless last link is refused") {
    gen::Model model = two_link_model();
    model.links.back().inertia = gen::Inertia{};
    model.payload_mass = 0.0;
    CHECK_THROWS_WITH(gen::to_mjcf(model), Catch::Contains("last link 'forearm' is massless"));
  }
  SECTION("zero mass with inertia is refused") {
    gen::Model model = two_link_model();
    model.links.front().inertia.mass = 0.0;
    model.links.front().inertia.com.setZero();
    CHECK_THROWS_WITH(gen::to_mjcf(model),
                      Catch::Contains("body 'upper_arm': zero mass with a non-zero inertia"));
  }
  SECTION("a massless multirotor body is refused: it would need more than 6 joints") {
    gen::Model model = three_link_dummy_model();
    model.base.inertia = gen::Inertia{};
    CHECK_THROWS_WITH(gen::to_mjcf(model), Catch::Contains("body 'turret' would carry 7 joints") &&
                                               Catch::Contains("at most 6 per body"));
  }
  SECTION("theta of the wrong size is refused") {
    CHECK_THROWS_WITH(gen::to_mjcf(two_link_model(), std::vector<double>(3)),
                      Catch::Contains("expected 32 parameters, found 3"));
  }
}

TEST_CASE("MJCF export: numbers round-trip (%.17g)", "[oracle][mjcf]") {
  gen::Model model = two_link_model();
  model.gravity = std::nextafter(9.81, 10.0);  // differs from 9.81 in the 17th digit
  const std::string xml = gen::to_mjcf(model);
  const std::string key = "gravity=\"0 0 ";
  const size_t at = xml.find(key);
  REQUIRE(at != std::string::npos);
  CHECK(std::strtod(xml.c_str() + at + key.size(), nullptr) == -model.gravity);
}

TEST_CASE("numeric oracle: the Euler rate matrix is the rotation's derivative",
          "[oracle][numeric]") {
  // omega_W = vee(R_dot R^T) with R_dot by finite differences along phi_dot, against the
  // oracle's product-rule T: sixth-order difference, ~1e-13; tolerance 1e-10.
  Rng rng(0x5eed0002);
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d phi(rng.uniform(-3, 3), rng.uniform(-1.5, 1.5), rng.uniform(-3, 3));
    const Eigen::Vector3d phi_dot = rng.uniform(3, -2, 2);
    const Eigen::Matrix3d R_dot =
        derivative([&](double t) { return Eigen::Matrix3d(euler_rotation(phi + t * phi_dot)); });
    const Eigen::Vector3d omega = vee(R_dot * euler_rotation(phi).transpose());
    CHECK_THAT(Eigen::MatrixXd(euler_rate_matrix(phi) * phi_dot), IsApproxRel(omega, 1e-10));
  }
}

TEST_CASE("numeric oracle: energies have the invariances of the physics", "[oracle][numeric]") {
  const gen::Model model = two_link_model();
  NumericDynamics numeric(model);
  Rng rng(0x5eed0003);
  for (int k = 0; k < 4; ++k) {
    const Eigen::VectorXd xi = random_configuration(model, rng);
    const Eigen::VectorXd xi_dot = random_velocity(model, rng);
    Eigen::VectorXd shifted = xi;
    shifted.head<3>() += Eigen::Vector3d(0.7, -1.1, 0.4);
    // T does not depend on where the system is; U grows with height by m_total g dz.
    CHECK(numeric.kinetic_energy(shifted, xi_dot) ==
          Approx(numeric.kinetic_energy(xi, xi_dot)).epsilon(1e-13));
    const double m_total = 1.6 + 0.35 + 0.22 + 0.15;
    CHECK(numeric.potential_energy(shifted) - numeric.potential_energy(xi) ==
          Approx(m_total * 9.81 * 0.4).epsilon(1e-12));
    // B is exactly what T is made of: T = 1/2 xi_dot^T B xi_dot.
    const Eigen::MatrixXd B = numeric.mass_matrix(xi);
    CHECK(0.5 * xi_dot.dot(B * xi_dot) ==
          Approx(numeric.kinetic_energy(xi, xi_dot)).epsilon(1e-13));
    CHECK_THAT(B, IsSymmetric());
    CHECK_THAT(B, IsPositiveDefinite());
    // B11 = m_total I3 (docs/equations.md, (5)).
    CHECK_THAT(Eigen::MatrixXd(B.topLeftCorner<3, 3>()),
               IsApproxRel(m_total * Eigen::Matrix3d::Identity(), 1e-14));
  }
}

#ifdef ARS_WITH_MUJOCO

namespace {

struct NamedModel {
  std::string name;
  gen::Model model;
};

// The hand-made models, and variants that exercise the exporter's special cases.
std::vector<NamedModel> hand_models() {
  std::vector<NamedModel> models = {{"two_link", two_link_model()},
                                    {"three_link_dummy", three_link_dummy_model()}};
  gen::Model no_payload = two_link_model();
  no_payload.payload_mass = 0.0;
  models.push_back({"two_link without payload", no_payload});
  Rng rng(0x5eed0001);
  models.push_back({"two_link, perturbed parameters", perturbed_model(two_link_model(), rng)});
  return models;
}

std::vector<NamedModel> loaded_models() {
  return {{"reference", gen::load_description(ARS_SOURCE_DIR "/models/reference.yaml")},
          {"z1_quad", gen::load_description(ARS_SOURCE_DIR "/models/z1_quad.yaml")}};
}

void check_oracles_agree(const gen::Model& model, std::uint64_t seed) {
  NumericDynamics numeric(model);
  MujocoOracle mujoco(model);
  for (const TestState& s : test_states(model, seed, kRandomStates)) {
    INFO("state: " << s.name << "\nxi = " << s.xi.transpose()
                   << "\nxi_dot = " << s.xi_dot.transpose());
    CHECK_THAT(numeric.mass_matrix(s.xi), IsApproxRel(mujoco.mass_matrix(s.xi), kMassMatrixTol));
    CHECK_THAT(numeric.gravity(s.xi), IsApproxRel(mujoco.gravity(s.xi), kGravityTol));
    CHECK_THAT(numeric.bias(s.xi, s.xi_dot), IsApproxRel(mujoco.bias(s.xi, s.xi_dot), kBiasTol));
  }
}

// MuJoCo's world pose of the body that carries link i, against the numeric forward kinematics.
void check_kinematics_agree(const gen::Model& model, std::uint64_t seed) {
  NumericDynamics numeric(model);
  MujocoOracle mujoco(model);
  const std::vector<RigidBody>& bodies = numeric.bodies();
  for (const TestState& s : test_states(model, seed, kRandomStates)) {
    INFO("state: " << s.name);
    const std::vector<Eigen::Matrix4d> X = numeric.body_transforms(s.xi);
    // Pure frames are merged into their child by the exporter: compare the bodies with mass.
    if (bodies[0].mass > 0.0)
      CHECK_THAT(mujoco.body_transform(s.xi, model.base.name), IsApproxRel(X[0], kPoseTol));
    for (size_t i = 0; i < model.links.size(); ++i)
      if (bodies[i + 1].mass > 0.0 || i + 1 == model.links.size())
        CHECK_THAT(mujoco.body_transform(s.xi, model.links[i].name),
                   IsApproxRel(X[i + 1], kPoseTol));
  }
}

}  // namespace

TEST_CASE("MJCF export: MuJoCo applies the base joints as R_WB = Rz(yaw) Ry(pitch) Rx(roll)",
          "[oracle][mjcf]") {
  const gen::Model model = two_link_model();
  MujocoOracle mujoco(model);
  Eigen::VectorXd xi = Eigen::VectorXd::Zero(model.dof());
  xi.head<6>() << 0.5, -0.25, 1.5, 0.3, -0.7, 1.9;  // x, y, z, roll, pitch, yaw
  const Eigen::Matrix4d X_WB = mujoco.body_transform(xi, model.base.name);
  const Eigen::Matrix3d R_expected = rpy(0.3, -0.7, 1.9);
  CHECK_THAT(Eigen::MatrixXd(X_WB.topLeftCorner<3, 3>()), IsApproxRel(R_expected, kPoseTol));
  CHECK_THAT(Eigen::MatrixXd(X_WB.topRightCorner<3, 1>()),
             IsApproxRel(Eigen::Vector3d(0.5, -0.25, 1.5), kPoseTol));
}

TEST_CASE("MJCF export: the exported inertias reproduce theta's", "[oracle][mjcf]") {
  for (const NamedModel& m : hand_models()) {
    DYNAMIC_SECTION(m.name) {
      MujocoOracle mujoco(m.model);
      NumericDynamics numeric(m.model);
      double total = numeric.payload_mass();
      for (const RigidBody& body : numeric.bodies()) total += body.mass;
      // Every mass reaches MuJoCo, the payload included (world body 0 holds the subtree).
      CHECK(mujoco.model()->body_subtreemass[0] == Approx(total).epsilon(1e-15));
    }
  }
}

TEST_CASE("MJCF export: a dummy link becomes a second joint of its child's body",
          "[oracle][mjcf]") {
  MujocoOracle mujoco(three_link_dummy_model());
  CHECK(mujoco.model()->nbody == 4);  // world, base, turret, dummy + hand
  CHECK(mujoco.model()->njnt == 9);
}

TEST_CASE("MJCF export: a point-mass last link gets a tiny inertia", "[oracle][mjcf]") {
  // The payload on a massless last link: MuJoCo needs a rotational inertia, the exporter
  // gives 1e-12 kg m^2 per kg, which moves B by ~1e-13 relative here: 1e-10.
  gen::Model model = two_link_model();
  model.links.back().inertia = gen::Inertia{};
  model.payload_mass = 0.2;
  NumericDynamics numeric(model);
  MujocoOracle mujoco(model);
  for (const TestState& s : test_states(model, 0x5eed0006, 2)) {
    INFO("state: " << s.name);
    CHECK_THAT(numeric.mass_matrix(s.xi), IsApproxRel(mujoco.mass_matrix(s.xi), 1e-10));
    CHECK_THAT(numeric.bias(s.xi, s.xi_dot), IsApproxRel(mujoco.bias(s.xi, s.xi_dot), 1e-10));
  }
}

TEST_CASE("numeric oracle and MuJoCo agree on hand-made models", "[oracle]") {
  std::uint64_t seed = 0x5eed0100;
  for (const NamedModel& m : hand_models()) {
    DYNAMIC_SECTION(m.name) {
      check_kinematics_agree(m.model, seed);
      check_oracles_agree(m.model, seed);
    }
    ++seed;
  }
}

TEST_CASE("numeric oracle and MuJoCo agree with theta given explicitly", "[oracle]") {
  // The same model with different parameters passed through theta (not the Model's own).
  const gen::Model model = three_link_dummy_model();
  Rng rng(0x5eed0004);
  const std::vector<double> theta = gen::default_parameters(perturbed_model(model, rng, 0.4));
  NumericDynamics numeric(model, theta);
  MujocoOracle mujoco(model, theta);
  for (const TestState& s : test_states(model, 0x5eed0005, kRandomStates)) {
    INFO("state: " << s.name);
    CHECK_THAT(numeric.mass_matrix(s.xi), IsApproxRel(mujoco.mass_matrix(s.xi), kMassMatrixTol));
    CHECK_THAT(numeric.bias(s.xi, s.xi_dot), IsApproxRel(mujoco.bias(s.xi, s.xi_dot), kBiasTol));
  }
}

TEST_CASE("numeric oracle and MuJoCo agree on the loaded models", "[oracle][loaded]") {
  std::uint64_t seed = 0x5eed0200;
  for (const NamedModel& m : loaded_models()) {
    DYNAMIC_SECTION(m.name) {
      check_kinematics_agree(m.model, seed);
      check_oracles_agree(m.model, seed);
    }
    ++seed;
  }
}

#endif  // ARS_WITH_MUJOCO

}  // namespace ars::test

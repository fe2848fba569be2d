// The YAML description: every form loads to the numbers a hand computation gives, the shipped
// models have the physics they document, validate() and the loader reject every bad input
// with a message naming file, line or key, what was expected and what was found.
#include "description/error.hpp"
#include "description/hash.hpp"
#include "description/loader.hpp"
#include "description/parameters.hpp"
#include "description/validate.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <sstream>

using namespace ars::gen;
using Catch::Matchers::Contains;

namespace {

// Decimal literals through a few products and rpy rotations: 1e-12 is double precision's
// rounding at values of order 1.
constexpr double kTol = 1e-12;
constexpr double kPi = std::numbers::pi;

std::string source(const std::string& relative) {
  return std::string(ARS_SOURCE_DIR) + "/" + relative;
}
std::string data(const std::string& name) { return source("tests/generator/data/" + name); }

std::string read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string write_temp(const std::string& name, const std::string& text) {
  // Scratch files live in the build tree; each test case writes its own names.
  const auto dir = std::filesystem::path(ARS_BINARY_DIR) / "test_scratch" / "ars_description_test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream(path) << text;
  return path;
}

// `text` with its one occurrence of `from` replaced by `to` (the test fails if it is absent).
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.replace(at, from.size(), to);
}

double total_mass(const Model& m) {
  double total = m.base.inertia.mass;
  for (const Body& l : m.links) total += l.inertia.mass;
  return total;
}

Eigen::Matrix3d diag(double a, double b, double c) { return Eigen::Vector3d(a, b, c).asDiagonal(); }

// A valid inline description, one key per line so that the tests can name lines:
const std::string kTiny =
    "name: tiny\n"                                             // 1
    "body:\n"                                                  // 2
    "  mass: 1.0\n"                                            // 3
    "  inertia: {ixx: 0.01, iyy: 0.01, izz: 0.02}\n"           // 4
    "arm:\n"                                                   // 5
    "  joints:\n"                                              // 6
    "    - name: q1\n"                                         // 7
    "      type: revolute\n"                                   // 8
    "      axis: [0, 0, 1]\n"                                  // 9
    "      limit: {lower: -1, upper: 1}\n"                     // 10
    "      link:\n"                                            // 11
    "        name: link1\n"                                    // 12
    "        inertial:\n"                                      // 13
    "          mass: 0.1\n"                                    // 14
    "          inertia: {ixx: 1e-4, iyy: 1e-4, izz: 1e-4}\n";  // 15

}  // namespace

// ---- the three forms --------------------------------------------------------------------

TEST_CASE("an inline arm loads with every conversion as computed by hand", "[description]") {
  const Model m = load_description(data("inline_arm.yaml"));
  CHECK(m.name == "two_link");
  CHECK(m.source == data("inline_arm.yaml"));
  CHECK(m.gravity == 9.8);

  // The body as written.
  CHECK(m.base.name == "base");
  CHECK(m.base.inertia.mass == 1.0);
  CHECK(m.base.inertia.com == Eigen::Vector3d(0.01, 0, 0));
  Eigen::Matrix3d I_body;
  I_body << 0.01, 0.0001, 0, 0.0001, 0.012, 0, 0, 0, 0.02;
  CHECK(m.base.inertia.I_com == I_body);

  // q1: mount (pi roll, z -0.1) * origin (z 0.02) -> R = diag(1, -1, -1), p = (0, 0, -0.12);
  // axis [0, 0, 2] normalised; limits -pi/2 .. pi/2 from the expressions.
  REQUIRE(m.joints.size() == 2);
  CHECK(m.joints[0].X_parent_joint.R == diag(1, -1, -1));
  CHECK((m.joints[0].X_parent_joint.p - Eigen::Vector3d(0, 0, -0.12)).norm() < kTol);
  CHECK(m.joints[0].axis == Eigen::Vector3d::UnitZ());
  CHECK(m.joints[0].lower == -kPi / 2);
  CHECK(m.joints[0].upper == kPi / 2);
  CHECK(m.joints[0].velocity == 2.0);
  CHECK(m.joints[0].effort == 1.0);

  // link1: inertial yawed 90 deg -> CoM (0.1, 0, 0) and I = Rz diag(1, 2, 3)e-3 Rz^T =
  // diag(2, 1, 3)e-3.
  CHECK(m.links[0].name == "link1");
  CHECK(m.links[0].inertia.mass == 0.2);
  CHECK((m.links[0].inertia.com - Eigen::Vector3d(0.1, 0, 0)).norm() < kTol);
  CHECK((m.links[0].inertia.I_com - diag(0.002, 0.001, 0.003)).cwiseAbs().maxCoeff() < kTol);

  // q2 (not the first joint: no mount), continuous, and its massless link.
  CHECK(m.joints[1].type == JointType::kContinuous);
  CHECK(m.joints[1].lower == -std::numeric_limits<double>::infinity());
  CHECK(m.joints[1].upper == std::numeric_limits<double>::infinity());
  CHECK((m.joints[1].X_parent_joint.p - Eigen::Vector3d(0.2, 0, 0)).norm() < kTol);
  CHECK(m.joints[1].X_parent_joint.R ==
        Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitX()).matrix().array().round().matrix());
  CHECK(m.links[1].inertia.mass == 0.0);
  CHECK(m.links[1].inertia.I_com == Eigen::Matrix3d::Zero());

  // Camera: given xyz, default rpy [0, pi, 0] = the paper's sRu = diag(-1, 1, -1).
  CHECK(m.X_base_camera.R == diag(-1, 1, -1));
  CHECK(m.X_base_camera.p == Eigen::Vector3d(0.1, 0, -0.05));
  CHECK(m.X_tip_ee.p == Eigen::Vector3d(0.1, 0, 0));
  CHECK(m.X_tip_ee.R == Eigen::Matrix3d::Identity());
  REQUIRE(m.part_points_ee.size() == 3);
  CHECK(m.part_points_ee[1] == Eigen::Vector3d(0, 0.1, 0));
  CHECK(m.payload_mass == 0.15);
  CHECK(m.payload_point_ee == Eigen::Vector3d(0.01, 0, 0));
  CHECK(m.dof() == 8);
}

TEST_CASE("the URDF arm form lumps the root link into the body through the mount",
          "[description]") {
  // urdf_arm.yaml: body 1 kg at its origin, diag(0.01, 0.01, 0.02); arm from lumping.urdf,
  // whose root `carrier` (+ block) is 3 kg, CoM c = (0, 1/30, 1/6), I_r (urdf_test.cpp works
  // it out); mount: pi roll at z -0.1.
  const Model m = load_description(data("urdf_arm.yaml"));

  // By hand: the mount puts the root's CoM at (0, -1/30, -1/6 - 0.1) and leaves I_r (its only
  // product is yz, unchanged by diag(1, -1, -1)). Mass 4, CoM 3/4 of that; the two-body
  // term mu (|r|^2 I3 - r r^T), mu = 3/4, r = (0, -1/30, -4/15), |r|^2 = 65/900.
  CHECK(m.base.inertia.mass == Approx(4.0).epsilon(kTol));
  CHECK((m.base.inertia.com - Eigen::Vector3d(0, -0.025, -0.2)).norm() < kTol);
  Eigen::Matrix3d expected;
  expected << 0.01 + 0.88 / 3 + 0.75 * 65 / 900, 0, 0,                        //
      0, 0.01 + 0.21 + 0.5 / 3 + 0.75 * 64 / 900, -0.1 / 3 - 0.75 * 4 / 450,  //
      0, -0.1 / 3 - 0.75 * 4 / 450, 0.02 + 0.33 + 0.02 / 3 + 0.75 / 900;
  CHECK((m.base.inertia.I_com - expected).cwiseAbs().maxCoeff() < kTol);

  // The first joint: mount * X_carrier_hinge = (Rx(pi), (0,0,-0.1)) * (Rz(pi/2), (0, 0.2, 0.5)).
  REQUIRE(m.joints.size() == 1);
  CHECK((m.joints[0].X_parent_joint.p - Eigen::Vector3d(0, -0.2, -0.6)).norm() < kTol);
  Eigen::Matrix3d R;
  R << 0, -1, 0, -1, 0, 0, 0, 0, -1;  // diag(1, -1, -1) * Rz(90)
  CHECK((m.joints[0].X_parent_joint.R - R).cwiseAbs().maxCoeff() < kTol);

  // The ee: X_last_tip (tcp at z 0.3 in lever) * end_effector (z 0.05).
  CHECK((m.X_tip_ee.p - Eigen::Vector3d(0, 0, 0.35)).norm() < kTol);
  CHECK(std::any_of(m.notes.begin(), m.notes.end(), [](const std::string& n) {
    return n.find("root link 'carrier' (3 kg with its attachments) lumped into the body") !=
           std::string::npos;
  }));

  // The hash covers the YAML and then the URDF, byte for byte.
  CHECK(m.source_hash == sha256_hex(read(data("urdf_arm.yaml")) + read(data("lumping.urdf"))));
}

TEST_CASE("the minimal whole-system YAML loads with the documented defaults", "[description]") {
  const Model m = load_description(data("aerial_manipulator.yaml"));
  CHECK(m.name == "aerial_manipulator");

  // Body and arm from the URDF (urdf_test.cpp checks the lumping itself).
  CHECK(m.base.inertia.mass == Approx(1.32).epsilon(kTol));
  CHECK(m.joints.size() == 3);
  CHECK(total_mass(m) ==
        Approx(1.2 + 4 * 0.03 + 0.1 + 0.15 + 0.08 + 0.02 + 0.01 + 0.005).epsilon(kTol));

  // Defaults: gravity 9.81; camera at the body origin with rpy [0, pi, 0]; ee = the tip link
  // (here the tool, yawed 90 deg at z 0.12 in the forearm); one part point at the ee origin;
  // payload 0 kg at the ee origin.
  CHECK(m.gravity == 9.81);
  CHECK(m.X_base_camera.R == diag(-1, 1, -1));
  CHECK(m.X_base_camera.p == Eigen::Vector3d::Zero());
  Eigen::Matrix3d yaw90;
  yaw90 << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  CHECK(m.X_tip_ee.R == yaw90);
  CHECK((m.X_tip_ee.p - Eigen::Vector3d(0, 0, 0.12)).norm() < kTol);
  REQUIRE(m.part_points_ee.size() == 1);
  CHECK(m.part_points_ee[0] == Eigen::Vector3d::Zero());
  CHECK(m.payload_mass == 0.0);
  CHECK(m.payload_point_ee == Eigen::Vector3d::Zero());
  CHECK(m.source_hash ==
        sha256_hex(read(data("aerial_manipulator.yaml")) + read(data("aerial_manipulator.urdf"))));
  CHECK(m.notes.back() ==
        "base_link 'body' (1.32 kg with its attachments) is the multirotor "
        "body 'base'");
}

// ---- the shipped models -----------------------------------------------------------------

TEST_CASE("the reference model has the paper's masses, joints, camera and part",
          "[description][reference]") {
  const Model m = load_description(source("models/reference.yaml"));
  CHECK(m.name == "reference");

  // Total 2.04 kg: hover thrust about 20 N; last link 1.5 g, so 150 g is 100 times it.
  CHECK(total_mass(m) == Approx(2.04).epsilon(1e-12));
  CHECK(total_mass(m) * m.gravity == Approx(20.0).margin(0.05));
  REQUIRE(m.links.size() == 5);
  CHECK(m.links.back().inertia.mass == 0.0015);

  // q1 yaw and q5 roll about the arm's axis, q2..q4 pitch about a common axis normal to it.
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ(), y = Eigen::Vector3d::UnitY();
  CHECK(m.joints[0].axis == z);
  CHECK(m.joints[1].axis == y);
  CHECK(m.joints[2].axis == y);
  CHECK(m.joints[3].axis == y);
  CHECK(m.joints[4].axis == z);

  // The arm hangs below the body: at q = 0 the chain runs down the body's -z.
  Pose X;  // body -> ee at q = 0
  for (const Joint& j : m.joints) X = X * j.X_parent_joint;
  X = X * m.X_tip_ee;
  CHECK((X.p - Eigen::Vector3d(0, 0, -0.05 - 0.39)).norm() < kTol);

  // Pitch limits contain Fig. 5's [-140, 40] deg; yaw and roll +-160 deg.
  const double deg = kPi / 180;
  for (int i : {1, 2, 3}) {
    CHECK(m.joints[i].lower <= -140 * deg);
    CHECK(m.joints[i].upper >= 40 * deg);
  }
  CHECK(m.joints[0].upper == Approx(160 * deg));
  CHECK(m.joints[4].lower == Approx(-160 * deg));

  // Nothing trivially zero: products of inertia everywhere, CoMs off every joint axis.
  for (const Body* b : {&m.base, &m.links[0], &m.links[1], &m.links[2], &m.links[3], &m.links[4]}) {
    INFO(b->name);
    const Eigen::Matrix3d& I = b->inertia.I_com;
    CHECK((I(0, 1) != 0 && I(0, 2) != 0 && I(1, 2) != 0));
  }
  for (size_t i = 0; i < m.links.size(); ++i)
    CHECK(m.links[i].inertia.com.cross(m.joints[i].axis).norm() > 1e-4);

  // The downward camera sRu = diag(-1, 1, -1), 10 cm ahead, 5 cm below.
  CHECK(m.X_base_camera.R == diag(-1, 1, -1));
  CHECK(m.X_base_camera.p == Eigen::Vector3d(0.1, 0, -0.05));

  // The part: a 20 cm square (4 sides of 0.2, 2 diagonals of 0.2 sqrt 2), centred on the ee.
  REQUIRE(m.part_points_ee.size() == 4);
  std::vector<double> d;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < 4; ++i) {
    centre += m.part_points_ee[i] / 4;
    for (size_t k = i + 1; k < 4; ++k)
      d.push_back((m.part_points_ee[i] - m.part_points_ee[k]).norm());
  }
  std::sort(d.begin(), d.end());
  for (int i = 0; i < 4; ++i) CHECK(d[i] == Approx(0.2).epsilon(kTol));
  for (int i = 4; i < 6; ++i) CHECK(d[i] == Approx(0.2 * std::sqrt(2.0)).epsilon(kTol));
  CHECK(centre.norm() < kTol);
  CHECK(m.payload_mass == 0.0);
  CHECK(m.payload_point_ee == Eigen::Vector3d::Zero());
  CHECK(m.notes.empty());
}

TEST_CASE("z1_quad: the Unitree Z1 hangs below a 3 kg quadrotor", "[description][z1]") {
  const std::string path = source("models/z1_quad.yaml");
  const std::string urdf = std::string(ARS_SHARED_DIR) + "/models/unitree_z1.urdf";
  const Model m = load_description(path);
  CHECK(m.name == "z1_quad");
  REQUIRE(m.joints.size() == 6);
  CHECK(m.dof() == 12);

  // link00 (0.47247481 kg) is lumped into the body; the rest of the file is the arm.
  CHECK(m.base.inertia.mass == Approx(3.0 + 0.47247481).epsilon(kTol));
  CHECK(total_mass(m) == Approx(3.0 + 0.47247481 + 0.67332551 + 1.19132258 + 0.83940874 +
                                0.56404563 + 0.38938492 + 0.28875807 + 0.52603655 + 0.27621302)
                             .epsilon(kTol));

  // joint1 at z 0.0585 of link00, through the mount (pi roll at z -0.05): p = (0, 0, -0.1085),
  // the arm's z along the body's -z.
  CHECK((m.joints[0].X_parent_joint.p - Eigen::Vector3d(0, 0, -0.1085)).norm() < kTol);
  CHECK(m.joints[0].X_parent_joint.R == diag(1, -1, -1));
  CHECK(m.part_points_ee.size() == 4);
  CHECK(m.source_hash == sha256_hex(read(path) + read(urdf)));
}

TEST_CASE("default parameters are (m, m c, I about the origin) by the parallel axis theorem",
          "[description][parameters]") {
  for (const char* file : {"models/reference.yaml", "models/z1_quad.yaml"}) {
    INFO(file);
    const Model m = load_description(source(file));
    const std::vector<double> theta = default_parameters(m);
    REQUIRE(theta.size() == size_t(10 * (m.links.size() + 1) + 2));
    REQUIRE(parameter_names(m).size() == theta.size());

    std::vector<const Body*> bodies = {&m.base};
    for (const Body& l : m.links) bodies.push_back(&l);
    for (size_t b = 0; b < bodies.size(); ++b) {
      INFO(bodies[b]->name);
      const Inertia& in = bodies[b]->inertia;
      const double* block = theta.data() + 10 * b;
      CHECK(block[0] == in.mass);
      CHECK((Eigen::Vector3d(block[1], block[2], block[3]) - in.mass * in.com).norm() < 1e-15);

      // I_o - I_com = -m [c]x [c]x, the inertia of a point mass m at c about the origin.
      Eigen::Matrix3d I_o;
      I_o << block[4], block[5], block[6], block[5], block[7], block[8], block[6], block[8],
          block[9];
      Eigen::Matrix3d c_cross;
      c_cross << 0, -in.com.z(), in.com.y(), in.com.z(), 0, -in.com.x(), -in.com.y(), in.com.x(), 0;
      CHECK((I_o - in.I_com + in.mass * c_cross * c_cross).cwiseAbs().maxCoeff() <
            1e-12 * I_o.norm());
      // About any point the inertia stays positive definite.
      CHECK(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I_o).eigenvalues().minCoeff() > 0);
    }
    CHECK(theta[payload_parameter_index(m)] == m.payload_mass);
    CHECK(theta[gravity_parameter_index(m)] == m.gravity);
  }
}

TEST_CASE("numbers may be written with pi, products and quotients", "[description]") {
  const std::string path = write_temp(
      "pi.yaml", replaced(kTiny, "{lower: -1, upper: 1}", "{lower: -5*pi/6, upper: 2.5e-1*pi}"));
  const Model m = load_description(path);
  CHECK(m.joints[0].lower == -5 * kPi / 6);
  CHECK(m.joints[0].upper == 0.25 * kPi);
}

// ---- rejected descriptions --------------------------------------------------------------

TEST_CASE(
    "bad YAML descriptions throw a DescriptionError naming file, line, key, expected "
    "and found",
    "[description][errors]") {
  struct Case {
    const char* name;
    std::string text;
    std::vector<std::string> expected;  // after "<path>:"
  };
  const Case cases[] = {
      {"malformed.yaml",
       replaced(kTiny, "[0, 0, 1]", "[0, 0, 1"),
       {"10: expected valid YAML, found a syntax error: end of sequence flow not found"}},
      {"missing_name.yaml",
       replaced(kTiny, "name: tiny\n", ""),
       {"1: name: expected a model name (a C identifier) (required), found none"}},
      {"bad_name.yaml",
       replaced(kTiny, "name: tiny", "name: my-arm"),
       {"1: name: expected a C identifier", "found 'my-arm'"}},
      {"missing_mass.yaml",
       replaced(kTiny, "  mass: 1.0\n", ""),
       {"3: body.mass: expected a mass in kg (required), found none"}},
      {"unknown_key.yaml",
       replaced(kTiny, "  mass: 1.0\n", "  mass: 1.0\n  comm: [0, 0, 0]\n"),
       {"4: body: expected one of mass, com, inertia, found unknown key 'comm'"}},
      {"unknown_top_key.yaml",
       kTiny + "gravty: 9.8\n",
       {"16: (top level): expected one of name, gravity, body,", "found unknown key 'gravty'"}},
      {"duplicate_key.yaml",
       kTiny + "name: again\n",
       {"16: name: expected each key once, found it twice"}},
      {"wrong_type.yaml",
       replaced(kTiny, "mass: 1.0", "mass: [1, 2]"),
       {"3: body.mass: expected a number, found a list of 2"}},
      {"bad_number.yaml",
       replaced(kTiny, "mass: 1.0", "mass: 1.5kg"),
       {"3: body.mass: expected a finite number", "found '1.5kg'"}},
      {"short_vector.yaml",
       replaced(kTiny, "[0, 0, 1]", "[0, 1]"),
       {"9: arm.joints[0].axis: expected a list of 3 numbers [x, y, z], found a list of 2"}},
      {"unknown_joint_type.yaml",
       replaced(kTiny, "type: revolute", "type: revolut"),
       {"8: arm.joints[0].type: expected revolute or continuous, found 'revolut'"}},
      {"prismatic.yaml",
       replaced(kTiny, "type: revolute", "type: prismatic"),
       {"8: arm.joints[0].type: expected revolute or continuous, found 'prismatic'",
        "not supported inline"}},
      {"missing_limit.yaml",
       replaced(kTiny, "      limit: {lower: -1, upper: 1}\n", ""),
       {"7: arm.joints[0].limit: expected a limit {lower, upper, velocity, effort} (required)"}},
      {"inverted_limit.yaml",
       replaced(kTiny, "{lower: -1, upper: 1}", "{lower: 1, upper: -1}"),
       {"10: arm.joints[0].limit: expected lower <= upper, found lower 1 > upper -1"}},
      {"continuous_lower.yaml",
       replaced(replaced(kTiny, "type: revolute", "type: continuous"), "{lower: -1, upper: 1}",
                "{lower: -1, velocity: 2}"),
       {"10: arm.joints[0].limit: expected one of velocity, effort, found unknown key 'lower'; a "
        "continuous joint has no lower/upper"}},
      {"zero_axis.yaml",
       replaced(kTiny, "[0, 0, 1]", "[0, 0, 0]"),
       {"9: arm.joints[0].axis: expected a nonzero axis, found [0, 0, 0]"}},
      {"negative_mass.yaml",
       replaced(kTiny, "mass: 0.1", "mass: -0.2"),
       {"14: arm.joints[0].link.inertial.mass: expected a mass >= 0, found -0.2"}},
      {"not_pd.yaml",
       replaced(kTiny, "{ixx: 0.01, iyy: 0.01, izz: 0.02}", "{ixx: -1e-4, iyy: 2e-3, izz: 3e-3}"),
       {"4: body.inertia: expected a positive definite inertia, found eigenvalues -0.0001, "
        "0.002, 0.003"}},
      {"triangle.yaml",
       replaced(kTiny, "{ixx: 1e-4, iyy: 1e-4, izz: 1e-4}", "{ixx: 1e-4, iyy: 1e-4, izz: 3e-4}"),
       {"15: arm.joints[0].link.inertial.inertia: expected principal moments with I1 + I2 >= "
        "I3 (triangle inequality), found 0.0001 + 0.0001 < 0.0003"}},
      {"massless_inertia.yaml",
       replaced(kTiny, "mass: 0.1", "mass: 0"),
       {"15: arm.joints[0].link.inertial.inertia: expected zero inertia for a body of mass 0"}},
      {"massless_body.yaml",
       replaced(kTiny, "  mass: 1.0\n  inertia: {ixx: 0.01, iyy: 0.01, izz: 0.02}",
                "  mass: 0\n  inertia: {ixx: 0, iyy: 0, izz: 0}"),
       {" body 'base': expected a mass > 0 for the multirotor body, found 0"}},
      {"no_joints.yaml",
       replaced(kTiny, kTiny.substr(kTiny.find("  joints:")), "  joints: []\n"),
       {"6: arm.joints: expected at least one joint, found an empty list"}},
      {"both_arm_forms.yaml",
       kTiny + "  urdf: arm.urdf\n",
       {"16: arm.urdf: expected either joints: or urdf: in arm, found urdf: beside joints:"}},
      {"whole_with_body.yaml",
       "name: x\nurdf: a.urdf\nbase_link: a\ntip_link: b\nbody: {mass: 1}\n",
       {"5: body: expected no body: in the whole-system form", "found one"}},
      {"tip_without_urdf.yaml",
       kTiny + "tip_link: link1\n",
       {"16: tip_link: expected tip_link: only beside a top-level urdf:"}},
      {"missing_urdf.yaml",
       "name: x\nurdf: nowhere.urdf\nbase_link: a\ntip_link: b\n",
       {"2: urdf: expected a readable URDF file, found none at", "nowhere.urdf"}},
      {"bad_payload.yaml",
       kTiny + "payload: {mass: -0.15}\n",
       {"16: payload.mass: expected a mass >= 0, found -0.15"}},
      {"empty.yaml",
       "# nothing but a comment\n",
       {"1: (top level): expected a map, found nothing"}},
      {"empty_part.yaml",
       kTiny + "part_points: []\n",
       {"16: part_points: expected at least one point [x, y, z], found none"}},
  };
  for (const Case& c : cases) {
    INFO(c.name);
    const std::string path = write_temp(c.name, c.text);
    auto in_file = Contains(path + ":");
    for (const std::string& e : c.expected)
      REQUIRE_THROWS_WITH(load_description(path), in_file && Contains(e));
  }
}

TEST_CASE("URDF errors inside a description name the URDF and its line", "[description][errors]") {
  // The whole-system YAML pointing at a link the URDF does not have.
  const std::string urdf = data("aerial_manipulator.urdf");
  const std::string yaml = write_temp(
      "bad_tip.yaml", "name: x\nurdf: " + urdf + "\nbase_link: body\ntip_link: gripper\n");
  REQUIRE_THROWS_WITH(load_description(yaml),
                      Contains(urdf + ": tip_link: expected the name of a <link> of the file, "
                                      "found 'gripper'"));
  // The same URDF, but the arm starting above the body: the tip is not below the root.
  const std::string yaml2 = write_temp(
      "tip_above.yaml", "name: x\nurdf: " + urdf + "\nbase_link: shoulder\ntip_link: body\n");
  REQUIRE_THROWS_WITH(
      load_description(yaml2),
      Contains("tip_link: expected a link below root_link 'shoulder', found 'body'"));
  REQUIRE_THROWS_WITH(load_description("/nonexistent/model.yaml"),
                      Contains("/nonexistent/model.yaml: expected a readable description file"));
}

// ---- validate(): the last net -----------------------------------------------------------

TEST_CASE("validate accepts the loaded model and a massless dummy link", "[validate]") {
  Model m = load_description(data("inline_arm.yaml"));
  REQUIRE_NOTHROW(validate(m));
  m.links[0].inertia = Inertia{};  // mass 0 and zero inertia: an allowed dummy
  REQUIRE_NOTHROW(validate(m));
}

TEST_CASE("validate rejects every unphysical or malformed model with FILE: KEY: expected, found",
          "[validate][errors]") {
  const Model good = load_description(data("inline_arm.yaml"));
  const std::string file = data("inline_arm.yaml") + ": ";
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();

  struct Case {
    const char* what;
    std::function<void(Model&)> spoil;
    std::string expected;  // after "<file>: "
  };
  const std::vector<Case> cases = {
      {"name", [](Model& m) { m.name = "2arm"; }, "name: expected a C identifier"},
      {"gravity", [&](Model& m) { m.gravity = nan; }, "gravity: expected a finite number >= 0"},
      {"negative mass", [](Model& m) { m.links[0].inertia.mass = -1; },
       "link 'link1': expected a mass >= 0, found -1"},
      {"nan mass", [&](Model& m) { m.links[0].inertia.mass = nan; },
       "link 'link1': expected a finite mass, found nan"},
      {"inf com", [&](Model& m) { m.links[0].inertia.com.x() = inf; },
       "link 'link1': expected a finite centre of mass"},
      {"not symmetric", [](Model& m) { m.links[0].inertia.I_com(0, 1) = 1e-4; },
       "link 'link1': expected a symmetric inertia"},
      {"not positive definite",
       [](Model& m) { m.links[0].inertia.I_com = diag(-1e-4, 2e-3, 3e-3); },
       "link 'link1': expected a positive definite inertia, found eigenvalues -0.0001, 0.002, "
       "0.003"},
      {"triangle", [](Model& m) { m.links[0].inertia.I_com = diag(1e-3, 1e-3, 2.1e-3); },
       "link 'link1': expected principal moments with I1 + I2 >= I3 (triangle inequality), "
       "found 0.001 + 0.001 < 0.0021"},
      {"massless with inertia", [](Model& m) { m.links[0].inertia.mass = 0; },
       "link 'link1': expected zero inertia for a body of mass 0"},
      {"massless base", [](Model& m) { m.base.inertia = Inertia{}; },
       "body 'base': expected a mass > 0 for the multirotor body, found 0"},
      {"no joints", [](Model& m) { m.joints.clear(), m.links.clear(); },
       "arm: expected at least one joint, found none"},
      {"links != joints", [](Model& m) { m.links.pop_back(); },
       "arm: expected one link per joint, found 2 joints and 1 links"},
      {"duplicate link", [](Model& m) { m.links[1].name = "link1"; },
       "link 'link1': expected a body name used once (including the base), found it twice"},
      {"duplicate joint", [](Model& m) { m.joints[1].name = "q1"; },
       "joint 'q1': expected a unique joint name, found it twice"},
      {"not orthonormal", [](Model& m) { m.joints[1].X_parent_joint.R(0, 0) = 1.1; },
       "joint 'q2': origin: expected a rotation (orthonormal, det +1), found max|R^T R - I| = "
       "0.21"},
      {"reflection", [](Model& m) { m.joints[0].X_parent_joint.R = diag(1, 1, -1); },
       "joint 'q1': origin: expected a rotation (orthonormal, det +1), found max|R^T R - I| = 0, "
       "det -1"},
      {"zero axis", [](Model& m) { m.joints[0].axis.setZero(); },
       "joint 'q1': axis: expected a nonzero finite axis, found [0, 0, 0]"},
      {"non-unit axis", [](Model& m) { m.joints[0].axis = Eigen::Vector3d(0, 0, 2); },
       "joint 'q1': axis: expected a unit axis, found [0, 0, 2]"},
      {"inverted limits", [](Model& m) { m.joints[0].lower = 1, m.joints[0].upper = -1; },
       "joint 'q1': limit: expected lower <= upper, found lower 1 > upper -1"},
      {"infinite revolute limit", [&](Model& m) { m.joints[0].upper = inf; },
       "joint 'q1': limit: expected finite limits for a revolute joint, found "
       "[-1.5707963267948966, inf]"},
      {"negative effort", [](Model& m) { m.joints[0].effort = -1; },
       "joint 'q1': limit: expected finite velocity and effort >= 0"},
      {"camera", [&](Model& m) { m.X_base_camera.p.y() = nan; },
       "camera: expected finite numbers in the pose"},
      {"end effector", [](Model& m) { m.X_tip_ee.R *= 2; },
       "end_effector: expected a rotation (orthonormal, det +1)"},
      {"no part points", [](Model& m) { m.part_points_ee.clear(); },
       "part_points: expected at least one point, found none"},
      {"part point", [&](Model& m) { m.part_points_ee[2].z() = inf; },
       "part_points[2]: expected finite numbers, found [0, 0, inf]"},
      {"payload", [](Model& m) { m.payload_mass = -0.1; },
       "payload.mass: expected a finite mass >= 0, found -0.1"},
  };
  for (const Case& c : cases) {
    INFO(c.what);
    Model m = good;
    c.spoil(m);
    REQUIRE_THROWS_AS(validate(m), DescriptionError);
    REQUIRE_THROWS_WITH(validate(m), Contains(file + c.expected));
  }
}

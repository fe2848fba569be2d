// URDF import: lumping by the parallel axis theorem checked against hand computations, the
// real Unitree Z1 file, a whole aerial manipulator, and every malformed input by its message.
#include "description/error.hpp"
#include "description/urdf_loader.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

using namespace ars::gen;
using Catch::Matchers::Contains;

namespace {

// Every number below comes from decimal literals combined by a handful of operations:
// agreement to 1e-12 (relative to values of order 1) is what double precision leaves.
constexpr double kTol = 1e-12;

std::string data(const std::string& name) {
  return std::string(ARS_SOURCE_DIR) + "/tests/generator/data/" + name;
}
std::string z1_path() { return std::string(ARS_SHARED_DIR) + "/models/unitree_z1.urdf"; }

std::string read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A URDF written for one test: line 1 the XML declaration, line 2 <robot>, then `lines`, one
// element per line, so that line k of `lines` (0-based) is line k + 3 of the file.
std::string write_urdf(const std::string& name, const std::vector<std::string>& lines) {
  // Scratch files live in the build tree; each test case writes its own names.
  const auto dir = std::filesystem::path(ARS_BINARY_DIR) / "test_scratch" / "ars_urdf_test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream out(path);
  out << "<?xml version=\"1.0\"?>\n<robot name=\"t\">\n";
  for (const std::string& line : lines) out << line << "\n";
  out << "</robot>\n";
  return path;
}

// One-line URDF elements.
std::string urdf_link(const std::string& name, const std::string& mass = "1",
                      const std::string& diag = "ixx=\"0.1\" iyy=\"0.1\" izz=\"0.1\"") {
  return "<link name=\"" + name + "\"><inertial><mass value=\"" + mass + "\"/><inertia " + diag +
         " ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>";
}
std::string urdf_joint(const std::string& name, const std::string& type, const std::string& parent,
                       const std::string& child, const std::string& extra = "") {
  return "<joint name=\"" + name + "\" type=\"" + type + "\"><parent link=\"" + parent +
         "\"/><child link=\"" + child + "\"/><axis xyz=\"0 0 1\"/>" +
         "<limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>" + extra + "</joint>";
}

Eigen::Matrix3d rot_z(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).matrix(); }
Eigen::Matrix3d rot_x(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).matrix(); }

// Inertia of a body about the frame origin, the independent route the checks go through:
// I_o = I_com + m (|c|^2 I3 - c c^T).
Eigen::Matrix3d about_origin(double m, const Eigen::Vector3d& c, const Eigen::Matrix3d& I_com) {
  return I_com + m * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
}

bool has_note(const std::vector<std::string>& notes, const std::string& text) {
  for (const std::string& n : notes)
    if (n.find(text) != std::string::npos) return true;
  return false;
}

}  // namespace

TEST_CASE("a fixed child is lumped with the exact combined mass, CoM and inertia", "[urdf]") {
  // lumping.urdf: carrier (2 kg, CoM at its origin, diag(0.1, 0.2, 0.3)) carries block (1 kg,
  // CoM at x 0.1 in its frame, diag(0.01, 0.02, 0.03)) through the fixed joint "bolt" at
  // z 0.5, yaw 90 deg.
  const UrdfChain chain = load_urdf_chain(data("lumping.urdf"), "carrier", "lever");
  const Inertia& root = chain.root.inertia;

  // By hand: the yaw maps the block's x to y, so its CoM is (0, 0.1, 0.5) in carrier's frame
  // and its inertia there is diag(0.02, 0.01, 0.03). Mass 3; CoM (0, 0.1, 0.5) / 3.
  CHECK(chain.root.name == "carrier");
  CHECK(root.mass == Approx(3.0).epsilon(kTol));
  CHECK((root.com - Eigen::Vector3d(0, 0.1 / 3, 0.5 / 3)).norm() < kTol);

  // Two bodies at separation r = (0, 0.1, 0.5) add mu (|r|^2 I3 - r r^T) about their common
  // CoM, mu = m1 m2 / (m1 + m2) = 2/3:  |r|^2 = 0.26, so mu * [[0.26, 0, 0], [0, 0.25, -0.05],
  // [0, -0.05, 0.01]] on top of diag(0.1, 0.2, 0.3) + diag(0.02, 0.01, 0.03).
  Eigen::Matrix3d expected;
  expected << 0.12 + 0.26 * 2 / 3, 0, 0,      //
      0, 0.21 + 0.25 * 2 / 3, -0.05 * 2 / 3,  //
      0, -0.05 * 2 / 3, 0.33 + 0.01 * 2 / 3;
  CHECK((root.I_com - expected).cwiseAbs().maxCoeff() < kTol);
  CHECK(has_note(chain.notes,
                 "fixed joint 'bolt' on the chain: link 'block' (1 kg) merged into "
                 "'carrier'"));
}

TEST_CASE("fixed joints before a moving joint compose into its frame", "[urdf]") {
  // hinge sits at x 0.2 in block, which sits at (0, 0, 0.5) yawed 90 deg in carrier:
  // X_carrier_hinge = (Rz(90), (0, 0.2, 0.5)).
  const UrdfChain chain = load_urdf_chain(data("lumping.urdf"), "carrier", "lever");
  REQUIRE(chain.joints.size() == 1);
  const Joint& hinge = chain.joints[0];
  CHECK(hinge.name == "hinge");
  CHECK(hinge.type == JointType::kRevolute);
  CHECK((hinge.X_parent_joint.p - Eigen::Vector3d(0, 0.2, 0.5)).norm() < kTol);
  CHECK((hinge.X_parent_joint.R - rot_z(std::numbers::pi / 2)).cwiseAbs().maxCoeff() < kTol);
  CHECK(hinge.axis == Eigen::Vector3d::UnitY());
  CHECK(hinge.lower == -1.0);
  CHECK(hinge.upper == 1.0);
  CHECK(hinge.effort == 10.0);
  CHECK(hinge.velocity == 2.0);
}

TEST_CASE("a movable side branch is frozen at q = 0 and lumped into its chain body", "[urdf]") {
  // lever: 0.5 kg, CoM (0, 0, 0.1), diag(0.004, 0.004, 0.001). flap_hinge (revolute, off the
  // chain) at z 0.2 rolled 90 deg; flap: 0.25 kg at its origin, diag(0.001, 0.002, 0.003).
  const UrdfChain chain = load_urdf_chain(data("lumping.urdf"), "carrier", "lever");
  REQUIRE(chain.links.size() == 1);
  const Inertia& lever = chain.links[0].inertia;

  // By hand: the roll swaps the flap's y and z moments -> diag(0.001, 0.003, 0.002) at
  // (0, 0, 0.2). Mass 0.75, CoM z = (0.05 + 0.05) / 0.75; mu = 1/6, r = (0, 0, 0.1) adds
  // diag(0.01, 0.01, 0) / 6.
  CHECK(lever.mass == Approx(0.75).epsilon(kTol));
  CHECK((lever.com - Eigen::Vector3d(0, 0, 0.1 / 0.75)).norm() < kTol);
  const Eigen::Vector3d expected_diag(0.005 + 0.01 / 6, 0.007 + 0.01 / 6, 0.003);
  CHECK((lever.I_com - Eigen::Matrix3d(expected_diag.asDiagonal())).cwiseAbs().maxCoeff() < kTol);
  CHECK(has_note(chain.notes,
                 "revolute joint 'flap_hinge' frozen at q = 0: link 'flap' "
                 "(0.25 kg) lumped into 'lever'"));

  // The massless tcp below the tip is a side branch too, and changes nothing.
  CHECK(has_note(chain.notes, "fixed joint 'tcp_joint': link 'tcp' (0 kg) merged into 'lever'"));
  CHECK((chain.X_last_tip.p).norm() == 0);
}

TEST_CASE("a tip behind fixed joints gives X_last_tip, links above the root are ignored",
          "[urdf]") {
  const UrdfChain chain = load_urdf_chain(data("lumping.urdf"), "carrier", "tcp");
  CHECK((chain.X_last_tip.p - Eigen::Vector3d(0, 0, 0.3)).norm() < kTol);
  CHECK(chain.X_last_tip.R == Eigen::Matrix3d::Identity());
  // `stand` (5 kg) is the parent of the root: not part of the system.
  CHECK(chain.root.inertia.mass == Approx(3.0).epsilon(kTol));
  CHECK(has_note(chain.notes, "link 'stand' (5 kg) ignored: not below root_link 'carrier'"));
}

TEST_CASE("rpy is fixed-axis roll-pitch-yaw, exact at multiples of pi/2", "[urdf]") {
  // R = Rz(y) Ry(p) Rx(r), against Eigen's axis-angle products.
  const Eigen::Vector3d rpy(0.3, -0.7, 1.9);
  const Eigen::Matrix3d expected = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                                    Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                                    Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                                       .matrix();
  CHECK((rotation_from_rpy(rpy) - expected).cwiseAbs().maxCoeff() < 1e-15);

  // pi about y is the paper's camera sRu = diag(-1, 1, -1), with exact zeros.
  CHECK(rotation_from_rpy({0, std::numbers::pi, 0}) ==
        Eigen::Vector3d(-1, 1, -1).asDiagonal().toDenseMatrix());
  Eigen::Matrix3d yaw90;
  yaw90 << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  CHECK(rotation_from_rpy({0, 0, std::numbers::pi / 2}) == yaw90);
}

TEST_CASE("combining inertias preserves mass, first and second moments", "[urdf]") {
  // Two arbitrary bodies, one moved by an arbitrary pose: the combination must have the
  // summed mass, the summed first moment, and the summed inertia about the frame origin.
  const Inertia a{
      0.7,
      {0.1, -0.2, 0.05},
      (Eigen::Matrix3d() << 0.02, 0.001, -0.002, 0.001, 0.03, 0.0005, -0.002, 0.0005, 0.04)
          .finished()};
  const Inertia b_local{
      0.3, {0.0, 0.02, 0.1}, Eigen::Vector3d(0.001, 0.002, 0.0025).asDiagonal().toDenseMatrix()};
  const Pose X{rotation_from_rpy({0.4, -0.2, 1.1}), {0.3, 0.1, -0.2}};
  const Inertia b = transform_inertia(X, b_local);

  // Transforming rotates the inertia: same principal moments.
  const auto eig = [](const Eigen::Matrix3d& I) {
    return Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I).eigenvalues();
  };
  CHECK((eig(b.I_com) - eig(b_local.I_com)).norm() < kTol);
  CHECK((b.com - (X.R * b_local.com + X.p)).norm() < kTol);

  const Inertia c = combine_inertias(a, b);
  CHECK(c.mass == Approx(1.0).epsilon(kTol));
  CHECK((c.mass * c.com - (a.mass * a.com + b.mass * b.com)).norm() < kTol);
  const Eigen::Matrix3d I_o =
      about_origin(a.mass, a.com, a.I_com) + about_origin(b.mass, b.com, b.I_com);
  CHECK((about_origin(c.mass, c.com, c.I_com) - I_o).cwiseAbs().maxCoeff() < kTol);

  // A massless, inertia-free dummy changes nothing.
  const Inertia d = combine_inertias(a, Inertia{});
  CHECK(d.mass == a.mass);
  CHECK((d.com - a.com).norm() < kTol);
  CHECK((d.I_com - a.I_com).cwiseAbs().maxCoeff() < kTol);
}

TEST_CASE("the Unitree Z1 chain: six joints, their axes and limits, all mass accounted for",
          "[urdf][z1]") {
  const UrdfChain chain = load_urdf_chain(z1_path(), "link00", "link06");

  // Joints 1..6 with the file's axes z, y, y, y, z, x and origins.
  REQUIRE(chain.joints.size() == 6);
  REQUIRE(chain.links.size() == 6);
  const Eigen::Vector3d axes[6] = {Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY(),
                                   Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitY(),
                                   Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX()};
  const Eigen::Vector3d origins[6] = {{0, 0, 0.0585},    {0, 0, 0.045}, {-0.35, 0, 0},
                                      {0.218, 0, 0.057}, {0.07, 0, 0},  {0.0492, 0, 0}};
  for (int i = 0; i < 6; ++i) {
    INFO("joint " << i + 1);
    CHECK(chain.joints[i].name == "joint" + std::to_string(i + 1));
    CHECK(chain.links[i].name == "link0" + std::to_string(i + 1));
    CHECK(chain.joints[i].axis == axes[i]);
    CHECK((chain.joints[i].X_parent_joint.p - origins[i]).norm() < kTol);
    CHECK(chain.joints[i].X_parent_joint.R == Eigen::Matrix3d::Identity());
  }
  CHECK(chain.joints[1].lower == 0.0);
  CHECK(chain.joints[1].upper == 2.9670597283903604);
  CHECK(chain.joints[1].effort == 60.0);
  CHECK(chain.joints[1].velocity == 3.1415);

  // Masses: the chain links as in the file; link06 carries the gripper stator (fixed) and
  // the gripper mover (revolute, frozen).
  const double file_masses[6] = {0.67332551, 1.19132258, 0.83940874,
                                 0.56404563, 0.38938492, 0.28875807};
  for (int i = 0; i < 5; ++i) CHECK(chain.links[i].inertia.mass == file_masses[i]);
  const double gripper = 0.52603655 + 0.27621302;
  CHECK(chain.links[5].inertia.mass == Approx(file_masses[5] + gripper).epsilon(kTol));
  CHECK(chain.root.inertia.mass == 0.47247481);

  // Everything the file weighs, summed from its <mass> tags, is in the root or the chain.
  const std::string text = read(z1_path());
  const std::string mass_tag = "<mass value=\"";
  double file_total = 0;
  int tags = 0;
  for (size_t at = text.find(mass_tag); at != std::string::npos;
       at = text.find(mass_tag, at + 1), ++tags)
    file_total += std::stod(text.substr(at + mass_tag.size()));
  CHECK(tags == 9);
  double chain_total = 0;
  for (const Body& l : chain.links) chain_total += l.inertia.mass;
  CHECK(chain_total == Approx(file_total - chain.root.inertia.mass).epsilon(kTol));

  // link06's CoM by hand: stator frame at x 0.051, mover frame at x 0.051 + 0.049.
  const Eigen::Vector3d c6(0.0241569, -0.00017355, -0.00143876);
  const Eigen::Vector3d c_stator =
      Eigen::Vector3d(0.051, 0, 0) + Eigen::Vector3d(0.04764427, -0.00035819, -0.00249162);
  const Eigen::Vector3d c_mover =
      Eigen::Vector3d(0.1, 0, 0) + Eigen::Vector3d(0.01320633, 0.00476708, 0.00380534);
  const Eigen::Vector3d com =
      (0.28875807 * c6 + 0.52603655 * c_stator + 0.27621302 * c_mover) / (0.28875807 + gripper);
  CHECK((chain.links[5].inertia.com - com).norm() < kTol);

  CHECK(has_note(chain.notes,
                 "fixed joint 'gripperStator': link 'gripperStator' (0.526037 kg) "
                 "merged into 'link06'"));
  CHECK(has_note(chain.notes,
                 "revolute joint 'jointGripper' frozen at q = 0: link "
                 "'gripperMover' (0.276213 kg) lumped into 'link06'"));
  CHECK(chain.notes.size() == 2);  // `world` above link00 is massless: no note
  CHECK(chain.X_last_tip.p.norm() == 0);
}

TEST_CASE("the Z1 up to its gripper stator: the tip behind a fixed joint", "[urdf][z1]") {
  const UrdfChain chain = load_urdf_chain(z1_path(), "link00", "gripperStator");
  REQUIRE(chain.joints.size() == 6);
  CHECK((chain.X_last_tip.p - Eigen::Vector3d(0.051, 0, 0)).norm() < kTol);
  CHECK(has_note(chain.notes, "fixed joint 'gripperStator' on the chain"));
}

TEST_CASE("a whole aerial manipulator URDF: rotors lumped, axes normalised, branch frozen",
          "[urdf]") {
  const UrdfChain chain = load_urdf_chain(data("aerial_manipulator.urdf"), "body", "tool");

  // The body: its own inertial (rpy-rotated) plus four 30 g rotors; dummies add nothing.
  const Inertia& base = chain.root.inertia;
  CHECK(base.mass == Approx(1.2 + 4 * 0.03).epsilon(kTol));
  const Eigen::Vector3d c_body(0.01, 0, 0.02);
  CHECK((base.com - (1.2 * c_body + 4 * 0.03 * Eigen::Vector3d(0, 0, 0.03)) / 1.32).norm() < kTol);

  // Its inertia about the body origin, summed part by part (rotor inertias are symmetric about
  // their z axes, so their yaw does not matter).
  Eigen::Matrix3d I_body;
  I_body << 0.011, 0.0001, -0.0002, 0.0001, 0.012, 0.00005, -0.0002, 0.00005, 0.021;
  const Eigen::Matrix3d R_body = rot_z(0.1);
  Eigen::Matrix3d I_o = about_origin(1.2, c_body, R_body * I_body * R_body.transpose());
  const Eigen::Matrix3d I_rotor = Eigen::Vector3d(1e-5, 1e-5, 1.9e-5).asDiagonal();
  for (double sx : {1.0, -1.0})
    for (double sy : {1.0, -1.0})
      I_o += about_origin(0.03, Eigen::Vector3d(0.16 * sx, 0.16 * sy, 0.03), I_rotor);
  CHECK((about_origin(base.mass, base.com, base.I_com) - I_o).cwiseAbs().maxCoeff() < kTol);

  // The arm: mount (pi roll at z -0.05) composed into the first joint; axes normalised.
  REQUIRE(chain.joints.size() == 3);
  CHECK((chain.joints[0].X_parent_joint.p - Eigen::Vector3d(0, 0, -0.07)).norm() < kTol);
  CHECK(chain.joints[0].X_parent_joint.R ==
        Eigen::Vector3d(1, -1, -1).asDiagonal().toDenseMatrix());
  CHECK((chain.joints[1].X_parent_joint.R - rot_x(std::numbers::pi / 2)).cwiseAbs().maxCoeff() <
        kTol);
  CHECK(chain.joints[1].axis == Eigen::Vector3d::UnitY());                      // "0 3 0"
  CHECK((chain.joints[2].axis - Eigen::Vector3d(0.6, 0.8, 0)).norm() < 1e-15);  // "3 4 0"
  CHECK(chain.joints[2].type == JointType::kContinuous);
  CHECK(chain.joints[2].lower == -std::numeric_limits<double>::infinity());
  CHECK(chain.joints[2].upper == std::numeric_limits<double>::infinity());
  CHECK(chain.joints[2].velocity == 4.0);

  // The forearm carries the tool (on the chain), the finger and its tip (frozen branch).
  CHECK(chain.links[2].inertia.mass == Approx(0.08 + 0.02 + 0.01 + 0.005).epsilon(kTol));
  CHECK((chain.X_last_tip.p - Eigen::Vector3d(0, 0, 0.12)).norm() < kTol);
  CHECK((chain.X_last_tip.R - rot_z(std::numbers::pi / 2)).cwiseAbs().maxCoeff() < kTol);
  for (const char* rotor : {"rotor_fl", "rotor_fr", "rotor_rl", "rotor_rr"})
    CHECK(has_note(chain.notes, std::string("link '") + rotor + "' (0.03 kg) merged into 'body'"));
  CHECK(has_note(chain.notes, "link 'imu_link' (0 kg) merged into 'body'"));
  CHECK(has_note(chain.notes,
                 "revolute joint 'finger_joint' frozen at q = 0 (its <mimic> "
                 "ignored): link 'finger' (0.01 kg) lumped into 'forearm'"));
  CHECK(has_note(chain.notes,
                 "fixed joint 'fingertip_joint': link 'fingertip' (0.005 kg) merged "
                 "into 'forearm'"));
}

TEST_CASE("a mimic joint on the chain is kept as an independent joint, with a note", "[urdf]") {
  const std::string path = write_urdf(
      "mimic_chain.urdf", {urdf_link("a"), urdf_link("b"),
                           urdf_joint("j", "revolute", "a", "b", "<mimic joint=\"other\"/>")});
  const UrdfChain chain = load_urdf_chain(path, "a", "b");
  CHECK(chain.joints.size() == 1);
  CHECK(has_note(chain.notes, "joint 'j': <mimic joint=\"other\"> ignored"));
}

TEST_CASE(
    "malformed or unsupported URDFs throw a DescriptionError naming file, line, "
    "expected and found",
    "[urdf][errors]") {
  struct Case {
    const char* name;
    std::vector<std::string> lines;
    std::string root, tip;
    std::vector<std::string> expected;  // substrings of the message; the path is checked too
  };
  const Case cases[] = {
      {"malformed.urdf",
       {urdf_link("a"), "<link name=\"b\">", urdf_joint("j", "revolute", "a", "b")},
       "a",
       "b",
       {"expected well-formed XML, found XML_ERROR_MISMATCHED_ELEMENT"}},
      {"unknown_type.urdf",
       {urdf_link("a"), urdf_link("b"), urdf_joint("j", "revolve", "a", "b")},
       "a",
       "b",
       {":5: joint 'j': expected a joint type", "found 'revolve'"}},
      {"prismatic_chain.urdf",
       {urdf_link("a"), urdf_link("b"), urdf_joint("slide", "prismatic", "a", "b")},
       "a",
       "b",
       {":5: joint 'slide': expected a revolute, continuous or fixed joint on the chain",
        "found a prismatic joint (not supported)"}},
      {"floating_branch.urdf",
       {urdf_link("a"), urdf_link("b"), urdf_link("c"), urdf_joint("j", "revolute", "a", "b"),
        urdf_joint("free", "floating", "a", "c")},
       "a",
       "b",
       {":7: joint 'free'", "found a floating joint (not supported)"}},
      {"missing_attribute.urdf",
       {urdf_link("a"), urdf_link("b"),
        "<joint name=\"j\"><parent link=\"a\"/><child link=\"b\"/></joint>"},
       "a",
       "b",
       {":5: joint 'j': expected attribute type=\"...\" on <joint>, found none"}},
      {"missing_child.urdf",
       {urdf_link("a"), "<joint name=\"j\" type=\"fixed\"><parent link=\"a\"/></joint>"},
       "a",
       "a",
       {":4: joint 'j': expected a <child link=\"...\"/> element, found none"}},
      {"unknown_root.urdf",
       {urdf_link("a"), urdf_link("b"), urdf_joint("j", "revolute", "a", "b")},
       "base",
       "b",
       {"root_link: expected the name of a <link> of the file, found 'base'", "(links: a, b)"}},
      {"unknown_tip.urdf",
       {urdf_link("a"), urdf_link("b"), urdf_joint("j", "revolute", "a", "b")},
       "a",
       "tool",
       {"tip_link: expected the name of a <link> of the file, found 'tool'"}},
      {"tip_not_below.urdf",
       {urdf_link("a"), urdf_link("b"), urdf_link("c"), urdf_joint("j", "revolute", "a", "b"),
        urdf_joint("k", "revolute", "a", "c")},
       "b",
       "c",
       {"tip_link: expected a link below root_link 'b', found 'c'"}},
      {"tip_is_root.urdf",
       {urdf_link("a"), urdf_link("b"), urdf_joint("j", "revolute", "a", "b")},
       "a",
       "a",
       {"expected at least one revolute or continuous joint", "found the same link"}},
      {"only_fixed.urdf",
       {urdf_link("a"), urdf_link("b"), urdf_joint("j", "fixed", "a", "b")},
       "a",
       "b",
       {"expected at least one revolute or continuous joint", "found only fixed joints"}},
      {"two_parents.urdf",
       {urdf_link("a"), urdf_link("b"), urdf_link("c"), urdf_joint("j", "revolute", "a", "c"),
        urdf_joint("k", "revolute", "b", "c")},
       "a",
       "c",
       {":7: joint 'k': expected a tree, found a loop: link 'c' has two parents"}},
      {"cycle.urdf",
       {urdf_link("a"), urdf_link("b"), urdf_joint("j", "revolute", "a", "b"),
        urdf_joint("k", "revolute", "b", "a")},
       "a",
       "b",
       {"expected a tree, found a loop", "is its own ancestor"}},
      {"undefined_link.urdf",
       {urdf_link("a"), urdf_joint("j", "revolute", "a", "ghost")},
       "a",
       "ghost",
       {":4: joint 'j': expected child link 'ghost' to be a <link> of the file, "
        "found no such link"}},
      {"duplicate_link.urdf",
       {urdf_link("a"), urdf_link("a")},
       "a",
       "a",
       {":4: link 'a': expected a unique link name", "(first at line 3)"}},
      {"negative_mass.urdf",
       {urdf_link("a"), urdf_link("b", "-1"), urdf_joint("j", "revolute", "a", "b")},
       "a",
       "b",
       {":4: link 'b': inertial.mass: expected a mass >= 0, found -1"}},
      {"bad_number.urdf",
       {urdf_link("a"), urdf_link("b"),
        "<joint name=\"j\" type=\"revolute\"><origin xyz=\"0 0 abc\"/><parent link=\"a\"/>"
        "<child link=\"b\"/><limit effort=\"1\" velocity=\"1\"/></joint>"},
       "a",
       "b",
       {":5: joint 'j': <origin xyz>: expected 3 finite numbers, found '0 0 abc'"}},
      {"not_pd.urdf",
       {urdf_link("a"), urdf_link("b", "1", "ixx=\"-0.0001\" iyy=\"0.002\" izz=\"0.003\""),
        urdf_joint("j", "revolute", "a", "b")},
       "a",
       "b",
       {":4: link 'b': inertial: expected a positive definite inertia, found "
        "eigenvalues -0.0001, 0.002, 0.003"}},
      {"triangle.urdf",
       {urdf_link("a"), urdf_link("b", "1", "ixx=\"0.001\" iyy=\"0.001\" izz=\"0.003\""),
        urdf_joint("j", "revolute", "a", "b")},
       "a",
       "b",
       {":4: link 'b': inertial: expected principal moments with I1 + I2 >= I3",
        "found 0.001 + 0.001 < 0.003"}},
      {"no_limit.urdf",
       {urdf_link("a"), urdf_link("b"),
        "<joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/></joint>"},
       "a",
       "b",
       {":5: joint 'j': expected a <limit> element (required for revolute joints)"}},
      {"zero_axis.urdf",
       {urdf_link("a"), urdf_link("b"),
        "<joint name=\"j\" type=\"continuous\"><parent link=\"a\"/><child link=\"b\"/>"
        "<axis xyz=\"0 0 0\"/></joint>"},
       "a",
       "b",
       {":5: joint 'j': axis: expected a nonzero axis, found '0 0 0'"}},
  };
  for (const Case& c : cases) {
    INFO(c.name);
    const std::string path = write_urdf(c.name, c.lines);
    auto matcher = Contains(path + ":");
    for (const std::string& e : c.expected)
      REQUIRE_THROWS_WITH(load_urdf_chain(path, c.root, c.tip), matcher && Contains(e));
  }
}

TEST_CASE("malformed XML is reported at tinyxml2's line, a missing file as such",
          "[urdf][errors]") {
  // The <link name="b"> opened on line 4 is never closed: tinyxml2 reports the line of the
  // element left open.
  const std::string path = write_urdf("mismatch.urdf", {urdf_link("a"), "<link name=\"b\">",
                                                        urdf_joint("j", "revolute", "a", "b")});
  REQUIRE_THROWS_WITH(load_urdf_chain(path, "a", "b"),
                      Contains(path + ":4: expected well-formed XML, found "
                                      "XML_ERROR_MISMATCHED_ELEMENT (XMLElement name=link)"));
  REQUIRE_THROWS_AS(load_urdf_chain(path, "a", "b"), DescriptionError);
  REQUIRE_THROWS_WITH(load_urdf_chain("/nonexistent/arm.urdf", "a", "b"),
                      Contains("/nonexistent/arm.urdf: expected a readable URDF file, found none"));
}

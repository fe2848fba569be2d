#include "description/mjcf_export.hpp"

#include "description/parameters.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <fmt/format.h>

#include <stdexcept>

// How the Model maps onto MJCF.
//
// Chain body 0 is the multirotor, chain body i (1..n) the link moved by joints[i-1]. Each gets
// an MJCF body whose frame is the ars body frame, so the inertial's pos is the CoM in that
// frame and child bodies sit at X_parent_joint with the hinge at the body origin.
//
// Joint order. MuJoCo applies a body's joints in the order they are written; each joint's
// axis and anchor are read in the body frame as already moved by the joints before it
// (mj_kinematics rotates xquat joint by joint). Slides x, y, z, then hinges about z, y, x
// therefore give p_WB = (x, y, z) and R_WB = Rz(yaw) Ry(pitch) Rx(roll), with qpos =
// (x, y, z, yaw, pitch, roll, q1..qn).
//
// Inertias. MuJoCo 2.2.2 diagonalises `fullinertia` itself with relative errors around 1e-6,
// which would make it useless as an oracle at 1e-10. Each body instead gets `diaginertia` and
// `quat` from Eigen's iterative (QR-based) eigen-decomposition of I_com, accurate to a few
// ulps, with the eigenvector matrix made a proper rotation.
//
// Payload. The payload point mass is added to the last link's inertia exactly (combined mass,
// combined CoM, parallel-axis theorem), so no extra body is needed.
//
// Massless bodies. MuJoCo refuses a moving body whose mass or inertia (with its static
// children) is below mjMINVAL. A body with zero mass and zero inertia (a pure frame, e.g. a
// dummy link between two joints) is merged into its child: the merged MJCF body carries both
// joints, the dummy's written first, each with its anchor and axis expressed in the child's
// zero-configuration frame. This is exact, not an approximation: for bodies with several
// joints MuJoCo composes the rotations about each joint's anchor, which is the same rigid
// motion as the chain of frames. The dof order (one per joint, in chain order) is unchanged.
// MuJoCo allows at most 6 joints per body, so a massless multirotor body (6 joints already)
// cannot be merged and is rejected, as is a run of massless links that would exceed 6. A
// massless last link has nothing to merge into and is rejected, as is a body with zero mass
// and non-zero inertia. A body that is a pure point mass (the payload on a massless last
// link) gets principal inertias kPointMassInertia * mass, the only approximation made here.

namespace ars::gen {
namespace {

// kg m^2 per kg: the rotational inertia given to a body that is a pure point mass, which
// MuJoCo cannot represent. It changes B by at most this much per kg of that body.
constexpr double kPointMassInertia = 1e-12;

// MuJoCo's limit on the degrees of freedom of one body.
constexpr int kMaxDofsPerBody = 6;

struct MassProperties {
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();    // in the body frame
  Eigen::Matrix3d I_com = Eigen::Matrix3d::Zero();  // about the CoM, body axes
};

// |r|^2 I - r r^T: the inertia of a unit point mass at r about the origin.
Eigen::Matrix3d point_inertia(const Eigen::Vector3d& r) {
  return r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose();
}

// The physical form (m, c, I_com) of one body's block (m, m*c, I_o) of theta.
MassProperties from_block(const double* block, const std::string& body) {
  MassProperties props;
  props.mass = block[0];
  const Eigen::Vector3d mc(block[1], block[2], block[3]);
  Eigen::Matrix3d I_o;
  I_o << block[4], block[5], block[6],  //
      block[5], block[7], block[8],     //
      block[6], block[8], block[9];
  if (!(props.mass >= 0.0))
    throw std::invalid_argument(
        fmt::format("to_mjcf: body '{}': expected a mass >= 0, found {}", body, props.mass));
  if (props.mass == 0.0) {
    if (!mc.isZero(0.0))
      throw std::invalid_argument(
          fmt::format("to_mjcf: body '{}': zero mass with a non-zero first moment ({}, {}, {})",
                      body, mc.x(), mc.y(), mc.z()));
    props.I_com = I_o;
    return props;
  }
  props.com = mc / props.mass;
  props.I_com = I_o - props.mass * point_inertia(props.com);
  return props;
}

// Adds a point mass at `point` (body frame) to the body, exactly.
void add_point_mass(MassProperties& props, double mass, const Eigen::Vector3d& point) {
  const double total = props.mass + mass;
  const Eigen::Vector3d com = (props.mass * props.com + mass * point) / total;
  props.I_com += props.mass * point_inertia(props.com - com) + mass * point_inertia(point - com);
  props.com = com;
  props.mass = total;
}

struct JointSpec {
  std::string name;
  bool slide = false;
  Eigen::Vector3d axis;  // in the frame of the chain body the joint moves
  bool free = false;     // MuJoCo's free joint (the quaternion base)
};

std::string number(double x) { return fmt::format("{:.17g}", x); }
std::string vec3(const Eigen::Vector3d& v) {
  return fmt::format("{:.17g} {:.17g} {:.17g}", v.x(), v.y(), v.z());
}
std::string quat(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q(R);
  return fmt::format("{:.17g} {:.17g} {:.17g} {:.17g}", q.w(), q.x(), q.y(), q.z());
}

std::string xml_escape(const std::string& text) {
  std::string out;
  for (char ch : text) {
    switch (ch) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += ch;
    }
  }
  return out;
}

// <inertial> with the principal axes of I_com as `quat`.
std::string inertial_element(const MassProperties& props, const std::string& body) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(props.I_com);
  if (eig.info() != Eigen::Success)
    throw std::runtime_error(fmt::format("to_mjcf: body '{}': eigen-decomposition failed", body));
  Eigen::Matrix3d V = eig.eigenvectors();
  if (V.determinant() < 0.0) V.col(2) = -V.col(2);
  Eigen::Vector3d principal = eig.eigenvalues();
  if (props.I_com.isZero(0.0)) principal.setConstant(kPointMassInertia * props.mass);
  if (principal.minCoeff() < 0.0)
    throw std::invalid_argument(
        fmt::format("to_mjcf: body '{}': inertia about the CoM is not positive semidefinite "
                    "(eigenvalues {}, {}, {})",
                    body, principal.x(), principal.y(), principal.z()));
  return fmt::format(R"(<inertial pos="{}" quat="{}" mass="{}" diaginertia="{}"/>)",
                     vec3(props.com), quat(V), number(props.mass), vec3(principal));
}

}  // namespace

std::vector<int> mjcf_coordinate_map(const Model& model) {
  std::vector<int> map(model.nq());
  for (int i = 0; i < model.nq(); ++i) map[i] = i;
  // The quaternion base is MuJoCo's free joint: qpos = xi and qvel = nu, entry for entry.
  if (model.base_kind == BaseKind::kQuaternion) return map;
  // xi = (x, y, z, roll, pitch, yaw, q...), qpos = (x, y, z, yaw, pitch, roll, q...).
  map[3] = 5;
  map[5] = 3;
  return map;
}

std::string to_mjcf(const Model& model, const std::vector<double>& theta_in) {
  const int n = static_cast<int>(model.joints.size());
  if (n < 1 || static_cast<int>(model.links.size()) != n)
    throw std::invalid_argument(fmt::format(
        "to_mjcf: model '{}': expected n >= 1 joints and as many links, found {} and {}",
        model.name, n, model.links.size()));
  const std::vector<double> theta = theta_in.empty() ? default_parameters(model) : theta_in;
  if (static_cast<int>(theta.size()) != num_parameters(model))
    throw std::invalid_argument(fmt::format("to_mjcf: model '{}': expected {} parameters, found {}",
                                            model.name, num_parameters(model), theta.size()));

  // Chain bodies 0..n: name, mass properties, zero-configuration pose in the parent, joints.
  std::vector<std::string> names(n + 1);
  std::vector<MassProperties> props(n + 1);
  std::vector<Pose> X_parent_body(n + 1);  // X_parent_body[0]: base in world at xi = 0
  std::vector<std::vector<JointSpec>> joints(n + 1);
  names[0] = model.base.name;
  for (int i = 1; i <= n; ++i) {
    names[i] = model.links[i - 1].name;
    X_parent_body[i] = model.joints[i - 1].X_parent_joint;
    joints[i].push_back({model.joints[i - 1].name, false, model.joints[i - 1].axis.normalized()});
  }
  const std::string& b = model.base.name;
  if (model.base_kind == BaseKind::kQuaternion)
    joints[0] = {{b + "_free", false, Eigen::Vector3d::Zero(), true}};
  else
    joints[0] = {{b + "_x", true, Eigen::Vector3d::UnitX()},
                 {b + "_y", true, Eigen::Vector3d::UnitY()},
                 {b + "_z", true, Eigen::Vector3d::UnitZ()},
                 {b + "_yaw", false, Eigen::Vector3d::UnitZ()},
                 {b + "_pitch", false, Eigen::Vector3d::UnitY()},
                 {b + "_roll", false, Eigen::Vector3d::UnitX()}};
  for (int i = 0; i <= n; ++i)
    props[i] = from_block(theta.data() + body_parameter_index(model, i), names[i]);

  // The payload, exactly, into the last link.
  const double payload = theta[payload_parameter_index(model)];
  if (!(payload >= 0.0))
    throw std::invalid_argument(
        fmt::format("to_mjcf: expected a payload mass >= 0, found {}", payload));
  if (payload > 0.0)
    add_point_mass(props[n], payload, model.X_tip_ee.R * model.payload_point_ee + model.X_tip_ee.p);

  std::string xml = fmt::format(
      "<mujoco model=\"{}\">\n"
      "  <compiler angle=\"radian\" inertiafromgeom=\"false\" balanceinertia=\"false\"/>\n"
      "  <option gravity=\"0 0 {}\">\n"
      "    <flag contact=\"disable\"/>\n"
      "  </option>\n"
      "  <default>\n"
      "    <joint limited=\"false\" damping=\"0\" stiffness=\"0\" armature=\"0\" "
      "frictionloss=\"0\"/>\n"
      "  </default>\n"
      "  <worldbody>\n",
      xml_escape(model.name), number(-theta[gravity_parameter_index(model)]));

  // Group the chain into MJCF bodies: pure frames merge into the next body of the chain.
  // Within a group [first..last] the MJCF frame is chain body `last`'s; K[i] is chain body
  // i's zero-configuration pose relative to the parent group's frame.
  std::string indent = "    ";
  int groups = 0;
  int first = 0;
  for (int last = 0; last <= n; ++last) {
    const MassProperties& p = props[last];
    const bool pure_frame = p.mass == 0.0 && p.I_com.isZero(0.0);
    if (p.mass == 0.0 && !pure_frame)
      throw std::invalid_argument(fmt::format(
          "to_mjcf: body '{}': zero mass with a non-zero inertia cannot be exported to MuJoCo",
          names[last]));
    if (pure_frame) {
      if (last == n)
        throw std::invalid_argument(fmt::format(
            "to_mjcf: last link '{}' is massless: its joint has no inertia (B is singular) "
            "and MuJoCo cannot represent it",
            names[last]));
      continue;
    }
    int group_dofs = 0;
    for (int i = first; i <= last; ++i) group_dofs += static_cast<int>(joints[i].size());
    if (group_dofs > kMaxDofsPerBody)
      throw std::invalid_argument(fmt::format(
          "to_mjcf: body '{}' would carry {} joints after merging the massless bodies before "
          "it, MuJoCo allows at most {} per body",
          names[last], group_dofs, kMaxDofsPerBody));
    std::vector<Pose> K(last + 1);
    K[first] = X_parent_body[first];
    for (int i = first + 1; i <= last; ++i) K[i] = K[i - 1] * X_parent_body[i];
    const Pose K_last_inv = K[last].inverse();

    xml += fmt::format("{}<body name=\"{}\" pos=\"{}\" quat=\"{}\">\n", indent,
                       xml_escape(names[last]), vec3(K[last].p), quat(K[last].R));
    for (int i = first; i <= last; ++i) {
      const Pose L = K_last_inv * K[i];  // chain body i's joint frame in the MJCF frame
      for (const JointSpec& joint : joints[i])
        if (joint.free)  // at the body frame's origin, position in the world, rotation local
          xml += fmt::format("{}  <joint name=\"{}\" type=\"free\"/>\n", indent,
                             xml_escape(joint.name));
        else
          xml += fmt::format("{}  <joint name=\"{}\" type=\"{}\" pos=\"{}\" axis=\"{}\"/>\n",
                             indent, xml_escape(joint.name), joint.slide ? "slide" : "hinge",
                             vec3(L.p), vec3(L.R * joint.axis));
    }
    xml += indent + "  " + inertial_element(p, names[last]) + "\n";
    indent += "  ";
    ++groups;
    first = last + 1;
  }
  for (int g = groups; g > 0; --g) {
    indent.resize(indent.size() - 2);
    xml += indent + "</body>\n";
  }
  xml += "  </worldbody>\n</mujoco>\n";
  return xml;
}

}  // namespace ars::gen

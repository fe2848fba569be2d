// URDF import (http://wiki.ros.org/urdf/XML): a tree of links joined by joints, reduced to the
// serial chain between two of its links with everything else rigidly lumped in.
#include "description/urdf_loader.hpp"

#include "description/error.hpp"
#include "description/validate.hpp"
#include "io/file.hpp"

#include <Eigen/Geometry>
#include <fmt/format.h>
#include <tinyxml2.h>

#include <charconv>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <set>

namespace ars::gen {

// ---- rigid-body helpers -----------------------------------------------------------------

Eigen::Matrix3d rotation_from_rpy(const Eigen::Vector3d& rpy) {
  // One elementary rotation, with sin/cos snapped to exact values near multiples of pi/2.
  auto sin_cos = [](double angle) {
    double s = std::sin(angle), c = std::cos(angle);
    constexpr double kSnap = 1e-15;
    if (std::abs(s) < kSnap) s = 0, c = std::copysign(1.0, c);
    if (std::abs(c) < kSnap) c = 0, s = std::copysign(1.0, s);
    return std::pair{s, c};
  };
  const auto [sr, cr] = sin_cos(rpy.x());
  const auto [sp, cp] = sin_cos(rpy.y());
  const auto [sy, cy] = sin_cos(rpy.z());
  Eigen::Matrix3d Rx, Ry, Rz;
  Rx << 1, 0, 0, 0, cr, -sr, 0, sr, cr;
  Ry << cp, 0, sp, 0, 1, 0, -sp, 0, cp;
  Rz << cy, -sy, 0, sy, cy, 0, 0, 0, 1;
  return Rz * Ry * Rx;
}

Inertia transform_inertia(const Pose& X_PB, const Inertia& inertia) {
  Inertia out;
  out.mass = inertia.mass;
  out.com = X_PB.R * inertia.com + X_PB.p;
  out.I_com = X_PB.R * inertia.I_com * X_PB.R.transpose();
  return out;
}

Inertia combine_inertias(const Inertia& a, const Inertia& b) {
  Inertia out;
  out.mass = a.mass + b.mass;
  if (out.mass == 0) {
    out.I_com = a.I_com + b.I_com;
    return out;
  }
  out.com = (a.mass * a.com + b.mass * b.com) / out.mass;
  // Each part's inertia carried to the common centre of mass (parallel axis theorem).
  auto shifted = [&](const Inertia& part) -> Eigen::Matrix3d {
    const Eigen::Vector3d d = part.com - out.com;
    return part.I_com +
           part.mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
  };
  out.I_com = shifted(a) + shifted(b);
  return out;
}

namespace {

using tinyxml2::XMLElement;

constexpr double kInf = std::numeric_limits<double>::infinity();

struct UrdfLink {
  std::string name;
  int line = 0;
  Inertia inertia;  // in the link frame
};

struct UrdfJoint {
  std::string name, type, parent, child;
  int line = 0;
  Pose origin;                                      // child link frame in the parent's
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();  // URDF's default axis
  std::optional<double> lower, upper, velocity, effort;
  bool has_limit = false;
  std::string mimic;  // the <mimic joint="..."> it follows, or ""
};

bool is_movable(const std::string& type) {
  return type == "revolute" || type == "continuous" || type == "prismatic";
}

// Whitespace-separated decimal numbers, all finite; nullopt if any token is not one.
std::optional<std::vector<double>> parse_numbers(std::string_view text) {
  std::vector<double> values;
  size_t i = 0;
  while (true) {
    while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
    if (i == text.size()) break;
    size_t end = i;
    while (end < text.size() && !std::isspace(static_cast<unsigned char>(text[end]))) ++end;
    std::string_view token = text.substr(i, end - i);
    if (token.size() > 1 && token[0] == '+') token.remove_prefix(1);
    double value = 0;
    const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (ec != std::errc() || ptr != token.data() + token.size() || !std::isfinite(value))
      return std::nullopt;
    values.push_back(value);
    i = end;
  }
  return values;
}

// The reader of one file: every error names the file and the line.
class UrdfReader {
 public:
  explicit UrdfReader(std::string path) : path_(std::move(path)) {}

  [[noreturn]] void fail(int line, const std::string& what) const {
    throw DescriptionError(fmt::format("{}:{}: {}", path_, line, what));
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw DescriptionError(fmt::format("{}: {}", path_, what));
  }

  const std::string& path() const { return path_; }

  // A required attribute of `e`; `where` names the element in the message.
  std::string attribute(const XMLElement* e, const char* name, const std::string& where) const {
    const char* value = e->Attribute(name);
    if (!value)
      fail(e->GetLineNum(), fmt::format("{}: expected attribute {}=\"...\" on <{}>, found none",
                                        where, name, e->Name()));
    return value;
  }

  // `count` numbers from an attribute, or `fallback` when the attribute is absent.
  std::vector<double> numbers(const XMLElement* e, const char* name, size_t count,
                              const std::string& where,
                              std::optional<std::vector<double>> fallback) const {
    const char* text = e->Attribute(name);
    if (!text) {
      if (fallback) return *fallback;
      fail(e->GetLineNum(), fmt::format("{}: expected attribute {}=\"...\" on <{}>, found none",
                                        where, name, e->Name()));
    }
    const auto values = parse_numbers(text);
    if (!values || values->size() != count)
      fail(e->GetLineNum(),
           fmt::format("{}: <{} {}>: expected {} finite number{}, found '{}'", where, e->Name(),
                       name, count, count == 1 ? "" : "s", text));
    return *values;
  }

  double number(const XMLElement* e, const char* name, const std::string& where,
                std::optional<double> fallback = std::nullopt) const {
    std::optional<std::vector<double>> fb;
    if (fallback) fb = std::vector<double>{*fallback};
    return numbers(e, name, 1, where, fb)[0];
  }

  // <origin xyz="" rpy=""> (both default 0); identity when the element is absent.
  Pose origin(const XMLElement* parent, const std::string& where) const {
    Pose X;
    const XMLElement* e = parent->FirstChildElement("origin");
    if (!e) return X;
    const std::vector<double> zero3 = {0, 0, 0};
    const auto xyz = numbers(e, "xyz", 3, where, zero3);
    const auto rpy = numbers(e, "rpy", 3, where, zero3);
    X.p = Eigen::Vector3d(xyz[0], xyz[1], xyz[2]);
    if (const std::string problem = length_problem(X.p); !problem.empty())
      fail(e->GetLineNum(), fmt::format("{}: <origin xyz>: {}", where, problem));
    X.R = rotation_from_rpy(Eigen::Vector3d(rpy[0], rpy[1], rpy[2]));
    return X;
  }

  // <link>: its name and mass properties in the link frame (massless without <inertial>).
  UrdfLink link(const XMLElement* e) const {
    UrdfLink link;
    link.line = e->GetLineNum();
    link.name = attribute(e, "name", "link");
    const std::string where = fmt::format("link '{}'", link.name);
    const XMLElement* inertial = e->FirstChildElement("inertial");
    if (!inertial) return link;

    // <mass value>, checked here where the line is known.
    const XMLElement* mass = inertial->FirstChildElement("mass");
    if (!mass)
      fail(inertial->GetLineNum(), fmt::format("{}: expected <mass value=\"...\"/> in <inertial>, "
                                               "found none",
                                               where));
    link.inertia.mass = number(mass, "value", where);
    if (link.inertia.mass < 0)
      fail(mass->GetLineNum(), fmt::format("{}: inertial.mass: expected a mass >= 0, found {:.6g}",
                                           where, link.inertia.mass));

    // <inertia>: about the CoM in the inertial frame; rotated into the link axes.
    const XMLElement* tensor = inertial->FirstChildElement("inertia");
    if (!tensor)
      fail(inertial->GetLineNum(),
           fmt::format("{}: expected <inertia ixx=... izz=.../> in <inertial>, found none", where));
    const double ixx = number(tensor, "ixx", where), iyy = number(tensor, "iyy", where),
                 izz = number(tensor, "izz", where), ixy = number(tensor, "ixy", where),
                 ixz = number(tensor, "ixz", where), iyz = number(tensor, "iyz", where);
    Eigen::Matrix3d I;
    I << ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz;
    const Pose X_link_inertial = origin(inertial, where);
    link.inertia =
        transform_inertia(X_link_inertial, Inertia{link.inertia.mass, Eigen::Vector3d::Zero(), I});
    if (const std::string p = inertia_problem(link.inertia); !p.empty())
      fail(tensor->GetLineNum(), fmt::format("{}: inertial: {}", where, p));
    return link;
  }

  // <joint>: type, links, origin, axis, limits.
  UrdfJoint joint(const XMLElement* e) const {
    static const std::set<std::string> kTypes = {"revolute", "continuous", "prismatic",
                                                 "fixed",    "floating",   "planar"};
    UrdfJoint joint;
    joint.line = e->GetLineNum();
    joint.name = attribute(e, "name", "joint");
    const std::string where = fmt::format("joint '{}'", joint.name);
    joint.type = attribute(e, "type", where);
    if (!kTypes.count(joint.type))
      fail(joint.line, fmt::format("{}: expected a joint type (revolute, continuous, prismatic, "
                                   "fixed, floating or planar), found '{}'",
                                   where, joint.type));

    // <parent link>, <child link>.
    for (const char* role : {"parent", "child"}) {
      const XMLElement* r = e->FirstChildElement(role);
      if (!r)
        fail(joint.line,
             fmt::format("{}: expected a <{} link=\"...\"/> element, found none", where, role));
      (std::string(role) == "parent" ? joint.parent : joint.child) = attribute(r, "link", where);
    }
    joint.origin = origin(e, where);

    // <axis xyz>, default x, normalised; movable joints need a nonzero one.
    if (const XMLElement* a = e->FirstChildElement("axis")) {
      const auto xyz = numbers(a, "xyz", 3, where, std::vector<double>{1, 0, 0});
      const Eigen::Vector3d axis(xyz[0], xyz[1], xyz[2]);
      if (is_movable(joint.type) && axis.norm() == 0)
        fail(a->GetLineNum(), fmt::format("{}: axis: expected a nonzero axis, found '{}'", where,
                                          a->Attribute("xyz")));
      if (axis.norm() != 0) joint.axis = axis.normalized();
    }

    // <limit>: numbers read whenever present; which are required is the chain's business.
    if (const XMLElement* l = e->FirstChildElement("limit")) {
      joint.has_limit = true;
      auto opt = [&](const char* name) -> std::optional<double> {
        if (!l->Attribute(name)) return std::nullopt;
        return number(l, name, where);
      };
      joint.lower = opt("lower");
      joint.upper = opt("upper");
      joint.velocity = opt("velocity");
      joint.effort = opt("effort");
    }
    if (const XMLElement* m = e->FirstChildElement("mimic")) {
      const char* of = m->Attribute("joint");
      joint.mimic = of ? of : "?";
    }
    return joint;
  }

 private:
  std::string path_;
};

// The tree of one URDF and the reduction of it to a chain.
class Reduction {
 public:
  Reduction(const UrdfReader& reader, std::vector<UrdfLink> links, std::vector<UrdfJoint> joints)
      : reader_(reader), links_(std::move(links)), joints_(std::move(joints)) {
    index_tree();
  }

  UrdfChain chain(const std::string& root_link, const std::string& tip_link);

 private:
  void index_tree();
  const UrdfLink& link(const std::string& name) const { return links_[link_index_.at(name)]; }
  std::string link_list() const;
  void lump_branch(int joint, const Pose& X_body_parent, Inertia& body,
                   const std::string& body_name, UrdfChain& chain);
  Joint chain_joint(const UrdfJoint& j, const Pose& X_body_parent, UrdfChain& chain) const;

  const UrdfReader& reader_;
  std::vector<UrdfLink> links_;
  std::vector<UrdfJoint> joints_;
  std::map<std::string, int> link_index_;
  std::map<std::string, int> parent_joint_;           // child link -> the joint above it
  std::map<std::string, std::vector<int>> children_;  // parent link -> joints below it
  std::set<int> on_path_;                             // joints from root to tip
  std::set<std::string> visited_;                     // links lumped somewhere
};

void Reduction::index_tree() {
  // Unique link names.
  for (size_t i = 0; i < links_.size(); ++i)
    if (!link_index_.emplace(links_[i].name, static_cast<int>(i)).second)
      reader_.fail(links_[i].line,
                   fmt::format("link '{}': expected a unique link name, found a second <link> "
                               "with it (first at line {})",
                               links_[i].name, link(links_[i].name).line));

  // Joints: unique names, known links, one parent per link (a tree has no loops).
  std::map<std::string, int> joint_lines;
  for (size_t j = 0; j < joints_.size(); ++j) {
    const UrdfJoint& joint = joints_[j];
    const std::string where = fmt::format("joint '{}'", joint.name);
    if (const auto [it, fresh] = joint_lines.emplace(joint.name, joint.line); !fresh)
      reader_.fail(joint.line, fmt::format("{}: expected a unique joint name, found a second "
                                           "<joint> with it (first at line {})",
                                           where, it->second));
    for (const std::string* name : {&joint.parent, &joint.child})
      if (!link_index_.count(*name))
        reader_.fail(joint.line,
                     fmt::format("{}: expected {} link '{}' to be a <link> of the "
                                 "file, found no such link",
                                 where, name == &joint.parent ? "parent" : "child", *name));
    if (joint.parent == joint.child)
      reader_.fail(joint.line, fmt::format("{}: expected a tree, found a loop (link '{}' is its "
                                           "own parent)",
                                           where, joint.child));
    if (const auto [it, fresh] = parent_joint_.emplace(joint.child, static_cast<int>(j)); !fresh)
      reader_.fail(joint.line,
                   fmt::format("{}: expected a tree, found a loop: link '{}' has two parents, "
                               "'{}' (joint '{}', line {}) and '{}'",
                               where, joint.child, joints_[it->second].parent,
                               joints_[it->second].name, joints_[it->second].line, joint.parent));
    children_[joint.parent].push_back(static_cast<int>(j));
  }

  // Cycles: with one parent per link, walking up from any link must reach a parentless one.
  for (const UrdfLink& start : links_) {
    std::set<std::string> seen = {start.name};
    std::string at = start.name;
    while (parent_joint_.count(at)) {
      const UrdfJoint& up = joints_[parent_joint_.at(at)];
      at = up.parent;
      if (!seen.insert(at).second)
        reader_.fail(up.line, fmt::format("joint '{}': expected a tree, found a loop: link '{}' "
                                          "is its own ancestor",
                                          up.name, at));
    }
  }
}

std::string Reduction::link_list() const {
  std::string list;
  for (size_t i = 0; i < links_.size() && i < 20; ++i) list += (i ? ", " : "") + links_[i].name;
  if (links_.size() > 20) list += ", ...";
  return list;
}

// Lumps the subtree below joint `j` (off the chain) into `body`, the chain body whose frame
// holds the joint's parent link at X_body_parent. Movable joints are frozen at q = 0.
void Reduction::lump_branch(int j, const Pose& X_body_parent, Inertia& body,
                            const std::string& body_name, UrdfChain& chain) {
  const UrdfJoint& joint = joints_[j];
  const UrdfLink& child = link(joint.child);
  if (joint.type == "floating" || joint.type == "planar")
    reader_.fail(joint.line, fmt::format("joint '{}': expected a fixed, revolute, continuous or "
                                         "prismatic joint in a side branch, found a {} joint "
                                         "(not supported)",
                                         joint.name, joint.type));
  if (joint.type == "fixed")
    chain.notes.push_back(fmt::format("fixed joint '{}': link '{}' ({:.6g} kg) merged into '{}'",
                                      joint.name, child.name, child.inertia.mass, body_name));
  else
    chain.notes.push_back(
        fmt::format("{} joint '{}' frozen at q = 0{}: link '{}' ({:.6g} kg) "
                    "lumped into '{}'",
                    joint.type, joint.name, joint.mimic.empty() ? "" : " (its <mimic> ignored)",
                    child.name, child.inertia.mass, body_name));

  // At q = 0 every joint is its origin transform.
  const Pose X_body_child = X_body_parent * joint.origin;
  body = combine_inertias(body, transform_inertia(X_body_child, child.inertia));
  visited_.insert(child.name);
  for (int below : children_[child.name]) lump_branch(below, X_body_child, body, body_name, chain);
}

// A revolute or continuous joint of the chain, its frame in the chain body's frame.
Joint Reduction::chain_joint(const UrdfJoint& j, const Pose& X_body_parent,
                             UrdfChain& chain) const {
  const std::string where = fmt::format("joint '{}'", j.name);
  if (j.type != "revolute" && j.type != "continuous")
    reader_.fail(j.line, fmt::format("{}: expected a revolute, continuous or fixed joint on the "
                                     "chain, found a {} joint (not supported)",
                                     where, j.type));
  Joint joint;
  joint.name = j.name;
  joint.X_parent_joint = X_body_parent * j.origin;
  joint.axis = j.axis;
  joint.velocity = j.velocity.value_or(0.0);
  joint.effort = j.effort.value_or(0.0);
  if (j.type == "continuous") {
    joint.type = JointType::kContinuous;
    joint.lower = -kInf;
    joint.upper = kInf;
  } else {
    // URDF: a revolute joint needs <limit effort velocity>; lower and upper default to 0.
    joint.type = JointType::kRevolute;
    if (!j.has_limit)
      reader_.fail(j.line, fmt::format("{}: expected a <limit> element (required for revolute "
                                       "joints), found none",
                                       where));
    if (!j.effort || !j.velocity)
      reader_.fail(j.line, fmt::format("{}: limit: expected attributes effort and velocity "
                                       "(required by URDF), found {}",
                                       where, !j.effort ? "no effort" : "no velocity"));
    joint.lower = j.lower.value_or(0.0);
    joint.upper = j.upper.value_or(0.0);
    if (joint.lower > joint.upper)
      reader_.fail(j.line, fmt::format("{}: limit: expected lower <= upper, found lower {:.6g} > "
                                       "upper {:.6g}",
                                       where, joint.lower, joint.upper));
  }
  if (!j.mimic.empty())
    chain.notes.push_back(
        fmt::format("joint '{}': <mimic joint=\"{}\"> ignored, '{}' is an "
                    "independent coordinate of the model",
                    j.name, j.mimic, j.name));
  return joint;
}

UrdfChain Reduction::chain(const std::string& root_link, const std::string& tip_link) {
  // The two ends, and the path of joints between them.
  using Role = std::pair<const char*, const std::string*>;
  for (const auto& [role, name] : {Role{"root_link", &root_link}, Role{"tip_link", &tip_link}})
    if (!link_index_.count(*name))
      reader_.fail(
          fmt::format("{}: expected the name of a <link> of the file, found '{}' "
                      "(links: {})",
                      role, *name, link_list()));
  std::vector<int> path;
  for (std::string at = tip_link; at != root_link;) {
    if (!parent_joint_.count(at))
      reader_.fail(
          fmt::format("tip_link: expected a link below root_link '{}', found '{}', "
                      "which is not in the subtree of '{}'",
                      root_link, tip_link, root_link));
    const int j = parent_joint_.at(at);
    path.insert(path.begin(), j);
    at = joints_[j].parent;
  }
  on_path_.insert(path.begin(), path.end());

  // Walk the path from the root: fixed joints extend the current body, moving joints start
  // a new one; every side branch is lumped into the body it hangs from.
  UrdfChain chain;
  chain.root.name = root_link;
  chain.links.reserve(path.size());  // `body` points into it
  Body* body = &chain.root;
  Pose X_body_link;  // the current path link in the current body's frame
  std::string at = root_link;
  size_t next = 0;
  while (true) {
    body->inertia =
        combine_inertias(body->inertia, transform_inertia(X_body_link, link(at).inertia));
    visited_.insert(at);
    for (int j : children_[at])
      if (!on_path_.count(j)) lump_branch(j, X_body_link, body->inertia, body->name, chain);
    if (next == path.size()) break;

    const UrdfJoint& j = joints_[path[next++]];
    if (j.type == "fixed") {
      chain.notes.push_back(
          fmt::format("fixed joint '{}' on the chain: link '{}' ({:.6g} kg) "
                      "merged into '{}'",
                      j.name, j.child, link(j.child).inertia.mass, body->name));
      X_body_link = X_body_link * j.origin;
    } else {
      chain.joints.push_back(chain_joint(j, X_body_link, chain));
      chain.links.push_back(Body{j.child, Inertia{}});
      body = &chain.links.back();
      X_body_link = Pose{};
    }
    at = j.child;
  }
  if (chain.joints.empty())
    reader_.fail(
        fmt::format("expected at least one revolute or continuous joint between "
                    "root_link '{}' and tip_link '{}', found {}",
                    root_link, tip_link, path.empty() ? "the same link" : "only fixed joints"));
  chain.X_last_tip = X_body_link;

  // Links outside root_link's subtree are not part of the system.
  for (const UrdfLink& l : links_)
    if (!visited_.count(l.name) && l.inertia.mass > 0)
      chain.notes.push_back(fmt::format("link '{}' ({:.6g} kg) ignored: not below root_link '{}'",
                                        l.name, l.inertia.mass, root_link));
  return chain;
}

}  // namespace

UrdfChain load_urdf_chain(const std::string& path, const std::string& root_link,
                          const std::string& tip_link) {
  const UrdfReader reader(path);

  // The XML itself.
  std::string found;
  const std::optional<std::string> bytes = io::read_regular_file(path, found);
  if (!bytes) reader.fail("expected a readable URDF file, found " + found);
  tinyxml2::XMLDocument doc;
  const tinyxml2::XMLError status = doc.Parse(bytes->data(), bytes->size());
  if (status != tinyxml2::XML_SUCCESS) {
    // ErrorStr() is "Error=NAME ErrorID=.. (0x..) Line number=N[: detail]": keep the detail.
    const std::string full = doc.ErrorStr() ? doc.ErrorStr() : "";
    const size_t colon = full.find(": ");
    const std::string detail =
        colon == std::string::npos ? "" : " (" + full.substr(colon + 2) + ")";
    reader.fail(doc.ErrorLineNum(),
                fmt::format("expected well-formed XML, found {}{}", doc.ErrorName(), detail));
  }
  const XMLElement* robot = doc.RootElement();
  if (!robot || std::string(robot->Name()) != "robot")
    reader.fail(
        robot ? robot->GetLineNum() : 1,
        fmt::format("expected a <robot> root element, found <{}>", robot ? robot->Name() : ""));

  // Links and joints; every other element (material, gazebo, transmission, ...) is ignored.
  std::vector<UrdfLink> links;
  std::vector<UrdfJoint> joints;
  for (const XMLElement* e = robot->FirstChildElement(); e; e = e->NextSiblingElement()) {
    const std::string tag = e->Name();
    if (tag == "link") links.push_back(reader.link(e));
    if (tag == "joint") joints.push_back(reader.joint(e));
  }

  return Reduction(reader, std::move(links), std::move(joints)).chain(root_link, tip_link);
}

}  // namespace ars::gen

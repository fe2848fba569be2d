// The YAML description (docs/description.md): a strict schema reader. Every key is known,
// every value typed, and every error names the file, the line and the key path.
#include "description/error.hpp"
#include "description/hash.hpp"
#include "description/loader.hpp"
#include "description/urdf_loader.hpp"
#include "description/validate.hpp"
#include "io/file.hpp"
#include "io/yaml.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <optional>
#include <set>
#include <sstream>

namespace ars::gen {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// One value of the document (io/yaml.hpp): its node, its key path (e.g. arm.joints[2].axis)
// and its line; not present() when the key is absent.
using Value = io::Node;

// The reader of one description file: the shared strict reader's values, read as the
// description's types.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  const std::string& file() const { return file_; }

  // The entries of a map, checked against the keys it may have.
  class Map {
   public:
    Map(const Reader&, const Value& value, std::initializer_list<const char*> keys,
        const char* hint = nullptr)
        : value_(value) {
      value.require_keys(keys, hint ? hint : "");
    }
    bool has(const std::string& name) const { return value_.get(name).present(); }
    Value get(const std::string& name) const { return value_.get(name); }
    Value required(const std::string& name, const std::string& what) const {
      return value_.required(name, what);
    }
    const Value& value() const { return value_; }

   private:
    Value value_;
  };

  Eigen::Vector3d vec3(const Value& v) const {
    if (!v.yaml().IsSequence() || v.yaml().size() != 3) v.expected("a list of 3 numbers [x, y, z]");
    const std::vector<Value> xyz = v.items();
    return {xyz[0].number(), xyz[1].number(), xyz[2].number()};
  }
  Eigen::Vector3d vec3(const Value& v, const Eigen::Vector3d& fallback) const {
    return v.present() ? vec3(v) : fallback;
  }
  // A position in m: a vec3 within the lengths the model accepts (validate.hpp).
  Eigen::Vector3d position(const Value& v, const Eigen::Vector3d& fallback) const {
    if (!v.present()) return fallback;
    const Eigen::Vector3d p = vec3(v);
    if (const std::string problem = length_problem(p); !problem.empty()) v.fail(problem);
    return p;
  }

  // {xyz: [..], rpy: [..]}, each defaulted; identity (or `default_rpy`) when absent.
  Pose pose(const Value& v, const Eigen::Vector3d& default_rpy = Eigen::Vector3d::Zero()) const {
    Eigen::Vector3d xyz = Eigen::Vector3d::Zero(), rpy = default_rpy;
    if (v.present()) {
      const Map map(*this, v, {"xyz", "rpy"});
      xyz = position(map.get("xyz"), xyz);
      rpy = vec3(map.get("rpy"), rpy);
    }
    return Pose{rotation_from_rpy(rpy), xyz};
  }

  double mass(const Value& v) const {
    const double m = v.number();
    if (m < 0) v.fail(fmt::format("expected a mass >= 0, found {:.6g}", m));
    return m;
  }

  // {ixx, iyy, izz, ixy: 0, ixz: 0, iyz: 0}: the entries of the inertia matrix, as URDF's.
  Eigen::Matrix3d tensor(const Value& v) const {
    const Map map(*this, v, {"ixx", "iyy", "izz", "ixy", "ixz", "iyz"});
    const double ixx = map.required("ixx", "a number (kg m^2)").number();
    const double iyy = map.required("iyy", "a number (kg m^2)").number();
    const double izz = map.required("izz", "a number (kg m^2)").number();
    const double ixy = map.get("ixy").number(0), ixz = map.get("ixz").number(0),
                 iyz = map.get("iyz").number(0);
    Eigen::Matrix3d I;
    I << ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz;
    return I;
  }

  // Reports a physically impossible inertia at the line of `at`.
  void check_inertia(const Value& at, const Inertia& inertia) const {
    if (const std::string p = inertia_problem(inertia); !p.empty()) at.fail(p);
  }

  // body: {mass, com: [0,0,0], inertia: {...}}, inertia about the CoM in body axes.
  Inertia body(const Value& v) const {
    const Map map(*this, v, {"mass", "com", "inertia"});
    Inertia inertia;
    inertia.mass = mass(map.required("mass", "a mass in kg"));
    inertia.com = position(map.get("com"), Eigen::Vector3d::Zero());
    const Value tensor_value = map.required("inertia", "an inertia {ixx, iyy, izz, ...}");
    inertia.I_com = tensor(tensor_value);
    check_inertia(tensor_value, inertia);
    return inertia;
  }

  // inertial: {origin: {xyz, rpy}, mass, inertia}, URDF-like: the inertia is about the CoM in
  // the inertial frame; returned in the link frame.
  Inertia inertial(const Value& v) const {
    const Map map(*this, v, {"origin", "mass", "inertia"});
    const Pose X_link_inertial = pose(map.get("origin"));
    const double m = mass(map.required("mass", "a mass in kg"));
    const Value tensor_value = map.required("inertia", "an inertia {ixx, iyy, izz, ...}");
    const Inertia inertia = transform_inertia(
        X_link_inertial, Inertia{m, Eigen::Vector3d::Zero(), tensor(tensor_value)});
    check_inertia(tensor_value, inertia);
    return inertia;
  }

  // One inline joint and the link it moves.
  std::pair<Joint, Body> joint(const Value& v) const {
    const Map map(*this, v, {"name", "type", "origin", "axis", "limit", "link"});
    Joint joint;
    joint.name = map.required("name", "a joint name").string();

    // Type: revolute or continuous.
    const Value type = map.required("type", "a joint type (revolute or continuous)");
    const std::string type_name = type.string();
    if (type_name == "revolute") {
      joint.type = JointType::kRevolute;
    } else if (type_name == "continuous") {
      joint.type = JointType::kContinuous;
    } else if (type_name == "fixed" || type_name == "prismatic") {
      type.expected("revolute or continuous",
                    fmt::format("{} joints are not supported inline: lump a fixed part into its "
                                "link's inertial, or describe the arm in a URDF",
                                type_name));
    } else {
      type.expected("revolute or continuous");
    }

    // Frame and axis.
    joint.X_parent_joint = pose(map.get("origin"));
    const Value axis = map.required("axis", "an axis [x, y, z]");
    joint.axis = vec3(axis);
    if (joint.axis.norm() == 0) axis.fail("expected a nonzero axis, found [0, 0, 0]");
    joint.axis.normalize();

    // Limits: required for revolute joints; a continuous joint has no position limits.
    const Value limit = map.get("limit");
    if (joint.type == JointType::kRevolute) {
      const Map lim(*this, map.required("limit", "a limit {lower, upper, velocity, effort}"),
                    {"lower", "upper", "velocity", "effort"});
      joint.lower = lim.required("lower", "a number (rad)").number();
      joint.upper = lim.required("upper", "a number (rad)").number();
      joint.velocity = lim.get("velocity").number(0);
      joint.effort = lim.get("effort").number(0);
      if (joint.lower > joint.upper)
        lim.value().fail(
            fmt::format("expected lower <= upper, found lower {:.6g} > upper "
                        "{:.6g}",
                        joint.lower, joint.upper));
    } else {
      joint.lower = -kInf;
      joint.upper = kInf;
      if (limit.present()) {
        const Map lim(*this, limit, {"velocity", "effort"},
                      "a continuous joint has no lower/upper");
        joint.velocity = lim.get("velocity").number(0);
        joint.effort = lim.get("effort").number(0);
      }
    }
    if (joint.velocity < 0 || joint.effort < 0)
      limit.fail(
          fmt::format("expected velocity and effort >= 0, found velocity {:.6g}, effort "
                      "{:.6g}",
                      joint.velocity, joint.effort));

    // The link it moves: massless without an inertial.
    const Map link(*this, map.required("link", "a link {name, inertial}"), {"name", "inertial"});
    Body body;
    body.name = link.required("name", "a link name").string();
    if (const Value in = link.get("inertial"); in.present()) body.inertia = inertial(in);
    return {joint, body};
  }

 private:
  std::string file_;
};

using Map = Reader::Map;

// The URDF a description names, resolved against the description's folder.
std::string resolve(const std::string& description, const std::string& urdf) {
  const std::filesystem::path p(urdf);
  if (p.is_absolute()) return p.lexically_normal().string();
  return (std::filesystem::path(description).parent_path() / p).lexically_normal().string();
}

// Reads the URDF named by `value`, appending its bytes to the hashed text.
UrdfChain urdf_chain(const Reader& reader, const Value& value, const std::string& root,
                     const std::string& tip, std::string& hashed) {
  const std::string path = resolve(reader.file(), value.string());
  std::string found;
  const auto bytes = io::read_regular_file(path, found);
  if (!bytes)
    value.fail(fmt::format("expected a readable URDF file, found {} at '{}'", found, path));
  hashed += *bytes;
  UrdfChain chain = load_urdf_chain(path, root, tip);
  const std::string file = std::filesystem::path(path).filename().string();
  for (std::string& note : chain.notes) note = file + ": " + note;
  return chain;
}

Model load_file(const std::string& path, int depth);

// `extends: other.yaml` (relative to this file): that description's model under this file's
// name and base, so that one arm flies with both parameterisations from one source.
Model load_extension(const Map& top, const std::string& path, const std::string& text, int depth) {
  for (const char* key : {"gravity", "body", "camera", "arm", "end_effector", "part_points",
                          "payload", "urdf", "base_link", "tip_link"})
    if (top.has(key))
      top.get(key).fail(
          fmt::format("expected only name: and base: beside extends:, found {}:", key));
  const Value extends = top.get("extends");
  if (depth > 0)
    extends.fail(
        "expected a description without extends: (one level only), found extends: in "
        "an extended description");
  Model model = load_file(resolve(path, extends.string()), depth + 1);
  model.notes.push_back(fmt::format("extends '{}' (model '{}')", extends.string(), model.name));
  model.source = path;
  model.source_hash = sha256_hex(text + model.source_hash);
  return model;
}

BaseKind base_kind(const Value& value) {
  if (!value.present()) return BaseKind::kEulerZyx;
  const std::string kind = value.string();
  if (kind == "euler_zyx") return BaseKind::kEulerZyx;
  if (kind == "quaternion") return BaseKind::kQuaternion;
  value.expected("euler_zyx or quaternion");
}

Model load_file(const std::string& path, int depth) {
  const Reader reader(path);
  std::string found;
  const auto text = io::read_regular_file(path, found);
  if (!text)
    throw DescriptionError(
        io::located(path, 0, "", "expected a readable description file, found " + found));
  std::string hashed = *text;

  // The YAML document: a map of known keys.
  const Value root = io::parse(*text, path, io::raise_as<DescriptionError>);
  const Map top(reader, root,
                {"name", "gravity", "body", "camera", "arm", "end_effector", "part_points",
                 "payload", "urdf", "base_link", "tip_link", "base", "extends"});

  Model model;
  if (top.has("extends")) model = load_extension(top, path, *text, depth);
  model.source = path;
  model.base.name = "base";
  model.base_kind = base_kind(top.get("base"));

  // Name and gravity.
  const Value name = top.required("name", "a model name (a C identifier)");
  model.name = name.string();
  if (const std::string problem = model_name_problem(model.name); !problem.empty())
    name.fail(problem);
  if (top.has("extends")) {
    validate(model);
    return model;
  }
  const Value gravity = top.get("gravity");
  model.gravity = gravity.number(9.81);
  if (model.gravity < 0)
    gravity.fail(
        fmt::format("expected a number >= 0 (m/s^2 along "
                    "-z), found {:.6g}",
                    model.gravity));

  Pose X_last_tip;  // the tip link in the last moving link (URDF forms)
  if (top.has("urdf")) {
    // Whole-system form: the URDF's base_link is the multirotor, the chain below it the arm.
    for (const char* absent : {"body", "arm"})
      if (top.has(absent))
        top.get(absent).fail(
            fmt::format("expected no {}: in the whole-system form (a top-level urdf: "
                        "describes the body and the arm), found one",
                        absent));
    const std::string base_link =
        top.required("base_link", "the URDF link of the multirotor body").string();
    const std::string tip_link = top.required("tip_link", "the URDF tip link").string();
    UrdfChain chain = urdf_chain(reader, top.get("urdf"), base_link, tip_link, hashed);
    model.base.inertia = chain.root.inertia;
    model.joints = std::move(chain.joints);
    model.links = std::move(chain.links);
    model.notes = std::move(chain.notes);
    model.notes.push_back(
        fmt::format("base_link '{}' ({:.6g} kg with its attachments) is the "
                    "multirotor body 'base'",
                    base_link, chain.root.inertia.mass));
    X_last_tip = chain.X_last_tip;
  } else {
    for (const char* only_whole : {"base_link", "tip_link"})
      if (top.has(only_whole))
        top.get(only_whole)
            .fail(fmt::format("expected {}: only beside a top-level urdf: (the whole-system "
                              "form), found it without one",
                              only_whole));

    // The multirotor body.
    model.base.inertia = reader.body(top.required("body", "the multirotor body {mass, inertia}"));

    // The arm: inline joints, or a chain of a URDF.
    const Map arm(reader, top.required("arm", "the arm {mount, joints} or {mount, urdf, ...}"),
                  {"mount", "joints", "urdf", "root_link", "tip_link"});
    const Pose X_body_mount = reader.pose(arm.get("mount"));
    if (arm.has("joints")) {
      for (const char* urdf_key : {"urdf", "root_link", "tip_link"})
        if (arm.has(urdf_key))
          arm.get(urdf_key).fail(
              fmt::format("expected either joints: or urdf: in arm, found {}: beside "
                          "joints:",
                          urdf_key));
      const std::vector<Value> joints = arm.get("joints").items();
      if (joints.empty())
        arm.get("joints").fail("expected at least one joint, found an empty list");
      std::set<std::string> names = {model.base.name};
      for (const Value& j : joints) {
        auto [joint, link] = reader.joint(j);
        if (!names.insert(link.name).second)
          j.fail(
              fmt::format("expected a link name used once (including 'base'), found "
                          "'{}' twice",
                          link.name));
        model.joints.push_back(std::move(joint));
        model.links.push_back(std::move(link));
      }
    } else if (arm.has("urdf")) {
      const std::string root_link =
          arm.required("root_link", "the URDF link the arm is mounted by").string();
      const std::string tip_link = arm.required("tip_link", "the URDF tip link").string();
      UrdfChain chain = urdf_chain(reader, arm.get("urdf"), root_link, tip_link, hashed);

      // The root link (with its attachments) is rigid on the body: lump it in at the mount.
      model.base.inertia =
          combine_inertias(model.base.inertia, transform_inertia(X_body_mount, chain.root.inertia));
      model.notes = std::move(chain.notes);
      model.notes.push_back(
          fmt::format("root link '{}' ({:.6g} kg with its attachments) lumped "
                      "into the body through arm.mount",
                      root_link, chain.root.inertia.mass));
      model.joints = std::move(chain.joints);
      model.links = std::move(chain.links);
      X_last_tip = chain.X_last_tip;
    } else {
      arm.value().fail(
          "expected joints: (inline) or urdf: with root_link: and tip_link:, found "
          "neither");
    }
    // The first joint's frame is given in the mount frame.
    model.joints.front().X_parent_joint = X_body_mount * model.joints.front().X_parent_joint;
  }

  // The visual servo's frames: the camera on the body, the end effector and its part.
  model.X_base_camera = reader.pose(top.get("camera"), Eigen::Vector3d(0, std::numbers::pi, 0));
  model.X_tip_ee = X_last_tip * reader.pose(top.get("end_effector"));
  if (const Value points = top.get("part_points"); points.present()) {
    const std::vector<Value> items = points.items();
    if (items.empty()) points.fail("expected at least one point [x, y, z], found none");
    for (const Value& p : items)
      model.part_points_ee.push_back(reader.position(p, Eigen::Vector3d::Zero()));
  } else {
    model.part_points_ee = {Eigen::Vector3d::Zero()};
  }

  // The payload slot.
  if (const Value payload = top.get("payload"); payload.present()) {
    const Map map(reader, payload, {"mass", "xyz"});
    if (const Value m = map.get("mass"); m.present()) model.payload_mass = reader.mass(m);
    model.payload_point_ee = reader.position(map.get("xyz"), Eigen::Vector3d::Zero());
  }

  model.source_hash = sha256_hex(hashed);
  validate(model);
  return model;
}

}  // namespace

Model load_description(const std::string& path) { return load_file(path, 0); }

}  // namespace ars::gen

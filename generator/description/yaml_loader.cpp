// The YAML description (docs/description.md): a strict schema reader. Every key is known,
// every value typed, and every error names the file, the line and the key path.
#include "description/error.hpp"
#include "description/hash.hpp"
#include "description/loader.hpp"
#include "description/urdf_loader.hpp"
#include "description/validate.hpp"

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

// The whole file as bytes, or nullopt when it cannot be read.
std::optional<std::string> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

// A number as the description writes it: a decimal, `pi`, or a product/quotient of those with
// an optional leading sign ("-5*pi/6", "pi/2", "1.5e-3"). nullopt for anything else.
std::optional<double> evaluate_number(std::string_view s) {
  size_t i = 0;
  auto skip = [&] {
    while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
  };
  auto atom = [&]() -> std::optional<double> {
    skip();
    if (s.substr(i, 2) == "pi") {
      i += 2;
      return std::numbers::pi;
    }
    if (i == s.size() || !(std::isdigit(static_cast<unsigned char>(s[i])) || s[i] == '.'))
      return std::nullopt;
    double value = 0;
    const auto [ptr, ec] = std::from_chars(s.data() + i, s.data() + s.size(), value,
                                           std::chars_format::general);
    if (ec != std::errc()) return std::nullopt;
    i = static_cast<size_t>(ptr - s.data());
    return value;
  };

  skip();
  double sign = 1;
  if (i < s.size() && (s[i] == '-' || s[i] == '+')) sign = s[i++] == '-' ? -1 : 1;
  std::optional<double> value = atom();
  if (!value) return std::nullopt;
  double result = sign * *value;
  for (skip(); i < s.size(); skip()) {
    const char op = s[i++];
    if (op != '*' && op != '/') return std::nullopt;
    value = atom();
    if (!value) return std::nullopt;
    result = op == '*' ? result * *value : result / *value;
  }
  if (!std::isfinite(result)) return std::nullopt;
  return result;
}

// One value of the document: its node, its key path (e.g. arm.joints[2].axis) and its line.
struct Value {
  YAML::Node node;  // undefined when the key is absent
  std::string key;
  int line = 0;  // 1-based
  bool present() const { return node.IsDefined(); }
};

// What a node is, for "found ..." in messages.
std::string describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Map: return "a map";
    case YAML::NodeType::Sequence: return fmt::format("a list of {}", node.size());
    case YAML::NodeType::Scalar: return fmt::format("'{}'", node.Scalar());
    case YAML::NodeType::Null: return "nothing";
    default: return "no value";
  }
}

int line_of(const YAML::Node& node, int fallback) {
  const YAML::Mark mark = node.Mark();
  return mark.is_null() ? fallback : mark.line + 1;
}

// The reader of one description file.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  const std::string& file() const { return file_; }

  [[noreturn]] void fail(const Value& at, const std::string& what) const {
    throw DescriptionError(fmt::format("{}:{}: {}: {}", file_, at.line,
                                       at.key.empty() ? "(top level)" : at.key, what));
  }
  [[noreturn]] void expected(const Value& at, const std::string& what) const {
    fail(at, fmt::format("expected {}, found {}", what, describe(at.node)));
  }

  // The entries of a map, checked against the keys it may have.
  class Map {
   public:
    Map(const Reader& reader, const Value& value, std::initializer_list<const char*> keys,
        const char* hint = nullptr)
        : reader_(reader), value_(value) {
      if (!value.node.IsMap()) reader.expected(value, "a map");
      std::set<std::string> allowed(keys.begin(), keys.end());
      for (auto it = value.node.begin(); it != value.node.end(); ++it) {
        const int key_line = line_of(it->first, value.line);
        const std::string name = it->first.IsScalar() ? it->first.Scalar() : "";
        const Value entry{it->second, child_key(name), line_of(it->second, key_line)};
        if (!allowed.count(name)) {
          std::string list;
          for (const char* k : keys) list += (list.empty() ? "" : ", ") + std::string(k);
          throw DescriptionError(fmt::format("{}:{}: {}: expected one of {}{}, found unknown key "
                                             "'{}'",
                                             reader.file(), key_line,
                                             value.key.empty() ? "(top level)" : value.key, list,
                                             hint ? hint : "", name));
        }
        for (const auto& [seen, _] : entries_)
          if (seen == name)
            throw DescriptionError(fmt::format("{}:{}: {}: expected each key once, found it "
                                               "twice",
                                               reader.file(), key_line, entry.key));
        entries_.emplace_back(name, entry);
      }
    }

    bool has(const std::string& name) const { return find(name) != nullptr; }

    // The value of `name`; not present() when absent.
    Value get(const std::string& name) const {
      if (const Value* v = find(name)) return *v;
      return Value{YAML::Node(YAML::NodeType::Undefined), child_key(name), value_.line};
    }

    Value required(const std::string& name, const std::string& what) const {
      const Value v = get(name);
      if (!v.present())
        throw DescriptionError(fmt::format("{}:{}: {}: expected {} (required), found none",
                                           reader_.file(), value_.line, v.key, what));
      return v;
    }

    const Value& value() const { return value_; }

   private:
    std::string child_key(const std::string& name) const {
      return value_.key.empty() ? name : value_.key + "." + name;
    }
    const Value* find(const std::string& name) const {
      for (const auto& [k, v] : entries_)
        if (k == name) return &v;
      return nullptr;
    }

    const Reader& reader_;
    Value value_;
    std::vector<std::pair<std::string, Value>> entries_;
  };

  // The items of a list.
  std::vector<Value> items(const Value& v) const {
    if (!v.node.IsSequence()) expected(v, "a list");
    std::vector<Value> out;
    for (size_t i = 0; i < v.node.size(); ++i)
      out.push_back(Value{v.node[i], fmt::format("{}[{}]", v.key, i), line_of(v.node[i], v.line)});
    return out;
  }

  double number(const Value& v) const {
    if (!v.node.IsScalar()) expected(v, "a number");
    const auto value = evaluate_number(v.node.Scalar());
    if (!value) expected(v, "a finite number (a decimal, pi, or a product/quotient like -5*pi/6)");
    return *value;
  }
  double number(const Value& v, double fallback) const {
    return v.present() ? number(v) : fallback;
  }

  std::string string(const Value& v) const {
    if (!v.node.IsScalar() || v.node.Scalar().empty()) expected(v, "a string");
    return v.node.Scalar();
  }

  Eigen::Vector3d vec3(const Value& v) const {
    if (!v.node.IsSequence() || v.node.size() != 3) expected(v, "a list of 3 numbers [x, y, z]");
    const std::vector<Value> xyz = items(v);
    return {number(xyz[0]), number(xyz[1]), number(xyz[2])};
  }
  Eigen::Vector3d vec3(const Value& v, const Eigen::Vector3d& fallback) const {
    return v.present() ? vec3(v) : fallback;
  }

  // {xyz: [..], rpy: [..]}, each defaulted; identity (or `default_rpy`) when absent.
  Pose pose(const Value& v, const Eigen::Vector3d& default_rpy = Eigen::Vector3d::Zero()) const {
    Eigen::Vector3d xyz = Eigen::Vector3d::Zero(), rpy = default_rpy;
    if (v.present()) {
      const Map map(*this, v, {"xyz", "rpy"});
      xyz = vec3(map.get("xyz"), xyz);
      rpy = vec3(map.get("rpy"), rpy);
    }
    return Pose{rotation_from_rpy(rpy), xyz};
  }

  double mass(const Value& v) const {
    const double m = number(v);
    if (m < 0) fail(v, fmt::format("expected a mass >= 0, found {:.6g}", m));
    return m;
  }

  // {ixx, iyy, izz, ixy: 0, ixz: 0, iyz: 0}: the entries of the inertia matrix, as URDF's.
  Eigen::Matrix3d tensor(const Value& v) const {
    const Map map(*this, v, {"ixx", "iyy", "izz", "ixy", "ixz", "iyz"});
    const double ixx = number(map.required("ixx", "a number (kg m^2)"));
    const double iyy = number(map.required("iyy", "a number (kg m^2)"));
    const double izz = number(map.required("izz", "a number (kg m^2)"));
    const double ixy = number(map.get("ixy"), 0), ixz = number(map.get("ixz"), 0),
                 iyz = number(map.get("iyz"), 0);
    Eigen::Matrix3d I;
    I << ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz;
    return I;
  }

  // Reports a physically impossible inertia at the line of `at`.
  void check_inertia(const Value& at, const Inertia& inertia) const {
    if (const std::string p = inertia_problem(inertia); !p.empty()) fail(at, p);
  }

  // body: {mass, com: [0,0,0], inertia: {...}}, inertia about the CoM in body axes.
  Inertia body(const Value& v) const {
    const Map map(*this, v, {"mass", "com", "inertia"});
    Inertia inertia;
    inertia.mass = mass(map.required("mass", "a mass in kg"));
    inertia.com = vec3(map.get("com"), Eigen::Vector3d::Zero());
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
    const Inertia inertia =
        transform_inertia(X_link_inertial, Inertia{m, Eigen::Vector3d::Zero(),
                                                   tensor(tensor_value)});
    check_inertia(tensor_value, inertia);
    return inertia;
  }

  // One inline joint and the link it moves.
  std::pair<Joint, Body> joint(const Value& v) const {
    const Map map(*this, v, {"name", "type", "origin", "axis", "limit", "link"});
    Joint joint;
    joint.name = string(map.required("name", "a joint name"));

    // Type: revolute or continuous.
    const Value type = map.required("type", "a joint type (revolute or continuous)");
    const std::string type_name = string(type);
    if (type_name == "revolute") {
      joint.type = JointType::kRevolute;
    } else if (type_name == "continuous") {
      joint.type = JointType::kContinuous;
    } else if (type_name == "fixed" || type_name == "prismatic") {
      fail(type, fmt::format("expected revolute or continuous, found '{}' ({} joints are not "
                             "supported inline: lump a fixed part into its link's inertial, or "
                             "describe the arm in a URDF)",
                             type_name, type_name));
    } else {
      fail(type, fmt::format("expected revolute or continuous, found '{}'", type_name));
    }

    // Frame and axis.
    joint.X_parent_joint = pose(map.get("origin"));
    const Value axis = map.required("axis", "an axis [x, y, z]");
    joint.axis = vec3(axis);
    if (joint.axis.norm() == 0) fail(axis, "expected a nonzero axis, found [0, 0, 0]");
    joint.axis.normalize();

    // Limits: required for revolute joints; a continuous joint has no position limits.
    const Value limit = map.get("limit");
    if (joint.type == JointType::kRevolute) {
      const Map lim(*this, map.required("limit", "a limit {lower, upper, velocity, effort}"),
                    {"lower", "upper", "velocity", "effort"});
      joint.lower = number(lim.required("lower", "a number (rad)"));
      joint.upper = number(lim.required("upper", "a number (rad)"));
      joint.velocity = number(lim.get("velocity"), 0);
      joint.effort = number(lim.get("effort"), 0);
      if (joint.lower > joint.upper)
        fail(lim.value(), fmt::format("expected lower <= upper, found lower {:.6g} > upper "
                                      "{:.6g}",
                                      joint.lower, joint.upper));
    } else {
      joint.lower = -kInf;
      joint.upper = kInf;
      if (limit.present()) {
        const Map lim(*this, limit, {"velocity", "effort"},
                      " (a continuous joint has no lower/upper)");
        joint.velocity = number(lim.get("velocity"), 0);
        joint.effort = number(lim.get("effort"), 0);
      }
    }
    if (joint.velocity < 0 || joint.effort < 0)
      fail(limit, fmt::format("expected velocity and effort >= 0, found velocity {:.6g}, effort "
                              "{:.6g}",
                              joint.velocity, joint.effort));

    // The link it moves: massless without an inertial.
    const Map link(*this, map.required("link", "a link {name, inertial}"), {"name", "inertial"});
    Body body;
    body.name = string(link.required("name", "a link name"));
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
  const std::string path = resolve(reader.file(), reader.string(value));
  const auto bytes = read_bytes(path);
  if (!bytes) reader.fail(value, fmt::format("expected a readable URDF file, found none at '{}'",
                                             path));
  hashed += *bytes;
  UrdfChain chain = load_urdf_chain(path, root, tip);
  const std::string file = std::filesystem::path(path).filename().string();
  for (std::string& note : chain.notes) note = file + ": " + note;
  return chain;
}

Model load_file(const std::string& path, int depth);

// `extends: other.yaml` (relative to this file): that description's model under this file's
// name and base, so that one arm flies with both parameterisations from one source.
Model load_extension(const Reader& reader, const Map& top, const std::string& path,
                     const std::string& text, int depth) {
  for (const char* key : {"gravity", "body", "camera", "arm", "end_effector", "part_points",
                          "payload", "urdf", "base_link", "tip_link"})
    if (top.has(key))
      reader.fail(top.get(key), fmt::format("expected only name: and base: beside extends:, "
                                            "found {}:",
                                            key));
  const Value extends = top.get("extends");
  if (depth > 0)
    reader.fail(extends, "expected a description without extends: (one level only), found "
                         "extends: in an extended description");
  Model model = load_file(resolve(path, reader.string(extends)), depth + 1);
  model.notes.push_back(fmt::format("extends '{}' (model '{}')", reader.string(extends),
                                    model.name));
  model.source = path;
  model.source_hash = sha256_hex(text + model.source_hash);
  return model;
}

BaseKind base_kind(const Reader& reader, const Value& value) {
  if (!value.present()) return BaseKind::kEulerZyx;
  const std::string kind = reader.string(value);
  if (kind == "euler_zyx") return BaseKind::kEulerZyx;
  if (kind == "quaternion") return BaseKind::kQuaternion;
  reader.fail(value, fmt::format("expected euler_zyx or quaternion, found '{}'", kind));
  return BaseKind::kEulerZyx;
}

Model load_file(const std::string& path, int depth) {
  const Reader reader(path);
  const auto text = read_bytes(path);
  if (!text)
    throw DescriptionError(fmt::format("{}: expected a readable description file, found none",
                                       path));
  std::string hashed = *text;

  // The YAML document: a map of known keys.
  YAML::Node root;
  try {
    root = YAML::Load(*text);
  } catch (const YAML::Exception& e) {
    throw DescriptionError(fmt::format("{}:{}: expected valid YAML, found a syntax error: {}", path,
                                       e.mark.is_null() ? 1 : e.mark.line + 1, e.msg));
  }
  const Map top(reader, Value{root, "", 1},
                {"name", "gravity", "body", "camera", "arm", "end_effector", "part_points",
                 "payload", "urdf", "base_link", "tip_link", "base", "extends"});

  Model model;
  if (top.has("extends")) model = load_extension(reader, top, path, *text, depth);
  model.source = path;
  model.base.name = "base";
  model.base_kind = base_kind(reader, top.get("base"));

  // Name and gravity.
  const Value name = top.required("name", "a model name (a C identifier)");
  model.name = reader.string(name);
  const auto is_ident_char = [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
  };
  if (std::isdigit(static_cast<unsigned char>(model.name[0])) ||
      !std::all_of(model.name.begin(), model.name.end(), is_ident_char))
    reader.fail(name, fmt::format("expected a C identifier ([A-Za-z_][A-Za-z0-9_]*), found '{}'",
                                  model.name));
  if (top.has("extends")) {
    validate(model);
    return model;
  }
  const Value gravity = top.get("gravity");
  model.gravity = reader.number(gravity, 9.81);
  if (model.gravity < 0) reader.fail(gravity, fmt::format("expected a number >= 0 (m/s^2 along "
                                                          "-z), found {:.6g}",
                                                          model.gravity));

  Pose X_last_tip;  // the tip link in the last moving link (URDF forms)
  if (top.has("urdf")) {
    // Whole-system form: the URDF's base_link is the multirotor, the chain below it the arm.
    for (const char* absent : {"body", "arm"})
      if (top.has(absent))
        reader.fail(top.get(absent),
                    fmt::format("expected no {}: in the whole-system form (a top-level urdf: "
                                "describes the body and the arm), found one",
                                absent));
    const std::string base_link =
        reader.string(top.required("base_link", "the URDF link of the multirotor body"));
    const std::string tip_link = reader.string(top.required("tip_link", "the URDF tip link"));
    UrdfChain chain = urdf_chain(reader, top.get("urdf"), base_link, tip_link, hashed);
    model.base.inertia = chain.root.inertia;
    model.joints = std::move(chain.joints);
    model.links = std::move(chain.links);
    model.notes = std::move(chain.notes);
    model.notes.push_back(fmt::format("base_link '{}' ({:.6g} kg with its attachments) is the "
                                      "multirotor body 'base'",
                                      base_link, chain.root.inertia.mass));
    X_last_tip = chain.X_last_tip;
  } else {
    for (const char* only_whole : {"base_link", "tip_link"})
      if (top.has(only_whole))
        reader.fail(top.get(only_whole),
                    fmt::format("expected {}: only beside a top-level urdf: (the whole-system "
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
          reader.fail(arm.get(urdf_key),
                      fmt::format("expected either joints: or urdf: in arm, found {}: beside "
                                  "joints:",
                                  urdf_key));
      const std::vector<Value> joints = reader.items(arm.get("joints"));
      if (joints.empty())
        reader.fail(arm.get("joints"), "expected at least one joint, found an empty list");
      std::set<std::string> names = {model.base.name};
      for (const Value& j : joints) {
        auto [joint, link] = reader.joint(j);
        if (!names.insert(link.name).second)
          reader.fail(j, fmt::format("expected a link name used once (including 'base'), found "
                                     "'{}' twice",
                                     link.name));
        model.joints.push_back(std::move(joint));
        model.links.push_back(std::move(link));
      }
    } else if (arm.has("urdf")) {
      const std::string root_link =
          reader.string(arm.required("root_link", "the URDF link the arm is mounted by"));
      const std::string tip_link = reader.string(arm.required("tip_link", "the URDF tip link"));
      UrdfChain chain = urdf_chain(reader, arm.get("urdf"), root_link, tip_link, hashed);

      // The root link (with its attachments) is rigid on the body: lump it in at the mount.
      model.base.inertia = combine_inertias(model.base.inertia,
                                            transform_inertia(X_body_mount, chain.root.inertia));
      model.notes = std::move(chain.notes);
      model.notes.push_back(fmt::format("root link '{}' ({:.6g} kg with its attachments) lumped "
                                        "into the body through arm.mount",
                                        root_link, chain.root.inertia.mass));
      model.joints = std::move(chain.joints);
      model.links = std::move(chain.links);
      X_last_tip = chain.X_last_tip;
    } else {
      throw DescriptionError(fmt::format("{}:{}: arm: expected joints: (inline) or urdf: with "
                                         "root_link: and tip_link:, found neither",
                                         path, arm.value().line));
    }
    // The first joint's frame is given in the mount frame.
    model.joints.front().X_parent_joint = X_body_mount * model.joints.front().X_parent_joint;
  }

  // The visual servo's frames: the camera on the body, the end effector and its part.
  model.X_base_camera = reader.pose(top.get("camera"), Eigen::Vector3d(0, std::numbers::pi, 0));
  model.X_tip_ee = X_last_tip * reader.pose(top.get("end_effector"));
  if (const Value points = top.get("part_points"); points.present()) {
    const std::vector<Value> items = reader.items(points);
    if (items.empty()) reader.fail(points, "expected at least one point [x, y, z], found none");
    for (const Value& p : items) model.part_points_ee.push_back(reader.vec3(p));
  } else {
    model.part_points_ee = {Eigen::Vector3d::Zero()};
  }

  // The payload slot.
  if (const Value payload = top.get("payload"); payload.present()) {
    const Map map(reader, payload, {"mass", "xyz"});
    if (const Value m = map.get("mass"); m.present()) model.payload_mass = reader.mass(m);
    model.payload_point_ee = reader.vec3(map.get("xyz"), Eigen::Vector3d::Zero());
  }

  model.source_hash = sha256_hex(hashed);
  validate(model);
  return model;
}

}  // namespace

Model load_description(const std::string& path) { return load_file(path, 0); }

}  // namespace ars::gen

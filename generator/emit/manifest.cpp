#include "emit/manifest.hpp"

#include "description/parameters.hpp"

#include <nlohmann/json.hpp>

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>

namespace ars::gen::emit {

namespace {

using Json = nlohmann::ordered_json;

// One line per top-level key and per element of a top-level array of objects; everything
// else on one line with ", " and ": " (nlohmann writes the numbers: shortest round-trip).
std::string one_line(const Json& j) {
  if (j.is_object()) {
    std::string s = "{";
    bool first = true;
    for (const auto& [key, value] : j.items()) {
      s += (first ? "" : ", ") + Json(key).dump() + ": " + one_line(value);
      first = false;
    }
    return s + "}";
  }
  if (j.is_array()) {
    std::string s = "[";
    for (size_t i = 0; i < j.size(); ++i) s += (i ? ", " : "") + one_line(j[i]);
    return s + "]";
  }
  return j.dump();
}

std::string layout(const Json& root) {
  std::string s = "{\n";
  size_t k = 0;
  for (const auto& [key, value] : root.items()) {
    s += "  " + Json(key).dump() + ": ";
    if (value.is_array() && !value.empty() && value.front().is_object()) {
      s += "[\n";
      for (size_t i = 0; i < value.size(); ++i)
        s += "    " + one_line(value[i]) + (i + 1 < value.size() ? ",\n" : "\n");
      s += "  ]";
    } else {
      s += one_line(value);
    }
    s += ++k < root.size() ? ",\n" : "\n";
  }
  return s + "}\n";
}

Json finite_or_null(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

Json vec3(const Eigen::Vector3d& v) { return Json::array({v(0), v(1), v(2)}); }

}  // namespace

std::string manifest_json(const Model& model, const ModelSizes& sizes,
                          const sym::BaseParameters& base, const std::vector<EntryPoint>& entries,
                          const std::vector<KernelReport>& kernels,
                          const std::vector<std::string>& sources) {
  Json j;
  j["name"] = model.name;
  j["generator_version"] = ARS_VERSION;
  j["generator_revision"] = generator_revision();
  j["kernel_abi_version"] = kKernelAbiVersion;
  j["description_sha256"] = model.source_hash;
  j["base"] = base_kind_name(model);
  j["nq"] = sizes.nq;
  j["nv"] = sizes.nv;
  j["dof"] = sizes.nv;
  j["num_joints"] = sizes.num_joints;
  j["num_params"] = sizes.num_params;
  j["num_points"] = sizes.num_points;
  j["num_base_params"] = sizes.num_base_params;
  j["sources"] = sources;
  if (model.base_kind == gen::BaseKind::kQuaternion) {
    Json coordinates = Json::array({"x", "y", "z", "qw", "qx", "qy", "qz"});
    Json velocity = Json::array({"v_x_W", "v_y_W", "v_z_W", "omega_x_B", "omega_y_B", "omega_z_B"});
    for (const Joint& joint : model.joints) {
      coordinates.push_back(joint.name);
      velocity.push_back(joint.name + "_dot");
    }
    j["coordinates"] = coordinates;
    j["velocity"] = velocity;
    j["quaternion_convention"] =
        "xi[3..6] = q_WB = (w, x, y, z), scalar first, Hamilton product, R_WB(q) p_B = q p_B q*; "
        "unit norm required: the kernels never normalise it (a zero quaternion is the caller's "
        "error)";
    j["velocity_frames"] =
        "nu = (v_W, omega_B, q_dot): v_W the body origin's velocity in the world frame "
        "(= d/dt p_W), omega_B the body's angular velocity in the body frame, q_WB_dot = "
        "1/2 q_WB (0, omega_B); as MuJoCo's free joint (qpos = xi, qvel = nu). u_bar: force in "
        "the world frame, torque in the body frame, joint torques";
  } else {
    Json coordinates = Json::array({"x", "y", "z", "roll", "pitch", "yaw"});
    for (const Joint& joint : model.joints) coordinates.push_back(joint.name);
    j["coordinates"] = coordinates;
    j["euler_convention"] = "ZYX: R_WB = Rz(yaw) Ry(pitch) Rx(roll); xi[3..5] = (roll, pitch, yaw)";
  }
  j["frames"] = {{"world", "z up, gravity along -z"}, {"matrices", "column-major"}};
  Json limits = Json::array();
  for (const Joint& jt : model.joints)
    limits.push_back({{"name", jt.name},
                      {"lower", finite_or_null(jt.lower)},
                      {"upper", finite_or_null(jt.upper)},
                      {"velocity", jt.velocity},
                      {"effort", jt.effort}});
  j["joint_limits"] = limits;
  // The visual servo's geometry: the camera frame {Rs} in the body frame (p_BS, R_BS
  // column-major) and the carried part's points in the end-effector frame.
  const Eigen::Matrix3d& R_BS = model.X_base_camera.R;
  Json R = Json::array();
  for (int k = 0; k < 9; ++k) R.push_back(R_BS(k % 3, k / 3));
  j["camera"] = {
      {"frame", "{Rs} in the body frame"}, {"p_BS", vec3(model.X_base_camera.p)}, {"R_BS", R}};
  Json points = Json::array();
  for (const Eigen::Vector3d& p : model.part_points_ee) points.push_back(vec3(p));
  j["part_points_ee"] = points;
  const ParameterLayout pl = parameter_layout(model);
  j["parameter_layout"] = {
      {"num_bodies", pl.num_bodies},     {"body_first", pl.body_first},
      {"body_stride", pl.body_stride},   {"body_fields", body_parameter_fields()},
      {"payload_mass", pl.payload_mass}, {"gravity", pl.gravity}};
  Json parameters = Json::array();
  const std::vector<double> theta = default_parameters(model);
  const std::vector<std::string> names = parameter_names(model);
  for (size_t i = 0; i < theta.size(); ++i)
    parameters.push_back({{"index", i}, {"name", names[i]}, {"default", theta[i]}});
  j["parameters"] = parameters;
  // theta_b = the base_parameters kernel's output; Y_b's column k is Y's column theta_index.
  Json base_parameters = Json::array();
  const std::vector<std::string> base_names = base.names(names);
  for (size_t k = 0; k < base_names.size(); ++k)
    base_parameters.push_back(
        {{"index", k}, {"name", base_names[k]}, {"theta_index", base.independent[k]}});
  j["base_parameters"] = base_parameters;
  // How they were found (symbolic/base_parameters.hpp): a column is independent when its
  // component orthogonal to the kept ones exceeds tolerance * the largest column norm; the
  // smallest kept one (2 digits; the dropped ones are at rounding level) shows the margin.
  auto two_digits = [](double v) { return std::strtod(fmt::format("{:.1e}", v).c_str(), nullptr); };
  j["base_parameter_search"] = {{"states", base.samples},
                                {"tolerance", base.tolerance},
                                {"smallest_kept", two_digits(base.smallest_kept)}};
  Json entry_points = Json::array();
  for (const EntryPoint& e : entries) {
    Json args = Json::array();
    auto arg = [&](const Arg& a, const char* direction) {
      args.push_back({{"name", a.name},
                      {"direction", direction},
                      {"rows", a.rows.text()},
                      {"cols", a.cols.text()},
                      {"shape", {a.rows.resolve(sizes), a.cols.resolve(sizes)}}});
    };
    for (const std::string& in : e.kernel->inputs) arg(input_descriptor(in).arg, "in");
    for (const Arg& out : e.kernel->outputs) arg(out, "out");
    Json entry = {{"symbol", e.symbol},
                  {"scalar", scalar_type(e.precision)},
                  {"kernel", e.kernel->name},
                  {"returns", e.kernel->returns_status ? "int" : "void"},
                  {"args", args}};
    for (const KernelReport& r : kernels)
      if (r.symbol == e.symbol)
        entry["ops"] = {{"mul", r.ops.mul},
                        {"add", r.ops.add},
                        {"div", r.ops.div},
                        {"trig", r.ops.trig},
                        {"total", r.ops.total()}};
    entry["doc"] = e.kernel->doc;
    entry_points.push_back(entry);
  }
  j["entry_points"] = entry_points;
  return layout(j);
}

}  // namespace ars::gen::emit

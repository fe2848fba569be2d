#include "emit/manifest.hpp"

#include "description/parameters.hpp"
#include "emit/c_emitter.hpp"

#include <fmt/format.h>

#include <cmath>

namespace ars::gen::emit {

namespace {
std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}
}  // namespace

std::string manifest_json(const Model& model, const std::vector<EntryPoint>& entries,
                          const std::vector<KernelReport>& kernels) {
  std::string j = "{\n";
  j += fmt::format("  \"name\": {},\n", quoted(model.name));
  j += fmt::format("  \"generator_version\": {},\n", quoted(ARS_VERSION));
  j += fmt::format("  \"kernel_abi_version\": {},\n", kKernelAbiVersion);
  j += fmt::format("  \"description_sha256\": {},\n", quoted(model.source_hash));
  j += fmt::format("  \"dof\": {},\n  \"joints\": {},\n  \"part_points\": {},\n", model.dof(),
                   model.joints.size(), model.part_points_ee.size());
  j += "  \"coordinates\": [\"x\", \"y\", \"z\", \"roll\", \"pitch\", \"yaw\"";
  for (const Joint& joint : model.joints) j += ", " + quoted(joint.name);
  j += "],\n";
  j += "  \"euler_convention\": \"ZYX: R_WB = Rz(yaw) Ry(pitch) Rx(roll); xi[3..5] = (roll, pitch, yaw)\",\n";
  j += "  \"frames\": {\"world\": \"z up, gravity along -z\", \"matrices\": \"column-major\"},\n";
  j += "  \"joint_limits\": [";
  for (size_t i = 0; i < model.joints.size(); ++i) {
    const Joint& jt = model.joints[i];
    auto num = [](double v) { return std::isfinite(v) ? format_double(v) : std::string("null"); };
    j += fmt::format("{}{{\"name\": {}, \"lower\": {}, \"upper\": {}, \"velocity\": {}, \"effort\": {}}}",
                     i ? ", " : "", quoted(jt.name), num(jt.lower), num(jt.upper),
                     format_double(jt.velocity), format_double(jt.effort));
  }
  j += "],\n";
  // The visual servo's geometry: the camera frame {Rs} in the body frame (X_BS, R_BS
  // column-major) and the carried part's points in the end-effector frame.
  auto vec3 = [](const Eigen::Vector3d& v) {
    return fmt::format("[{}, {}, {}]", format_double(v(0)), format_double(v(1)), format_double(v(2)));
  };
  const Eigen::Matrix3d& R_BS = model.X_base_camera.R;
  j += fmt::format("  \"camera\": {{\"frame\": \"{{Rs}} in the body frame\", \"p_BS\": {}, \"R_BS\": [", vec3(model.X_base_camera.p));
  for (int k = 0; k < 9; ++k) j += (k ? ", " : "") + format_double(R_BS(k % 3, k / 3));
  j += "]},\n";
  j += "  \"part_points_ee\": [";
  for (size_t i = 0; i < model.part_points_ee.size(); ++i) j += (i ? ", " : "") + vec3(model.part_points_ee[i]);
  j += "],\n";
  j += "  \"parameters\": [\n";
  const std::vector<double> theta = default_parameters(model);
  const std::vector<std::string> names = parameter_names(model);
  for (size_t i = 0; i < theta.size(); ++i)
    j += fmt::format("    {{\"index\": {}, \"name\": {}, \"default\": {}}}{}\n", i, quoted(names[i]),
                     format_double(theta[i]), i + 1 < theta.size() ? "," : "");
  j += "  ],\n";
  j += "  \"entry_points\": [\n";
  for (size_t i = 0; i < entries.size(); ++i) {
    const EntryPoint& e = entries[i];
    j += fmt::format("    {{\"symbol\": {}, \"scalar\": {}, \"returns\": {}, \"inputs\": [",
                     quoted(e.symbol), quoted(scalar_type(e.precision)), quoted(e.returns));
    for (size_t k = 0; k < e.inputs.size(); ++k) j += (k ? ", " : "") + quoted(e.inputs[k]);
    j += "], \"outputs\": [";
    for (size_t k = 0; k < e.outputs.size(); ++k)
      j += fmt::format("{}{{\"name\": {}, \"rows\": {}, \"cols\": {}}}", k ? ", " : "",
                       quoted(e.outputs[k].first), e.outputs[k].second.first, e.outputs[k].second.second);
    j += "]";
    for (const KernelReport& r : kernels)
      if (r.symbol == e.symbol)
        j += fmt::format(", \"ops\": {{\"mul\": {}, \"add\": {}, \"div\": {}, \"trig\": {}, \"total\": {}}}",
                         r.ops.mul, r.ops.add, r.ops.div, r.ops.trig, r.ops.total());
    j += fmt::format(", \"doc\": {}}}{}\n", quoted(e.doc), i + 1 < entries.size() ? "," : "");
  }
  j += "  ]\n}\n";
  return j;
}

}  // namespace ars::gen::emit

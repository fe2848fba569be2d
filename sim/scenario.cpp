#include "sim/scenario.hpp"

#include "io/json.hpp"
#include "io/yaml.hpp"
#include "reference.h"
#include "reference_quat.h"
#include "runtime/geometry.hpp"
#include "sim/rng.hpp"

#include <fmt/format.h>

#include <dlfcn.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <mutex>
#include <numbers>

namespace ars::sim {

double Sinusoid::at(double t) const {
  if (period == 0) return offset;
  return offset + amplitude * std::sin(2 * std::numbers::pi * t / period + phase);
}

std::uint64_t Scenario::noise_seed() const { return Rng::derive(seed, 100); }
std::uint64_t Scenario::model_error_seed() const { return Rng::derive(seed, 200); }
std::uint64_t Scenario::camera_seed() const { return Rng::derive(seed, 300); }

std::string Scenario::check(int num_joints) const {
  auto bad = [](double x) { return !std::isfinite(x); };
  if (bad(duration) || duration <= 0)
    return fmt::format("duration: expected a duration > 0 s, found {}", duration);
  if (bad(control_rate) || control_rate <= 0)
    return fmt::format("rates.control: expected a rate > 0 Hz, found {}", control_rate);
  if (bad(camera_rate) || camera_rate <= 0 || camera_rate > control_rate)
    return fmt::format("rates.camera: expected a rate in (0, {}] Hz, found {}", control_rate,
                       camera_rate);
  const double ratio = control_rate / camera_rate;
  if (std::abs(ratio - std::round(ratio)) > 1e-9)
    return fmt::format("rates.camera: expected a rate dividing rates.control = {} Hz, found {} Hz",
                       control_rate, camera_rate);
  if (plant_substeps < 1)
    return fmt::format("rates.plant_substeps: expected an integer >= 1, found {}", plant_substeps);
  if (q0.size() != num_joints)
    return fmt::format("initial.q: expected {} joint angles, found {}", num_joints, q0.size());
  if (references.q_dot.size() != static_cast<size_t>(num_joints))
    return fmt::format("references.q_dot: expected {} channels, found {}", num_joints,
                       references.q_dot.size());
  if (std::abs(attitude(0)) >= limits.max_tilt || std::abs(attitude(1)) >= limits.max_tilt)
    return fmt::format(
        "initial.attitude: expected |roll|, |pitch| < limits.max_tilt = {}, "
        "found ({}, {})",
        limits.max_tilt, attitude(0), attitude(1));
  if (bad(model_error) || model_error < 0 || model_error >= 1)
    return fmt::format("model_error.fraction: expected a fraction in [0, 1), found {}",
                       model_error);
  for (size_t i = 0; i < events.size(); ++i)
    if (bad(events[i].time) || events[i].time < 0 || bad(events[i].mass) || events[i].mass < 0)
      return fmt::format(
          "events[{}]: expected time >= 0 s and payload_mass >= 0 kg, found "
          "time {} and mass {}",
          i, events[i].time, events[i].mass);
  if (std::string m = noise.check(); !m.empty()) return m;
  if (payload_estimator.enabled) {
    if (std::string m = payload_estimator.options.check(); !m.empty())
      return "payload_estimator." + m;
    // Its weights are measured over the filters' start and variance_time, before any grasp.
    const auto grasp = std::find_if(events.begin(), events.end(),
                                    [](const PayloadEvent& e) { return e.mass > 0; });
    const double start = 5 * std::sqrt(2.0) / (2 * M_PI * payload_estimator.options.cutoff) +
                         payload_estimator.options.variance_time;
    if (grasp == events.end())
      return "payload_estimator: expected a grasp to estimate (an events entry with "
             "payload_mass > 0), found none";
    if (events.front().time < start)
      return fmt::format(
          "payload_estimator.variance_time: expected the first event after the filters' start "
          "and variance_time, {:.3g} s, found it at {} s",
          start, events.front().time);
  }
  if (kinematic_error.joint_offsets.size() != 0 &&
      kinematic_error.joint_offsets.size() != num_joints)
    return fmt::format("model_error.kinematic.joint_offsets: expected {} offsets, found {}",
                       num_joints, kinematic_error.joint_offsets.size());
  if (std::string m = physical.rotors.check(); !m.empty()) return "physical_limits.rotors: " + m;
  if (std::string m = gains.check(num_joints); !m.empty()) return "controller.gains." + m;
  if (plant_base != "euler_zyx" && plant_base != "quaternion")
    return fmt::format("plant.base: expected euler_zyx or quaternion, found '{}'", plant_base);
  if (flip.enabled && physical.enforce)
    return "physical_limits.enforce: expected no flip (its open-loop inputs bypass the rotors' "
           "allocation), found flip:";
  if (flip.enabled) {
    if (plant_base != "quaternion")
      return "flip: expected plant: {base: quaternion} (the Euler plant is singular at pitch = "
             "90 deg), found the plant on euler_zyx";
    const double values[] = {flip.start,       flip.duration, flip.thrust,
                             flip.turns,       flip.recovery, flip.attitude_kp,
                             flip.attitude_kd, flip.joint_kp, flip.joint_kd};
    for (double v : values)
      if (bad(v) || v < 0) return fmt::format("flip: expected finite values >= 0, found {}", v);
    if (flip.duration <= 0) return "flip.duration: expected a duration > 0 s, found 0";
  }
  return {};
}

namespace {
// Models loaded from shared libraries, by name; never unloaded.
std::mutex& loaded_mutex() {
  static std::mutex m;
  return m;
}
std::map<std::string, const ars_kernels*>& loaded_models() {
  static std::map<std::string, const ars_kernels*> models;
  return models;
}
}  // namespace

const ars_kernels* find_model(const std::string& name) {
  if (name == "reference") return ars_reference_kernels();
  if (name == "reference_quat") return ars_reference_quat_kernels();
  const std::lock_guard<std::mutex> lock(loaded_mutex());
  auto it = loaded_models().find(name);
  return it == loaded_models().end() ? nullptr : it->second;
}

std::pair<const ars_kernels*, std::string> plant_twin(const Scenario& s) {
  if (s.plant_base != "quaternion") return {nullptr, ""};
  const std::string name = s.plant_name();
  const ars_kernels* model = find_model(s.model);
  const ars_kernels* twin = find_model(name);
  if (!twin)
    return {nullptr, fmt::format("expected the quaternion-base model '{}' of '{}' (known: {}), "
                                 "found none",
                                 name, s.model, known_models())};
  if (!model || twin->base_kind != ARS_BASE_QUATERNION || twin->nv != model->nv ||
      twin->num_params != model->num_params || twin->num_joints != model->num_joints)
    return {nullptr, fmt::format("expected '{}' on the quaternion base with the arm and "
                                 "parameters of '{}', found another model",
                                 name, s.model)};
  return {twin, ""};
}

std::string known_models() {
  std::string names = "reference, reference_quat";
  const std::lock_guard<std::mutex> lock(loaded_mutex());
  for (const auto& [name, kernels] : loaded_models()) names += ", " + name;
  return names;
}

namespace {
std::vector<std::string>& library_folders() {
  static std::vector<std::string> folders;
  return folders;
}
}  // namespace

void restrict_model_libraries(const std::vector<std::string>& folders) {
  const std::lock_guard<std::mutex> lock(loaded_mutex());
  library_folders().clear();
  for (const std::string& f : folders) {
    std::error_code ec;
    const std::filesystem::path canonical = std::filesystem::weakly_canonical(f, ec);
    library_folders().push_back(ec ? f : canonical.string());
  }
}

std::string load_model_library(const std::string& path, const std::string& name) {
  namespace fs = std::filesystem;
  if (name == "reference") return "expected a model name other than the built-in 'reference'";
  const std::string symbol = "ars_" + name + "_kernels";
  // Before anything of the library runs (dlopen runs its constructors): where it is, that it
  // is a file, and that its manifest (NAME.json, beside it as ars-gen and ars_add_model put
  // it) names this model and this build's kernel ABI.
  std::error_code ec;
  const fs::path real = fs::weakly_canonical(path, ec);
  {
    std::vector<std::string> folders;
    {
      const std::lock_guard<std::mutex> lock(loaded_mutex());
      folders = library_folders();
    }
    if (!folders.empty()) {
      bool inside = false;
      std::string list;
      for (const std::string& f : folders) {
        const fs::path rel = real.lexically_relative(f);
        inside = inside || (!ec && !rel.empty() && *rel.begin() != "..");
        list += (list.empty() ? "" : ", ") + f;
      }
      if (!inside)
        return fmt::format(
            "expected a library inside the folders --library-dir allows ({}), "
            "found '{}'",
            list, ec ? path : real.string());
    }
  }
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::is_regular_file(st))
    return fmt::format("expected a shared library of generated kernels, found {} at '{}'",
                       ec || !fs::exists(st)  ? "none"
                       : fs::is_directory(st) ? "a directory"
                                              : "a special file",
                       path);
  const std::string manifest_path = (fs::path(path).parent_path() / (name + ".json")).string();
  try {
    const io::Json manifest = io::read_json(manifest_path, "model manifest");
    const io::Json& m_name =
        io::json_member(manifest, "name", "a string", &io::Json::is_string, manifest_path, "name");
    const io::Json& abi =
        io::json_member(manifest, "kernel_abi_version", "a number", &io::Json::is_number_integer,
                        manifest_path, "kernel_abi_version");
    if (m_name.get<std::string>() != name)
      return fmt::format(
          "expected the manifest of model '{}' beside '{}', found model '{}' in "
          "'{}'",
          name, path, m_name.get<std::string>(), manifest_path);
    if (abi.get<int>() != ARS_KERNELS_ABI_VERSION)
      return fmt::format(
          "expected kernels of ABI version {} in '{}', found version {} in its "
          "manifest '{}' (regenerate them with this ars-gen)",
          ARS_KERNELS_ABI_VERSION, path, abi.get<int>(), manifest_path);
  } catch (const io::InputError& e) {
    return fmt::format(
        "expected the model's manifest beside the library (written with it by "
        "ars-gen), found: {}",
        e.what());
  }
  void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* why = ::dlerror();
    return fmt::format("expected a shared library of generated kernels, found '{}' ({})", path,
                       why ? why : "dlopen failed");
  }
  // The library's table of this model's kernels in k; or why it has none.
  const ars_kernels* k = nullptr;
  auto check = [&]() -> std::string {
    using TableFn = const ars_kernels* (*)();
    auto table = reinterpret_cast<TableFn>(::dlsym(handle, symbol.c_str()));
    if (!table)
      return fmt::format("expected the symbol {} (the kernels of model '{}') in '{}', found none",
                         symbol, name, path);
    k = table();
    if (!k || k->abi_version != ARS_KERNELS_ABI_VERSION ||
        k->table_size != static_cast<int>(sizeof(ars_kernels)))
      return fmt::format(
          "expected kernels of ABI version {} ({}-byte table) in '{}', found {} "
          "(regenerate them with this ars-gen)",
          ARS_KERNELS_ABI_VERSION, sizeof(ars_kernels), path,
          k ? fmt::format("version {} ({}-byte table)", k->abi_version, k->table_size)
            : std::string("none"));
    if (k->name == nullptr || name != k->name || k->dof != 6 + k->num_joints)
      return fmt::format("expected the kernels of model '{}' in '{}', found model '{}'", name, path,
                         k->name ? k->name : "");
    return {};
  };
  if (std::string why = check(); !why.empty()) {
    ::dlclose(handle);  // not kept: nothing of it is used
    return why;
  }
  const std::lock_guard<std::mutex> lock(loaded_mutex());
  loaded_models()[name] = k;
  return {};
}

namespace {

// One node of a scenario or gains file: the shared strict reader (io/yaml.hpp) with the
// scenario's own accessors.
struct Node : io::NodeOf<Node> {
  using NodeOf::NodeOf;
  double at_least(double fallback, double lower, bool strict, const char* unit) const {
    const double v = number(fallback);
    if (strict ? !(v > lower) : !(v >= lower))
      fail(fmt::format("expected a value {} {}{}, found {}", strict ? ">" : ">=", lower, unit, v));
    return v;
  }
  Eigen::VectorXd vector(int size) const {
    const std::vector<Node> xs = items();
    if (size >= 0 && static_cast<int>(xs.size()) != size)
      expected(fmt::format("a list of {} numbers", size));
    Eigen::VectorXd v(xs.size());
    for (size_t i = 0; i < xs.size(); ++i) v(i) = xs[i].number();
    return v;
  }
};

constexpr io::Raise kRaise = io::raise_as<ScenarioError>;

Sinusoid read_sinusoid(const Node& n) {
  n.require_keys({"offset", "amplitude", "period", "phase"});
  Sinusoid s;
  s.offset = n.get("offset").number(0);
  s.amplitude = n.get("amplitude").at_least(0, 0, false, "");
  s.period = n.get("period").at_least(0, 0, false, " s");
  s.phase = n.get("phase").number(0);
  if (s.amplitude > 0 && s.period == 0)
    n.fail(fmt::format("expected a period > 0 s with amplitude {}, found period 0", s.amplitude));
  return s;
}

runtime::Gains read_gains(const Node& n, std::string& preset_name) {
  n.require_keys({"preset", "k1", "alpha1", "k2", "alpha2", "K_r", "alpha_r"});
  runtime::Gains g;
  preset_name = n.get("preset").string("");
  if (preset_name == "paper_velocity_control") {
    g = runtime::Gains::paper_velocity_control();
  } else if (preset_name == "paper_visual_servo") {
    g = runtime::Gains::paper_visual_servo();
  } else if (!preset_name.empty()) {
    n.get("preset").expected("one of paper_velocity_control, paper_visual_servo");
  } else {
    for (const char* key : {"k1", "alpha1", "k2", "alpha2", "K_r", "alpha_r"})
      n.required(key, "a gain (no preset given)");
  }
  g.outer.k1 = n.get("k1").number(g.outer.k1);
  g.outer.alpha1 = n.get("alpha1").number(g.outer.alpha1);
  g.outer.k2 = n.get("k2").number(g.outer.k2);
  g.outer.alpha2 = n.get("alpha2").number(g.outer.alpha2);
  if (n.get("K_r").present()) g.inner.K_r = n.get("K_r").vector(-1);
  if (n.get("alpha_r").present()) g.inner.alpha_r = n.get("alpha_r").vector(-1);
  return g;
}

VisualServoScenario read_visual_servo(const Node& v, int num_points, int kernels_joints) {
  v.require_keys({"target", "camera", "noise", "gain", "weights", "secondary", "bounds",
                  "omega_compensation", "fast_compensation", "compensation_depth", "warmup",
                  "damping", "success", "position_anchor"});
  VisualServoScenario vs;
  vs.enabled = true;
  {
    const Node t = v.required("target", "the target's points or square");
    t.require_keys({"points", "square"});
    if (t.get("points").present() == t.get("square").present())
      t.expected("exactly one of points (a list of [x, y, z] in W) or square");
    if (t.get("points").present()) {
      const std::vector<Node> ps = t.get("points").items();
      vs.target.resize(3, static_cast<Eigen::Index>(ps.size()));
      for (size_t i = 0; i < ps.size(); ++i)
        vs.target.col(static_cast<Eigen::Index>(i)) = ps[i].vector(3);
    } else {
      // The square of the paper: its corners in the order of the reference model's part points,
      // (+,+), (-,+), (-,-), (+,-) in a frame R_t = Rz(yaw) Ry(tilt) Rx(pi) at `center`: the
      // pose the end effector has to take (docs/visual-servo.md, "The target").
      const Node q = t.get("square");
      q.require_keys({"center", "side", "tilt", "yaw"});
      const Eigen::Vector3d c = q.required("center", "[x, y, z] in W").vector(3);
      const double side = q.required("side", "a length in m").at_least(0, 0, true, " m");
      const double tilt = q.get("tilt").number(0), yaw = q.get("yaw").number(0);
      const Eigen::Matrix3d R = runtime::rotation_zyx(std::numbers::pi, tilt, yaw);
      const double h = side / 2;
      const double corners[4][2] = {{h, h}, {-h, h}, {-h, -h}, {h, -h}};
      vs.target.resize(3, 4);
      for (int i = 0; i < 4; ++i)
        vs.target.col(i) = c + R * Eigen::Vector3d(corners[i][0], corners[i][1], 0);
    }
    if (vs.target.cols() != num_points)
      t.expected(fmt::format("{} target points (one per part point of the model)", num_points));
  }
  if (const Node c = v.get("camera"); c.present()) {
    c.require_keys({"fx", "fy", "cx", "cy", "width", "height", "min_depth"});
    CameraIntrinsics& K = vs.camera;
    K.fx = c.get("fx").at_least(K.fx, 0, true, " px");
    K.fy = c.get("fy").at_least(K.fy, 0, true, " px");
    K.width = c.get("width").at_least(K.width, 0, false, " px");
    K.height = c.get("height").at_least(K.height, 0, false, " px");
    K.cx = c.get("cx").number(K.width / 2);
    K.cy = c.get("cy").number(K.height / 2);
    K.min_depth = c.get("min_depth").at_least(K.min_depth, 0, true, " m");
    if (std::string m = K.check(); !m.empty()) c.fail(m);
  }
  if (const Node z = v.get("noise"); z.present()) {
    z.require_keys({"image", "depth"});
    vs.noise.image = z.get("image").at_least(0, 0, false, "");
    vs.noise.depth = z.get("depth").at_least(0, 0, false, " m");
  }
  runtime::VisualServoOptions& o = vs.options;
  if (const Node g = v.get("gain"); g.present()) {
    g.require_keys({"law", "lambda_max", "lambda_min", "beta", "lambda_zero", "lambda_infinity",
                    "slope_zero"});
    const std::string law = g.get("law").string("paper");
    if (law == "paper")
      o.gain.law = runtime::AdaptiveGain::Law::paper;
    else if (law == "exponential")
      o.gain.law = runtime::AdaptiveGain::Law::exponential;
    else
      g.get("law").expected("paper or exponential");
    o.gain.lambda_max = g.get("lambda_max").number(o.gain.lambda_max);
    o.gain.lambda_min = g.get("lambda_min").number(o.gain.lambda_min);
    o.gain.beta = g.get("beta").number(o.gain.beta);
    o.gain.lambda_zero = g.get("lambda_zero").number(o.gain.lambda_zero);
    o.gain.lambda_infinity = g.get("lambda_infinity").number(o.gain.lambda_infinity);
    o.gain.slope_zero = g.get("slope_zero").number(o.gain.slope_zero);
  }
  if (const Node w = v.get("weights"); w.present()) {
    w.require_keys({"error_half", "floor", "limit_margin", "direction_horizon", "direction_filter",
                    "joint_limits"});
    o.weights.error_half = w.get("error_half").number(o.weights.error_half);
    o.weights.floor = w.get("floor").number(o.weights.floor);
    o.weights.limit_margin = w.get("limit_margin").number(o.weights.limit_margin);
    o.weights.direction_horizon = w.get("direction_horizon").number(o.weights.direction_horizon);
    o.weights.direction_filter = w.get("direction_filter").number(o.weights.direction_filter);
    o.weights.joint_limits = w.get("joint_limits").boolean(o.weights.joint_limits);
  }
  vs.warmup = v.get("warmup").at_least(0, 0, false, " s");
  o.omega_compensation = v.get("omega_compensation").number(o.omega_compensation);
  o.fast_compensation = v.get("fast_compensation").boolean(o.fast_compensation);
  o.compensation_depth = v.get("compensation_depth").at_least(o.compensation_depth, 0, false, " m");
  o.position_anchor = v.get("position_anchor").at_least(o.position_anchor, 0, false, " 1/s");
  if (const Node sec = v.get("secondary"); sec.present()) {
    sec.require_keys({"gain", "rest"});
    o.secondary_gain = sec.get("gain").at_least(o.secondary_gain, 0, false, " 1/s");
    if (sec.get("rest").present()) o.rest_posture = sec.get("rest").vector(kernels_joints);
  }
  if (const Node b = v.get("bounds"); b.present()) {
    b.require_keys({"max_speed", "max_yaw_rate", "joint_rate_limits", "min_points"});
    o.max_speed = b.get("max_speed").at_least(o.max_speed, 0, false, " m/s");
    o.max_yaw_rate = b.get("max_yaw_rate").at_least(o.max_yaw_rate, 0, false, " rad/s");
    o.joint_rate_limits = b.get("joint_rate_limits").boolean(o.joint_rate_limits);
    const double mp = b.get("min_points").at_least(o.min_points, 1, false, "");
    if (mp != std::floor(mp) || mp > num_points)
      b.get("min_points").expected(fmt::format("an integer in [1, {}]", num_points));
    o.min_points = static_cast<int>(mp);
  }
  if (const Node d = v.get("damping"); d.present()) {
    d.require_keys({"far", "threshold", "max"});
    o.far_damping = d.get("far").at_least(o.far_damping, 0, false, "");
    o.damping_threshold = d.get("threshold").at_least(o.damping_threshold, 0, true, "");
    o.max_damping = d.get("max").at_least(o.max_damping, 0, false, "");
  }
  if (const Node s = v.get("success"); s.present()) {
    s.require_keys({"tolerance", "final_window"});
    vs.tolerance = s.get("tolerance").at_least(vs.tolerance, 0, true, " m");
    vs.final_window = s.get("final_window").at_least(vs.final_window, 0, true, " s");
  }
  if (std::string m = o.check(); !m.empty()) v.fail(m);
  if (std::string m = vs.noise.check(); !m.empty()) v.fail(m);
  return vs;
}

// physical_limits: {enforce, rotors}; rotors a layout's name, a named layout with its numbers
// ({layout, arm_length, height, max_thrust, drag_to_thrust}) or every rotor given
// ({positions, spins, max_thrust, drag_to_thrust}).
PhysicalLimitsScenario read_physical_limits(const Node& p) {
  p.require_keys({"enforce", "rotors"});
  PhysicalLimitsScenario out;
  out.enforce = p.get("enforce").boolean(false);
  const Node r = p.get("rotors");
  if (!r.present()) return out;
  auto named = [&](const Node& name, const RotorDefaults& d) {
    const std::string layout = name.string();
    if (layout != "quad_x" && layout != "quad_plus" && layout != "hexa")
      name.expected(fmt::format("a rotor layout ({})", rotor_layout_names()));
    return named_rotor_layout(layout, d);
  };
  if (r.yaml().IsScalar()) {
    out.rotors = named(r, {});
  } else {
    r.require_keys(
        {"layout", "arm_length", "height", "max_thrust", "drag_to_thrust", "positions", "spins"});
    RotorDefaults d;
    d.max_thrust = r.get("max_thrust").at_least(d.max_thrust, 0, true, " N");
    d.drag_to_thrust = r.get("drag_to_thrust").at_least(d.drag_to_thrust, 0, true, " m");
    if (r.get("layout").present() == r.get("positions").present())
      r.expected(
          "exactly one of layout (a name) or positions (a list of [x, y, z] in B) with spins");
    if (r.get("layout").present()) {
      d.arm_length = r.get("arm_length").at_least(d.arm_length, 0, true, " m");
      d.height = r.get("height").number(d.height);
      out.rotors = named(r.get("layout"), d);
    } else {
      for (const char* key : {"arm_length", "height"})
        if (r.get(key).present())
          r.get(key).fail("expected no arm_length or height with positions (they are given)");
      const std::vector<Node> ps = r.get("positions").items();
      out.rotors.name = "custom";
      out.rotors.positions.resize(3, static_cast<Eigen::Index>(ps.size()));
      for (size_t i = 0; i < ps.size(); ++i)
        out.rotors.positions.col(static_cast<Eigen::Index>(i)) = ps[i].vector(3);
      out.rotors.spins =
          r.required("spins", "one spin (+1 or -1) per rotor").vector(static_cast<int>(ps.size()));
      out.rotors.max_thrust = d.max_thrust, out.rotors.drag_to_thrust = d.drag_to_thrust;
    }
    if (std::string m = out.rotors.check(); !m.empty()) r.fail(m);
    try {
      RotorAllocation check(out.rotors);
    } catch (const std::invalid_argument& e) {
      r.fail(e.what());
    }
  }
  return out;
}

Scenario read_scenario(const Node& top) {
  const std::string& file = top.file();
  Scenario s;
  s.file = file;
  top.require_keys({"name",          "description",     "model",
                    "model_library", "duration",        "seed",
                    "rates",         "controller",      "initial",
                    "references",    "noise",           "model_error",
                    "events",        "limits",          "metrics",
                    "integral",      "visual_servo",    "plant",
                    "flip",          "physical_limits", "payload_estimator"});
  s.name = top.required("name", "a string").string("");
  s.description = top.get("description").string("");
  s.model = top.get("model").string("reference");
  if (const Node lib = top.get("model_library"); lib.present()) {
    // Relative to the scenario file, like every path in it, and made absolute: a bare name
    // must not go through the system's library search path.
    std::filesystem::path path = lib.string("");
    if (path.is_relative()) path = std::filesystem::path(file).parent_path() / path;
    s.model_library = std::filesystem::absolute(path).lexically_normal().string();
    if (std::string why = load_model_library(s.model_library, s.model); !why.empty()) lib.fail(why);
  }
  const ars_kernels* kernels = find_model(s.model);
  if (!kernels)
    top.get("model").expected(
        fmt::format("a model built into ars ({}) or one loaded with "
                    "model_library: PATH",
                    known_models()));
  if (kernels->base_kind != ARS_BASE_EULER_ZYX)
    top.get("model").expected(
        "a model on the Euler-angle base (the paper's controller and "
        "sensors speak Euler angles)",
        "fly a quaternion model as the plant of its Euler-angle twin: "
        "plant: {base: quaternion}");
  const int n = kernels->num_joints;
  // The default plant: the quaternion twin when there is one (model + "_quat"), else the model.
  if (!top.get("plant").get("base").present() && !top.get("plant").get("model").present() &&
      !plant_twin(s).first)
    s.plant_base = "euler_zyx";
  if (const Node p = top.get("plant"); p.present()) {
    p.require_keys({"base", "model", "model_library"});
    s.plant_base = p.get("base").string(s.plant_base);
    if (s.plant_base != "euler_zyx" && s.plant_base != "quaternion")
      p.get("base").expected("euler_zyx or quaternion");
    s.plant_model = p.get("model").string("");
    if (!s.plant_model.empty() && s.plant_base != "quaternion")
      p.get("model").fail("expected no plant model with base euler_zyx (the plant is the model)");
    if (const Node lib = p.get("model_library"); lib.present()) {
      // The plant's own kernels (relative to the scenario, as the model's library).
      if (s.plant_model.empty())
        lib.fail("expected plant.model beside it: the name of the model the library holds");
      std::filesystem::path path = lib.string("");
      if (path.is_relative()) path = std::filesystem::path(file).parent_path() / path;
      s.plant_model_library = std::filesystem::absolute(path).lexically_normal().string();
      if (std::string why = load_model_library(s.plant_model_library, s.plant_model); !why.empty())
        lib.fail(why);
    }
    if (s.plant_base == "quaternion")
      if (std::string why = plant_twin(s).second; !why.empty())
        (p.get("model").present() ? p.get("model") : p.get("base")).fail(why);
  }
  if (const Node pe = top.get("payload_estimator"); pe.present()) {
    pe.require_keys({"model", "cutoff", "memory", "variance_time", "use"});
    PayloadEstimatorScenario& e = s.payload_estimator;
    e.enabled = true;
    e.model = pe.get("model").string("plant");
    if (e.model != "plant") {
      // ars identify's estimate, relative to the scenario file like every path in it.
      std::filesystem::path path = e.model;
      if (path.is_relative()) path = std::filesystem::path(file).parent_path() / path;
      try {
        const io::Json j = io::read_json(path.string(), "identification.json of ars identify");
        for (const auto& p : j.at("parameters"))
          e.theta_b.push_back(p.at("estimate").get<double>());
      } catch (const std::exception& err) {
        pe.get("model").fail(
            fmt::format("expected plant or an identification.json of ars "
                        "identify, found '{}' ({})",
                        e.model, err.what()));
      }
      if (static_cast<int>(e.theta_b.size()) != kernels->num_base_params)
        pe.get("model").fail(
            fmt::format("expected {} base parameters of model '{}', found {} in '{}'",
                        kernels->num_base_params, s.model, e.theta_b.size(), e.model));
    }
    e.options.cutoff = pe.get("cutoff").at_least(e.options.cutoff, 0, true, " Hz");
    e.options.memory = pe.get("memory").at_least(e.options.memory, 0, true,
                                                 " s (the forgetting factor is exp(-dt / memory))");
    e.options.variance_time =
        pe.get("variance_time").at_least(e.options.variance_time, 0, true, " s");
    e.use = pe.get("use").boolean(false);
    if (kernels->base_kind != ARS_BASE_EULER_ZYX || !kernels->base_regressor)
      pe.fail(fmt::format("expected a model with Euler angles and a base regressor, found '{}'",
                          s.model));
  }
  if (const Node f = top.get("flip"); f.present()) {
    f.require_keys({"start", "duration", "thrust", "turns", "recovery", "attitude_kp",
                    "attitude_kd", "joint_kp", "joint_kd"});
    FlipManoeuvre& m = s.flip;
    m.enabled = true;
    m.start = f.get("start").at_least(m.start, 0, false, " s");
    m.duration = f.get("duration").at_least(m.duration, 0, true, " s");
    m.thrust = f.get("thrust").at_least(m.thrust, 0, false, "");
    m.turns = f.get("turns").at_least(m.turns, 0, false, "");
    m.recovery = f.get("recovery").at_least(m.recovery, 0, false, " s");
    m.attitude_kp = f.get("attitude_kp").at_least(m.attitude_kp, 0, false, " 1/s^2");
    m.attitude_kd = f.get("attitude_kd").at_least(m.attitude_kd, 0, false, " 1/s");
    m.joint_kp = f.get("joint_kp").at_least(m.joint_kp, 0, false, " 1/s^2");
    m.joint_kd = f.get("joint_kd").at_least(m.joint_kd, 0, false, " 1/s");
  }
  s.duration = top.required("duration", "a duration in s").at_least(0, 0, true, " s");
  {
    const Node seed = top.get("seed");
    const double v = seed.number(1);
    if (v < 0 || v != std::floor(v) || v > 9.007199254740992e15)
      seed.expected("an integer seed in [0, 2^53]");
    s.seed = static_cast<std::uint64_t>(v);
  }
  s.integral = top.get("integral").boolean(true);

  if (const Node r = top.get("rates"); r.present()) {
    r.require_keys({"control", "camera", "plant_substeps"});
    s.control_rate = r.get("control").at_least(s.control_rate, 0, true, " Hz");
    s.camera_rate = r.get("camera").at_least(s.camera_rate, 0, true, " Hz");
    const double sub = r.get("plant_substeps").at_least(1, 1, false, "");
    if (sub != std::floor(sub)) r.get("plant_substeps").expected("an integer >= 1");
    s.plant_substeps = static_cast<int>(sub);
  }
  if (const Node c = top.get("controller"); c.present()) {
    c.require_keys({"gains", "min_thrust", "camera_rpy"});
    if (c.get("gains").present()) s.gains = read_gains(c.get("gains"), s.gains_preset);
    s.min_thrust = c.get("min_thrust").at_least(s.min_thrust, 0, true, " N");
    // The camera's mounting has one source, the model's description (`camera:`), through
    // the kernels' camera_pose: the controller's (17) and the visual servo read the same R_BS.
    if (c.get("camera_rpy").present())
      c.get("camera_rpy")
          .fail(
              "expected no camera mounting here: it is the model's (its "
              "description's camera: key); remove this key");
  }
  s.q0 = Eigen::VectorXd::Zero(n);
  if (const Node i = top.get("initial"); i.present()) {
    i.require_keys({"position", "attitude", "q"});
    if (i.get("position").present()) s.position = i.get("position").vector(3);
    if (i.get("attitude").present()) s.attitude = i.get("attitude").vector(3);
    if (const Node q = i.get("q"); q.present()) {
      s.q0 = q.vector(n);
      // Inside the model's joint limits (a continuous joint has none).
      std::vector<double> lower(static_cast<size_t>(n)), upper(lower), velocity(lower);
      kernels->joint_limits(lower.data(), upper.data(), velocity.data());
      for (int j = 0; j < n; ++j)
        if (!(s.q0(j) >= lower[j] && s.q0(j) <= upper[j]))
          q.fail(
              fmt::format("expected joint {} ('{}') within its limits [{:.6g}, {:.6g}] rad, "
                          "found {:.6g}",
                          j + 1, kernels->joint_names[j], lower[j], upper[j], s.q0(j)));
    }
  }
  if (const Node v = top.get("visual_servo"); v.present()) {
    s.visual_servo = read_visual_servo(v, kernels->num_points, n);
    if (top.get("references").present())
      top.get("references")
          .fail(
              "expected no velocity references with visual_servo (the servo "
              "computes them), found some");
  }
  s.references.q_dot.assign(n, Sinusoid{});
  if (!s.visual_servo.enabled) {
    const Node r = top.required("references", "the velocity references");
    r.require_keys({"v_x", "v_y", "v_z", "omega_z", "q_dot"});
    const char* v_keys[3] = {"v_x", "v_y", "v_z"};
    for (int k = 0; k < 3; ++k)
      if (r.get(v_keys[k]).present()) s.references.v_W[k] = read_sinusoid(r.get(v_keys[k]));
    if (r.get("omega_z").present()) s.references.omega_z = read_sinusoid(r.get("omega_z"));
    if (r.get("q_dot").present()) {
      const std::vector<Node> qs = r.get("q_dot").items();
      if (static_cast<int>(qs.size()) != n)
        r.get("q_dot").expected(fmt::format("a list of {} joint-rate references", n));
      for (int j = 0; j < n; ++j) s.references.q_dot[j] = read_sinusoid(qs[j]);
    }
  }
  if (const Node z = top.get("noise"); z.present()) {
    z.require_keys({"attitude", "angular_velocity", "velocity", "joint_angle", "joint_rate"});
    s.noise.attitude = z.get("attitude").at_least(0, 0, false, " rad");
    s.noise.angular_velocity = z.get("angular_velocity").at_least(0, 0, false, " rad/s");
    s.noise.velocity = z.get("velocity").at_least(0, 0, false, " m/s");
    s.noise.joint_angle = z.get("joint_angle").at_least(0, 0, false, " rad");
    s.noise.joint_rate = z.get("joint_rate").at_least(0, 0, false, " rad/s");
  }
  if (const Node e = top.get("model_error"); e.present()) {
    e.require_keys({"fraction", "kinematic"});
    s.model_error = e.get("fraction").at_least(0, 0, false, "");
    if (s.model_error >= 1) e.get("fraction").expected("a fraction in [0, 1)");
    if (const Node k = e.get("kinematic"); k.present()) {
      k.require_keys({"camera_position", "camera_rpy", "joint_offsets"});
      KinematicError& x = s.kinematic_error;
      if (k.get("camera_position").present())
        x.camera_position = k.get("camera_position").vector(3);
      if (k.get("camera_rpy").present()) x.camera_rpy = k.get("camera_rpy").vector(3);
      if (k.get("joint_offsets").present()) x.joint_offsets = k.get("joint_offsets").vector(n);
    }
  }
  if (const Node ev = top.get("events"); ev.present()) {
    for (const Node& item : ev.items()) {
      item.require_keys({"time", "payload_mass"});
      PayloadEvent p;
      const Node time = item.required("time", "a time in s");
      p.time = time.at_least(0, 0, false, " s");
      if (p.time >= s.duration)
        time.fail(fmt::format("expected a time within the run, [0, {}) s (duration), found {}",
                              s.duration, p.time));
      p.mass = item.required("payload_mass", "a mass in kg").at_least(0, 0, false, " kg");
      s.events.push_back(p);
    }
  }
  if (const Node l = top.get("limits"); l.present()) {
    l.require_keys({"max_tilt", "max_speed", "max_angular_rate", "max_joint_rate", "max_distance"});
    s.limits.max_tilt = l.get("max_tilt").at_least(s.limits.max_tilt, 0, true, " rad");
    if (s.limits.max_tilt >= std::numbers::pi / 2)
      l.get("max_tilt").expected("a tilt below pi/2 (T(phi) is singular at pitch = 90 deg)");
    s.limits.max_speed = l.get("max_speed").at_least(s.limits.max_speed, 0, true, " m/s");
    s.limits.max_angular_rate =
        l.get("max_angular_rate").at_least(s.limits.max_angular_rate, 0, true, " rad/s");
    s.limits.max_joint_rate =
        l.get("max_joint_rate").at_least(s.limits.max_joint_rate, 0, true, " rad/s");
    s.limits.max_distance = l.get("max_distance").at_least(s.limits.max_distance, 0, true, " m");
  }
  if (const Node p = top.get("physical_limits"); p.present()) s.physical = read_physical_limits(p);
  if (const Node m = top.get("metrics"); m.present()) {
    m.require_keys({"transient", "tolerance", "recovery_limit", "thrust_window", "thrust_lag"});
    s.metrics.transient = m.get("transient").at_least(s.metrics.transient, 0, false, " s");
    if (s.metrics.transient >= s.duration)
      m.get("transient")
          .fail(fmt::format("expected a transient shorter than the run's duration "
                            "{} s (the RMS is taken after it), found {}",
                            s.duration, s.metrics.transient));
    s.metrics.tolerance = m.get("tolerance").at_least(s.metrics.tolerance, 0, true, "");
    s.metrics.recovery_limit =
        m.get("recovery_limit").at_least(s.metrics.recovery_limit, 0, true, " s");
    s.metrics.thrust_window =
        m.get("thrust_window").at_least(s.metrics.thrust_window, 0, true, " s");
    s.metrics.thrust_lag = m.get("thrust_lag").at_least(s.metrics.thrust_lag, 0, false, " s");
  }
  if (std::string msg = s.check(n); !msg.empty())
    throw ScenarioError(fmt::format("{}: {}", file, msg));
  return s;
}

}  // namespace

Scenario parse_scenario(const std::string& text, const std::string& file) {
  return read_scenario(io::parse(text, file, kRaise));
}

runtime::Gains load_gains(const std::string& path) {
  const Node top = io::load(path, "gains file", kRaise);
  if (!top.yaml().IsMap())
    top.expected("a map of gains (the schema of a scenario's controller.gains)");
  std::string preset;
  return read_gains(top, preset);
}

Scenario load_scenario(const std::string& path) {
  return read_scenario(io::load(path, "scenario file", kRaise));
}

}  // namespace ars::sim

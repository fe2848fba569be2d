#include "sim/metrics.hpp"

#include "io/json.hpp"
#include "sim/deviations.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace ars::sim {

namespace {

// Mean of column c over rows with t (column t_col) in [t0, t1).
double mean_over(const Log& log, size_t t_col, size_t c, double t0, double t1) {
  double sum = 0;
  long count = 0;
  for (size_t r = 0; r < log.rows(); ++r) {
    const double t = log.at(r, t_col);
    if (t >= t0 && t < t1) sum += log.at(r, c), ++count;
  }
  return count ? sum / count : std::nan("");
}

VisualServoMetrics visual_servo_metrics(const Simulation& sim) {
  const Log& log = sim.log();
  const Scenario& s = sim.scenario();
  const VisualServoScenario& v = s.visual_servo;
  const int n = sim.controller().model().num_joints();
  const int m = static_cast<int>(v.target.cols());
  const double end = sim.outcome().end_time;
  VisualServoMetrics out;
  out.servo_start = v.warmup;
  out.tolerance = v.tolerance;
  out.final_window = v.final_window;
  // The columns, by name, once.
  const size_t t_col = log.column("t"), e_col = log.column("e_norm"),
               max_col = log.column("err3d_max"), u_col = log.column("u"),
               sat_col = log.column("saturation"), cond_col = log.column("condition_JW"),
               w_omega_col = log.column("W_omega_z_S"), depth_col = log.column("Z_mean"),
               used_col = log.column("used_points");
  const LogGroup &attitude = log.group("attitude"), &p_col = log.group("p"),
                 &vref_col = log.group("v_ref"), &wq_col = log.group("W_q"),
                 &wv_col = log.group("W_v"), &err_col = log.group("err3d"), &q_col = log.group("q"),
                 &tau_col = log.group("tau");
  const size_t roll_col = attitude[0], pitch_col = attitude[1];
  const Eigen::Vector3d centroid = v.target.rowwise().mean();
  out.joints.resize(n);
  for (int j = 0; j < n; ++j) {
    out.joints[j].lower = sim.servo()->lower()(j), out.joints[j].upper = sim.servo()->upper()(j);
    out.joints[j].min = 1e300, out.joints[j].max = -1e300;
  }
  out.thrust_min = 1e300, out.thrust_max = -1e300;
  double last_above = -1, sum3d = 0, wu0 = 0, wa0 = 0, wu1 = 0, wa1 = 0;
  long n3d = 0, c0 = 0, c1 = 0, saturated = 0, steps = 0;
  bool started = false;
  for (size_t r = 0; r < log.rows(); ++r) {
    const double t = log.at(r, t_col);
    for (int j = 0; j < n; ++j) {
      out.joints[j].min = std::min(out.joints[j].min, log.at(r, q_col[j]));
      out.joints[j].max = std::max(out.joints[j].max, log.at(r, q_col[j]));
    }
    if (t < v.warmup - 1e-9) continue;
    if (!started) {
      started = true;
      const Eigen::Vector3d p(log.at(r, p_col[0]), log.at(r, p_col[1]), log.at(r, p_col[2]));
      out.initial_distance = (p - centroid).norm();
      out.initial_depth = log.at(r, depth_col);
      out.error3d_start = log.at(r, max_col);
      out.error_norm_start = log.at(r, e_col);  // the servo's first update is logged in its row
    }
    ++steps;
    const double u = log.at(r, u_col);
    out.thrust_min = std::min(out.thrust_min, u), out.thrust_max = std::max(out.thrust_max, u);
    out.max_tilt_deg = std::max({out.max_tilt_deg, std::abs(log.at(r, roll_col)) * 180 / M_PI,
                                 std::abs(log.at(r, pitch_col)) * 180 / M_PI});
    out.max_condition = std::max(out.max_condition, log.at(r, cond_col));
    if (log.at(r, sat_col) < 1) ++saturated;
    // W is held between frames: a change from one row to the next is a frame's step.
    if (r > 0 && log.at(r, used_col) > 0 && log.at(r - 1, used_col) > 0)
      for (int j = 0; j < n; ++j)
        out.max_weight_step = std::max(out.max_weight_step,
                                       std::abs(log.at(r, wq_col[j]) - log.at(r - 1, wq_col[j])));
    if (log.at(r, max_col) >= v.tolerance) last_above = t;
    double wu = 0, wa = 0;
    for (int k = 0; k < 3; ++k) wu += log.at(r, wv_col[k]) / 4;
    wu += log.at(r, w_omega_col) / 4;
    for (int j = 0; j < n; ++j) wa += log.at(r, wq_col[j]) / n;
    if (t < v.warmup + 1) wu0 += wu, wa0 += wa, ++c0;
    if (t >= end - v.final_window) {
      wu1 += wu, wa1 += wa, ++c1;
      for (int i = 0; i < m; ++i) sum3d += log.at(r, err_col[i]) * log.at(r, err_col[i]), ++n3d;
    }
    if (r > 0 && log.at(r - 1, t_col) >= v.warmup - 1e-9) {
      out.thrust_variation += std::abs(u - log.at(r - 1, u_col));
      for (int j = 0; j < n; ++j)
        out.torque_variation += std::abs(log.at(r, tau_col[j]) - log.at(r - 1, tau_col[j]));
      Eigen::Vector3d dv;
      for (int k = 0; k < 3; ++k) dv(k) = log.at(r, vref_col[k]) - log.at(r - 1, vref_col[k]);
      out.reference_variation += dv.norm();
    }
  }
  const double T = std::max(1e-9, end - v.warmup);
  out.thrust_variation /= T, out.torque_variation /= T, out.reference_variation /= T;
  if (log.rows() > 0) {
    out.error_norm_end = log.at(log.rows() - 1, e_col);
    out.all_points_at_end = log.at(log.rows() - 1, used_col) == m;
    out.error3d_end = log.at(log.rows() - 1, max_col);
  }
  out.time_to_tolerance =
      last_above < 0 ? 0 : (last_above < end - 1e-9 ? last_above - v.warmup : std::nan(""));
  out.rms3d_final = n3d ? std::sqrt(sum3d / n3d) : std::nan("");
  out.diverged = sim.outcome().diverged;
  out.reached = !out.diverged && out.rms3d_final < v.tolerance;
  if (c0) out.uav_weight_start = wu0 / c0, out.arm_weight_start = wa0 / c0;
  if (c1) out.uav_weight_end = wu1 / c1, out.arm_weight_end = wa1 / c1;
  out.joints_within_limits = true;
  for (JointRange& j : out.joints) {
    j.within = j.min >= j.lower && j.max <= j.upper;
    out.joints_within_limits = out.joints_within_limits && j.within;
  }
  out.saturated_share = steps ? static_cast<double>(saturated) / steps : 0;
  if (const Camera* c = sim.camera()) {
    out.frames = c->frames();
    out.frames_with_lost_points = c->frames_with_lost_points();
  }
  return out;
}

LimitsMetrics limits_metrics(const Simulation& sim) {
  const Log& log = sim.log();
  const Scenario& s = sim.scenario();
  const ars_kernels* k = sim.plant().kernels();
  const int n = k->num_joints;
  const double dt = sim.dt();
  const JointLimits limits(k);
  const RotorAllocation allocation(s.physical.rotors);
  LimitsMetrics out;
  out.enforced = s.physical.enforce;
  out.layout = s.physical.rotors.name;
  out.max_thrust = s.physical.rotors.max_thrust;
  out.drag_to_thrust = s.physical.rotors.drag_to_thrust;
  out.stop_energy_loss = sim.plant().stop_energy_loss();
  out.stop_impacts = sim.plant().stop_impacts();
  out.velocity_clamps = sim.plant().velocity_clamps();
  const double nan = std::nan("");
  out.joints.resize(n);
  for (int j = 0; j < n; ++j) {
    JointLimitMetrics& m = out.joints[j];
    m.name = k->joint_names[j];
    m.lower = limits.lower(j), m.upper = limits.upper(j);
    m.velocity = limits.velocity(j), m.effort = limits.effort(j);
    m.peak_rate_ratio = m.velocity > 0 ? 0 : nan;
    m.peak_torque_ratio = m.effort > 0 ? 0 : nan;
  }
  const int r = s.physical.rotors.rotors();
  out.rotors.resize(r);
  for (int i = 0; i < r; ++i) {
    out.rotors[i].position = s.physical.rotors.positions.col(i);
    out.rotors[i].spin = s.physical.rotors.spins(i);
    out.rotors[i].min_demand = 1e300, out.rotors[i].max_demand = -1e300;
  }
  const LogGroup &q = log.group("q"), &qdot = log.group("qdot"), &tau = log.group("tau"),
                 &gamma = log.group("Gamma"), &attitude = log.group("attitude");
  const size_t u_col = log.column("u"), t_col = log.column("t");
  Eigen::VectorXd f(r);
  for (size_t row = 0; row < log.rows(); ++row) {
    for (int j = 0; j < n; ++j) {
      JointLimitMetrics& m = out.joints[j];
      const double qj = log.at(row, q[j]), vj = std::abs(log.at(row, qdot[j]));
      const double tj = std::abs(log.at(row, tau[j]));
      const double beyond = std::max(qj - m.upper, m.lower - qj);
      if (beyond > 1e-9)
        m.beyond_position_s += dt, m.max_beyond_rad = std::max(m.max_beyond_rad, beyond);
      if (m.velocity > 0) {
        m.peak_rate_ratio = std::max(m.peak_rate_ratio, vj / m.velocity);
        if (vj > m.velocity) m.beyond_velocity_s += dt;
      }
      if (m.effort > 0) {
        m.peak_torque_ratio = std::max(m.peak_torque_ratio, tj / m.effort);
        if (tj >= m.effort) m.at_effort_s += dt;
      }
    }
    // The rotors' demand from the controller's commands (a flip's open-loop inputs are body
    // torques through any attitude, not the allocation's; they are left out).
    if (s.flip.active(log.at(row, t_col))) continue;
    const Eigen::Vector3d G(log.at(row, gamma[0]), log.at(row, gamma[1]), log.at(row, gamma[2]));
    allocation.demand(
        body_wrench(log.at(row, u_col), G, log.at(row, attitude[0]), log.at(row, attitude[1])), f);
    bool any = false;
    for (int i = 0; i < r; ++i) {
      RotorMetrics& m = out.rotors[i];
      m.min_demand = std::min(m.min_demand, f(i)), m.max_demand = std::max(m.max_demand, f(i));
      if (f(i) < 0 || f(i) > out.max_thrust) m.saturated_s += dt, any = true;
    }
    if (any) out.rotors_saturated_s += dt;
  }
  for (const JointLimitMetrics& m : out.joints) {
    out.joints_beyond_position += m.beyond_position_s > 0 ? 1 : 0;
    out.joints_beyond_velocity += m.beyond_velocity_s > 0 ? 1 : 0;
    out.joints_at_effort += m.at_effort_s > 0 ? 1 : 0;
  }
  out.violated = out.joints_beyond_position > 0 || out.joints_beyond_velocity > 0;
  return out;
}

}  // namespace

Summary compute_summary(const Simulation& sim) {
  const Log& log = sim.log();
  const Scenario& s = sim.scenario();
  const MetricsOptions& m = s.metrics;
  const double end = sim.outcome().end_time;
  const size_t t_col = log.column("t"), u_col = log.column("u");
  Summary out;

  for (const Channel& ch : sim.channels()) {
    ChannelMetrics cm{ch.name, ch.unit, ch.amplitude};
    double sum = 0;
    long count = 0;
    for (size_t r = 0; r < log.rows(); ++r) {
      if (log.at(r, t_col) < m.transient) continue;
      const double e = log.at(r, ch.true_column) - log.at(r, ch.reference_column);
      sum += e * e, ++count;
      cm.max_abs = std::max(cm.max_abs, std::abs(e));
    }
    cm.rms = count ? std::sqrt(sum / count) : std::nan("");
    cm.rms_fraction = ch.amplitude > 0 ? cm.rms / ch.amplitude : 0;
    if (ch.amplitude > 0)
      out.worst_rms_fraction = std::max(out.worst_rms_fraction, cm.rms_fraction);
    out.channels.push_back(cm);
  }

  const double gravity = sim.true_theta_initial()(sim.true_theta_initial().size() - 1);
  for (const PayloadEvent& ev : s.events) {
    EventMetrics em;
    em.time = ev.time, em.mass = ev.mass, em.expected_delta = ev.mass * gravity;
    em.thrust_before = mean_over(log, t_col, u_col, ev.time - m.thrust_window, ev.time);
    em.thrust_after = mean_over(log, t_col, u_col, ev.time - m.thrust_window + m.thrust_lag,
                                ev.time + m.thrust_lag);
    em.thrust_delta = em.thrust_after - em.thrust_before;
    for (const Channel& ch : sim.channels()) {
      ChannelEventMetrics ce;
      ce.name = ch.name;
      const double tol = m.tolerance * ch.amplitude;
      double last_out = -1, sum = 0, sum2 = 0, sum_before = 0;
      long count = 0, count_before = 0, samples = 0, outside = 0;
      for (size_t r = 0; r < log.rows(); ++r) {
        const double t = log.at(r, t_col);
        const double e = log.at(r, ch.true_column) - log.at(r, ch.reference_column);
        if (t < ev.time) {
          if (t >= m.transient) sum_before += e, ++count_before;
          continue;
        }
        ++samples;
        if (t <= ev.time + m.recovery_limit && std::abs(e) > std::abs(ce.worst))
          ce.worst = e, ce.worst_time = t;
        if (std::abs(e) > tol) {
          last_out = t, ++outside;
          if (t <= ev.time + m.recovery_limit) ce.disturbed = true;
        }
        if (t >= ev.time + m.recovery_limit) sum += e, sum2 += e * e, ++count;
      }
      ce.outside_fraction = samples ? static_cast<double>(outside) / samples : 0;
      ce.mean_before = count_before ? sum_before / count_before : std::nan("");
      ce.recovery_time = last_out < 0 ? 0 : last_out - ev.time;
      ce.recovered = last_out < end - 1e-9 && ch.amplitude > 0;
      ce.within_limit = ce.recovered && ce.recovery_time <= m.recovery_limit;
      ce.mean_after = count ? sum / count : std::nan("");
      ce.rms_after = count ? std::sqrt(sum2 / count) : std::nan("");
      em.channels.push_back(ce);
    }
    out.events.push_back(em);
  }
  if (sim.servo()) out.visual_servo = visual_servo_metrics(sim);
  out.limits = limits_metrics(sim);
  return out;
}

std::string summary_json(const Simulation& sim, const Summary& summary, double wall_seconds) {
  using io::Json;
  const Scenario& s = sim.scenario();
  const Outcome& o = sim.outcome();
  auto list = [](const Eigen::VectorXd& v) {
    Json a = Json::array();
    for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v(i));
    return a;
  };
  Json j;
  j["scenario"] = s.name;
  j["file"] = s.file;
  j["model"] = s.model;
  j["integral_terms"] = s.integral;
  // What ran differently from the paper (sim/deviations.cpp), with the justification's file.
  Json deviations = Json::array();
  for (const ActiveDeviation& d : active_deviations(s))
    deviations.push_back({{"id", d.id}, {"what", d.what}, {"justification", d.link}});
  j["deviations_from_paper"] = deviations;
  const runtime::Gains& gains = sim.controller().gains();
  j["gains"] = {{"preset", s.gains_preset},
                {"k1", gains.outer.k1},
                {"alpha1", gains.outer.alpha1},
                {"k2", gains.outer.k2},
                {"alpha2", gains.outer.alpha2},
                {"K_r", list(gains.inner.K_r)},
                {"alpha_r", list(gains.inner.alpha_r)}};
  j["rates"] = {{"control_hz", s.control_rate},
                {"camera_hz", s.camera_rate},
                {"plant_substeps", s.plant_substeps},
                {"integrator", "RK4, input held over the control period"}};
  // The base the plant integrated on; on the quaternion base the largest correction of |q_WB|
  // the per-step renormalisation made (sim/plant.hpp).
  j["plant"] = {{"base", s.plant_base},
                {"model", s.plant_name()},
                {"quaternion_drift", sim.plant().quaternion_drift()}};
  if (!s.plant_model_library.empty()) j["plant"]["model_library"] = s.plant_model_library;
  const std::uint64_t* seeds = sim.sensors().stream_seeds();
  j["seeds"] = {{"scenario", s.seed},
                {"noise", s.noise_seed()},
                {"noise_streams", {seeds[0], seeds[1], seeds[2], seeds[3], seeds[4]}},
                {"model_error", s.model_error_seed()}};
  j["noise_sd"] = {{"attitude_rad", s.noise.attitude},
                   {"angular_velocity_rad_s", s.noise.angular_velocity},
                   {"velocity_m_s", s.noise.velocity},
                   {"joint_angle_rad", s.noise.joint_angle},
                   {"joint_rate_rad_s", s.noise.joint_rate}};
  Json bodies = Json::array();
  const auto& f = sim.model_error_factors();
  for (size_t b = 0; b < f.size(); ++b)
    bodies.push_back(
        {{"body", b}, {"mass", f[b].mass}, {"com", f[b].com}, {"inertia", f[b].inertia}});
  // The bodies' masses (the initial plant carries no payload yet).
  const runtime::Model& model = sim.controller().model();
  const double m_true = runtime::bodies_mass(model.kernels(), sim.true_theta_initial());
  const KinematicError& ke = s.kinematic_error;
  j["kinematic_model_error"] = {
      {"camera_position_m",
       {ke.camera_position.x(), ke.camera_position.y(), ke.camera_position.z()}},
      {"camera_rpy_rad", {ke.camera_rpy.x(), ke.camera_rpy.y(), ke.camera_rpy.z()}},
      {"joint_offsets_rad", list(ke.joint_offsets)},
      {"geometry",
       s.plant_model_library.empty()
           ? std::string("the plant's link lengths, joint axes and part points are the "
                         "controllers' model's (compiled into the kernels)")
           : fmt::format("the plant's kernels are '{}' from {} (their link lengths, joint axes "
                         "and part points against the controllers' '{}')",
                         s.plant_model, s.plant_model_library, s.model)}};
  j["model_error"] = {{"fraction", s.model_error},
                      {"bodies", bodies},
                      {"total_mass_true_kg", m_true},
                      {"total_mass_controller_kg", sim.controller().model().total_mass()}};
  j["outcome"] = {
      {"finished", true},     {"diverged", o.diverged},   {"interrupted", o.interrupted},
      {"message", o.message}, {"end_time_s", o.end_time}, {"duration_s", s.duration}};
  Json channels = Json::array();
  for (const ChannelMetrics& c : summary.channels)
    channels.push_back({{"channel", c.name},
                        {"unit", c.unit},
                        {"amplitude", c.amplitude},
                        {"rms", c.rms},
                        {"rms_fraction_of_amplitude", c.rms_fraction},
                        {"max_abs", c.max_abs}});
  j["rms_after_transient"] = {{"transient_s", s.metrics.transient},
                              {"worst_fraction", summary.worst_rms_fraction},
                              {"channels", channels}};
  Json events = Json::array();
  for (const EventMetrics& ev : summary.events) {
    Json event_channels = Json::array();
    for (const ChannelEventMetrics& c : ev.channels)
      event_channels.push_back({{"channel", c.name},
                                {"worst_deviation", c.worst},
                                {"worst_time_s", c.worst_time},
                                {"recovery_time_s", c.recovery_time},
                                {"recovered", c.recovered},
                                {"recovered_within_limit", c.within_limit},
                                {"mean_error_after", c.mean_after},
                                {"rms_error_after", c.rms_after},
                                {"disturbed", c.disturbed},
                                {"outside_fraction_after", c.outside_fraction},
                                {"mean_error_before", c.mean_before}});
    const double w = s.metrics.thrust_window, lag = s.metrics.thrust_lag;
    events.push_back(
        {{"time_s", ev.time},
         {"payload_kg", ev.mass},
         {"tolerance_fraction", s.metrics.tolerance},
         {"recovery_limit_s", s.metrics.recovery_limit},
         {"thrust_before_N", ev.thrust_before},
         {"thrust_after_N", ev.thrust_after},
         {"thrust_delta_N", ev.thrust_delta},
         {"expected_delta_N", ev.expected_delta},
         {"thrust_windows_s", {{ev.time - w, ev.time}, {ev.time - w + lag, ev.time + lag}}},
         {"channels", event_channels}});
  }
  j["events"] = events;
  if (summary.visual_servo) {
    const VisualServoMetrics& v = *summary.visual_servo;
    const VisualServoScenario& vs = s.visual_servo;
    Json targets = Json::array();
    for (Eigen::Index i = 0; i < vs.target.cols(); ++i)
      targets.push_back({vs.target(0, i), vs.target(1, i), vs.target(2, i)});
    Json joints = Json::array();
    for (const JointRange& r : v.joints)
      joints.push_back({{"min", r.min},
                        {"max", r.max},
                        {"lower", r.lower},
                        {"upper", r.upper},
                        {"within", r.within}});
    Json vj;
    vj["servo_start_s"] = v.servo_start;
    vj["initial_distance_m"] = v.initial_distance;
    vj["initial_depth_m"] = v.initial_depth;
    vj["target_points_W"] = targets;
    vj["camera"] = {{"fx", vs.camera.fx}, {"fy", vs.camera.fy},       {"cx", vs.camera.cx},
                    {"cy", vs.camera.cy}, {"width", vs.camera.width}, {"height", vs.camera.height}};
    vj["noise_sd"] = {{"image_normalised", vs.noise.image}, {"depth_m", vs.noise.depth}};
    vj["camera_seeds"] = {sim.camera()->image_seed(), sim.camera()->depth_seed()};
    vj["error_norm_start"] = v.error_norm_start;
    vj["error_norm_end"] = v.error_norm_end;
    vj["error3d_start_m"] = v.error3d_start;
    vj["error3d_end_m"] = v.error3d_end;
    vj["tolerance_m"] = v.tolerance;
    vj["time_to_tolerance_s"] = v.time_to_tolerance;
    vj["final_window_s"] = v.final_window;
    vj["rms3d_final_window_m"] = v.rms3d_final;
    vj["reached"] = v.reached;
    vj["weights"] = {{"uav_start", v.uav_weight_start},
                     {"arm_start", v.arm_weight_start},
                     {"uav_end", v.uav_weight_end},
                     {"arm_end", v.arm_weight_end}};
    vj["thrust_range_N"] = {v.thrust_min, v.thrust_max};
    vj["max_tilt_deg"] = v.max_tilt_deg;
    vj["joints_rad"] = joints;
    vj["joints_within_limits"] = v.joints_within_limits;
    vj["smoothness"] = {{"thrust_total_variation_N_per_s", v.thrust_variation},
                        {"torque_total_variation_Nm_per_s", v.torque_variation},
                        {"velocity_reference_total_variation_m_per_s2", v.reference_variation}};
    vj["frames"] = v.frames;
    vj["frames_with_lost_points"] = v.frames_with_lost_points;
    vj["max_condition"] = v.max_condition;
    vj["saturated_share"] = v.saturated_share;
    vj["max_weight_step"] = v.max_weight_step;
    j["visual_servo"] = vj;
  }
  {
    const LimitsMetrics& l = summary.limits;
    Json joints = Json::array(), rotors = Json::array();
    for (const JointLimitMetrics& m : l.joints)
      joints.push_back({{"joint", m.name},
                        {"lower_rad", m.lower},
                        {"upper_rad", m.upper},
                        {"velocity_rad_s", m.velocity},
                        {"effort_Nm", m.effort},
                        {"time_beyond_position_s", m.beyond_position_s},
                        {"max_beyond_position_rad", m.max_beyond_rad},
                        {"peak_rate_over_limit", m.peak_rate_ratio},
                        {"time_beyond_velocity_s", m.beyond_velocity_s},
                        {"time_at_effort_s", m.at_effort_s},
                        {"peak_torque_over_effort", m.peak_torque_ratio}});
    for (const RotorMetrics& m : l.rotors)
      rotors.push_back({{"position_B_m", {m.position.x(), m.position.y(), m.position.z()}},
                        {"spin", m.spin},
                        {"time_saturated_s", m.saturated_s},
                        {"demand_range_N", {m.min_demand, m.max_demand}}});
    j["physical_limits"] = {
        {"enforced", l.enforced},
        {"stops", "plastic clamp of position and velocity (docs/closed-loop.md)"},
        {"violated", l.violated},
        {"joints_beyond_position", l.joints_beyond_position},
        {"joints_beyond_velocity", l.joints_beyond_velocity},
        {"joints_at_effort", l.joints_at_effort},
        {"stop_impacts", l.stop_impacts},
        {"velocity_clamps", l.velocity_clamps},
        {"stop_energy_loss_J", l.stop_energy_loss},
        {"joints", joints},
        {"rotors",
         {{"layout", l.layout},
          {"max_thrust_N", l.max_thrust},
          {"drag_to_thrust_m", l.drag_to_thrust},
          {"time_any_saturated_s", l.rotors_saturated_s},
          {"rotors", rotors}}}};
  }
  j["timing"] = {{"steps", sim.steps()},
                 {"wall_s", wall_seconds},
                 {"real_time_factor", wall_seconds > 0 ? o.end_time / wall_seconds : std::nan("")}};
  return io::to_text(j);
}

std::string unfinished_summary_json(const Simulation& sim) {
  using io::Json;
  const Scenario& s = sim.scenario();
  Json j;
  j["scenario"] = s.name;
  j["file"] = s.file;
  j["model"] = s.model;
  j["outcome"] = {
      {"finished", false},
      {"diverged", false},
      {"interrupted", true},
      {"message",
       "the run has not finished: this summary is written as it starts and replaced as it ends; "
       "found after the run, the run was stopped (killed, or the disk full) and log.csv.partial "
       "holds its rows up to the last block written"},
      {"end_time_s", nullptr},
      {"duration_s", s.duration}};
  j["log"] = "log.csv.partial";
  return io::to_text(j);
}

}  // namespace ars::sim

#include "sim/metrics.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace ars::sim {

std::string json_number(double x) { return std::isfinite(x) ? fmt::format("{:.9g}", x) : "null"; }

namespace {

std::string num(double x) { return json_number(x); }

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out + "\"";
}

// Mean of column c over rows with t in [t0, t1).
double mean_over(const Log& log, size_t c, double t0, double t1) {
  double sum = 0;
  long count = 0;
  for (size_t r = 0; r < log.rows(); ++r) {
    const double t = log.at(r, 0);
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
  const size_t t_col = 0, e_col = log.column("e_norm [1]"), max_col = log.column("err3d_max [m]"),
               u_col = log.column("u [N]"), sat_col = log.column("saturation [1]"),
               cond_col = log.column("condition_JW [1]"), roll_col = log.column("roll [rad]"),
               pitch_col = log.column("pitch [rad]"), p_col = log.column("p_x_W [m]"),
               vref_col = log.column("v_ref_x_W [m/s]"), wq_col = log.column("W_q1 [1]"),
               wv_col = log.column("W_v_x_S [1]"), err_col = log.column("err3d_1 [m]"),
               q_col = log.column("q_1 [rad]"), tau_col = log.column("tau_1 [N m]");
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
      out.joints[j].min = std::min(out.joints[j].min, log.at(r, q_col + j));
      out.joints[j].max = std::max(out.joints[j].max, log.at(r, q_col + j));
    }
    if (t < v.warmup - 1e-9) continue;
    if (!started) {
      started = true;
      const Eigen::Vector3d p(log.at(r, p_col), log.at(r, p_col + 1), log.at(r, p_col + 2));
      out.initial_distance = (p - centroid).norm();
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
    if (log.at(r, max_col) >= v.tolerance) last_above = t;
    double wu = 0, wa = 0;
    for (int k = 0; k < 4; ++k) wu += log.at(r, wv_col + k) / 4;
    for (int j = 0; j < n; ++j) wa += log.at(r, wq_col + j) / n;
    if (t < v.warmup + 1) wu0 += wu, wa0 += wa, ++c0;
    if (t >= end - v.final_window) {
      wu1 += wu, wa1 += wa, ++c1;
      for (int i = 0; i < m; ++i) sum3d += log.at(r, err_col + i) * log.at(r, err_col + i), ++n3d;
    }
    if (r > 0 && log.at(r - 1, t_col) >= v.warmup - 1e-9) {
      out.thrust_variation += std::abs(u - log.at(r - 1, u_col));
      for (int j = 0; j < n; ++j)
        out.torque_variation += std::abs(log.at(r, tau_col + j) - log.at(r - 1, tau_col + j));
      Eigen::Vector3d dv;
      for (int k = 0; k < 3; ++k) dv(k) = log.at(r, vref_col + k) - log.at(r - 1, vref_col + k);
      out.reference_variation += dv.norm();
    }
  }
  const double T = std::max(1e-9, end - v.warmup);
  out.thrust_variation /= T, out.torque_variation /= T, out.reference_variation /= T;
  if (log.rows() > 0) {
    out.error_norm_end = log.at(log.rows() - 1, e_col);
    out.error3d_end = log.at(log.rows() - 1, max_col);
  }
  out.time_to_tolerance = last_above < 0 ? 0 : (last_above < end - 1e-9 ? last_above - v.warmup : std::nan(""));
  out.rms3d_final = n3d ? std::sqrt(sum3d / n3d) : std::nan("");
  out.reached = !sim.outcome().diverged && out.rms3d_final < v.tolerance;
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

}  // namespace

Summary compute_summary(const Simulation& sim) {
  const Log& log = sim.log();
  const Scenario& s = sim.scenario();
  const MetricsOptions& m = s.metrics;
  const double end = sim.outcome().end_time;
  Summary out;

  for (const Channel& ch : sim.channels()) {
    ChannelMetrics cm{ch.name, ch.unit, ch.amplitude};
    double sum = 0;
    long count = 0;
    for (size_t r = 0; r < log.rows(); ++r) {
      if (log.at(r, 0) < m.transient) continue;
      const double e = log.at(r, ch.true_column) - log.at(r, ch.reference_column);
      sum += e * e, ++count;
      cm.max_abs = std::max(cm.max_abs, std::abs(e));
    }
    cm.rms = count ? std::sqrt(sum / count) : std::nan("");
    cm.rms_fraction = ch.amplitude > 0 ? cm.rms / ch.amplitude : 0;
    if (ch.amplitude > 0) out.worst_rms_fraction = std::max(out.worst_rms_fraction, cm.rms_fraction);
    out.channels.push_back(cm);
  }

  const size_t u_col = log.column("u [N]");
  const double gravity = sim.true_theta_initial()(sim.true_theta_initial().size() - 1);
  for (const PayloadEvent& ev : s.events) {
    EventMetrics em;
    em.time = ev.time, em.mass = ev.mass, em.expected_delta = ev.mass * gravity;
    em.thrust_before = mean_over(log, u_col, ev.time - m.thrust_window, ev.time);
    em.thrust_after = mean_over(log, u_col, ev.time - m.thrust_window + m.thrust_lag,
                                ev.time + m.thrust_lag);
    em.thrust_delta = em.thrust_after - em.thrust_before;
    for (const Channel& ch : sim.channels()) {
      ChannelEventMetrics ce;
      ce.name = ch.name;
      const double tol = m.tolerance * ch.amplitude;
      double last_out = -1, sum = 0, sum2 = 0;
      long count = 0;
      for (size_t r = 0; r < log.rows(); ++r) {
        const double t = log.at(r, 0);
        if (t < ev.time) continue;
        const double e = log.at(r, ch.true_column) - log.at(r, ch.reference_column);
        if (t <= ev.time + m.recovery_limit && std::abs(e) > std::abs(ce.worst))
          ce.worst = e, ce.worst_time = t;
        if (std::abs(e) > tol) last_out = t;
        if (t >= ev.time + m.recovery_limit) sum += e, sum2 += e * e, ++count;
      }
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
  return out;
}

std::string summary_json(const Simulation& sim, const Summary& summary, double wall_seconds) {
  const Scenario& s = sim.scenario();
  const Outcome& o = sim.outcome();
  std::string j = "{\n";
  j += fmt::format("  \"scenario\": {},\n  \"file\": {},\n  \"model\": {},\n", quoted(s.name),
                   quoted(s.file), quoted(s.model));
  j += fmt::format("  \"integral_terms\": {},\n", s.integral ? "true" : "false");
  j += fmt::format("  \"gains\": {{\"preset\": {}, \"k1\": {}, \"alpha1\": {}, \"k2\": {}, "
                   "\"alpha2\": {}, \"K_r\": [",
                   quoted(s.gains_preset), num(sim.controller().gains().outer.k1),
                   num(sim.controller().gains().outer.alpha1),
                   num(sim.controller().gains().outer.k2),
                   num(sim.controller().gains().outer.alpha2));
  const auto& g = sim.controller().gains().inner;
  for (Eigen::Index i = 0; i < g.K_r.size(); ++i) j += (i ? ", " : "") + num(g.K_r(i));
  j += "], \"alpha_r\": [";
  for (Eigen::Index i = 0; i < g.alpha_r.size(); ++i) j += (i ? ", " : "") + num(g.alpha_r(i));
  j += "]},\n";
  j += fmt::format("  \"rates\": {{\"control_hz\": {}, \"camera_hz\": {}, \"plant_substeps\": {}, "
                   "\"integrator\": \"RK4, input held over the control period\"}},\n",
                   num(s.control_rate), num(s.camera_rate), s.plant_substeps);
  const std::uint64_t* seeds = sim.sensors().stream_seeds();
  j += fmt::format("  \"seeds\": {{\"scenario\": {}, \"noise\": {}, \"noise_streams\": [{}, {}, {}, "
                   "{}, {}], \"model_error\": {}}},\n",
                   s.seed, s.noise_seed(), seeds[0], seeds[1], seeds[2], seeds[3], seeds[4],
                   s.model_error_seed());
  j += fmt::format("  \"noise_sd\": {{\"attitude_rad\": {}, \"angular_velocity_rad_s\": {}, "
                   "\"velocity_m_s\": {}, \"joint_angle_rad\": {}, \"joint_rate_rad_s\": {}}},\n",
                   num(s.noise.attitude), num(s.noise.angular_velocity), num(s.noise.velocity),
                   num(s.noise.joint_angle), num(s.noise.joint_rate));
  j += fmt::format("  \"model_error\": {{\"fraction\": {}, \"bodies\": [", num(s.model_error));
  const auto& f = sim.model_error_factors();
  for (size_t b = 0; b < f.size(); ++b)
    j += fmt::format("{}{{\"body\": {}, \"mass\": {}, \"com\": {}, \"inertia\": {}}}",
                     b ? ", " : "", b, num(f[b].mass), num(f[b].com), num(f[b].inertia));
  // The bodies' masses (the initial plant carries no payload yet).
  const runtime::Model& model = sim.controller().model();
  const double m_true = runtime::bodies_mass(model.kernels(), sim.true_theta_initial());
  j += fmt::format("], \"total_mass_true_kg\": {}, \"total_mass_controller_kg\": {}}},\n",
                   num(m_true), num(sim.controller().model().total_mass()));
  j += fmt::format("  \"outcome\": {{\"diverged\": {}, \"message\": {}, \"end_time_s\": {}, "
                   "\"duration_s\": {}}},\n",
                   o.diverged ? "true" : "false", quoted(o.message), num(o.end_time),
                   num(s.duration));
  j += fmt::format("  \"rms_after_transient\": {{\"transient_s\": {}, \"worst_fraction\": {}, "
                   "\"channels\": [\n",
                   num(s.metrics.transient), num(summary.worst_rms_fraction));
  for (size_t i = 0; i < summary.channels.size(); ++i) {
    const ChannelMetrics& c = summary.channels[i];
    j += fmt::format("    {{\"channel\": {}, \"unit\": {}, \"amplitude\": {}, \"rms\": {}, "
                     "\"rms_fraction_of_amplitude\": {}, \"max_abs\": {}}}{}\n",
                     quoted(c.name), quoted(c.unit), num(c.amplitude), num(c.rms),
                     num(c.rms_fraction), num(c.max_abs),
                     i + 1 < summary.channels.size() ? "," : "");
  }
  j += "  ]},\n  \"events\": [";
  for (size_t e = 0; e < summary.events.size(); ++e) {
    const EventMetrics& ev = summary.events[e];
    j += fmt::format("{}\n    {{\"time_s\": {}, \"payload_kg\": {}, \"tolerance_fraction\": {}, "
                     "\"recovery_limit_s\": {},\n     \"thrust_before_N\": {}, \"thrust_after_N\": "
                     "{}, \"thrust_delta_N\": {}, \"expected_delta_N\": {},\n     \"thrust_windows_s\": "
                     "[[{}, {}], [{}, {}]],\n     \"channels\": [\n",
                     e ? "," : "", num(ev.time), num(ev.mass), num(s.metrics.tolerance),
                     num(s.metrics.recovery_limit), num(ev.thrust_before), num(ev.thrust_after),
                     num(ev.thrust_delta), num(ev.expected_delta),
                     num(ev.time - s.metrics.thrust_window), num(ev.time),
                     num(ev.time - s.metrics.thrust_window + s.metrics.thrust_lag),
                     num(ev.time + s.metrics.thrust_lag));
    for (size_t i = 0; i < ev.channels.size(); ++i) {
      const ChannelEventMetrics& c = ev.channels[i];
      j += fmt::format("      {{\"channel\": {}, \"worst_deviation\": {}, \"worst_time_s\": {}, "
                       "\"recovery_time_s\": {}, \"recovered\": {}, \"recovered_within_limit\": {}, "
                       "\"mean_error_after\": {}, \"rms_error_after\": {}}}{}\n",
                       quoted(c.name), num(c.worst), num(c.worst_time), num(c.recovery_time),
                       c.recovered ? "true" : "false", c.within_limit ? "true" : "false",
                       num(c.mean_after), num(c.rms_after), i + 1 < ev.channels.size() ? "," : "");
    }
    j += "    ]}";
  }
  j += summary.events.empty() ? "],\n" : "\n  ],\n";
  if (summary.visual_servo) {
    const VisualServoMetrics& v = *summary.visual_servo;
    const VisualServoScenario& vs = s.visual_servo;
    j += "  \"visual_servo\": {\n";
    j += fmt::format("    \"servo_start_s\": {}, \"initial_distance_m\": {}, \"target_points_W\": [",
                     num(v.servo_start), num(v.initial_distance));
    for (Eigen::Index i = 0; i < vs.target.cols(); ++i)
      j += fmt::format("{}[{}, {}, {}]", i ? ", " : "", num(vs.target(0, i)), num(vs.target(1, i)),
                       num(vs.target(2, i)));
    j += "],\n";
    j += fmt::format("    \"camera\": {{\"fx\": {}, \"fy\": {}, \"cx\": {}, \"cy\": {}, \"width\": {}, "
                     "\"height\": {}}}, \"noise_sd\": {{\"image_normalised\": {}, \"depth_m\": {}}},\n"
                     "    \"camera_seeds\": [{}, {}],\n",
                     num(vs.camera.fx), num(vs.camera.fy), num(vs.camera.cx), num(vs.camera.cy),
                     num(vs.camera.width), num(vs.camera.height), num(vs.noise.image),
                     num(vs.noise.depth), sim.camera()->image_seed(), sim.camera()->depth_seed());
    j += fmt::format("    \"error_norm_start\": {}, \"error_norm_end\": {},\n", num(v.error_norm_start),
                     num(v.error_norm_end));
    j += fmt::format("    \"error3d_start_m\": {}, \"error3d_end_m\": {}, \"tolerance_m\": {}, "
                     "\"time_to_tolerance_s\": {},\n",
                     num(v.error3d_start), num(v.error3d_end), num(v.tolerance),
                     num(v.time_to_tolerance));
    j += fmt::format("    \"final_window_s\": {}, \"rms3d_final_window_m\": {}, \"reached\": {},\n",
                     num(v.final_window), num(v.rms3d_final), v.reached ? "true" : "false");
    j += fmt::format("    \"weights\": {{\"uav_start\": {}, \"arm_start\": {}, \"uav_end\": {}, "
                     "\"arm_end\": {}}},\n",
                     num(v.uav_weight_start), num(v.arm_weight_start), num(v.uav_weight_end),
                     num(v.arm_weight_end));
    j += fmt::format("    \"thrust_range_N\": [{}, {}], \"max_tilt_deg\": {},\n", num(v.thrust_min),
                     num(v.thrust_max), num(v.max_tilt_deg));
    j += "    \"joints_rad\": [";
    for (size_t i = 0; i < v.joints.size(); ++i)
      j += fmt::format("{}{{\"min\": {}, \"max\": {}, \"lower\": {}, \"upper\": {}, \"within\": {}}}",
                       i ? ", " : "", num(v.joints[i].min), num(v.joints[i].max),
                       num(v.joints[i].lower), num(v.joints[i].upper),
                       v.joints[i].within ? "true" : "false");
    j += fmt::format("], \"joints_within_limits\": {},\n", v.joints_within_limits ? "true" : "false");
    j += fmt::format("    \"smoothness\": {{\"thrust_total_variation_N_per_s\": {}, "
                     "\"torque_total_variation_Nm_per_s\": {}, "
                     "\"velocity_reference_total_variation_m_per_s2\": {}}},\n",
                     num(v.thrust_variation), num(v.torque_variation), num(v.reference_variation));
    j += fmt::format("    \"frames\": {}, \"frames_with_lost_points\": {}, \"max_condition\": {}, "
                     "\"saturated_share\": {}\n  }},\n",
                     v.frames, v.frames_with_lost_points, num(v.max_condition),
                     num(v.saturated_share));
  }
  j += fmt::format("  \"timing\": {{\"steps\": {}, \"wall_s\": {}, \"real_time_factor\": {}}}\n}}\n",
                   sim.steps(), num(wall_seconds),
                   num(wall_seconds > 0 ? o.end_time / wall_seconds : std::nan("")));
  return j;
}

}  // namespace ars::sim

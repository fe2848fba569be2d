#include "sim/metrics.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace ars::sim {
namespace {

// A JSON number (null when not finite).
std::string num(double x) { return std::isfinite(x) ? fmt::format("{:.9g}", x) : "null"; }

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
  const double m_true = [&] {
    double m = 0;
    for (int b = 0; b <= sim.controller().model().num_joints(); ++b)
      m += sim.true_theta_initial()(10 * b);
    return m;
  }();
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
  j += fmt::format("  \"timing\": {{\"steps\": {}, \"wall_s\": {}, \"real_time_factor\": {}}}\n}}\n",
                   sim.steps(), num(wall_seconds),
                   num(wall_seconds > 0 ? o.end_time / wall_seconds : std::nan("")));
  return j;
}

}  // namespace ars::sim

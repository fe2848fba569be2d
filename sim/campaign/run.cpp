#include "sim/campaign/run.hpp"

#include "sim/simulation.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <cstdlib>

namespace ars::campaign {

namespace {

// The run against the physical limits (sim/metrics.hpp, LimitsMetrics): per joint and rotor.
void limit_metrics(const sim::LimitsMetrics& l, std::vector<std::pair<std::string, double>>& m) {
  m.emplace_back("limits_violated", l.violated ? 1 : 0);
  m.emplace_back("joints_beyond_position", l.joints_beyond_position);
  for (const sim::JointLimitMetrics& j : l.joints) {
    m.emplace_back(j.name + "_beyond_position_s", j.beyond_position_s);
    m.emplace_back(j.name + "_peak_rate_over_limit", j.peak_rate_ratio);
    m.emplace_back(j.name + "_at_effort_s", j.at_effort_s);
  }
  m.emplace_back("rotors_saturated_s", l.rotors_saturated_s);
  for (size_t i = 0; i < l.rotors.size(); ++i)
    m.emplace_back(fmt::format("rotor{}_saturated_s", i + 1), l.rotors[i].saturated_s);
}

}  // namespace

std::vector<std::pair<std::string, double>> run_metrics(const sim::Summary& summary,
                                                        const sim::Outcome& outcome) {
  std::vector<std::pair<std::string, double>> m;
  m.emplace_back("diverged", outcome.diverged ? 1 : 0);
  m.emplace_back("end_time_s", outcome.end_time);
  if (const auto& v = summary.visual_servo) {
    m.emplace_back("rms3d_final_m", v->rms3d_final);
    m.emplace_back("error3d_end_m", v->error3d_end);
    m.emplace_back("time_to_tolerance_s", v->time_to_tolerance);
    m.emplace_back("error_norm_end", v->error_norm_end);
    m.emplace_back("thrust_min_N", v->thrust_min);
    m.emplace_back("thrust_max_N", v->thrust_max);
    m.emplace_back("max_tilt_deg", v->max_tilt_deg);
    m.emplace_back("joints_within_limits", v->joints_within_limits ? 1 : 0);
    m.emplace_back("frames_with_lost_points", static_cast<double>(v->frames_with_lost_points));
    m.emplace_back("thrust_variation_N_s", v->thrust_variation);
    m.emplace_back("torque_variation_Nm_s", v->torque_variation);
    m.emplace_back("max_condition", v->max_condition);
    m.emplace_back("saturated_share", v->saturated_share);
    m.emplace_back("initial_depth_m", v->initial_depth);
    m.emplace_back("max_weight_step", v->max_weight_step);
    limit_metrics(summary.limits, m);
    return m;
  }
  m.emplace_back("worst_rms_fraction", summary.worst_rms_fraction);
  for (const sim::ChannelMetrics& c : summary.channels) {
    m.emplace_back("rms_" + c.name, c.rms);
    m.emplace_back("rms_fraction_" + c.name, c.rms_fraction);
  }
  for (size_t k = 0; k < summary.events.size(); ++k) {
    const sim::EventMetrics& e = summary.events[k];
    m.emplace_back(fmt::format("event{}_thrust_delta_N", k), e.thrust_delta);
    for (const sim::ChannelEventMetrics& c : e.channels) {
      m.emplace_back(fmt::format("event{}_{}_worst", k, c.name), c.worst);
      m.emplace_back(fmt::format("event{}_{}_recovery_s", k, c.name), c.recovery_time);
      m.emplace_back(fmt::format("event{}_{}_offset", k, c.name), c.mean_after);
    }
  }
  limit_metrics(summary.limits, m);
  return m;
}

std::vector<std::string> metric_names(const sim::Scenario& scenario) {
  sim::Scenario probe = scenario;
  probe.duration = 1 / probe.control_rate;  // one step: the structure, not the values
  sim::Simulation sim(probe);
  sim.run();
  std::vector<std::string> names;
  for (const auto& [name, value] : run_metrics(sim::compute_summary(sim), sim.outcome()))
    names.push_back(name);
  return names;
}

RunRecord run_one(const Campaign& campaign, std::size_t run) {
  const sim::Scenario s = campaign.scenario_of(run);
  sim::Simulation sim(s);
  const sim::Outcome outcome = sim.run();
  const auto metrics = run_metrics(sim::compute_summary(sim), outcome);
  if (metrics.size() != campaign.metrics.size())
    throw CampaignError(fmt::format("run {}: expected {} metrics, found {}", run,
                                    campaign.metrics.size(), metrics.size()));
  RunRecord r;
  r.seed = s.seed;
  r.diverged = outcome.diverged;
  r.message = outcome.message;
  r.values.reserve(metrics.size());
  for (const auto& [name, value] : metrics) r.values.push_back(value);
  r.passed = !r.diverged;
  for (const Condition& c : campaign.criterion.conditions)
    for (size_t i = 0; i < campaign.metrics.size(); ++i)
      if (campaign.metrics[i] == c.metric) r.passed = r.passed && c.holds(r.values[i]);
  return r;
}

std::string to_text(const RunRecord& r) {
  std::string t =
      fmt::format("{}\t{}\t{}\t", r.seed, r.diverged ? "diverged" : "ok", r.passed ? 1 : 0);
  for (size_t i = 0; i < r.values.size(); ++i)
    t += fmt::format("{}{:.17g}", i ? " " : "", r.values[i]);
  std::string msg = r.message;
  for (char& ch : msg)
    if (ch == '\t' || ch == '\n' || ch == '\r') ch = ' ';
  return t + "\t" + msg;
}

RunRecord from_text(const std::string& text, std::size_t metrics) {
  auto bad = [&](const char* what) {
    return CampaignError(
        fmt::format("expected a run record ({}), found '{}'", what, text.substr(0, 80)));
  };
  std::vector<std::string> f;
  size_t at = 0;
  for (int k = 0; k < 4; ++k) {
    const size_t tab = text.find('\t', at);
    if (tab == std::string::npos) throw bad("5 tab-separated fields");
    f.push_back(text.substr(at, tab - at));
    at = tab + 1;
  }
  f.push_back(text.substr(at));
  RunRecord r;
  const auto [p, ec] = std::from_chars(f[0].data(), f[0].data() + f[0].size(), r.seed);
  if (ec != std::errc() || p != f[0].data() + f[0].size()) throw bad("a seed");
  if (f[1] != "ok" && f[1] != "diverged") throw bad("status ok or diverged");
  r.diverged = f[1] == "diverged";
  if (f[2] != "0" && f[2] != "1") throw bad("passed 0 or 1");
  r.passed = f[2] == "1";
  const char* s = f[3].c_str();
  for (size_t i = 0; i < metrics; ++i) {
    char* end = nullptr;
    r.values.push_back(std::strtod(s, &end));  // reads nan and inf too
    if (end == s) throw bad("numbers");
    s = end;
  }
  if (*s != '\0') throw bad("exactly the campaign's metrics");
  r.message = f[4];
  return r;
}

}  // namespace ars::campaign

#include "sim/tune/validation.hpp"

#include "sim/tune/visual_report.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace ars::tune {

sim::Scenario ValidationCondition::apply(const sim::Scenario& s) const {
  sim::Scenario r = s;
  if (payload_mass) {
    double total = 0;
    for (const sim::PayloadEvent& e : r.events) total += e.mass;
    if (total > 0)
      for (sim::PayloadEvent& e : r.events) e.mass *= *payload_mass / total;
  }
  if (model_error) r.model_error = *model_error;
  if (noise) r.noise = *noise;
  return r;
}

std::string FailureCauses::text() const {
  std::vector<std::string> t;
  if (diverged) t.push_back("diverged");
  if (joint_position) t.push_back("joint position");
  if (joint_velocity) t.push_back("joint velocity");
  if (joint_effort) t.push_back("joint effort");
  if (rotor_saturation) t.push_back("rotor saturation");
  if (not_positioned) t.push_back("not positioned");
  return fmt::format("{}", fmt::join(t, ", "));
}

FailureCauses failure_causes(const RunCost& run, double max_rotor_saturation) {
  FailureCauses f;
  f.diverged = run.diverged || !std::isfinite(run.cost);
  f.joint_position = run.limits.joints_beyond_position > 0;
  f.joint_velocity = run.limits.joints_beyond_velocity > 0;
  f.joint_effort = run.limits.joints_at_effort > 0;
  f.rotor_saturation = run.limits.rotors_saturated_s > max_rotor_saturation;
  f.not_positioned = run.visual.present && !run.visual.positioned;
  return f;
}

ValidationStats validation_stats(const std::vector<RunCost>& runs,
                                 const std::vector<std::uint64_t>& seeds,
                                 double max_rotor_saturation) {
  ValidationStats st;
  for (size_t i = 0; i < runs.size(); ++i) {
    ++st.runs;
    const FailureCauses f = failure_causes(runs[i], max_rotor_saturation);
    st.diverged += f.diverged, st.joint_position += f.joint_position;
    st.joint_velocity += f.joint_velocity, st.joint_effort += f.joint_effort;
    st.rotor_saturation += f.rotor_saturation, st.not_positioned += f.not_positioned;
    if (f.any()) {
      ++st.failures;
      st.failed_seeds.push_back(seeds[i]);
      st.failed_causes.push_back(f.text());
    }
    if (!f.diverged) st.costs.push_back(runs[i].cost);
  }
  std::sort(st.costs.begin(), st.costs.end());
  {
    // Seeds by J, a failed run after every run that held (by its J, a diverged one last).
    std::vector<std::pair<std::pair<int, double>, std::uint64_t>> order;
    for (size_t i = 0; i < runs.size(); ++i) {
      const FailureCauses f = failure_causes(runs[i], max_rotor_saturation);
      order.push_back({{f.diverged ? 2
                        : f.any()  ? 1
                                   : 0,
                        f.diverged ? 0.0 : runs[i].cost},
                       seeds[i]});
    }
    std::stable_sort(order.begin(), order.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    for (const auto& o : order) st.ranked_seeds.push_back(o.second);
  }
  auto quantile = [&](double p) {
    if (st.costs.empty()) return std::nan("");
    const double at = p * static_cast<double>(st.costs.size() - 1);
    const size_t lo = static_cast<size_t>(std::floor(at));
    const size_t hi = std::min(lo + 1, st.costs.size() - 1);
    return st.costs[lo] + (at - static_cast<double>(lo)) * (st.costs[hi] - st.costs[lo]);
  };
  st.median = quantile(0.5), st.p90 = quantile(0.9), st.worst = quantile(1.0);
  return st;
}

TimeResponse time_response(const sim::Scenario& scenario, double t0, const std::string& label,
                           bool tuned) {
  sim::Simulation sim(scenario);
  sim.run();
  TimeResponse r;
  r.label = label, r.tuned = tuned, r.seed = scenario.seed;
  r.cost = tracking_cost(sim, t0 < 0 ? scenario.metrics.transient : t0).cost;
  const sim::Log& log = sim.log();
  const size_t t_col = log.column("t");
  const int every = std::max(1, static_cast<int>(std::lround(scenario.control_rate / 100)));
  for (size_t row = 0; row < log.rows(); row += static_cast<size_t>(every)) {
    double sum = 0, vz = 0;
    int count = 0;
    for (const sim::Channel& c : sim.channels()) {
      if (!(c.amplitude > 0)) continue;
      const double e = log.at(row, c.true_column) - log.at(row, c.reference_column);
      if (c.name == "v_z") vz = e;
      sum += (e / c.amplitude) * (e / c.amplitude), ++count;
    }
    r.t.push_back(log.at(row, t_col));
    r.vz_error.push_back(vz);
    r.tracking.push_back(count ? std::sqrt(sum / count) : 0);
  }
  return r;
}

ValidationResult validate(const std::vector<sim::Scenario>& scenarios,
                          const ValidationOptions& options, const GainSet& start,
                          const GainSet& tuned, double t0, int threads, std::FILE* progress,
                          const VisualCostOptions& visual) {
  const auto t_begin = std::chrono::steady_clock::now();
  ValidationResult out;
  for (const ValidationCondition& c : options.conditions) {
    const auto t_c = std::chrono::steady_clock::now();
    std::vector<sim::Scenario> runs;
    std::vector<std::uint64_t> seeds;
    for (const sim::Scenario& s : scenarios)
      for (std::uint64_t seed : options.seeds) {
        sim::Scenario a = c.apply(s);
        a.seed = seed;
        sim::Scenario b = a;
        apply(start, a);
        apply(tuned, b);
        runs.push_back(a), runs.push_back(b);
        seeds.push_back(seed);
      }
    // In chunks, so that a long campaign shows its progress (one line per chunk).
    std::vector<RunCost> costs;
    const size_t chunk = 20;
    for (size_t k = 0; k < runs.size(); k += chunk) {
      const std::vector<sim::Scenario> part(
          runs.begin() + static_cast<long>(k),
          runs.begin() + static_cast<long>(std::min(runs.size(), k + chunk)));
      const std::vector<RunCost> done = simulate_costs(part, t0, threads, visual);
      costs.insert(costs.end(), done.begin(), done.end());
      if (progress && runs.size() > chunk)
        fmt::print(progress, "ars-tune validation '{}': {}/{} runs, {:.1f} s\n", c.name,
                   costs.size(), runs.size(),
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - t_c).count());
    }
    out.simulations += static_cast<long>(costs.size());
    std::vector<RunCost> a, b;
    for (size_t i = 0; i < costs.size(); i += 2) a.push_back(costs[i]), b.push_back(costs[i + 1]);
    ValidationRow row{c.name,
                      validation_stats(a, seeds, options.max_rotor_saturation),
                      validation_stats(b, seeds, options.max_rotor_saturation),
                      a,
                      b,
                      seeds};
    if (progress)
      fmt::print(progress,
                 "ars-tune validation '{}': {} runs per gain set; failures start {} ({} diverged), "
                 "tuned {} ({} diverged); median J start {:.4e}, tuned {:.4e}; {:.1f} s\n",
                 c.name, row.start.runs, row.start.failures, row.start.diverged, row.tuned.failures,
                 row.tuned.diverged, row.start.median, row.tuned.median,
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - t_c).count());
    if (progress) fmt::print(progress, "{}", visual_validation_line(row));
    out.rows.push_back(std::move(row));
  }
  // The nominal condition's best, median and worst runs, simulated again for their time response
  // (velocity-control scenarios: a visual servo tracks no reference channel).
  if (!options.conditions.empty() && !scenarios.empty() && !out.rows.empty() &&
      !scenarios.front().visual_servo.enabled) {
    const ValidationRow& row = out.rows.front();
    for (int which = 0; which < 2; ++which) {
      const ValidationStats& st = which == 0 ? row.start : row.tuned;
      if (st.ranked_seeds.empty()) continue;
      const size_t n = st.ranked_seeds.size();
      const std::pair<const char*, size_t> picks[3] = {
          {"best", 0}, {"median", (n - 1) / 2}, {"worst", n - 1}};
      for (const auto& [label, at] : picks) {
        sim::Scenario s = options.conditions.front().apply(scenarios.front());
        s.seed = st.ranked_seeds[at];
        apply(which == 0 ? start : tuned, s);
        out.responses.push_back(time_response(s, t0, label, which == 1));
        ++out.simulations;
      }
    }
  }
  out.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_begin).count();
  return out;
}

}  // namespace ars::tune

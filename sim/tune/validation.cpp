#include "sim/tune/validation.hpp"

#include <fmt/format.h>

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

ValidationStats validation_stats(const std::vector<RunCost>& runs,
                                 const std::vector<std::uint64_t>& seeds) {
  ValidationStats st;
  for (size_t i = 0; i < runs.size(); ++i) {
    ++st.runs;
    if (runs[i].diverged || !std::isfinite(runs[i].cost)) {
      ++st.failures;
      st.failed_seeds.push_back(seeds[i]);
    } else {
      st.costs.push_back(runs[i].cost);
    }
  }
  std::sort(st.costs.begin(), st.costs.end());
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

ValidationResult validate(const std::vector<sim::Scenario>& scenarios,
                          const ValidationOptions& options, const runtime::Gains& start,
                          const runtime::Gains& tuned, double t0, int threads,
                          std::FILE* progress) {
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
        a.gains = start, a.gains_preset.clear();
        b.gains = tuned, b.gains_preset.clear();
        runs.push_back(a), runs.push_back(b);
        seeds.push_back(seed);
      }
    const std::vector<RunCost> costs = simulate_costs(runs, t0, threads);
    out.simulations += static_cast<long>(costs.size());
    std::vector<RunCost> a, b;
    for (size_t i = 0; i < costs.size(); i += 2) a.push_back(costs[i]), b.push_back(costs[i + 1]);
    ValidationRow row{c.name, validation_stats(a, seeds), validation_stats(b, seeds)};
    if (progress)
      fmt::print(progress,
                 "ars-tune validation '{}': {} runs per gain set; failures start {}, tuned {}; "
                 "median J start {:.4e}, tuned {:.4e}; {:.1f} s\n",
                 c.name, row.start.runs, row.start.failures, row.tuned.failures, row.start.median,
                 row.tuned.median,
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - t_c).count());
    out.rows.push_back(std::move(row));
  }
  out.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_begin).count();
  return out;
}

}  // namespace ars::tune

#include "sim/tune/objective.hpp"

#include "sim/campaign/engine.hpp"
#include "sim/metrics.hpp"
#include "sim/physical_limits.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <memory>
#include <sstream>
#include <stdexcept>

namespace ars::tune {

RunCost tracking_cost(const sim::Simulation& sim, double t0) {
  const sim::Log& log = sim.log();
  RunCost out;
  out.diverged = sim.outcome().diverged;
  out.message = sim.outcome().message;
  out.end_time = sim.outcome().end_time;
  double total = 0;
  const size_t t_col = log.column("t");
  for (const sim::Channel& ch : sim.channels()) {
    if (!(ch.amplitude > 0)) continue;
    // Mean of the squared normalised error over the rows after the transient.
    double sum = 0;
    long count = 0;
    for (size_t r = 0; r < log.rows(); ++r) {
      if (log.at(r, t_col) < t0) continue;
      const double e = (log.at(r, ch.true_column) - log.at(r, ch.reference_column)) / ch.amplitude;
      sum += e * e, ++count;
    }
    const double c = count ? sum / static_cast<double>(count) : std::nan("");
    out.channels.push_back(ch.name);
    out.channel_costs.push_back(c);
    total += c;
  }
  out.cost = out.channels.empty() ? 0 : total / static_cast<double>(out.channels.size());
  // The control effort: squared rates of the thrust and the joint torques, each normalised.
  {
    const size_t u_col = log.column("u");
    const sim::LogGroup& tau = log.group("tau");
    const ars_kernels* k = sim.plant().kernels();
    const sim::JointLimits limits(k);
    double mean_u = 0;
    long rows = 0;
    for (size_t r = 0; r < log.rows(); ++r)
      if (log.at(r, t_col) >= t0) mean_u += std::abs(log.at(r, u_col)), ++rows;
    mean_u = rows ? mean_u / static_cast<double>(rows) : 0;
    double sum_u = 0, sum_tau = 0;
    long steps = 0;
    for (size_t r = 1; r < log.rows(); ++r) {
      if (log.at(r - 1, t_col) < t0) continue;
      const double dt = log.at(r, t_col) - log.at(r - 1, t_col);
      if (!(dt > 0)) continue;
      const double du = (log.at(r, u_col) - log.at(r - 1, u_col)) / dt / (mean_u > 0 ? mean_u : 1);
      sum_u += du * du;
      double s_tau = 0;
      for (size_t j = 0; j < tau.width; ++j) {
        const double e = limits.effort(static_cast<Eigen::Index>(j));
        const double d = (log.at(r, tau[j]) - log.at(r - 1, tau[j])) / dt / (e > 0 ? e : 1);
        s_tau += d * d;
      }
      sum_tau += tau.width ? s_tau / static_cast<double>(tau.width) : 0;
      ++steps;
    }
    out.effort = steps ? (sum_u + sum_tau) / static_cast<double>(steps) : 0;
  }
  if (out.diverged) out.cost = std::nan("");
  return out;
}

RunLimits run_limits(const sim::Simulation& sim) {
  const sim::LimitsMetrics l = sim::compute_summary(sim).limits;
  RunLimits out;
  out.joints_beyond_position = l.joints_beyond_position;
  out.joints_beyond_velocity = l.joints_beyond_velocity;
  out.joints_at_effort = l.joints_at_effort;
  out.rotors_saturated_s = l.rotors_saturated_s;
  for (const sim::JointLimitMetrics& j : l.joints)
    if (std::isfinite(j.peak_rate_ratio))
      out.peak_rate_ratio = std::max(out.peak_rate_ratio, j.peak_rate_ratio);
  return out;
}

RunCost simulate_cost(const sim::Scenario& scenario, double t0, const VisualCostOptions& visual,
                      const std::vector<Spec>& specs) {
  const auto start = std::chrono::steady_clock::now();
  sim::Simulation sim(scenario);
  sim.run();
  const double transient = t0 < 0 ? scenario.metrics.transient : t0;
  RunCost c = tracking_cost(sim, transient);
  c.limits = run_limits(sim);
  c.specs = spec_samples(specs, sim, transient);
  c.visual = visual_run_cost(sim, visual);
  if (c.visual.present) c.cost = c.visual.cost;
  c.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return c;
}

namespace {

// A RunCost as one line of text, numbers with 17 significant digits (read back bit for bit),
// so that the campaign engine can carry it between MPI ranks.
std::string cost_text(const RunCost& c) {
  const RunLimits& l = c.limits;
  std::string t = fmt::format(
      "{:.17g} {} {:.17g} {:.17g} {:.17g} {} {} {} {:.17g} {:.17g} {}", c.cost, c.diverged ? 1 : 0,
      c.end_time, c.wall, c.effort, l.joints_beyond_position, l.joints_beyond_velocity,
      l.joints_at_effort, l.rotors_saturated_s, l.peak_rate_ratio, c.channels.size());
  for (size_t i = 0; i < c.channels.size(); ++i)
    t += fmt::format(" {} {:.17g}", c.channels[i], c.channel_costs[i]);
  t += fmt::format(" {}", c.specs.size());
  for (const SpecSample& s : c.specs) t += fmt::format(" {:.17g} {:.17g}", s.max, s.sum);
  return t + " " + visual_text(c.visual) + "\n" + c.message;
}

RunCost cost_from_text(const std::string& text) {
  const size_t nl = text.find('\n');
  std::istringstream in(text.substr(0, nl));
  RunCost c;
  std::string cost, end, wall, effort, saturated, peak;
  int diverged = 0;
  size_t n = 0;
  RunLimits& l = c.limits;
  in >> cost >> diverged >> end >> wall >> effort >> l.joints_beyond_position >>
      l.joints_beyond_velocity >> l.joints_at_effort >> saturated >> peak >> n;
  l.rotors_saturated_s = std::strtod(saturated.c_str(), nullptr);
  c.effort = std::strtod(effort.c_str(), nullptr);
  l.peak_rate_ratio = std::strtod(peak.c_str(), nullptr);
  c.cost = std::strtod(cost.c_str(), nullptr);  // strtod reads nan, which >> does not
  c.diverged = diverged != 0;
  c.end_time = std::strtod(end.c_str(), nullptr);
  c.wall = std::strtod(wall.c_str(), nullptr);
  for (size_t i = 0; i < n; ++i) {
    std::string name, value;
    in >> name >> value;
    c.channels.push_back(name);
    c.channel_costs.push_back(std::strtod(value.c_str(), nullptr));
  }
  size_t m = 0;
  in >> m;
  for (size_t i = 0; i < m; ++i) {
    std::string mx, sum;
    in >> mx >> sum;
    c.specs.push_back({std::strtod(mx.c_str(), nullptr), std::strtod(sum.c_str(), nullptr)});
  }
  c.visual = visual_from_text(in);
  if (!in) throw std::runtime_error("simulate_costs: a malformed cost record");
  c.message = nl == std::string::npos ? "" : text.substr(nl + 1);
  return c;
}

}  // namespace

std::vector<RunCost> simulate_costs(const std::vector<sim::Scenario>& scenarios, double t0,
                                    int threads, const VisualCostOptions& visual,
                                    const std::vector<Spec>& specs) {
  // The campaign engine: the runs over this process's threads and, under MPI, every rank;
  // each rank gets every cost, in input order, whatever ran where.
  const std::vector<std::string> records = campaign::distribute_all(
      scenarios.size(), threads,
      [&](std::size_t i) { return cost_text(simulate_cost(scenarios[i], t0, visual, specs)); });
  std::vector<RunCost> out;
  out.reserve(records.size());
  for (const std::string& r : records) out.push_back(cost_from_text(r));
  return out;
}

const char* CostOptions::name(Aggregate a) {
  switch (a) {
    case Aggregate::mean:
      return "mean";
    case Aggregate::worst:
      return "worst";
    case Aggregate::cvar:
      return "cvar";
  }
  return "?";
}

double cvar(std::vector<double> costs, double beta) {
  if (costs.empty()) return std::nan("");
  if (!(beta > 0 && beta <= 1)) throw std::invalid_argument("cvar: expected beta in (0, 1]");
  for (double c : costs)
    if (!std::isfinite(c)) return std::nan("");
  std::sort(costs.begin(), costs.end(), std::greater<>());
  const double k = std::max(1.0, beta * static_cast<double>(costs.size()));
  const size_t whole = static_cast<size_t>(std::floor(k));
  double sum = 0;
  for (size_t i = 0; i < whole; ++i) sum += costs[i];
  if (whole < costs.size()) sum += (k - static_cast<double>(whole)) * costs[whole];
  return sum / k;
}

double aggregate(const std::vector<double>& costs, const CostOptions& options) {
  if (costs.empty()) return std::nan("");
  for (double c : costs)
    if (!std::isfinite(c)) return std::nan("");
  switch (options.aggregate) {
    case CostOptions::Aggregate::mean: {
      double s = 0;
      for (double c : costs) s += c;
      return s / static_cast<double>(costs.size());
    }
    case CostOptions::Aggregate::worst:
      return *std::max_element(costs.begin(), costs.end());
    case CostOptions::Aggregate::cvar:
      return cvar(costs, options.cvar_tail);
  }
  return std::nan("");
}

TrackingObjective::TrackingObjective(std::vector<sim::Scenario> runs, double t0, int threads,
                                     std::vector<int> groups, CostOptions options)
    : runs_(std::move(runs)),
      t0_(t0),
      threads_(std::max(1, threads)),
      groups_(std::move(groups)),
      options_(std::move(options)) {
  if (groups_.empty()) groups_.assign(runs_.size(), 0);
  if (groups_.size() != runs_.size())
    throw std::invalid_argument("TrackingObjective: expected one group per run");
  groups_count_ = 0;
  for (int g : groups_) groups_count_ = std::max(groups_count_, g + 1);
  scales_.assign(static_cast<size_t>(groups_count_), 1.0);
  if (!options_.weights.empty() && options_.weights.size() != scales_.size())
    throw std::invalid_argument("TrackingObjective: expected one weight per scenario");
}

double TrackingObjective::combine(const std::vector<RunCost>& costs) const {
  double total = 0, weights = 0;
  for (int g = 0; g < groups_count_; ++g) {
    std::vector<double> c;
    for (size_t r = 0; r < runs_.size(); ++r)
      if (groups_[r] == g) c.push_back(costs[r].cost + options_.effort * costs[r].effort);
    const double w = options_.weights.empty() ? 1.0 : options_.weights[static_cast<size_t>(g)];
    total += w * aggregate(c, options_) / scales_[static_cast<size_t>(g)];
    weights += w;
  }
  return total / weights;
}

std::vector<double> TrackingObjective::normalise_at(const GainSet& start) {
  const std::vector<RunCost> costs = runs(start);
  std::vector<double> out;
  for (int g = 0; g < groups_count_; ++g) {
    std::vector<double> c;
    for (size_t r = 0; r < runs_.size(); ++r)
      if (groups_[r] == g) c.push_back(costs[r].cost + options_.effort * costs[r].effort);
    out.push_back(aggregate(c, options_));
  }
  if (options_.normalise)
    for (size_t g = 0; g < out.size(); ++g)
      scales_[g] = std::isfinite(out[g]) && out[g] > 0 ? out[g] : 1.0;
  return out;
}

std::vector<double> TrackingObjective::operator()(const std::vector<GainSet>& candidates) const {
  std::vector<double> out;
  for (const std::vector<double>& v : evaluate(candidates)) out.push_back(v.front());
  return out;
}

std::vector<SpecSample> TrackingObjective::spec_samples(const std::vector<RunCost>& runs,
                                                        size_t k) const {
  // A run without specification k's sample (it diverged) contributes NaN: the envelope and the
  // maximum are then NaN, an evaluation error.
  std::vector<SpecSample> s;
  for (const RunCost& r : runs)
    s.push_back(k < r.specs.size() ? r.specs[k] : SpecSample{std::nan(""), 0});
  return s;
}

std::vector<double> TrackingObjective::spec_envelopes(const std::vector<RunCost>& runs) const {
  std::vector<double> out;
  for (size_t k = 0; k < options_.specs.size(); ++k)
    out.push_back(spec_envelope(spec_samples(runs, k), options_.specs[k].sharpness));
  return out;
}

std::vector<double> TrackingObjective::spec_maxima(const std::vector<RunCost>& runs) const {
  std::vector<double> out;
  for (size_t k = 0; k < options_.specs.size(); ++k)
    out.push_back(spec_maximum(spec_samples(runs, k)));
  return out;
}

std::vector<std::vector<double>> TrackingObjective::evaluate(
    const std::vector<GainSet>& candidates) const {
  // Every (candidate, run) pair is one simulation; they all share the thread pool.
  std::vector<sim::Scenario> all;
  all.reserve(candidates.size() * runs_.size());
  for (const GainSet& g : candidates)
    for (sim::Scenario s : runs_) {
      apply(g, s);
      all.push_back(std::move(s));
    }
  const std::vector<RunCost> costs =
      simulate_costs(all, t0_, threads_, options_.visual, options_.specs);
  *simulations_ += static_cast<long>(all.size());
  std::vector<std::vector<double>> out(candidates.size());
  for (size_t c = 0; c < candidates.size(); ++c) {
    const std::vector<RunCost> mine(costs.begin() + static_cast<long>(c * runs_.size()),
                                    costs.begin() + static_cast<long>((c + 1) * runs_.size()));
    out[c].push_back(combine(mine));
    for (double v : spec_envelopes(mine)) out[c].push_back(v);
  }
  return out;
}

std::vector<RunCost> TrackingObjective::runs(const GainSet& gains) const {
  std::vector<sim::Scenario> all = runs_;
  for (sim::Scenario& s : all) apply(gains, s);
  *simulations_ += static_cast<long>(all.size());
  return simulate_costs(all, t0_, threads_, options_.visual, options_.specs);
}

}  // namespace ars::tune

#include "sim/tune/objective.hpp"

#include "sim/campaign/engine.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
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
  if (out.diverged) out.cost = std::nan("");
  return out;
}

RunCost simulate_cost(const sim::Scenario& scenario, double t0) {
  const auto start = std::chrono::steady_clock::now();
  sim::Simulation sim(scenario);
  sim.run();
  RunCost c = tracking_cost(sim, t0 < 0 ? scenario.metrics.transient : t0);
  c.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return c;
}

namespace {

// A RunCost as one line of text, numbers with 17 significant digits (read back bit for bit),
// so that the campaign engine can carry it between MPI ranks.
std::string cost_text(const RunCost& c) {
  std::string t = fmt::format("{:.17g} {} {:.17g} {:.17g} {}", c.cost, c.diverged ? 1 : 0,
                              c.end_time, c.wall, c.channels.size());
  for (size_t i = 0; i < c.channels.size(); ++i)
    t += fmt::format(" {} {:.17g}", c.channels[i], c.channel_costs[i]);
  return t + "\n" + c.message;
}

RunCost cost_from_text(const std::string& text) {
  const size_t nl = text.find('\n');
  std::istringstream in(text.substr(0, nl));
  RunCost c;
  std::string cost, end, wall;
  int diverged = 0;
  size_t n = 0;
  in >> cost >> diverged >> end >> wall >> n;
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
  if (!in) throw std::runtime_error("simulate_costs: a malformed cost record");
  c.message = nl == std::string::npos ? "" : text.substr(nl + 1);
  return c;
}

}  // namespace

std::vector<RunCost> simulate_costs(const std::vector<sim::Scenario>& scenarios, double t0,
                                    int threads) {
  // The campaign engine: the runs over this process's threads and, under MPI, every rank;
  // each rank gets every cost, in input order, whatever ran where.
  const std::vector<std::string> records = campaign::distribute_all(
      scenarios.size(), threads,
      [&](std::size_t i) { return cost_text(simulate_cost(scenarios[i], t0)); });
  std::vector<RunCost> out;
  out.reserve(records.size());
  for (const std::string& r : records) out.push_back(cost_from_text(r));
  return out;
}

TrackingObjective::TrackingObjective(std::vector<sim::Scenario> runs, double t0, int threads)
    : runs_(std::move(runs)), t0_(t0), threads_(std::max(1, threads)) {}

std::vector<double> TrackingObjective::operator()(
    const std::vector<runtime::Gains>& candidates) const {
  // Every (candidate, run) pair is one simulation; they all share the thread pool.
  std::vector<sim::Scenario> all;
  all.reserve(candidates.size() * runs_.size());
  for (const runtime::Gains& g : candidates)
    for (sim::Scenario s : runs_) {
      s.gains = g;
      s.gains_preset.clear();
      all.push_back(std::move(s));
    }
  const std::vector<RunCost> costs = simulate_costs(all, t0_, threads_);
  *simulations_ += static_cast<long>(all.size());
  std::vector<double> out(candidates.size(), 0.0);
  for (size_t c = 0; c < candidates.size(); ++c) {
    for (size_t r = 0; r < runs_.size(); ++r) out[c] += costs[c * runs_.size() + r].cost;
    out[c] /= static_cast<double>(runs_.size());
  }
  return out;
}

std::vector<RunCost> TrackingObjective::runs(const runtime::Gains& gains) const {
  std::vector<sim::Scenario> all = runs_;
  for (sim::Scenario& s : all) s.gains = gains, s.gains_preset.clear();
  *simulations_ += static_cast<long>(all.size());
  return simulate_costs(all, t0_, threads_);
}

}  // namespace ars::tune

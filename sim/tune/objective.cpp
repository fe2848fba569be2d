#include "sim/tune/objective.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>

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

std::vector<RunCost> simulate_costs(const std::vector<sim::Scenario>& scenarios, double t0,
                                    int threads) {
  std::vector<RunCost> out(scenarios.size());
  std::atomic<size_t> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  // A shared work queue: each thread takes the next run until none is left.
  auto worker = [&] {
    for (size_t i = next++; i < scenarios.size(); i = next++) {
      try {
        out[i] = simulate_cost(scenarios[i], t0);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
      }
    }
  };
  const int count = std::max(1, std::min<int>(threads, static_cast<int>(scenarios.size())));
  std::vector<std::thread> pool;
  for (int i = 1; i < count; ++i) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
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

// The run's metrics (summary.json): RMS tracking error per channel after the transient, and for
// each payload event the worst deviation, the time to recover within a tolerance, the lasting
// offset, and the thrust before and after.
#pragma once

#include "sim/simulation.hpp"

#include <string>
#include <vector>

namespace ars::sim {

/// Tracking of one channel after the transient.
struct ChannelMetrics {
  std::string name, unit;
  double amplitude = 0;
  double rms = 0;            ///< RMS(true - reference) for t >= transient
  double rms_fraction = 0;   ///< rms / amplitude (0 when the amplitude is 0)
  double max_abs = 0;        ///< max |true - reference| for t >= transient
};

/// One channel's response to a payload event.
struct ChannelEventMetrics {
  std::string name;
  double worst = 0;          ///< the signed error of largest magnitude in [t_e, t_e + recovery_limit]
  double worst_time = 0;     ///< s
  double recovery_time = 0;  ///< last time |error| > tolerance x amplitude, minus t_e (0: never out)
  bool recovered = false;    ///< within tolerance from t_e + recovery_time to the end of the run
  bool within_limit = false; ///< recovered and recovery_time <= recovery_limit
  double mean_after = 0;     ///< mean error over [t_e + recovery_limit, end]: the lasting offset
  double rms_after = 0;      ///< RMS error over the same window
};

/// The effect of one payload event.
struct EventMetrics {
  double time = 0, mass = 0;
  double thrust_before = 0;   ///< mean u over [t_e - window, t_e), N
  double thrust_after = 0;    ///< mean u over the same window shifted by thrust_lag, N
  double thrust_delta = 0;    ///< after - before, N
  double expected_delta = 0;  ///< mass x gravity, N
  std::vector<ChannelEventMetrics> channels;
};

/// Every metric of a run.
struct Summary {
  std::vector<ChannelMetrics> channels;
  std::vector<EventMetrics> events;
  double worst_rms_fraction = 0;  ///< max over channels with an amplitude > 0
};

/// Computes the metrics from a finished (or diverged) run's log.
Summary compute_summary(const Simulation& sim);

/// summary.json's text: scenario, seeds, model error, outcome, metrics, timing.
std::string summary_json(const Simulation& sim, const Summary& summary, double wall_seconds);

}  // namespace ars::sim

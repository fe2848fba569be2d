// The run's metrics (summary.json): RMS tracking error per channel after the transient, and for
// each payload event the worst deviation, the time to recover within a tolerance, the lasting
// offset, and the thrust before and after.
#pragma once

#include "sim/simulation.hpp"

#include <optional>
#include <string>
#include <vector>

namespace ars::sim {

/// Tracking of one channel after the transient.
struct ChannelMetrics {
  std::string name, unit;
  double amplitude = 0;
  double rms = 0;           ///< RMS(true - reference) for t >= transient
  double rms_fraction = 0;  ///< rms / amplitude (0 when the amplitude is 0)
  double max_abs = 0;       ///< max |true - reference| for t >= transient
};

/// One channel's response to a payload event.
struct ChannelEventMetrics {
  std::string name;
  double worst = 0;       ///< the signed error of largest magnitude in [t_e, t_e + recovery_limit]
  double worst_time = 0;  ///< s
  double recovery_time =
      0;                   ///< last time |error| > tolerance x amplitude, minus t_e (0: never out)
  bool recovered = false;  ///< within tolerance from t_e + recovery_time to the end of the run
  bool within_limit = false;    ///< recovered and recovery_time <= recovery_limit
  double mean_after = 0;        ///< mean error over [t_e + recovery_limit, end]: the lasting offset
  double rms_after = 0;         ///< RMS error over the same window
  bool disturbed = false;       ///< outside the band at some time in [t_e, t_e + recovery_limit]
  double outside_fraction = 0;  ///< the share of the samples in [t_e, end] outside the band
  double mean_before = 0;       ///< mean error over [transient, t_e): the offset before the event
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

/// A joint's range over the run against its limits.
struct JointRange {
  double min = 0, max = 0;      ///< rad, over the whole run
  double lower = 0, upper = 0;  ///< the description's limits, rad
  bool within = false;
};

/// The visual servo's run (section V.B of the paper): positioning, convergence, the weights,
/// the ranges of Fig. 5 and the smoothness of the commands. Times are from the servo's start.
struct VisualServoMetrics {
  double servo_start = 0;       ///< s (after the warm-up)
  double initial_distance = 0;  ///< |p_WB - the target's centroid| at the start, m
  double initial_depth = 0;     ///< the target's mean measured depth at the servo's start, m
  double error_norm_start = 0, error_norm_end = 0;  ///< ||e||
  /// error_norm_end measures convergence only if the run did not diverge and its last row's e
  /// holds every target point (a servo that lost the target stops with e = 0).
  bool diverged = false;
  bool all_points_at_end = false;
  double error3d_start = 0, error3d_end = 0;  ///< max over the points of |p_ri - p_oi|, m
  double tolerance = 0;                       ///< m, from the scenario
  double time_to_tolerance =
      0;  ///< s from the start until the max 3D error stays below tolerance (NaN: never)
  double final_window = 0;  ///< s
  double rms3d_final = 0;   ///< RMS of |p_ri - p_oi| over the points and the final window, m
  bool reached = false;     ///< rms3d_final < tolerance and the run did not diverge
  double uav_weight_start = 0, arm_weight_start = 0;  ///< mean W entries over the first second
  double uav_weight_end = 0, arm_weight_end = 0;      ///< ... and over the final window
  double thrust_min = 0, thrust_max = 0;              ///< N, over the servo's run
  double max_tilt_deg = 0;                            ///< max |roll|, |pitch|, deg, servo's run
  std::vector<JointRange> joints;                     ///< over the whole run
  bool joints_within_limits = false;
  /// Smoothness: total variation per second of the commands over the servo's run.
  double thrust_variation = 0;     ///< sum |du| / T, N/s
  double torque_variation = 0;     ///< sum over joints of sum |d tau_j| / T, N m/s
  double reference_variation = 0;  ///< sum |d v*| / T (|.| of the vector), m/s^2
  long frames = 0, frames_with_lost_points = 0;
  double max_condition = 0;    ///< of J W^1/2 over the frames
  double saturated_share = 0;  ///< share of control steps whose command was scaled down
  double max_weight_step = 0;  ///< largest change of a joint's W entry from a frame to the next
};

/// One joint against the description's limits over the whole run (sim/physical_limits.hpp).
struct JointLimitMetrics {
  std::string name;
  double lower = 0, upper = 0;   ///< rad
  double velocity = 0;           ///< rad/s (0: none given)
  double effort = 0;             ///< N m (0: none given)
  double beyond_position_s = 0;  ///< time with q outside [lower, upper] (by more than 1e-9 rad)
  double max_beyond_rad = 0;     ///< the largest excursion beyond a limit
  double peak_rate_ratio = 0;    ///< max |q_dot| / velocity (NaN without a limit)
  double beyond_velocity_s = 0;  ///< time with |q_dot| > velocity
  double at_effort_s = 0;        ///< time the commanded |tau| reaches the effort limit
  double peak_torque_ratio = 0;  ///< max commanded |tau| / effort (NaN without a limit)
};

/// One rotor: the thrust the commands demand of it (the allocation before saturation).
struct RotorMetrics {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< m, body frame
  double spin = 1;
  double saturated_s = 0;                 ///< time its demand is outside [0, max_thrust]
  double min_demand = 0, max_demand = 0;  ///< N
};

/// The run against the physical limits: measured in every run; `enforced` says whether the
/// plant applied them (then the joints cannot pass their stops and the demands are clipped).
struct LimitsMetrics {
  bool enforced = false;
  std::string layout;
  double max_thrust = 0, drag_to_thrust = 0;
  std::vector<JointLimitMetrics> joints;
  std::vector<RotorMetrics> rotors;
  int joints_beyond_position = 0, joints_beyond_velocity = 0, joints_at_effort = 0;
  double rotors_saturated_s = 0;  ///< time any rotor's demand is outside [0, max_thrust]
  bool violated = false;          ///< a joint beyond its position or velocity limit
  double stop_energy_loss = 0;    ///< J, the kinetic energy the stops and rate clamps removed
  long stop_impacts = 0;
  long velocity_clamps = 0;  ///< steps a joint was brought back to its velocity limit
};

/// Every metric of a run.
struct Summary {
  std::vector<ChannelMetrics> channels;
  std::vector<EventMetrics> events;
  double worst_rms_fraction = 0;                   ///< max over channels with an amplitude > 0
  std::optional<VisualServoMetrics> visual_servo;  ///< for visual-servo scenarios
  LimitsMetrics limits;
};

/// Computes the metrics from a finished (or diverged) run's log.
Summary compute_summary(const Simulation& sim);

/// summary.json's text: scenario, seeds, model error, outcome, metrics, timing.
std::string summary_json(const Simulation& sim, const Summary& summary, double wall_seconds);

/// The summary.json a run writes as it starts (replaced by summary_json at its end): the
/// scenario and an outcome with finished = false, interrupted = true and a message saying
/// what a stopped run leaves.
std::string unfinished_summary_json(const Simulation& sim);

}  // namespace ars::sim

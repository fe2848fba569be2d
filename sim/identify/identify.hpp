// Identification of the base parameters theta_b from a logged closed-loop run: weighted least
// squares on the generated base regressor, Y_b(xi, xi_dot, xi_ddot) theta_b = u_bar, with the
// covariance of the estimate.
//
// What a log must hold (sim/log_schema.cpp): the time, the states (by default the sensors'
// noisy columns: attitude_meas, omega_meas, v_meas, q_meas, qdot_meas; the plant's true ones
// with `measured = false`) and the applied generalised input u_bar = (F_W, Gamma, tau). The
// dynamics do not depend on the position, which is taken as zero. Every signal, u_bar
// included, goes through the same zero-phase low-pass filter (a 2nd-order Butterworth run
// forwards and backwards, so 4th order without phase lag); the accelerations are central
// differences of the filtered rates, so noise is not differentiated above the cut-off. The
// filtered samples are then kept every `decimate` steps (default: one per 1/cutoff s, about
// where the filtered noise decorrelates), so that the residuals are close to independent and
// the covariance (Y^T W Y)^-1 means what it says. The weights W are 1/s_c^2 per row c of u_bar,
// s_c the residual's standard deviation on that row, from an ordinary least-squares start and
// one re-weighting (docs/identification.md).
#pragma once

#include "ars_kernels.h"

#include <Eigen/Core>

#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace ars::sim {
class Log;
}

namespace ars::identify {

/// Bad input: one line naming the file, what was expected and what was found.
class IdentifyError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The columns of a log that identification reads, by name (log.csv's header without the
/// unit), each as a column of values.
struct LogTable {
  std::string file;  ///< where it was read from, for messages
  std::vector<std::string> names;
  std::vector<std::vector<double>> columns;
  std::size_t rows() const { return columns.empty() ? 0 : columns.front().size(); }
  /// The column of that name, or nullptr.
  const std::vector<double>* find(const std::string& name) const;
};

/// The settings of an identification.
struct Options {
  bool measured = true;  ///< the sensors' columns (true) or the plant's true states (false)
  double cutoff = 2;     ///< Hz, the zero-phase low-pass filter's cut-off
  double from = -std::numeric_limits<double>::infinity();  ///< s, the window's start
  double to = std::numeric_limits<double>::infinity();     ///< s, the window's end
  double edge = 1;                                         ///< s dropped at both ends
  int decimate = 0;                ///< keep every N-th filtered sample (0: round(rate / cutoff))
  std::vector<std::string> names;  ///< the base parameters' names (empty: theta_b[i])
};

/// The column names an identification of a model with `num_joints` joints reads.
std::vector<std::string> needed_columns(int num_joints, bool measured);

/// Reads the columns `names` of a log.csv written by `ars sim` ('#' lines, a header of
/// "name [unit]" fields, rows of numbers). Throws IdentifyError naming the file and every
/// missing column, or the line of a malformed row.
LogTable read_log_csv(const std::string& path, const std::vector<std::string>& names);
/// The same columns from a run's log in memory.
LogTable table_of(const sim::Log& log, const std::vector<std::string>& names,
                  const std::string& file);

/// The estimate.
struct Estimate {
  std::vector<std::string> names;   ///< the base parameters, as the manifest names them
  Eigen::VectorXd theta_b;          ///< the estimate
  Eigen::MatrixXd covariance;       ///< its covariance
  Eigen::VectorXd sigma;            ///< the square roots of the covariance's diagonal
  bool has_truth = false;           ///< the plant's values are known (a log of ars sim)
  Eigen::VectorXd truth;            ///< base_parameters(theta of the plant)
  double payload = 0;               ///< the plant's payload over the window, kg
  Eigen::VectorXd channel_sigma;    ///< s_c, the residual's standard deviation per row of u_bar
  Eigen::VectorXd singular_values;  ///< of the weighted stack, columns at their reference scale
  double rate = 0;                  ///< Hz, the log's sample rate
  double t_first = 0, t_last = 0;   ///< s, the samples used
  int samples = 0;                  ///< kept samples
  int equations = 0;                ///< rows of the stack (samples x nv)
  int decimate = 0;
  /// (theta_b - truth) / sigma; empty without the truth.
  Eigen::VectorXd normalized_error() const;
  /// How many base parameters lie outside 3 sigma of `reference` (num_base_params values).
  int outside_3sigma(const Eigen::VectorXd& reference) const;
  /// The Mahalanobis distance (theta_b - reference)^T covariance^-1 (theta_b - reference),
  /// chi-squared with num_base_params degrees of freedom when the estimate is unbiased.
  double chi2(const Eigen::VectorXd& reference) const;
};

/// The relative singular value below which the stack counts as rank-deficient (too little
/// excitation): columns scaled to their size on random states (docs/identification.md).
inline constexpr double kRankTolerance = 1e-7;

/// Identifies the base parameters of `model` (an Euler-angle model with its base regressor)
/// from `log`. `truth_theta`, when not empty (num_params values), is the plant's theta without
/// the payload: the truth then adds the log's payload_true. Throws IdentifyError for a log that
/// does not fit (columns, rows, time steps, window) or too little excitation (naming the base
/// parameters the stack cannot tell apart).
Estimate identify(const LogTable& log, const ars_kernels* model, const Options& options,
                  const Eigen::VectorXd& truth_theta = {});

/// The base parameters' names from the model's manifest NAME.json (its `base_parameters`), or
/// theta_b[i] when no manifest is found at `manifest_path`.
std::vector<std::string> base_parameter_names(const std::string& manifest_path, int count);

/// Writes DIR/identification.json, DIR/parameters.csv and (with gnuplot, when `plot`)
/// DIR/identify.png, each atomically. Returns "" or the warning when the plot could not be written.
std::string write_outputs(const Estimate& e, const std::string& dir, const std::string& log_file,
                          const std::string& model_name, const Options& options, bool plot = true);

}  // namespace ars::identify

// `ars reproduce`: the list of the paper's experiments (and the campaigns beyond it), each with
// its scenario, what it changes in it, its output folder, its report rows and its figures; the
// runs of the list, and REPORT.md built from it and the criteria table (sim/criteria.hpp).
#pragma once

#include "sim/experiments.hpp"
#include "sim/scenario.hpp"

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace ars::sim {

struct ExperimentResult;

/// A report row without a pass/fail criterion: a figure reported as measured.
struct ReportedRow {
  const char* claim;
  std::string (*measured)(const ExperimentResult&);
};

/// A plot of the experiment's folder shown in REPORT.md.
struct ReportFigure {
  const char* file;  ///< in the experiment's folder
  const char* caption;
};

/// One experiment of `ars reproduce`.
struct Experiment {
  std::string name;      ///< the experiment's name and its output folder under --out
  const char* scenario;  ///< the scenario file in scenarios/
  /// What the experiment changes in the scenario (empty: nothing).
  std::function<void(Scenario&)> options;
  bool campaign;  ///< over seeds 1..N (ars campaign) instead of one run (ars sim)
  /// The report table's first column (the folder is appended).
  std::function<std::string(const Scenario&, int seeds)> title;
  /// Rows reported without a criterion, after the experiment's criteria (criteria.cpp).
  std::vector<ReportedRow> reported;
  const char* heading;  ///< Markdown before the experiment's figures (nullptr: none)
  std::vector<ReportFigure> figures;
  /// The experiment whose criteria judge this one's run (nullptr: its own name).
  const char* criteria_of = nullptr;
  /// A row group the report's table opens before this experiment (nullptr: none).
  const char* group = nullptr;
  /// The experiment this one repeats with the physical limits applied (empty: none); REPORT.md
  /// shows such a variant in its "Physical limits" section beside the base experiment.
  std::string limits_of = {};
  /// The experiment whose criteria judge the run.
  const char* judged_as() const { return criteria_of ? criteria_of : name.c_str(); }
};

/// Every experiment, in the order they run and appear in the report.
const std::vector<Experiment>& experiments();

/// The experiment `name`; throws std::out_of_range naming it when there is none.
const Experiment& experiment(const std::string& name);

/// The experiment's scenario as it runs: the file, loaded, with the experiment's options.
Scenario experiment_scenario(const Experiment& e);

/// What one experiment produced.
struct ExperimentResult {
  const Experiment* experiment = nullptr;
  Scenario scenario;
  std::optional<RunResult> run;              ///< one run
  std::optional<campaign::Result> campaign;  ///< a campaign
  bool diverged() const { return run && run->outcome.diverged; }
};

/// Runs `e` into `out`/`e.name` (a campaign over `seeds` seeds). `run_progress(t, duration)`
/// and `campaign_progress(done, total)` as in run_and_write and run_campaign (may be empty);
/// `plant_base` ("euler_zyx" or "quaternion") replaces the scenario's plant base when given.
ExperimentResult run_experiment(
    const Experiment& e, const std::string& out, int seeds,
    const std::function<void(double, double)>& run_progress = {},
    const std::function<void(std::size_t, std::size_t)>& campaign_progress = {},
    const std::string& plant_base = "");

/// REPORT.md of the experiments' results (in the list's order): the paper's claims beside
/// the measured figures, judged by the criteria table, then the plots.
std::string report_markdown(const std::vector<ExperimentResult>& results);

}  // namespace ars::sim

// The pass/fail criteria of the paper's experiments: one table (criteria.cpp), used by
// `ars reproduce` for REPORT.md and by the tests (tests/sim/paper_figures_test.cpp,
// visual_servo_test.cpp). Each criterion judges the summary of one experiment's run (the
// experiments are listed in sim/reproduce.cpp). A criterion the model does not meet yet is
// marked so: its test runs in the default suite as an expected failure that fails as soon as
// the criterion starts being met.
#pragma once

#include "sim/metrics.hpp"
#include "sim/scenario.hpp"

#include <string>
#include <vector>

namespace ars::sim {

/// A criterion's judgement of one run.
struct Verdict {
  bool met = false;
  std::string measured;  ///< the figures it was judged on, as REPORT.md shows them
};

/// One row of the criteria table.
struct Criterion {
  const char* id;          ///< e.g. "fig3.thrust"
  const char* experiment;  ///< the name of the experiment whose run it judges
  bool met_now;            ///< false: not met yet (its test is an expected failure)
  bool report;             ///< a row of REPORT.md (else checked by the tests only)
  /// The paper's claim and the target, as REPORT.md shows them (the scenario gives the
  /// metrics' tolerances, the summary what it derives, such as m g).
  std::string (*claim)(const Scenario&, const Summary&);
  /// Judges the run's summary (false with a reason when the summary lacks what it needs).
  Verdict (*judge)(const Scenario&, const Summary&);
};

/// Every criterion, in the report's order within each experiment.
const std::vector<Criterion>& criteria();

/// The criterion `id`; throws std::out_of_range naming it when there is none.
const Criterion& criterion(const std::string& id);

}  // namespace ars::sim

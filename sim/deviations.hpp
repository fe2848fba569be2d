// Where a scenario departs from the paper's set-up and law: one table (deviations.cpp) that
// REPORT.md's rows, summary.json and the docs read. Each entry says whether it is active in a
// scenario and how (with the scenario's values), and where its justification is written.
// paper_law() removes every deviation that can be removed, for the rows of "the paper's law
// exactly as written".
#pragma once

#include "sim/scenario.hpp"

#include <string>
#include <vector>

namespace ars::sim {

/// One way a run can depart from the paper.
struct Deviation {
  const char* id;    ///< e.g. "anchor"
  const char* link;  ///< the justification, relative to the repository's root
  /// Empty when not active in the scenario, else what is active, with its values.
  std::string (*active)(const Scenario&);
  /// Whether paper_law() removes it (false: the paper leaves no law to restore, e.g. W).
  bool removable;
};

/// Every deviation the simulator can run with, in the report's order.
const std::vector<Deviation>& deviations();

/// The deviations active in `s`: {id, what, link} in the table's order.
struct ActiveDeviation {
  const char* id;
  std::string what;
  const char* link;
};
std::vector<ActiveDeviation> active_deviations(const Scenario& s);

/// `s` with every removable deviation removed: the visual servo as the paper writes (30), no
/// joint position anchor, the gyro term compensated in full (c = 1), an undamped weighted
/// pseudo-inverse, no pose-hold warm-up, no bounds on the commands.
void paper_law(Scenario& s);

}  // namespace ars::sim

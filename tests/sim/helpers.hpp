// Shared helpers of the simulator tests: scenarios built in code.
#pragma once

#include "sim/scenario.hpp"

namespace ars::sim::testing {

/// Hover at 2 m with the arm bent, zero references, no error, no noise, `duration` s.
inline Scenario hover(double duration) {
  Scenario s;
  s.name = "hover";
  s.file = "(test)";
  s.duration = duration;
  s.position = {0, 0, 2};
  s.q0 = Eigen::VectorXd(5);
  s.q0 << 0, -0.8, 1.0, -0.6, 0;
  s.references.q_dot.assign(5, Sinusoid{});
  return s;
}

/// The Fig. 2 references on top of hover().
inline Scenario moving(double duration) {
  Scenario s = hover(duration);
  s.references.v_W[0] = {0, 0.5, 25, 0};
  s.references.v_W[1] = {0, 0.4, 25, 3.141592653589793};
  s.references.v_W[2] = {0, 0.5, 40, 0};
  s.references.omega_z = {0, 0.2, 25, 0};
  const double amp[5] = {0.3, 0.2, 0.25, 0.3, 0.3}, period[5] = {10, 10, 8, 10, 8};
  for (int j = 0; j < 5; ++j) s.references.q_dot[j] = {0, amp[j], period[j], 0};
  return s;
}

/// The one-line message parse_scenario(text, file) throws, or "(no error)".
inline std::string error_of(const std::string& text, const std::string& file = "x.yaml") {
  try {
    parse_scenario(text, file);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace ars::sim::testing

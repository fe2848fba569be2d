// What the tuner varies: the controller's gains (runtime::Gains, eqs. (4)-(27)) and, for a
// visual-servo scenario, the servo's options (runtime::VisualServoOptions: the adaptive gain of
// (30), the design of W, the joint position anchor). A GainSet is a runtime::Gains, so
// everything that reads the controller's gains (the bound (38), the inner loop's condition)
// takes it unchanged.
#pragma once

#include "runtime/gains.hpp"
#include "runtime/visual_servo.hpp"
#include "sim/scenario.hpp"

#include <vector>

namespace ars::tune {

struct GainSet : runtime::Gains {
  GainSet() = default;
  /// The controller's gains alone (no servo).
  GainSet(const runtime::Gains& g) : runtime::Gains(g) {}  // NOLINT: implicit on purpose
  /// A scenario's gains: its controller's and, when it has one, its servo's options.
  static GainSet of(const sim::Scenario& s);

  bool servo = false;                  ///< `visual` holds a servo's options
  runtime::VisualServoOptions visual;  ///< the servo's options (used when servo)
};

/// One tunable option of the servo: its name in a job's `vary` (the name runtime/visual_servo.hpp
/// gives it), where a scenario sets it, and the option itself.
struct ServoParameter {
  const char* name;     ///< e.g. "lambda_max"
  const char* section;  ///< the scenario's map under visual_servo ("gain", "weights", "")
  double& (*ref)(runtime::VisualServoOptions&);
  double get(const runtime::VisualServoOptions& o) const {
    return ref(const_cast<runtime::VisualServoOptions&>(o));
  }
};

/// The servo's tunable options, the one table (vary's names, apply(), the tuned scenario file):
/// the adaptive gain of (30) lambda_max (lambda_M), lambda_min (lambda_m) and beta; W's
/// error_half, floor and limit_margin; the joint position anchor's gain position_anchor.
const std::vector<ServoParameter>& servo_parameters();

/// `s` with the gain set's gains: controller.gains and, when both have a servo, every option of
/// servo_parameters(). The rest of the scenario's servo options stay its own.
void apply(const GainSet& g, sim::Scenario& s);

}  // namespace ars::tune

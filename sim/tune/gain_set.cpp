#include "sim/tune/gain_set.hpp"

namespace ars::tune {

GainSet GainSet::of(const sim::Scenario& s) {
  GainSet g(s.gains);
  g.servo = s.visual_servo.enabled;
  if (g.servo) g.visual = s.visual_servo.options;
  return g;
}

const std::vector<ServoParameter>& servo_parameters() {
  using O = runtime::VisualServoOptions;
  static const std::vector<ServoParameter> table = {
      {"lambda_max", "gain", [](O& o) -> double& { return o.gain.lambda_max; }},
      {"lambda_min", "gain", [](O& o) -> double& { return o.gain.lambda_min; }},
      {"beta", "gain", [](O& o) -> double& { return o.gain.beta; }},
      {"error_half", "weights", [](O& o) -> double& { return o.weights.error_half; }},
      {"floor", "weights", [](O& o) -> double& { return o.weights.floor; }},
      {"limit_margin", "weights", [](O& o) -> double& { return o.weights.limit_margin; }},
      {"position_anchor", "", [](O& o) -> double& { return o.position_anchor; }},
  };
  return table;
}

void apply(const GainSet& g, sim::Scenario& s) {
  s.gains = static_cast<const runtime::Gains&>(g);
  s.gains_preset.clear();
  if (!g.servo || !s.visual_servo.enabled) return;
  for (const ServoParameter& p : servo_parameters())
    p.ref(s.visual_servo.options) = p.get(g.visual);
}

}  // namespace ars::tune

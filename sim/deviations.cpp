#include "sim/deviations.hpp"

#include <fmt/format.h>

namespace ars::sim {

namespace {

bool servo(const Scenario& s) { return s.visual_servo.enabled; }
const runtime::VisualServoOptions& opt(const Scenario& s) { return s.visual_servo.options; }

}  // namespace

const std::vector<Deviation>& deviations() {
  using S = const Scenario&;
  static const std::vector<Deviation> table = {
      {"anchor", "docs/visual-servo.md#the-joint-position-anchor-an-addition-to-the-paper",
       [](S s) {
         return servo(s) && opt(s).position_anchor > 0
                    ? fmt::format("joint position anchor {:g}/s", opt(s).position_anchor)
                    : std::string();
       },
       true},
      {"compensation", "docs/visual-servo.md#the-law-30-and-the-gain",
       [](S s) {
         if (!servo(s)) return std::string();
         const runtime::VisualServoOptions& o = opt(s);
         if (o.compensation_depth > 0)
           return o.omega_compensation == 1
                      ? fmt::format("c = min(1, {:g} m / Z)", o.compensation_depth)
                      : fmt::format("c = {:g} min(1, {:g} m / Z)", o.omega_compensation,
                                    o.compensation_depth);
         return o.omega_compensation != 1 ? fmt::format("c = {:g}", o.omega_compensation)
                                          : std::string();
       },
       true},
      {"fast_compensation", "docs/visual-servo.md#the-law-30-and-the-gain",
       [](S s) {
         return servo(s) && opt(s).fast_compensation ? std::string("gyro term at 1 kHz")
                                                     : std::string();
       },
       true},
      {"damping", "docs/visual-servo.md#the-weighted-pseudo-inverse",
       [](S s) {
         if (!servo(s)) return std::string();
         const runtime::VisualServoOptions& o = opt(s);
         if (o.far_damping <= 0 && o.max_damping <= 0) return std::string();
         return fmt::format("damped pseudo-inverse (far {:g}, guard {:g})", o.far_damping,
                            o.max_damping);
       },
       true},
      {"payload_estimate", "docs/identification.md#the-payload-estimator",
       [](S s) {
         return s.payload_estimator.enabled && s.payload_estimator.use
                    ? std::string("the controller's model takes the payload estimate")
                    : std::string();
       },
       true},
      {"warmup", "docs/visual-servo.md#scenarios",
       [](S s) {
         return servo(s) && s.visual_servo.warmup > 0
                    ? fmt::format("{:g} s pose hold first", s.visual_servo.warmup)
                    : std::string();
       },
       true},
      {"bounds", "docs/visual-servo.md#the-law-30-and-the-gain",
       [](S s) {
         if (!servo(s)) return std::string();
         const runtime::VisualServoOptions& o = opt(s);
         std::string b;
         auto add = [&](const std::string& x) { b += (b.empty() ? "" : ", ") + x; };
         if (o.max_speed > 0) add(fmt::format("|v*| <= {:g} m/s", o.max_speed));
         if (o.max_yaw_rate > 0) add(fmt::format("|w_z*| <= {:g} rad/s", o.max_yaw_rate));
         if (o.joint_rate_limits) add("joint rate limits");
         return b.empty() ? b : "commands scaled to " + b;
       },
       true},
      {"secondary", "docs/visual-servo.md#the-law-30-and-the-gain",
       [](S s) {
         return servo(s) && opt(s).secondary_gain > 0
                    ? fmt::format("rest-posture task {:g}/s", opt(s).secondary_gain)
                    : std::string();
       },
       true},
      {"gain_law", "docs/visual-servo.md#the-law-30-and-the-gain",
       [](S s) {
         return servo(s) && opt(s).gain.law != runtime::AdaptiveGain::Law::paper
                    ? std::string("exponential adaptive gain")
                    : std::string();
       },
       true},
      {"W", "docs/visual-servo.md#w",
       [](S s) {
         if (!servo(s)) return std::string();
         const runtime::TaskWeights& w = opt(s).weights;
         return w.joint_limits ? fmt::format("W: own design (paper defers it), horizon {:g} s",
                                             w.direction_horizon)
                               : std::string("W: own task weights, no joint-limit factor");
       },
       false},
      {"gains", "docs/tuning.md",
       [](S s) {
         return s.gains_preset.rfind("paper_", 0) == 0 ? std::string() : "gains: " + s.gains_preset;
       },
       false},
      // The paper's Fig. 5 states dynamic and kinematic parameter errors (Fig. 3 dynamic only).
      {"model_error", "docs/visual-servo.md#scenarios",
       [](S s) {
         return servo(s) && s.model_error > 0 && !s.kinematic_error.any()
                    ? std::string("dynamic model error only (paper: also kinematic)")
                    : std::string();
       },
       false},
  };
  return table;
}

std::vector<ActiveDeviation> active_deviations(const Scenario& s) {
  std::vector<ActiveDeviation> out;
  for (const Deviation& d : deviations())
    if (std::string what = d.active(s); !what.empty()) out.push_back({d.id, what, d.link});
  return out;
}

void paper_law(Scenario& s) {
  runtime::VisualServoOptions& o = s.visual_servo.options;
  o.position_anchor = 0;
  o.omega_compensation = 1;
  o.compensation_depth = 0;
  o.fast_compensation = false;
  o.far_damping = 0;
  o.max_damping = 0;
  o.max_speed = 0;
  o.max_yaw_rate = 0;
  o.joint_rate_limits = false;
  o.secondary_gain = 0;
  o.gain.law = runtime::AdaptiveGain::Law::paper;
  s.visual_servo.warmup = 0;
  s.payload_estimator.use = false;
}

}  // namespace ars::sim

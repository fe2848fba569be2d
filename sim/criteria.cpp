#include "sim/criteria.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace ars::sim {

namespace {

// The paper (section V) gives curves, not numbers: each threshold below is the project's
// reading of a figure, and where the report and the tests once differed the stricter reading
// was kept, for the reason given beside it (docs/closed-loop.md, docs/visual-servo.md).

// Fig. 2: the RMS tracking error of every channel after the transient, as a fraction of the
// channel's amplitude. 2% is what the held 25 Hz references allow (docs/closed-loop.md: their
// 40 ms steps alone cost about 1% RMS on the fastest channels).
constexpr double kTrackingRms = 0.02;
// Fig. 3: the dip of v_z at the grasp, downwards beyond 0.05 m/s (5 times the 2% band of the
// 0.5 m/s amplitude), within 1.5 s of the event.
constexpr double kDipDepth = 0.05, kDipWithin = 1.5;
// Fig. 3: the thrust settles m g higher. The windows are one v_z period apart, so the
// references' own thrust variations cancel to a few hundredths of a newton: 5% of m g
// (0.07 N). (The report once accepted 15%: a 0.22 N unbalanced force is 0.1 m/s^2 on the
// 2.2 kg system, which the velocity loop would show as the offset the integrals remove.)
constexpr double kThrustDelta = 0.05;
// Fig. 3 with alpha = 0: the lasting v_z offset. The outer loop's rest point without sigma1,
// sigma2 is delta1 = -(g/k1)(m_true/m_model - 1), -1.29 m/s for this model and error; a lasting
// offset beyond 100 times the 2% band (1 m/s) shows that offset, where any value beyond the
// band (0.01 m/s, the report's reading once) would also admit a slow recovery.
constexpr double kOffsetBands = 100;
// Fig. 4: the UAV starts about 5 m away.
constexpr double kStartMin = 4.5, kStartMax = 5.5, kStartError = 4;
// Fig. 4: the 3D error below the scenario's tolerance (1 mm) within 50 s of the servo's start.
constexpr double kReachWithin = 50;
// Fig. 4: e converges to zero: ||e|| falls by three orders of magnitude over the run (the
// report once asked two; the tests always asked three).
constexpr double kErrorDecay = 1e-3;
// Fig. 4(c): W's UAV entries start high (> 0.9) and fall (< 0.1), the arm's start low (< 0.1)
// and rise (> 0.8).
constexpr double kWeightHigh = 0.9, kWeightLow = 0.1, kArmEnd = 0.8;
// Fig. 5: thrust within about 16-27 N, attitude within about +-15 deg.
constexpr double kThrustMin = 16, kThrustMax = 27, kTiltMax = 15;

const char* percent(double fraction, std::string& buf) {
  buf = fmt::format("{:g}%", 100 * fraction);
  return buf.c_str();
}

const ChannelEventMetrics* event_channel(const Summary& s, const std::string& name) {
  if (s.events.empty()) return nullptr;
  for (const ChannelEventMetrics& c : s.events.front().channels)
    if (c.name == name) return &c;
  return nullptr;
}

double amplitude(const Scenario& s, const std::string& channel) {
  if (channel == "v_z") return s.references.v_W[2].amplitude;
  throw std::out_of_range("criteria: no amplitude for channel '" + channel + "'");
}

Verdict missing(const char* what) { return {false, fmt::format("(no {})", what)}; }

}  // namespace

const std::vector<Criterion>& criteria() {
  using S = const Scenario&;
  using M = const Summary&;
  static const std::vector<Criterion> table = {
      // id, experiment, met now, in the report, claim, judge
      {"fig2.tracking", "fig2", true, true,
       [](S s, M) {
         std::string p;
         return fmt::format(
             "the references of bv*, omega_z*, q_dot* are tracked (target: RMS error < {} of "
             "each amplitude after {:g} s)",
             percent(kTrackingRms, p), s.metrics.transient);
       },
       [](S, M m) {
         bool all = !m.channels.empty();
         for (const ChannelMetrics& c : m.channels) all = all && c.amplitude > 0;
         return Verdict{all && m.worst_rms_fraction < kTrackingRms,
                        fmt::format("worst channel {:.2f}%", 100 * m.worst_rms_fraction)};
       }},
      {"fig3.dip", "fig3", true, false,
       [](S, M) {
         return fmt::format("v_z dips at the grasp (target: below -{:g} m/s within {:g} s)",
                            kDipDepth, kDipWithin);
       },
       [](S, M m) {
         const ChannelEventMetrics* vz = event_channel(m, "v_z");
         if (!vz) return missing("payload event");
         const double t_e = m.events.front().time;
         return Verdict{
             vz->worst < -kDipDepth && vz->worst_time > t_e && vz->worst_time < t_e + kDipWithin,
             fmt::format("worst {:+.3f} m/s at {:.2f} s", vz->worst, vz->worst_time)};
       }},
      {"fig3.thrust", "fig3", true, true,
       [](S, M m) {
         std::string p;
         const double mg = m.events.empty() ? 0 : m.events.front().expected_delta;
         return fmt::format("the thrust compensates the grasp (target: m g = {:.3f} N within {})",
                            mg, percent(kThrustDelta, p));
       },
       [](S, M m) {
         if (m.events.empty()) return missing("payload event");
         const EventMetrics& e = m.events.front();
         return Verdict{std::abs(e.thrust_delta - e.expected_delta) <=
                            kThrustDelta * std::abs(e.expected_delta),
                        fmt::format("thrust {:.3f} -> {:.3f} N, +{:.3f} N", e.thrust_before,
                                    e.thrust_after, e.thrust_delta)};
       }},
      {"fig3.no_offset", "fig3", true, false,
       [](S s, M) {
         std::string p;
         return fmt::format(
             "v_z comes back and stays within {} of its amplitude, without a lasting offset",
             percent(s.metrics.tolerance, p));
       },
       [](S s, M m) {
         const ChannelEventMetrics* vz = event_channel(m, "v_z");
         if (!vz) return missing("payload event");
         return Verdict{
             vz->recovered && std::abs(vz->mean_after) < s.metrics.tolerance * amplitude(s, "v_z"),
             fmt::format("mean error after the grasp {:+.3g} m/s", vz->mean_after)};
       }},
      {"fig3.vz_recovery", "fig3", false, true,
       [](S s, M) {
         std::string p;
         return fmt::format("v_z dips and recovers (target: within {} in {:g} s)",
                            percent(s.metrics.tolerance, p), s.metrics.recovery_limit);
       },
       [](S s, M m) {
         const ChannelEventMetrics* vz = event_channel(m, "v_z");
         if (!vz) return missing("payload event");
         std::string p;
         return Verdict{vz->within_limit,
                        fmt::format("back within {} after {:.2f} s",
                                    percent(s.metrics.tolerance, p), vz->recovery_time)};
       }},
      {"fig3.joint_recovery", "fig3", false, true,
       [](S s, M) {
         std::string p;
         return fmt::format("joint-rate tracking is disturbed, then resumes (within {} in {:g} s)",
                            percent(s.metrics.tolerance, p), s.metrics.recovery_limit);
       },
       [](S s, M m) {
         // Per joint: whether the grasp took it out of its band, and whether and when it came
         // back. A joint the grasp never disturbed is named as such, not counted as recovered.
         if (m.events.empty()) return missing("payload event");
         int disturbed = 0, back = 0, joints = 0;
         std::string detail;
         for (const ChannelEventMetrics& c : m.events.front().channels) {
           if (c.name.rfind("qdot_", 0) != 0) continue;
           ++joints;
           detail += detail.empty() ? "" : "; ";
           if (!c.disturbed) {
             detail += c.name + " not disturbed";
             continue;
           }
           ++disturbed;
           back += c.within_limit ? 1 : 0;
           if (c.recovered)
             detail += fmt::format("{} back after {:.2f} s", c.name, c.recovery_time);
           else
             detail += fmt::format("{} not back by the end, outside its band {:.0f}% of the time",
                                   c.name, 100 * c.outside_fraction);
         }
         return Verdict{joints > 0 && back == disturbed,
                        fmt::format("{} of {} disturbed joints back within {:g} s ({})", back,
                                    disturbed, s.metrics.recovery_limit, detail)};
       }},
      {"fig3_no_integral.offset", "fig3_no_integral", true, true,
       [](S s, M) {
         return fmt::format(
             "(the integral terms are what recovers; target: a lasting v_z "
             "offset beyond {:g} m/s)",
             kOffsetBands * s.metrics.tolerance * amplitude(s, "v_z"));
       },
       [](S s, M m) {
         const ChannelEventMetrics* vz = event_channel(m, "v_z");
         if (!vz) return missing("payload event");
         // The offset before the grasp (the model error's share) beside the one after it.
         return Verdict{
             !vz->recovered && std::abs(vz->mean_after) >
                                   kOffsetBands * s.metrics.tolerance * amplitude(s, "v_z"),
             fmt::format("lasting v_z offset {:+.3f} m/s after the grasp, {:+.3f} m/s before it",
                         vz->mean_after, vz->mean_before)};
       }},
      {"fig4.start", "fig4", true, false,
       [](S, M) {
         return fmt::format(
             "the UAV starts about 5 m away (target: {:g}-{:g} m, 3D error > {:g} "
             "m)",
             kStartMin, kStartMax, kStartError);
       },
       [](S, M m) {
         if (!m.visual_servo) return missing("visual servo");
         const VisualServoMetrics& v = *m.visual_servo;
         return Verdict{
             v.initial_distance > kStartMin && v.initial_distance < kStartMax &&
                 v.error3d_start > kStartError,
             fmt::format("from {:.2f} m, 3D error {:.3g} m", v.initial_distance, v.error3d_start)};
       }},
      {"fig4.reach", "fig4", true, true,
       [](S s, M) {
         return fmt::format(
             "from about 5 m, the 3D error between part and target points goes to zero "
             "(target: < {:g} mm within {:g} s)",
             1e3 * s.visual_servo.tolerance, kReachWithin);
       },
       [](S s, M m) {
         if (!m.visual_servo) return missing("visual servo");
         const VisualServoMetrics& v = *m.visual_servo;
         // A run that never gets below the tolerance says so, not "from t = nan s".
         const std::string reached =
             std::isfinite(v.time_to_tolerance)
                 ? fmt::format("below {:g} mm from t = {:.1f} s", 1e3 * s.visual_servo.tolerance,
                               v.time_to_tolerance)
                 : fmt::format("never below {:g} mm", 1e3 * s.visual_servo.tolerance);
         return Verdict{std::isfinite(v.time_to_tolerance) && v.time_to_tolerance <= kReachWithin &&
                            v.error3d_end < s.visual_servo.tolerance,
                        fmt::format("from {:.2f} m: 3D error {:.3g} m -> {:.3g} m, {}",
                                    v.initial_distance, v.error3d_start, v.error3d_end, reached)};
       }},
      {"fig4.visual_error", "fig4", true, true,
       [](S, M) {
         return fmt::format(
             "the visual error e converges to zero (target: norm(e) falls by "
             "{:g})",
             1 / kErrorDecay);
       },
       [](S, M m) {
         if (!m.visual_servo) return missing("visual servo");
         const VisualServoMetrics& v = *m.visual_servo;
         // A diverged run, or one whose servo lost the target (e = 0 once no point is seen),
         // has not converged, whatever its last norm(e) reads.
         const char* why = v.diverged             ? " (the run diverged)"
                           : !v.all_points_at_end ? " (the target left the image)"
                                                  : "";
         return Verdict{
             !v.diverged && v.all_points_at_end &&
                 v.error_norm_end < kErrorDecay * v.error_norm_start,
             fmt::format("norm(e) {:.3g} -> {:.3g}{}", v.error_norm_start, v.error_norm_end, why)};
       }},
      {"fig4.weights", "fig4", true, true,
       [](S, M) {
         return fmt::format(
             "W's UAV entries start high and fall while the arm's rise (Fig. 4(c); target: UAV "
             "> {0:g} -> < {1:g}, arm < {1:g} -> > {2:g})",
             kWeightHigh, kWeightLow, kArmEnd);
       },
       [](S, M m) {
         if (!m.visual_servo) return missing("visual servo");
         const VisualServoMetrics& v = *m.visual_servo;
         return Verdict{
             v.uav_weight_start > kWeightHigh && v.arm_weight_start < kWeightLow &&
                 v.uav_weight_end < kWeightLow && v.arm_weight_end > kArmEnd,
             fmt::format("UAV {:.3f} -> {:.3f}, arm {:.3f} -> {:.3f}", v.uav_weight_start,
                         v.uav_weight_end, v.arm_weight_start, v.arm_weight_end)};
       }},
      {"fig4.joints_and_view", "fig4", true, false,
       [](S, M) {
         return std::string("the joints stay within their limits and the target in the image");
       },
       [](S, M m) {
         if (!m.visual_servo) return missing("visual servo");
         const VisualServoMetrics& v = *m.visual_servo;
         return Verdict{
             v.joints_within_limits && v.frames_with_lost_points == 0,
             fmt::format("joints {}, {} frames with lost points",
                         v.joints_within_limits ? "within" : "outside", v.frames_with_lost_points)};
       }},
      {"fig5.positioned", "fig5", true, true,
       [](S s, M) {
         return fmt::format(
             "the part is still positioned on the target (target: RMS 3D error over the last "
             "{:g} s < {:g} cm)",
             s.visual_servo.final_window, 100 * s.visual_servo.tolerance);
       },
       [](S s, M m) {
         if (!m.visual_servo) return missing("visual servo");
         const VisualServoMetrics& v = *m.visual_servo;
         return Verdict{v.reached && v.rms3d_final < s.visual_servo.tolerance,
                        fmt::format("{:.2f} cm (the scenario's seed {}; the campaign below has "
                                    "the other seeds)",
                                    100 * v.rms3d_final, s.seed)};
       }},
      {"fig5.thrust", "fig5", true, true,
       [](S, M) { return fmt::format("thrust within about {:g}-{:g} N", kThrustMin, kThrustMax); },
       [](S, M m) {
         if (!m.visual_servo) return missing("visual servo");
         const VisualServoMetrics& v = *m.visual_servo;
         return Verdict{v.thrust_min >= kThrustMin && v.thrust_max <= kThrustMax,
                        fmt::format("[{:.2f}, {:.2f}] N", v.thrust_min, v.thrust_max)};
       }},
      {"fig5.tilt", "fig5", true, true,
       [](S, M) { return fmt::format("attitude within about +-{:g} deg", kTiltMax); },
       [](S, M m) {
         if (!m.visual_servo) return missing("visual servo");
         const VisualServoMetrics& v = *m.visual_servo;
         return Verdict{v.max_tilt_deg <= kTiltMax,
                        fmt::format("max tilt {:.2f} deg", v.max_tilt_deg)};
       }},
      {"fig5.joints", "fig5", true, true,
       [](S, M) { return std::string("joint angles within the arm's limits"); },
       [](S, M m) {
         if (!m.visual_servo) return missing("visual servo");
         const VisualServoMetrics& v = *m.visual_servo;
         return Verdict{v.joints_within_limits,
                        v.joints_within_limits ? "all within" : "a joint outside"};
       }},
  };
  return table;
}

const Criterion& criterion(const std::string& id) {
  for (const Criterion& c : criteria())
    if (c.id == id) return c;
  throw std::out_of_range("no criterion '" + id + "'");
}

}  // namespace ars::sim

#include "sim/tune/visual_cost.hpp"

#include "sim/criteria.hpp"
#include "sim/metrics.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>

namespace ars::tune {

double soft_above(double error, double level, double softness) {
  if (!(error > 0)) return 0;
  const double x = std::log(error / level) / softness;
  return x >= 0 ? 1 / (1 + std::exp(-x)) : std::exp(x) / (1 + std::exp(x));
}

VisualRunCost visual_run_cost(const sim::Simulation& sim, const VisualCostOptions& options) {
  VisualRunCost out;
  const sim::Scenario& s = sim.scenario();
  if (!s.visual_servo.enabled) return out;
  out.present = true;
  const sim::Summary summary = sim::compute_summary(sim);
  const sim::VisualServoMetrics& v = *summary.visual_servo;
  out.positioned = sim::criterion("fig5.positioned").judge(s, summary).met;
  out.diverged = v.diverged;
  out.target_lost = v.frames_with_lost_points > 0;
  out.rms_final = v.rms3d_final;
  out.tolerance = v.tolerance;
  out.levels = options.levels;
  const sim::Log& log = sim.log();
  const size_t t_col = log.column("t"), max_col = log.column("err3d_max");
  const double end = sim.outcome().end_time, start = v.servo_start;
  out.servo_time = end - start;
  const size_t L = options.levels.size();
  std::vector<double> last_above(L, -1);
  out.soft_time.assign(L, 0);
  // The rows are at the control rate: the integral is the sum of the rows' share times dt.
  for (size_t r = 0; r + 1 < log.rows(); ++r) {
    const double t = log.at(r, t_col);
    if (t < start - 1e-9) continue;
    const double dt = log.at(r + 1, t_col) - t, e = log.at(r, max_col);
    for (size_t l = 0; l < L; ++l) {
      out.soft_time[l] += dt * soft_above(e, options.levels[l], options.softness);
      if (e >= options.levels[l]) last_above[l] = t;
    }
  }
  if (log.rows() > 0)
    for (size_t l = 0; l < L; ++l)
      if (log.at(log.rows() - 1, max_col) >= options.levels[l])
        last_above[l] = log.at(log.rows() - 1, t_col);
  // As time_to_tolerance (sim/metrics.cpp): from the servo's start until the error stays below.
  for (size_t l = 0; l < L; ++l)
    out.time_to.push_back(last_above[l] < 0            ? 0
                          : last_above[l] < end - 1e-9 ? last_above[l] - start
                                                       : std::nan(""));
  double time = 0;
  for (double x : out.soft_time) time += x;
  out.cost = options.rms_weight * std::pow(out.rms_final / out.tolerance, 2) +
             (out.servo_time > 0 ? options.time_weight * time / out.servo_time : 0);
  if (out.diverged || sim.outcome().diverged) out.cost = std::nan("");
  return out;
}

std::string visual_text(const VisualRunCost& v) {
  std::string t = fmt::format("{} {} {} {} {:.17g} {:.17g} {:.17g} {:.17g} {}", v.present ? 1 : 0,
                              v.positioned ? 1 : 0, v.diverged ? 1 : 0, v.target_lost ? 1 : 0,
                              v.rms_final, v.tolerance, v.servo_time, v.cost, v.levels.size());
  for (size_t l = 0; l < v.levels.size(); ++l)
    t += fmt::format(" {:.17g} {:.17g} {:.17g}", v.levels[l], v.time_to[l], v.soft_time[l]);
  return t;
}

VisualRunCost visual_from_text(std::istream& in) {
  VisualRunCost v;
  int present = 0, positioned = 0, diverged = 0, lost = 0;
  size_t L = 0;
  std::string rms, tol, servo, cost;
  in >> present >> positioned >> diverged >> lost >> rms >> tol >> servo >> cost >> L;
  // strtod reads nan and inf, which >> does not.
  auto num = [](const std::string& x) { return std::strtod(x.c_str(), nullptr); };
  v.present = present != 0, v.positioned = positioned != 0, v.diverged = diverged != 0;
  v.target_lost = lost != 0;
  v.rms_final = num(rms), v.tolerance = num(tol), v.servo_time = num(servo), v.cost = num(cost);
  for (size_t l = 0; l < L && in; ++l) {
    std::string a, b, c;
    in >> a >> b >> c;
    v.levels.push_back(num(a)), v.time_to.push_back(num(b)), v.soft_time.push_back(num(c));
  }
  return v;
}

}  // namespace ars::tune

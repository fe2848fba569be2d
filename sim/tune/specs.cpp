#include "sim/tune/specs.hpp"

#include "sim/physical_limits.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace ars::tune {

const char* Spec::kind_name(Kind k) {
  switch (k) {
    case Kind::recovery:
      return "recovery";
    case Kind::overshoot:
      return "overshoot";
    case Kind::joint_position:
      return "joint_position";
    case Kind::joint_velocity:
      return "joint_velocity";
    case Kind::rotor_thrust:
      return "rotor_thrust";
  }
  return "?";
}

std::string Spec::name() const {
  return channel.empty() ? kind_name(kind) : fmt::format("{} {}", kind_name(kind), channel);
}

std::string Spec::bound() const {
  switch (kind) {
    case Kind::recovery:
      return fmt::format(
          "|{0} - {0}*| <= {1} x amplitude from {2} after each payload event", channel,
          tolerance < 0 ? std::string("metrics.tolerance") : fmt::format("{:g}", tolerance),
          within < 0 ? std::string("metrics.recovery_limit s") : fmt::format("{:g} s", within));
    case Kind::overshoot:
      return fmt::format("|{0} - {0}*| <= {1:g} x amplitude after the transient", channel, limit);
    case Kind::joint_position:
      return fmt::format("every joint within [lower + {0:g}, upper - {0:g}] rad", margin);
    case Kind::joint_velocity:
      return fmt::format("every |q_dot_j| <= {:g} x its velocity limit", 1 - margin);
    case Kind::rotor_thrust:
      return fmt::format("every rotor's demand within [{:g}, {:g}] x max_thrust", margin,
                         1 - margin);
  }
  return {};
}

namespace {

// Accumulates samples x into (M, S) with a running rescale (exact, no overflow).
struct Accumulator {
  double rho;
  SpecSample s;
  void add(double x) {
    if (!(x == x)) {
      s.max = std::nan("");
      return;
    }
    if (std::isnan(s.max)) return;
    if (x > s.max) {
      s.sum = s.sum * std::exp(rho * (s.max - x)) + 1;
      s.max = x;
    } else {
      s.sum += std::exp(rho * (x - s.max));
    }
  }
};

const sim::Channel* find_channel(const sim::Simulation& sim, const std::string& name) {
  for (const sim::Channel& c : sim.channels())
    if (c.name == name && c.amplitude > 0) return &c;
  return nullptr;
}

}  // namespace

std::vector<SpecSample> spec_samples(const std::vector<Spec>& specs, const sim::Simulation& sim,
                                     double t0) {
  std::vector<SpecSample> out;
  const sim::Log& log = sim.log();
  const sim::Scenario& scenario = sim.scenario();
  const size_t t_col = log.column("t");
  const bool diverged = sim.outcome().diverged;
  for (const Spec& spec : specs) {
    Accumulator a{spec.sharpness, {}};
    switch (spec.kind) {
      case Spec::Kind::recovery:
      case Spec::Kind::overshoot: {
        const sim::Channel* c = find_channel(sim, spec.channel);
        if (!c) break;
        const double scale = c->amplitude * (spec.kind == Spec::Kind::overshoot ? spec.limit
                                             : spec.tolerance < 0 ? scenario.metrics.tolerance
                                                                  : spec.tolerance);
        const double within = spec.within < 0 ? scenario.metrics.recovery_limit : spec.within;
        for (size_t r = 0; r < log.rows(); ++r) {
          const double t = log.at(r, t_col);
          bool in = false;
          if (spec.kind == Spec::Kind::overshoot) {
            in = t >= t0;
          } else {
            for (const sim::PayloadEvent& e : scenario.events) in = in || t >= e.time + within;
          }
          if (!in) continue;
          const double e = (log.at(r, c->true_column) - log.at(r, c->reference_column)) / scale;
          a.add(e * e);
        }
        break;
      }
      case Spec::Kind::joint_position:
      case Spec::Kind::joint_velocity: {
        const sim::JointLimits limits(sim.plant().kernels());
        const sim::LogGroup& g = log.group(spec.kind == Spec::Kind::joint_position ? "q" : "qdot");
        for (size_t j = 0; j < g.width; ++j) {
          const Eigen::Index jj = static_cast<Eigen::Index>(j);
          double centre = 0, half = 0;
          if (spec.kind == Spec::Kind::joint_position) {
            if (!std::isfinite(limits.lower(jj)) || !std::isfinite(limits.upper(jj))) continue;
            centre = 0.5 * (limits.lower(jj) + limits.upper(jj));
            half = 0.5 * (limits.upper(jj) - limits.lower(jj)) - spec.margin;
          } else {
            if (!(limits.velocity(jj) > 0)) continue;
            half = (1 - spec.margin) * limits.velocity(jj);
          }
          for (size_t r = 0; r < log.rows(); ++r) {
            const double x = (log.at(r, g[j]) - centre) / half;
            a.add(x * x);
          }
        }
        break;
      }
      case Spec::Kind::rotor_thrust: {
        const sim::RotorAllocation allocation(scenario.physical.rotors);
        const double F = scenario.physical.rotors.max_thrust;
        const sim::LogGroup &gamma = log.group("Gamma"), &attitude = log.group("attitude");
        const size_t u_col = log.column("u");
        Eigen::VectorXd f(scenario.physical.rotors.rotors());
        for (size_t r = 0; r < log.rows(); ++r) {
          if (scenario.flip.active(log.at(r, t_col))) continue;  // as limits_metrics
          const Eigen::Vector3d G(log.at(r, gamma[0]), log.at(r, gamma[1]), log.at(r, gamma[2]));
          allocation.demand(
              sim::body_wrench(log.at(r, u_col), G, log.at(r, attitude[0]), log.at(r, attitude[1])),
              f);
          for (Eigen::Index i = 0; i < f.size(); ++i) {
            const double x = (f(i) - 0.5 * F) / ((0.5 - spec.margin) * F);
            a.add(x * x);
          }
        }
        break;
      }
    }
    if (diverged) a.s.max = std::nan("");
    out.push_back(a.s);
  }
  return out;
}

double spec_envelope(const std::vector<SpecSample>& runs, double sharpness) {
  double m = -1e300;
  bool any = false;
  for (const SpecSample& s : runs) {
    if (std::isnan(s.max)) return std::nan("");
    if (s.sum > 0) m = std::max(m, s.max), any = true;
  }
  if (!any) return 0;
  double total = 0;
  for (const SpecSample& s : runs)
    if (s.sum > 0) total += s.sum * std::exp(sharpness * (s.max - m));
  return m + std::log(total) / sharpness;
}

double spec_maximum(const std::vector<SpecSample>& runs) {
  double m = 0;
  for (const SpecSample& s : runs) {
    if (std::isnan(s.max)) return std::nan("");
    if (s.sum > 0) m = std::max(m, s.max);
  }
  return m;
}

std::string spec_check(const Spec& spec, const sim::Scenario& scenario, double duration) {
  if (spec.kind != Spec::Kind::recovery && spec.kind != Spec::Kind::overshoot) return {};
  if (spec.kind == Spec::Kind::recovery) {
    if (scenario.events.empty())
      return fmt::format("scenario '{}' has no payload event to recover from", scenario.name);
    const double within = spec.within < 0 ? scenario.metrics.recovery_limit : spec.within;
    for (const sim::PayloadEvent& e : scenario.events)
      if (e.time + within >= duration)
        return fmt::format(
            "the window after the event at {:g} s + {:g} s does not fit in the runs' {:g} s",
            e.time, within, duration);
  }
  return {};
}

}  // namespace ars::tune

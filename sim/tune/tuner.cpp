#include "sim/tune/tuner.hpp"

#include "runtime/model.hpp"
#include "sim/rng.hpp"
#include "sim/scenario.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

namespace ars::tune {

namespace {
double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

namespace {

WorkspaceOptions workspace_options(const Job& job, const ars_kernels* kernels) {
  WorkspaceOptions w;
  w.joints = joint_ranges(kernels);
  w.samples = job.workspace_samples;
  w.seed = job.workspace_seed;
  w.attitudes = job.attitudes;
  w.payload_masses = job.payload_masses;
  if (w.payload_masses.empty()) {
    // No payload, and the total each scenario grasps (the plant's mass after its events).
    w.payload_masses = {0.0};
    for (const sim::Scenario& s : job.scenarios) {
      double total = 0;
      for (const sim::PayloadEvent& e : s.events) total += e.mass;
      if (total > 0 && std::find(w.payload_masses.begin(), w.payload_masses.end(), total) ==
                           w.payload_masses.end())
        w.payload_masses.push_back(total);
    }
  }
  for (const sim::Scenario& s : job.scenarios) w.extra_configurations.push_back(s.q0);
  return w;
}

const ars_kernels* job_kernels(const Job& job) {
  const sim::Scenario& first = job.scenarios.front();
  const ars_kernels* kernels = sim::find_model(first.model);
  if (!kernels)
    throw JobError(fmt::format("{}: model '{}' is not built in", job.file, first.model));
  return kernels;
}

}  // namespace

InnerStability job_inner_stability(
    const Job& job, const std::vector<std::pair<std::string, runtime::InnerGains>>& probes) {
  bool varies = false;
  for (const GainVariable& v : job.variables)
    varies |= v.kind == GainVariable::Kind::K_r || v.kind == GainVariable::Kind::alpha_r;
  if (!varies || !job.inner_enabled) return {};
  const ars_kernels* kernels = job_kernels(job);
  Eigen::VectorXd theta(kernels->num_params);
  kernels->default_parameters(theta.data());
  InnerOptions o;
  o.margin = job.inner_margin;
  o.cases = job.inner_cases;
  o.dt = 0;
  for (const sim::Scenario& s : job.scenarios) {
    o.fraction = std::max(o.fraction, s.model_error);
    o.dt = std::max(o.dt, 1 / s.control_rate);
  }
  Eigen::Vector3d p_BS;
  runtime::camera_in_body(kernels, p_BS, o.R_BS);
  // Probes: the start, the stiffest gains the bounds allow, and the integral's corner (K_r low,
  // alpha_r high: the slow poles' limit dt alpha < K).
  GainSet upper = job.start, corner = job.start;
  for (const GainVariable& v : job.variables) {
    if (v.kind == GainVariable::Kind::K_r) v.set(upper, v.upper), v.set(corner, v.lower);
    if (v.kind == GainVariable::Kind::alpha_r) v.set(upper, v.upper), v.set(corner, v.upper);
  }
  if (!probes.empty())
    return find_inner_cases(kernels, theta, workspace_options(job, kernels), o, probes);
  std::vector<std::pair<std::string, runtime::InnerGains>> all = {
      {"start", job.start.inner},
      {"upper bounds", upper.inner},
      {"K_r lower, alpha_r upper", corner.inner}};
  if (job.initial) all.emplace_back("initial", job.initial->inner);
  // inner_stability.probes more, log-uniform in the box of the varied inner gains: where the
  // optimiser may go (the start's worst cases alone missed the tuned gains' by rho 1.35).
  sim::Rng rng(job.workspace_seed);
  for (int i = 0; i < job.inner_probes; ++i) {
    GainSet g = job.initial ? *job.initial : job.start;
    for (const GainVariable& v : job.variables)
      if (v.kind == GainVariable::Kind::K_r || v.kind == GainVariable::Kind::alpha_r)
        v.set(g, v.lower * std::pow(v.upper / v.lower, rng.uniform()));
    all.emplace_back(fmt::format("random {}", i + 1), g.inner);
  }
  return find_inner_cases(kernels, theta, workspace_options(job, kernels), o, all);
}

WorkspaceBound job_workspace(const Job& job) {
  const sim::Scenario& first = job.scenarios.front();
  const ars_kernels* kernels = sim::find_model(first.model);
  if (!kernels)
    throw JobError(fmt::format("{}: model '{}' is not built in", job.file, first.model));
  Eigen::VectorXd theta(kernels->num_params);
  kernels->default_parameters(theta.data());

  const WorkspaceOptions w = workspace_options(job, kernels);
  return evaluate_workspace(kernels, theta, w);
}

std::vector<sim::Scenario> training_runs(const Job& job) {
  std::vector<sim::Scenario> runs;
  for (const sim::Scenario& s : job.scenarios)
    for (std::uint64_t seed : job.training_seeds) {
      sim::Scenario r = s;
      r.seed = seed;
      if (job.training_duration > 0) r.duration = std::min(r.duration, job.training_duration);
      runs.push_back(r);
    }
  return runs;
}

std::vector<sim::Scenario> held_out_runs(const Job& job) {
  std::vector<sim::Scenario> runs;
  for (const sim::Scenario& s : job.scenarios)
    for (std::uint64_t seed : job.held_out_seeds) {
      sim::Scenario r = s;
      r.seed = seed;
      runs.push_back(r);
    }
  return runs;
}

JobResult run_job(const Job& job, std::FILE* progress) {
  const auto t0 = std::chrono::steady_clock::now();
  JobResult out;
  out.job = job;

  // The bound (38) over the workspace.
  out.workspace = job_workspace(job);
  out.constraints.beta = out.workspace.beta;
  out.constraints.k = out.workspace.k;
  out.constraints.g = out.workspace.g;
  out.constraints.margin = job.margin;
  out.inner = job_inner_stability(job);
  if (progress)
    fmt::print(progress,
               "ars-tune {}: bound (38) over the workspace: beta = (1/u)|B12 A^+| <= {:.5g} s^2, "
               "k = |B11|/|B12| >= {:.5g} 1/m; with margin {:.3g}: alpha1 <= {:.5g}, "
               "k1(k1+k2)+alpha1 <= {:.5g} (38b) and <= {:.5g} (condensed)\n  {}\n",
               job.name, out.workspace.beta, out.workspace.k, job.margin, out.constraints.limit_a(),
               out.constraints.limit_b(), out.constraints.limit_condensed(),
               out.workspace.sampling);

  // The tuning on the training runs.
  std::vector<int> groups;
  for (size_t sc = 0; sc < job.scenarios.size(); ++sc)
    for (size_t k = 0; k < job.training_seeds.size(); ++k) groups.push_back(static_cast<int>(sc));
  TrackingObjective objective(training_runs(job), job.cost_transient, job.gradient.threads, groups,
                              job.cost);
  if (job.cost.normalise) out.scenario_scales = objective.normalise_at(job.start);
  TuningProblem problem;
  problem.variables = job.variables;
  problem.start = job.initial ? *job.initial : job.start;
  problem.constraints = out.constraints;
  problem.inner = out.inner;
  if (progress && !out.inner.cases.empty())
    fmt::print(progress,
               "ars-tune {}: inner loop at dt = {:g} s: rho <= 1 with gain margin {:.3g} on {} "
               "worst cases; rho at the start gains {:.6f}\n  {}\n",
               job.name, out.inner.dt, out.inner.margin, out.inner.cases.size(),
               out.inner.worst(job.start.inner), out.inner.sampling);
  problem.cost = [&objective](const std::vector<GainSet>& c) { return objective(c); };
  if (!job.cost.specs.empty()) {
    problem.evaluate = [&objective](const std::vector<GainSet>& c) {
      return objective.evaluate(c);
    };
    for (const Spec& s : job.cost.specs) problem.spec_names.push_back(s.name());
  }
  problem.gradient = job.gradient;
  problem.ipopt = job.ipopt;
  const auto t_tune = std::chrono::steady_clock::now();
  try {
    // Cutting planes on the inner loop: the cases were searched at probe gains, and the
    // optimiser may move to gains whose own worst (configuration, vertex) is none of them.
    // After each solve the search runs again at its result; the cases it finds that break
    // rho <= 1 join the constraint, and Ipopt starts again from that result.
    for (int round = 1;; ++round) {
      // ipopt.max_wall_time is the budget of the whole tuning, every round included.
      // The first solve leaves inner_stability.reserve for the rounds after it.
      const double reserve = round == 1 && job.inner_rounds > 1 ? job.inner_reserve : 0;
      problem.ipopt.max_wall_time =
          std::max(1.0, job.ipopt.max_wall_time - reserve - since(t_tune));
      TuningResult t = solve(problem, progress);
      if (round > 1) {
        // One record of the whole solve: counts add up, the history continues.
        TuningResult& a = out.tuning;
        const int offset = a.history.empty() ? 0 : a.history.back().iteration + 1;
        for (IterationRecord& h : t.history) h.iteration += offset;
        t.history.insert(t.history.begin(), a.history.begin(), a.history.end());
        t.start_cost = a.start_cost;
        t.iterations += offset;
        t.trial_points += a.trial_points, t.trial_diverged += a.trial_diverged;
        t.stencil_points += a.stencil_points, t.stencil_diverged += a.stencil_diverged;
        t.cost_evaluations += a.cost_evaluations;
        t.wall += a.wall;
      }
      out.tuning = std::move(t);
      if (!inner_constrained(problem)) break;
      const runtime::InnerGains& at = out.tuning.gains.inner;
      InnerStability found =
          job_inner_stability(job, {{fmt::format("round {} result", round), at}});
      const double before = problem.inner.worst(at), after = found.worst(at);
      std::string line = fmt::format(
          "round {}: {} cases, rho at the result {:.6f}; the search at the result finds {:.6f}",
          round, problem.inner.cases.size(), before, after);
      const bool breaks = after > 1;
      out.inner_search_worst = after;
      const bool out_of_time = since(t_tune) >= job.ipopt.max_wall_time;
      if (breaks && round < job.inner_rounds && !out_of_time) {
        const std::vector<double> values = found.values(at);
        for (size_t c = 0; c < found.cases.size(); ++c)
          if (values[c] > 1) problem.inner.cases.push_back(found.cases[c]);
        line += fmt::format(" > 1: its cases that break it join the constraint ({} in all)",
                            problem.inner.cases.size());
      } else {
        line += !breaks       ? " <= 1: done"
                : out_of_time ? " > 1, and ipopt.max_wall_time is spent"
                              : " > 1, and no round is left (inner_stability.rounds)";
      }
      out.inner_rounds.push_back(line);
      if (progress) fmt::print(progress, "ars-tune {}: inner loop {}\n", job.name, line);
      if (!breaks || round >= job.inner_rounds || out_of_time) break;
      problem.start = out.tuning.gains;
    }
    out.inner = problem.inner;
  } catch (const InfeasibleError&) {
    throw;
  } catch (const std::runtime_error&) {
    // A training run that diverges at the starting gains gives the tuner nothing to start
    // from: it is named (scenario, seed, time, cause) as ars sim names a divergence.
    const std::vector<RunCost> start = objective.runs(job.start);
    for (size_t i = 0; i < start.size(); ++i)
      if (start[i].diverged) {
        const sim::Scenario& run = objective.scenarios()[i];
        throw std::runtime_error(fmt::format(
            "{}: the starting gains fail on training run {} of {} (scenario '{}', seed {}): {}",
            job.file, i + 1, start.size(), run.name, run.seed, start[i].message));
      }
    throw;
  }
  out.tuning_wall = since(t_tune);
  out.spec_unmet = out.tuning.unmet;
  out.bound_holds = out.constraints.hold(out.tuning.gains.outer);
  out.inner_holds = out.inner.hold(out.tuning.gains.inner) && out.inner_search_worst <= 1;

  if (job.gradient.check) {
    // The objective's gradient at the result by the job's forward (or central) differences and
    // by central ones, in one batch: the error of the gradient Ipopt converged with.
    const auto t_check = std::chrono::steady_clock::now();
    const size_t n = job.variables.size();
    const double h = job.gradient.step;
    std::vector<double> x(n);
    for (size_t i = 0; i < n; ++i) x[i] = std::log(job.variables[i].get(out.tuning.gains));
    std::vector<GainSet> batch{out.tuning.gains};
    for (size_t i = 0; i < n; ++i)
      for (double side : {1.0, -1.0}) {
        std::vector<double> xs = x;
        xs[i] += side * h;
        batch.push_back(gains_at(job.variables, out.tuning.gains, xs.data()));
      }
    const std::vector<double> c = objective(batch);
    const double scale = 1 / out.tuning.start_cost;
    for (size_t i = 0; i < n; ++i) {
      const double plus = c[1 + 2 * i], minus = c[2 + 2 * i];
      out.gradient_forward.push_back(scale * (plus - c[0]) / h);
      out.gradient_central.push_back(scale * (plus - minus) / (2 * h));
    }
    out.gradient_check_wall = since(t_check);
  }

  // Training runs at both gain sets (for the report), then the held-out runs at full length.
  out.training_start = objective.runs(job.start);
  out.training_tuned = objective.runs(out.tuning.gains);
  if (!job.cost.specs.empty()) {
    out.spec_start = objective.spec_envelopes(out.training_start);
    out.spec_tuned = objective.spec_envelopes(out.training_tuned);
    out.spec_max_start = objective.spec_maxima(out.training_start);
    out.spec_max_tuned = objective.spec_maxima(out.training_tuned);
  }
  const auto t_held = std::chrono::steady_clock::now();
  const std::vector<sim::Scenario> held = held_out_runs(job);
  std::vector<sim::Scenario> all;
  for (const sim::Scenario& s : held) {
    sim::Scenario a = s, b = s;
    apply(job.start, a);
    apply(out.tuning.gains, b);
    all.push_back(a), all.push_back(b);
  }
  if (progress)
    fmt::print(progress,
               "ars-tune {}: evaluating {} held-out runs (full duration) at the start "
               "and the tuned gains\n",
               job.name, held.size());
  const std::vector<RunCost> costs =
      simulate_costs(all, job.cost_transient, job.gradient.threads, job.cost.visual);
  for (size_t i = 0; i < held.size(); ++i) {
    HeldOutRun h;
    h.scenario = held[i].name;
    h.seed = held[i].seed;
    h.start = costs[2 * i], h.tuned = costs[2 * i + 1];
    out.held_out_diverged_start += h.start.diverged,
        out.held_out_diverged_tuned += h.tuned.diverged;
    out.held_out_start += h.start.cost / static_cast<double>(held.size());
    out.held_out_tuned += h.tuned.cost / static_cast<double>(held.size());
    out.held_out.push_back(h);
  }
  out.reduction = 1 - out.held_out_tuned / out.held_out_start;
  out.held_out_wall = since(t_held);
  if (job.validation.enabled()) {
    if (progress)
      fmt::print(progress,
                 "ars-tune {}: validation on {} fresh seeds x {} condition(s) at the start and the "
                 "tuned gains (full duration)\n",
                 job.name, job.validation.seeds.size(), job.validation.conditions.size());
    out.validation = validate(job.scenarios, job.validation, job.start, out.tuning.gains,
                              job.cost_transient, job.gradient.threads, progress, job.cost.visual);
  }
  out.wall = since(t0);
  return out;
}

}  // namespace ars::tune

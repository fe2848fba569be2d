#include "sim/tune/report.hpp"

#include "sim/tune/visual_report.hpp"

#include "sim/output.hpp"
#include "sim/scenario.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace ars::tune {

namespace {

std::string list(const Eigen::VectorXd& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += fmt::format("{}{}", i ? ", " : "", v(i));
  return s + "]";
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(fmt::format("{}: expected a readable file, found none", path));
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string pct(double x) { return fmt::format("{:+.1f}%", 100 * x); }

// A table cell: '|' escaped.
std::string cell(const std::string& text) {
  std::string out;
  for (char ch : text) out += ch == '|' ? std::string("\\|") : std::string(1, ch);
  return out;
}

std::string vec_text(const Eigen::VectorXd& v, int digits = 3) {
  std::string s;
  for (Eigen::Index i = 0; i < v.size(); ++i)
    s += fmt::format("{}{:.{}f}", i ? ", " : "", v(i), digits);
  return s;
}

std::string error_text(const std::vector<sim::BodyError>& e) {
  std::string s;
  for (size_t b = 0; b < e.size(); ++b)
    s += fmt::format("{}{:+.0f}/{:+.0f}/{:+.0f}", b ? " " : "", 100 * (e[b].mass - 1),
                     100 * (e[b].com - 1), 100 * (e[b].inertia - 1));
  return s;
}

std::string inner_section(const JobResult& r) {
  const InnerStability& in = r.inner;
  if (in.cases.empty()) return {};
  std::string s = "## The inner loop at the control rate\n\n";
  s += fmt::format(
      "Spectral radius rho of the sampled map of the attitude-rate and joint-rate loops of (27) "
      "at dt = {:g} s, with the true-to-model gain M = G^-1 S_t^-1 S_m G scaled by 1 + {:.3g} "
      "(gain margin); each case below is a constraint rho <= 1. Cases: {}.\n\n",
      in.dt, in.margin, in.sampling);
  s += "| case | found with | q (rad) | payload (kg) | model error per body, % (mass/com/inertia) "
       "| largest eig(M) | rho, start | rho, tuned |\n|---|---|---|---|---|---|---|---|\n";
  for (size_t c = 0; c < in.cases.size(); ++c) {
    const InnerCase& k = in.cases[c];
    const Eigen::VectorXcd ev = k.M.eigenvalues();
    double top = 0;
    for (Eigen::Index i = 0; i < ev.size(); ++i) top = std::max(top, ev(i).real());
    InnerStability one = in;
    one.cases = {k};
    s += fmt::format("| {} | {} | {} | {:.3g} | {} | {:.4f} | {:.6f} | {:.6f} |\n", c + 1, k.probe,
                     vec_text(k.q), k.payload, error_text(k.error), top,
                     one.worst(r.job.start.inner), one.worst(r.tuning.gains.inner));
  }
  if (!r.inner_rounds.empty()) {
    s += "\nCutting-plane rounds (after each solve the worst cases are searched again at its "
         "result; those that break rho <= 1 join the constraint and Ipopt restarts there):\n\n";
    for (const std::string& line : r.inner_rounds) s += "- " + line + "\n";
  }
  s += fmt::format(
      "\nLargest rho: start {:.6f}, tuned {:.6f} (the last search at the tuned gains: {:.6f}); "
      "the tuned gains hold rho <= 1 on every case: **{}**.\n\n",
      in.worst(r.job.start.inner), in.worst(r.tuning.gains.inner), r.inner_search_worst,
      r.inner_holds ? "yes" : "NO");
  return s;
}

std::string specs_section(const JobResult& r) {
  const std::vector<Spec>& specs = r.job.cost.specs;
  if (specs.empty()) return {};
  std::string s = "## Time-domain specifications\n\n";
  s += fmt::format(
      "Each is a constraint on every training run ({} runs), its samples x <= 1 combined into "
      "the Kreisselmeier-Steinhauser envelope KS = M + log(sum exp(rho (x - M))) / rho >= max x "
      "(docs/tuning.md, \"Time-domain specifications\"); the table gives KS and the hard maximum "
      "M of the samples.\n\n",
      r.training_start.size());
  if (!r.spec_unmet.empty()) s += "**Not met**: " + r.spec_unmet + ".\n\n";
  s += "| specification | bound | KS start | max start | KS tuned | max tuned | holds |\n"
       "|---|---|---|---|---|---|---|\n";
  auto at = [](const std::vector<double>& v, size_t i) {
    return i < v.size() ? v[i] : std::nan("");
  };
  for (size_t i = 0; i < specs.size(); ++i)
    s += fmt::format("| {} | {} | {:.4g} | {:.4g} | {:.4g} | {:.4g} | {} |\n", specs[i].name(),
                     cell(specs[i].bound()), at(r.spec_start, i), at(r.spec_max_start, i),
                     at(r.spec_tuned, i), at(r.spec_max_tuned, i),
                     at(r.spec_tuned, i) <= 1 ? "yes" : "**NO**");
  return s + "\n";
}

std::string validation_section(const JobResult& r) {
  const ValidationResult& v = r.validation;
  if (v.rows.empty()) return {};
  const ValidationOptions& o = r.job.validation;
  std::string s = "## Validation on fresh seeds\n\n";
  s += fmt::format(
      "{} seeds ({}..{}), none used in training or held out, per scenario and condition, at the "
      "scenarios' full duration, the start and the tuned gains on the same seeds (the campaign "
      "engine; {} simulations, {:.1f} s). A failure is a run that diverged (the simulator's "
      "divergence limits) or broke a physical limit, measured whether or not the plant applies "
      "them: a joint beyond its position limits or faster than its velocity limit, a commanded "
      "joint torque at its effort limit, or the rotors' demand outside [0, max_thrust] for "
      "longer than {:g} s. J as above, over the runs that did not diverge.\n\n",
      o.seeds.size(), o.seeds.front(), o.seeds.back(), v.simulations, v.wall,
      o.max_rotor_saturation);
  s += "| condition | failures, start | failures, tuned | median J, start | median J, tuned | "
       "median change | 90% J, start | 90% J, tuned | worst J, start | worst J, tuned |\n"
       "|---|---|---|---|---|---|---|---|---|---|\n";
  bool nominal_ok = true, failures_ok = true, median_ok = true;
  for (size_t i = 0; i < v.rows.size(); ++i) {
    const ValidationRow& w = v.rows[i];
    s += fmt::format(
        "| {} | {} / {} | {} / {} | {:.4e} | {:.4e} | {} | {:.4e} | {:.4e} | {:.4e} | "
        "{:.4e} |\n",
        cell(w.condition), w.start.failures, w.start.runs, w.tuned.failures, w.tuned.runs,
        w.start.median, w.tuned.median, pct(w.tuned.median / w.start.median - 1), w.start.p90,
        w.tuned.p90, w.start.worst, w.tuned.worst);
    if (i == 0) nominal_ok = w.tuned.failures == 0;
    if (i > 0) failures_ok = failures_ok && w.tuned.failures <= w.start.failures;
    median_ok = median_ok && w.tuned.median <= 0.5 * w.start.median;
  }
  s += fmt::format(
      "\nTargets: no failure of the tuned gains at the nominal conditions: **{}**; at every "
      "variation no more failures than the start gains: **{}**; median J at least 50% below "
      "the start gains' everywhere: **{}**.\n\n",
      nominal_ok ? "met" : "NOT met", failures_ok ? "met" : "NOT met",
      median_ok ? "met" : "NOT met");
  s += "Failures by cause (diverged / joint position / joint velocity / joint effort / rotor "
       "saturation; a run may have several):\n\n| condition | start | tuned |\n|---|---|---|\n";
  auto causes = [](const ValidationStats& st) {
    return fmt::format("{} / {} / {} / {} / {}", st.diverged, st.joint_position, st.joint_velocity,
                       st.joint_effort, st.rotor_saturation);
  };
  for (const ValidationRow& w : v.rows)
    s += fmt::format("| {} | {} | {} |\n", cell(w.condition), causes(w.start), causes(w.tuned));
  s += "\n";
  auto failed = [](const ValidationStats& st) {
    std::vector<std::string> t;
    for (size_t k = 0; k < st.failed_seeds.size(); ++k)
      t.push_back(fmt::format("{} ({})", st.failed_seeds[k], st.failed_causes[k]));
    return fmt::format("{}", fmt::join(t, ", "));
  };
  for (const ValidationRow& w : v.rows)
    if (!w.tuned.failed_seeds.empty() || !w.start.failed_seeds.empty())
      s += fmt::format("Failed seeds, {}: start [{}], tuned [{}].\n\n", w.condition,
                       failed(w.start), failed(w.tuned));
  s += "![validation](validation.png)\n\n";
  if (!v.responses.empty()) {
    s += "Time responses (`responses.png`) of the nominal condition's best, median and worst run "
         "by J (a failed run counts as worst), simulated again:\n\n| gains | run | seed | J |\n"
         "|---|---|---|---|\n";
    for (const TimeResponse& tr : v.responses)
      s += fmt::format("| {} | {} | {} | {:.4e} |\n", tr.tuned ? "tuned" : "start", tr.label,
                       tr.seed, tr.cost);
    s += "\n![responses](responses.png)\n\n";
  }
  return s;
}

std::string optimiser_section(const JobResult& r) {
  const TuningResult& t = r.tuning;
  std::string s;
  s += fmt::format(
      "Final KKT error (Ipopt's NLP error at its last point): {:.3e} scaled (the objective "
      "scaled by 1 / J(start)), {:.3e} unscaled. Ipopt's trial points: {} evaluated, {} "
      "diverged (an evaluation error: Ipopt cuts its step back); finite-difference stencil "
      "points: {} evaluated, {} diverged.\n\n",
      t.kkt_error, t.kkt_error_unscaled, t.trial_points, t.trial_diverged, t.stencil_points,
      t.stencil_diverged);
  if (t.wall_stop == "between iterations")
    s += fmt::format(
        "Stopped by `ipopt.max_wall_time` ({:g} s) between iterations; Ipopt's status "
        "{}.\n\n",
        r.job.ipopt.max_wall_time, t.status);
  else if (!t.wall_stop.empty())
    s += fmt::format(
        "Stopped by `ipopt.max_wall_time` ({:g} s) {}: from then on every point Ipopt asked "
        "for was refused unevaluated (an evaluation error), and Ipopt ended with status {}. "
        "The result is the best evaluated point that holds every constraint.\n\n",
        r.job.ipopt.max_wall_time, t.wall_stop, t.status);
  if (!r.gradient_forward.empty()) {
    // gradient.check: the gradient's own error, the floor under Ipopt's dual infeasibility.
    double worst = 0, norm = 0;
    std::string rows;
    for (size_t i = 0; i < r.gradient_forward.size(); ++i) {
      const double f = r.gradient_forward[i], c = r.gradient_central[i];
      worst = std::max(worst, std::abs(f - c));
      norm = std::max(norm, std::abs(c));
      rows += fmt::format("| {} | {:.4e} | {:.4e} | {:.2e} |\n", r.job.variables[i].name(), f, c,
                          f - c);
    }
    s += fmt::format(
        "The objective's gradient at the result (dJ/dlog(gain) in Ipopt's scaling, J / J(start); "
        "step {:g}; {:.1f} s): forward differences against central "
        "ones, "
        "the finer reference (error O(h^2) against O(h)). Largest difference {:.3e}, "
        "largest central component {:.3e}: "
        "Ipopt's dual infeasibility cannot be resolved below about {:.1e}.\n\n"
        "| gain | forward | central | difference |\n|---|---|---|---|\n{}\n",
        r.job.gradient.step, r.gradient_check_wall, worst, norm, worst, rows);
  }
  if (t.final_x.size() != r.job.variables.size()) return s;
  const GainSet& g1 = t.gains;
  std::string bounds;
  for (size_t i = 0; i < r.job.variables.size(); ++i) {
    const GainVariable& v = r.job.variables[i];
    const double lo = std::log(v.lower), hi = std::log(v.upper), x = t.final_x[i];
    const double zl = i < t.z_lower.size() ? t.z_lower[i] : std::nan("");
    const double zu = i < t.z_upper.size() ? t.z_upper[i] : std::nan("");
    if (x - lo < 1e-3)
      bounds += fmt::format("| {} | lower {:.6g} | {:.6g} | {:.3e} |\n", v.name(), v.lower,
                            std::exp(x), zl);
    else if (hi - x < 1e-3)
      bounds += fmt::format("| {} | upper {:.6g} | {:.6g} | {:.3e} |\n", v.name(), v.upper,
                            std::exp(x), zu);
  }
  s += "Active variable bounds at Ipopt's final point (within 0.1% of the bound; z: Ipopt's "
       "bound multiplier, scaled):\n\n";
  s += bounds.empty() ? "none\n\n"
                      : "| gain | bound | value | z |\n|---|---|---|---|\n" + bounds + "\n";
  s += active_constraints_table(t);
  const bool same = gains_yaml_map(g1) ==
                    gains_yaml_map(gains_at(r.job.variables, r.job.start, t.final_x.data()));
  s += same ? "The result is Ipopt's final point.\n\n"
            : "The result is not Ipopt's final point but the best evaluated point that holds every "
              "constraint (docs/tuning.md, \"Stopping\").\n\n";
  return s;
}

}  // namespace

std::string active_constraints_table(const TuningResult& t) {
  // Every active row of (38) and the specifications; of the inner loop's (up to r rows per case,
  // hundreds with many cases) the kInnerRows with the largest multipliers, the rest counted.
  constexpr size_t kInnerRows = 8;
  std::string rows;
  std::vector<size_t> inner;
  auto name_of = [&](size_t j) {
    return j < t.constraint_names.size() ? t.constraint_names[j] : std::string("?");
  };
  auto lambda_of = [&](size_t j) { return j < t.lambda.size() ? t.lambda[j] : std::nan(""); };
  auto row = [&](size_t j) {
    return fmt::format("| {} | {:.8g} | {:.8g} | {:.3e} |\n", cell(name_of(j)), t.g[j],
                       t.g_upper[j], lambda_of(j));
  };
  for (size_t j = 0; j < t.g.size() && j < t.g_upper.size(); ++j) {
    if (!(t.g_upper[j] - t.g[j] < 1e-3 || std::abs(lambda_of(j)) > 1e-6)) continue;
    if (name_of(j).rfind("inner case ", 0) == 0)
      inner.push_back(j);
    else
      rows += row(j);
  }
  std::stable_sort(inner.begin(), inner.end(), [&](size_t a, size_t b) {
    return std::abs(lambda_of(a)) > std::abs(lambda_of(b));
  });
  for (size_t i = 0; i < inner.size() && i < kInnerRows; ++i) rows += row(inner[i]);
  if (inner.size() > kInnerRows) {
    double lo = 1e300, hi = -1e300, lam = 0;
    std::set<std::string> cases;
    for (size_t i = kInnerRows; i < inner.size(); ++i) {
      const size_t j = inner[i];
      lo = std::min(lo, t.g[j]), hi = std::max(hi, t.g[j]);
      lam = std::max(lam, std::abs(lambda_of(j)));
      const std::string n = name_of(j);
      cases.insert(n.substr(0, n.find(' ', std::string("inner case ").size())));
    }
    rows += fmt::format(
        "| {} more inner-loop rows, of {} cases | {:.8g} to {:.8g} | 1 | at most {:.3e} |\n",
        inner.size() - kInnerRows, cases.size(), lo, hi, lam);
  }
  std::string s = fmt::format(
      "Active constraints at Ipopt's final point (within 1e-3 of the upper bound, or a "
      "multiplier above 1e-6; lambda scaled; of the inner loop's {} active rows the {} with the "
      "largest multipliers, the rest in one line):\n\n",
      inner.size(), std::min(inner.size(), kInnerRows));
  s += rows.empty()
           ? "none\n\n"
           : "| constraint | value | upper bound | lambda |\n|---|---|---|---|\n" + rows + "\n";
  return s;
}

std::string gains_yaml_map(const runtime::Gains& g) {
  // fmt's default double format is the shortest representation that round-trips.
  return fmt::format("{{k1: {}, alpha1: {}, k2: {}, alpha2: {}, K_r: {}, alpha_r: {}}}", g.outer.k1,
                     g.outer.alpha1, g.outer.k2, g.outer.alpha2, list(g.inner.K_r),
                     list(g.inner.alpha_r));
}

std::string tuned_scenario_text(const std::string& text, const std::string& file,
                                const runtime::Gains& g, const std::string& header) {
  std::string out;
  const YAML::Node root = YAML::Load(text);
  const YAML::Node controller = root["controller"];
  const YAML::Node gains = controller ? controller["gains"] : YAML::Node();
  const std::string map = gains_yaml_map(g);
  if (gains && gains.IsMap() && gains.Style() == YAML::EmitterStyle::Flow) {
    // A flow map: replace its text, from '{' to the matching '}'.
    const size_t begin = static_cast<size_t>(gains.Mark().pos);
    size_t end = begin;
    int depth = 0;
    for (; end < text.size(); ++end) {
      if (text[end] == '{') ++depth;
      if (text[end] == '}' && --depth == 0) break;
    }
    if (begin >= text.size() || text[begin] != '{' || end >= text.size())
      throw std::runtime_error(fmt::format("{}: controller.gains: expected a flow map", file));
    out = text.substr(0, begin) + map + text.substr(end + 1);
  } else if (gains && gains.IsMap()) {
    // A block map: replace its lines (those indented at least as deep as its first key).
    const int line = gains.Mark().line, column = gains.Mark().column;
    std::istringstream in(text);
    std::string l, body;
    int i = 0;
    bool replaced = false;
    while (std::getline(in, l)) {
      const size_t indent = l.find_first_not_of(' ');
      const bool inside = i >= line && !replaced &&
                          (indent == std::string::npos || static_cast<int>(indent) >= column);
      if (i == line) {
        body += std::string(static_cast<size_t>(column), ' ') + "{}\n";  // placeholder
      } else if (i > line && inside) {
        // dropped: part of the old block map
      } else {
        if (i > line) replaced = true;
        body += l + "\n";
      }
      ++i;
    }
    // The block's key line ("gains:") ends the previous line; put the flow map after it.
    const std::string placeholder = std::string(static_cast<size_t>(column), ' ') + "{}\n";
    const size_t at = body.find(placeholder);
    out = body;
    if (at != std::string::npos)
      out.replace(at, placeholder.size(),
                  std::string(static_cast<size_t>(column), ' ') + map + "\n");
  } else {
    // No gains in the file: re-emit the document with controller.gains set (comments lost).
    YAML::Node copy = YAML::Clone(root);
    copy["controller"]["gains"] = YAML::Load(map);
    YAML::Emitter e;
    e << copy;
    out = std::string(e.c_str()) + "\n";
  }
  std::string head;
  std::istringstream h(header);
  for (std::string l; std::getline(h, l);) head += "# " + l + "\n";
  out = head + out;

  // It must read back with exactly these gains.
  const sim::Scenario s = sim::parse_scenario(out, file);
  if (s.gains.outer.k1 != g.outer.k1 || s.gains.outer.alpha1 != g.outer.alpha1 ||
      s.gains.outer.k2 != g.outer.k2 || s.gains.outer.alpha2 != g.outer.alpha2 ||
      s.gains.inner.K_r != g.inner.K_r || s.gains.inner.alpha_r != g.inner.alpha_r)
    throw std::runtime_error(
        fmt::format("{}: the tuned copy does not read back with the tuned "
                    "gains",
                    file));
  return out;
}

std::string history_csv(const JobResult& r) {
  std::string s = "iteration,cost,cost_vs_start,inf_pr,inf_du,mu,alpha_pr";
  for (const GainVariable& v : r.job.variables) s += fmt::format(",{}", v.name());
  s += ",slack_38a,slack_38b,slack_condensed,min_slack,wall_s,cost_evaluations,inner_rho\n";
  for (const IterationRecord& h : r.tuning.history) {
    s += fmt::format("{},{:.9g},{:.9g},{:.6g},{:.6g},{:.6g},{:.6g}", h.iteration, h.cost,
                     h.cost / r.tuning.start_cost, h.inf_pr, h.inf_du, h.mu, h.alpha_pr);
    for (const GainVariable& v : r.job.variables) s += fmt::format(",{:.9g}", v.get(h.gains));
    s += fmt::format(",{:.6g},{:.6g},{:.6g},{:.6g},{:.3f},{},{:.9g}\n", h.slacks[0], h.slacks[1],
                     h.slacks[2], *std::min_element(h.slacks.begin(), h.slacks.end()), h.wall,
                     h.cost_evaluations, h.inner_rho);
  }
  return s;
}

std::string report_markdown(const JobResult& r, const std::string& plots) {
  const Job& job = r.job;
  const StabilityConstraints& c = r.constraints;
  const WorkspaceBound& w = r.workspace;
  const GainSet& g0 = job.start;
  const GainSet& g1 = r.tuning.gains;
  std::string s;
  s += fmt::format("# Gain tuning: {}\n\n{}\n\n", job.name, job.description);
  s += fmt::format(
      "Job `{}`; scenarios {}; training seeds {}{}; held-out seeds {} (full "
      "duration).\n\n",
      job.file, fmt::join(job.scenario_files, ", "), fmt::join(job.training_seeds, ", "),
      job.training_duration > 0 ? fmt::format(" (runs shortened to {} s)", job.training_duration)
                                : "",
      fmt::join(job.held_out_seeds, ", "));

  s += "## Result\n\n";
  s += fmt::format("| | start gains ({}) | tuned gains |\n|---|---|---|\n",
                   job.scenarios.front().gains_preset.empty() ? "the scenario's"
                                                              : job.scenarios.front().gains_preset);
  double train0 = 0, train1 = 0;
  for (size_t i = 0; i < r.training_start.size(); ++i)
    train0 += r.training_start[i].cost / r.training_start.size(),
        train1 += r.training_tuned[i].cost / r.training_tuned.size();
  s += fmt::format("| training cost (mean J over {} runs) | {:.5e} | {:.5e} ({}) |\n",
                   r.training_start.size(), train0, train1, pct(train1 / train0 - 1));
  s += fmt::format(
      "| **held-out cost** (mean J over {} runs, never seen by the tuning) | {:.5e} | "
      "{:.5e} (**{}**) |\n",
      r.held_out.size(), r.held_out_start, r.held_out_tuned, pct(-r.reduction));
  const auto s0 = c.slacks(g0.outer), s1 = c.slacks(g1.outer);
  s +=
      fmt::format("| smallest slack of (38) (margin {:.3g}) | {:.4f} | {:.4f} |\n", c.margin,
                  *std::min_element(s0.begin(), s0.end()), *std::min_element(s1.begin(), s1.end()));
  s += fmt::format("| held-out runs that diverged | {} | {} |\n", r.held_out_diverged_start,
                   r.held_out_diverged_tuned);
  s += fmt::format(
      "\nHeld-out reduction **{:.1f}%** (target >= 20%); every form of (38) holds "
      "with the margin at the tuned gains: **{}**. Ipopt: {} after {} iterations, {} "
      "cost evaluations ({} simulations in all); wall time: job {:.1f} s (bound + "
      "tuning {:.1f} s + held-out evaluation {:.1f} s) on {} threads.\n\n",
      100 * r.reduction, r.bound_holds ? "yes" : "NO", r.tuning.status, r.tuning.iterations,
      r.tuning.cost_evaluations,
      r.tuning.cost_evaluations * static_cast<long>(r.training_start.size()) +
          2 * static_cast<long>(r.held_out.size()),
      r.wall, r.tuning_wall, r.held_out_wall, job.gradient.threads);
  s += "J is the mean over the tracked channels of the mean squared error normalised by the "
       "channel's reference amplitude, after the transient (docs/tuning.md).\n\n";
  if (job.initial)
    s += fmt::format(
        "Ipopt started from `{}` (`initial:`, the varied gains only; training cost there "
        "{:.5e}), not from the start gains; every comparison above and below is against the "
        "start gains.\n\n",
        job.initial_file, r.tuning.start_cost);

  s += "## Gains\n\n| gain | bounds | start | tuned | tuned / start |\n|---|---|---|---|---|\n";
  for (const GainVariable& v : job.variables)
    s += fmt::format("| {} | [{:.4g}, {:.4g}] | {:.6g} | {:.6g} | {:.3f} |\n", v.name(), v.lower,
                     v.upper, v.get(g0), v.get(g1), v.get(g1) / v.get(g0));
  s += fmt::format("\nAll tuned gains (`gains.yaml`): `{}`\n\n", gains_yaml_map(g1));

  s += "## The stability bound (38)\n\n";
  s += fmt::format(
      "Over the workspace ({}): worst beta = (1/u)|B12 A^+|_2 = **{:.6g} s^2** at q = "
      "({}) rad, attitude ({}) rad, payload {} kg; worst k = |B11|_2/|B12|_2 = "
      "**{:.6g} 1/m** at q = ({}), payload {} kg; hover thrust u = |B11|_2 g in "
      "[{:.4g}, {:.4g}] N. A is the 3x3 matrix of (33), A = -[R_WB e3]x T(phi); "
      "|.| the spectral norm.\n\n",
      w.sampling, w.beta, vec_text(w.q_beta), vec_text(w.rpy_beta), w.payload_beta, w.k,
      vec_text(w.q_k), w.payload_k, w.u_min, w.u_max);
  s += fmt::format(
      "With margin m = {:.3g} each form must satisfy value <= 1 - m, i.e. alpha1 <= "
      "{:.5g}, k1(k1+k2)+alpha1 <= {:.5g} (38b) and <= {:.5g} (condensed).\n\n",
      c.margin, c.limit_a(), c.limit_b(), c.limit_condensed());
  s += "| form | value, start | slack, start | value, tuned | slack, tuned | holds with margin |\n"
       "|---|---|---|---|---|---|\n";
  const auto v0 = c.values(g0.outer), v1 = c.values(g1.outer);
  for (int i = 0; i < StabilityConstraints::kCount; ++i)
    s += fmt::format("| {} | {:.5g} | {:.5f} | {:.5g} | {:.5f} | {} |\n",
                     cell(StabilityConstraints::name(i)), v0[i], s0[i], v1[i], s1[i],
                     s1[i] >= c.margin ? "yes" : "NO");
  s += fmt::format("\nk1(k1+k2)+alpha1: start {:.5g}, tuned {:.5g} (> 0 required).\n\n",
                   gain_combination(g0.outer), gain_combination(g1.outer));

  s += inner_section(r);
  s += specs_section(r);

  s += "## Held-out runs (full duration)\n\n| scenario | seed | J start | J tuned | change |\n"
       "|---|---|---|---|---|\n";
  for (const HeldOutRun& h : r.held_out)
    s += fmt::format("| {} | {} | {:.5e}{} | {:.5e}{} | {} |\n", h.scenario, h.seed, h.start.cost,
                     h.start.diverged ? " (diverged)" : "", h.tuned.cost,
                     h.tuned.diverged ? " (diverged)" : "", pct(h.tuned.cost / h.start.cost - 1));
  if (!r.held_out.empty() && !r.held_out.front().start.channels.empty()) {
    s += "\nPer channel, mean over the held-out runs of mean((y - y*)/A)^2 (and the RMS as a "
         "fraction of the amplitude):\n\n| channel | start | tuned |\n|---|---|---|\n";
    const HeldOutRun& f = r.held_out.front();
    for (size_t ch = 0; ch < f.start.channels.size(); ++ch) {
      double a = 0, b = 0;
      for (const HeldOutRun& h : r.held_out)
        a += h.start.channel_costs[ch] / r.held_out.size(),
            b += h.tuned.channel_costs[ch] / r.held_out.size();
      s += fmt::format("| {} | {:.4e} ({:.2f}%) | {:.4e} ({:.2f}%) |\n", f.start.channels[ch], a,
                       100 * std::sqrt(a), b, 100 * std::sqrt(b));
    }
  }
  s += "\n## Training runs\n\n| run | J start | J tuned |\n|---|---|---|\n";
  const std::vector<sim::Scenario> runs = training_runs(job);
  for (size_t i = 0; i < r.training_start.size(); ++i)
    s += fmt::format("| {} seed {} ({} s) | {:.5e} | {:.5e} |\n", runs[i].name, runs[i].seed,
                     runs[i].duration, r.training_start[i].cost, r.training_tuned[i].cost);

  s += fmt::format(
      "\n## Optimiser\n\nIpopt {} (TNLP), limited-memory Hessian (history {}), "
      "objective gradient by {} differences in log(gain) with step {:g}, {} "
      "simulations in parallel; tol {:g}, acceptable_tol {:g}, max_iter {}. Status "
      "{}, {} iterations; history in `history.csv`.\n\n",
      "3.11", job.ipopt.limited_memory_max_history, job.gradient.central ? "central" : "forward",
      job.gradient.step, job.gradient.threads, job.ipopt.tol, job.ipopt.acceptable_tol,
      job.ipopt.max_iter, r.tuning.status, r.tuning.iterations);
  s += optimiser_section(r);
  s += validation_section(r);
  s += visual_section(r);
  s += "## Plots\n\n" + plots + "\n\n";
  s += "![cost](cost.png)\n\n![slack](slack.png)\n\n![convergence](convergence.png)\n\n"
       "![gains](gains.png)\n";
  return s;
}

namespace {

// The PNGs: data files and a gnuplot script in a hidden folder, then renamed into place.
std::string write_plots(const JobResult& r, const std::string& dir) {
  namespace fs = std::filesystem;
  const std::string tmp = dir + "/.plots";
  fs::create_directories(tmp);
  // Costs per held-out run.
  std::string cost = "# run start tuned\n";
  for (const HeldOutRun& h : r.held_out)
    cost +=
        fmt::format("\"held-out s{}{}\" {:.9g} {:.9g}\n", h.seed,
                    r.job.scenarios.size() > 1 ? " " + h.scenario : "", h.start.cost, h.tuned.cost);
  const std::vector<sim::Scenario> runs = training_runs(r.job);
  for (size_t i = 0; i < r.training_start.size(); ++i)
    cost += fmt::format("\"train s{}{}\" {:.9g} {:.9g}\n", runs[i].seed,
                        r.job.scenarios.size() > 1 ? " " + runs[i].name : "",
                        r.training_start[i].cost, r.training_tuned[i].cost);
  sim::write_file_atomically(tmp + "/cost.dat", cost);
  // Slack per form.
  const auto s0 = r.constraints.slacks(r.job.start.outer),
             s1 = r.constraints.slacks(r.tuning.gains.outer);
  std::string slack = "# form start tuned\n";
  const char* names[3] = {"38a", "38b", "condensed"};
  for (int i = 0; i < 3; ++i) slack += fmt::format("{} {:.9g} {:.9g}\n", names[i], s0[i], s1[i]);
  sim::write_file_atomically(tmp + "/slack.dat", slack);
  // Gain ratios.
  std::string gains = "# gain tuned/start\n";
  for (const GainVariable& v : r.job.variables)
    gains += fmt::format("\"{}\" {:.9g}\n", v.name(), v.get(r.tuning.gains) / v.get(r.job.start));
  sim::write_file_atomically(tmp + "/gains.dat", gains);
  // Validation: the sorted costs per condition and gain set (an empirical distribution).
  std::string vplot;
  for (size_t c = 0; c < r.validation.rows.size(); ++c) {
    const ValidationRow& w = r.validation.rows[c];
    for (int which = 0; which < 2; ++which) {
      const ValidationStats& st = which == 0 ? w.start : w.tuned;
      std::string d = "# J fraction_of_runs\n";
      for (size_t i = 0; i < st.costs.size(); ++i)
        d += fmt::format("{:.9g} {:.6g}\n", st.costs[i],
                         static_cast<double>(i + 1) / static_cast<double>(st.runs));
      const std::string f = fmt::format("v{}_{}.dat", c, which);
      sim::write_file_atomically(tmp + "/" + f, d.size() > 22 ? d : d + "nan nan\n");
      vplot += fmt::format(
          "{}'{}' using 1:2 with steps lw 2 dt {} lc {} title '{} ({}, {} "
          "failed)'",
          vplot.empty() ? "" : ", ", f, which == 0 ? 2 : 1, c + 1, w.condition,
          which == 0 ? "start" : "tuned", st.failures);
    }
  }
  sim::write_file_atomically(tmp + "/history.csv",
                             fmt::format("#{}", history_csv(r)));  // header as a comment
  // Time responses of the nominal validation's best, median and worst runs.
  std::string rplot_vz, rplot_e;
  for (size_t k = 0; k < r.validation.responses.size(); ++k) {
    const TimeResponse& tr = r.validation.responses[k];
    std::string d = "# t vz_error tracking_error\n";
    for (size_t i = 0; i < tr.t.size(); ++i)
      d += fmt::format("{:.4f} {:.6g} {:.6g}\n", tr.t[i], tr.vz_error[i], tr.tracking[i]);
    const std::string f = fmt::format("resp{}.dat", k);
    sim::write_file_atomically(tmp + "/" + f, d);
    const int colour = tr.label == std::string("best")     ? 2
                       : tr.label == std::string("median") ? 3
                                                           : 1;
    const std::string title = fmt::format("{} {} (seed {}, J {:.3g})", tr.tuned ? "tuned" : "start",
                                          tr.label, tr.seed, tr.cost);
    for (std::string* plot : {&rplot_vz, &rplot_e})
      *plot += fmt::format("{}'{}' using 1:{} with lines lw {} dt {} lc {} title '{}'",
                           plot->empty() ? "" : ", ", f, plot == &rplot_vz ? 2 : 3,
                           tr.tuned ? 2 : 1, tr.tuned ? 1 : 2, colour, title);
  }

  std::string gp = "set terminal pngcairo noenhanced size 1100,600 font ',11'\nset grid ytics\n";
  gp +=
      "set style data histograms\nset style histogram clustered gap 1\nset style fill solid 0.8 "
      "border -1\n";
  gp += "set xtics rotate by -30\nset key top right\n";
  gp += fmt::format(
      "set output 'cost.png'\nset title '{}: tracking cost J per run, start vs tuned "
      "gains (held-out: full duration)'\nset ylabel 'J'\nset logscale y\n"
      "plot 'cost.dat' using 2:xtic(1) title 'start (paper)', '' using 3 title 'tuned'\n"
      "unset logscale y\n",
      r.job.name);
  gp += fmt::format(
      "set output 'slack.png'\nset title 'slack 1 - value of each form of (38); "
      "margin {:.3g}'\nset ylabel 'slack'\nset yrange [0:1.05]\n"
      "plot 'slack.dat' using 2:xtic(1) title 'start (paper)', '' using 3 title "
      "'tuned', {:.9g} with lines lw 2 dt 2 lc rgb 'red' title 'margin'\nset yrange [*:*]\n",
      r.constraints.margin, r.constraints.margin);
  gp +=
      "set output 'gains.png'\nset title 'tuned / start gain'\nset ylabel 'ratio'\nset logscale y\n"
      "plot 'gains.dat' using 2:xtic(1) title 'tuned / start', 1 with lines dt 2 lc rgb 'black' "
      "notitle\n"
      "unset logscale y\n";
  gp +=
      "set output 'convergence.png'\nset style data linespoints\nunset xtics\nset xtics\n"
      "set datafile separator ','\nset title 'convergence: cost (left) and smallest slack of (38) "
      "(right)'\n"
      "set xlabel 'Ipopt iteration'\nset ylabel 'J / J(start)'\nset y2label 'smallest slack'\n"
      "set y2tics\nset ytics nomirror\nset logscale y\nset y2range [0:1]\n"
      "plot 'history.csv' using 1:3 axes x1y1 lw 2 title 'J / J(start) (log)', '' using 1:" +
      std::to_string(11 + r.job.variables.size()) + " axes x1y2 lw 2 title 'smallest slack', " +
      fmt::format("{:.9g}", r.constraints.margin) +
      " axes x1y2 with lines dt 2 lc rgb 'red' title 'margin'\n";
  if (!vplot.empty())
    gp +=
        "set output 'validation.png'\nunset y2tics\nunset y2label\nset ytics mirror\n"
        "set datafile separator whitespace\nset logscale x\nunset logscale y\n"
        "set yrange [0:1.02]\nset key bottom right\nset xlabel 'J (tracking cost)'\n"
        "set ylabel 'fraction of runs with J <= x (failed runs never)'\n"
        "set title 'validation on fresh seeds: cost distribution, start (dashed) vs tuned'\n"
        "plot " +
        vplot + "\n";
  if (!rplot_vz.empty())
    gp +=
        "set terminal pngcairo noenhanced size 1100,900 font ',11'\nset output 'responses.png'\n"
        "unset y2tics\nunset y2label\nset ytics mirror\nset datafile separator whitespace\n"
        "unset logscale\nset xrange [*:*]\nset yrange [*:*]\nset key outside right\n"
        "set multiplot layout 2,1 title 'nominal validation: best, median and worst run, start "
        "(dashed) vs tuned (solid)'\nset xlabel 't (s)'\nset ylabel 'v_z - v_z* (m/s)'\n"
        "set title 'v_z error (the grasp at its event time)'\nplot " +
        rplot_vz +
        "\nset logscale y\nset yrange [1e-4:*]\nset ylabel 'e(t)'\nset title 'tracking error e(t) "
        "= sqrt(mean over "
        "channels of ((y - y*)/A)^2); J is its mean square after the transient'\nplot " +
        rplot_e + "\nunset multiplot\n";
  gp += "unset output\n";
  sim::write_file_atomically(tmp + "/plots.gp", gp);
  const std::string cmd = fmt::format("cd '{}' && gnuplot plots.gp > gnuplot.log 2>&1", tmp);
  if (std::system(cmd.c_str()) != 0)
    return fmt::format("Plots skipped: gnuplot failed or is missing (see {}/gnuplot.log).", tmp);
  std::string written;
  std::vector<std::string> pngs = {"cost.png", "slack.png", "gains.png", "convergence.png"};
  if (!vplot.empty()) pngs.push_back("validation.png");
  if (!rplot_vz.empty()) pngs.push_back("responses.png");
  for (const std::string& f : pngs) {
    std::error_code ec;
    fs::rename(tmp + "/" + f, dir + "/" + f, ec);
    if (ec) return fmt::format("Plots skipped: gnuplot wrote no {}.", f);
    written += (written.empty() ? "" : ", ") + std::string(f);
  }
  fs::remove_all(tmp);
  return "Plots: " + written + ".";
}

}  // namespace

std::string write_outputs(const JobResult& r, const std::string& dir) {
  namespace fs = std::filesystem;
  fs::create_directories(dir);
  std::vector<std::string> files;
  sim::write_file_atomically(
      dir + "/gains.yaml",
      fmt::format("# Tuned by ars-tune, job {} ({}): the value of a scenario's controller.gains.\n"
                  "# Held-out cost {:.5e} vs {:.5e} with the start gains ({:+.1f}%); (38) with "
                  "margin {:.3g}: {}.\n{}\n",
                  r.job.name, r.job.file, r.held_out_tuned, r.held_out_start, -100 * r.reduction,
                  r.constraints.margin, r.bound_holds ? "holds" : "VIOLATED",
                  gains_yaml_map(r.tuning.gains)));
  files.push_back("gains.yaml");
  for (size_t i = 0; i < r.job.scenarios.size(); ++i) {
    const sim::Scenario& s = r.job.scenarios[i];
    const std::string name = s.name + "_tuned.yaml";
    const std::string header = fmt::format(
        "A copy of {} with controller.gains replaced by the gains ars-tune found (job {},\n"
        "{}); everything else is unchanged. Run it with: build/bin/ars sim {}/{} --out DIR",
        r.job.scenario_files[i], r.job.name, r.job.file, dir, name);
    sim::write_file_atomically(
        dir + "/" + name,
        tuned_servo_text(tuned_scenario_text(read_text(r.job.scenario_files[i]), dir + "/" + name,
                                             r.tuning.gains, header),
                         dir + "/" + name, r.tuning.gains));
    files.push_back(name);
  }
  sim::write_file_atomically(dir + "/history.csv", history_csv(r));
  files.push_back("history.csv");
  if (has_servo(r.job)) {
    sim::write_file_atomically(
        dir + "/servo.yaml",
        fmt::format("# Tuned by ars-tune, job {} ({}): the visual servo's options, the keys of a "
                    "scenario's visual_servo.\n{}",
                    r.job.name, r.job.file, servo_yaml(r.tuning.gains)));
    files.push_back("servo.yaml");
  }
  std::string plots = write_plots(r, dir);
  if (const std::string v = write_visual_plots(r, dir); !v.empty()) plots += " " + v;
  sim::write_file_atomically(dir + "/report.md", report_markdown(r, plots));
  files.push_back("report.md");
  return fmt::format("{}; {}", fmt::join(files, ", "), plots);
}

}  // namespace ars::tune

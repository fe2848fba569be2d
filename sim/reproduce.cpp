#include "sim/reproduce.hpp"

#include "sim/data_dir.hpp"

#include "sim/criteria.hpp"
#include "sim/deviations.hpp"

#include <fmt/format.h>

#include <stdexcept>

namespace ars::sim {

namespace {

// The visual servo's plots (sim/output.hpp), as Figs. 4 and 5 show them.
const std::vector<ReportFigure> kServoFigures = {
    {"error_3d.png", "3D error between part and target points"},
    {"visual_error.png", "visual error e and the adaptive gain"},
    {"weights.png", "the W diagonal: UAV against arm"},
    {"image.png", "image trajectories of s_r and s_o"},
    {"paths_3d.png", "UAV and end-effector paths to the target"},
    {"thrust.png", "thrust and torques"},
    {"attitude.png", "attitude and joint angles"},
    {"joints.png", "joint angles against their limits"},
};

// The physical limits (sim/physical_limits.hpp) as REPORT.md states them, one run's or a
// campaign's.
std::string limits_text(const ExperimentResult& r);

std::string reached(const ExperimentResult& r) {
  const campaign::Result& c = *r.campaign;
  return fmt::format("{} of {} reach the target ({:.0f}%)", c.passed, c.runs.size(), 100 * c.share);
}

// `base` again with the physical limits on (joint stops, effort and velocity limits, rotor
// saturation): the same scenario and options, then physical_limits.enforce.
Experiment with_limits(const Experiment& base) {
  Experiment e;
  e.name = base.name + "_limits";
  e.scenario = base.scenario;
  e.options = [options = base.options](Scenario& s) {
    if (options) options(s);
    s.physical.enforce = true;
  };
  e.campaign = base.campaign;
  e.title = [title = base.title](const Scenario& s, int seeds) {
    return title(s, seeds) + ", limits on";
  };
  e.reported = {{"(limits)", limits_text}};
  e.heading = nullptr;
  e.limits_of = base.name;
  return e;
}

// The experiments REPORT.md's "Physical limits" section repeats with the limits on.
const char* const kWithLimits[] = {"fig2", "fig3", "fig3_no_integral", "fig4", "fig5", "campaign"};

std::vector<Experiment> all_experiments() {
  using S = const Scenario&;
  using R = const ExperimentResult&;
  std::vector<Experiment> list = {
      {"fig2",
       "fig2_velocity_ideal.yaml",
       nullptr,
       false,
       [](S, int) { return std::string("Fig. 2, velocity control, ideal"); },
       {},
       "## Velocity control (section V.A)\n\n",
       {{"velocity.png", "Fig. 2: velocities against their references"},
        {"joint_rates.png", "Fig. 2: joint rates against their references"},
        {"tracking_error.png", "Fig. 2: the tracking errors"}}},
      {"fig3",
       "fig3_velocity_robust.yaml",
       nullptr,
       false,
       [](S s, int) {
         return s.events.empty()
                    ? fmt::format("Fig. 3, {:g}% model error", 100 * s.model_error)
                    : fmt::format("Fig. 3, {:g}% model error, {} kg at {} s", 100 * s.model_error,
                                  s.events.front().mass, s.events.front().time);
       },
       {},
       nullptr,
       {{"grasp.png", "Fig. 3: the grasp at 9 s"}, {"thrust.png", "Fig. 3: thrust and torques"}}},
      {"fig3_no_integral",
       "fig3_velocity_robust.yaml",
       [](Scenario& s) { s.integral = false; },
       false,
       [](S, int) { return std::string("Fig. 3 with alpha = 0"); },
       {},
       nullptr,
       {{"grasp.png", "Fig. 3 without the integral terms"}}},
      {"fig4",
       "fig4_visual_servo_ideal.yaml",
       nullptr,
       false,
       [](S, int) { return std::string("Fig. 4, visual servo, ideal"); },
       {},
       "## Visual servo (section V.B)\n\n### Fig. 4: ideal\n\n",
       kServoFigures},
      {"fig5",
       "fig5_visual_servo_robust.yaml",
       nullptr,
       false,
       [](S, int) {
         return std::string("Fig. 5, visual servo with the paper's noise and 30% model error");
       },
       {{"the motion stays smooth",
         [](R r) {
           const VisualServoMetrics& v = *r.run->summary.visual_servo;
           return fmt::format(
               "total variation: thrust {:.3g} N/s, joint torques {:.3g} N m/s, "
               "v* {:.3g} m/s^2",
               v.thrust_variation, v.torque_variation, v.reference_variation);
         }}},
       "### Fig. 5: noise and 30% model error\n\n",
       kServoFigures},
      {"campaign",
       "fig5_visual_servo_robust.yaml",
       nullptr,
       true,
       [](S, int seeds) {
         return fmt::format("Beyond the paper: Fig. 5 over {} seeds of noise and model error",
                            seeds);
       },
       {{"(not in the paper)",
         [](R r) {
           return fmt::format("{}, {} threads, {:.1f} s wall", reached(r), r.campaign->threads,
                              r.campaign->wall_seconds);
         }}},
       "## Robustness campaign\n\n"
       "Fig. 5 over seeds 1..N of noise and model error (30% dynamic, and the scenario's "
       "kinematic error: camera mounting and joint zeros), with the paper's gains and the joint "
       "position anchor; then with the dynamic error alone; then under the paper's law (no "
       "anchor); then that with the joints' integral gain alpha_r raised from 10 to 100 "
       "(docs/visual-servo.md explains why).\n\n",
       {{"campaign.png", "per-seed RMS 3D error, the paper's gains with the anchor"}}},
      {"campaign_dynamic_error",
       "fig5_visual_servo_robust.yaml",
       [](Scenario& s) { s.kinematic_error = KinematicError{}; },
       true,
       [](S, int) {
         return std::string(
             "The same campaign with the dynamic model error alone (the controllers' camera "
             "mounting and joint zeros exact)");
       },
       {{"(not in the paper)", reached}},
       nullptr,
       {{"campaign.png", "per-seed RMS 3D error, dynamic model error only"}}},
      {"campaign_paper_law",
       "fig5_visual_servo_robust.yaml",
       [](Scenario& s) { s.visual_servo.options.position_anchor = 0; },
       true,
       [](S, int) {
         return std::string(
             "The same campaign without the joint position anchor (the joints on q_dot* "
             "alone), every other deviation kept");
       },
       {{"(not in the paper)", reached}},
       nullptr,
       {{"campaign.png", "per-seed RMS 3D error, the paper's law (no anchor)"}}},
      {"campaign_stiff_joints",
       "fig5_stiff_joints.yaml",
       nullptr,
       true,
       [](S, int) {
         return std::string(
             "Diagnosis: the paper's law (no anchor) with the joints' integral gain alpha_r 100 "
             "instead of 10");
       },
       {{"(not in the paper)", reached}},
       nullptr,
       {{"campaign.png", "per-seed RMS 3D error, no anchor, alpha_r 100 on the joints"}}},
      {"fig4_paper_law",
       "fig4_visual_servo_ideal.yaml",
       paper_law,
       false,
       [](S, int) { return std::string("Fig. 4 under the paper's law"); },
       {},
       "## The paper's law exactly as written\n\n"
       "(30) with no joint position anchor, the gyro term compensated in full (c = 1), an "
       "undamped weighted pseudo-inverse, no pose-hold warm-up and no bounds on the commands; W "
       "stays the project's (the paper defers its design). docs/visual-servo.md, \"Why c = 1 "
       "fails here\", measures why it does not converge from 5 m.\n\n",
       {{"error_3d.png", "Fig. 4 under the paper's law: 3D error"},
        {"thrust.png", "Fig. 4 under the paper's law: thrust and torques"}},
       "fig4",
       "The paper's law exactly as written (no anchor, c = 1, no damping, no warm-up, no "
       "command bounds)"},
      {"fig5_paper_law",
       "fig5_visual_servo_robust.yaml",
       paper_law,
       false,
       [](S, int) { return std::string("Fig. 5 under the paper's law"); },
       {},
       nullptr,
       {{"error_3d.png", "Fig. 5 under the paper's law: 3D error"}},
       "fig5"},
      {"campaign_paper_law_exact",
       "fig5_visual_servo_robust.yaml",
       paper_law,
       true,
       [](S, int seeds) {
         return fmt::format("Fig. 5 over {} seeds under the paper's law", seeds);
       },
       {{"(not in the paper)", reached}},
       nullptr,
       {{"campaign.png", "per-seed RMS 3D error, the paper's law exactly"}}},
  };
  for (const char* base : kWithLimits)
    for (std::size_t i = 0, n = list.size(); i < n; ++i)
      if (list[i].name == base) list.push_back(with_limits(list[i]));
  return list;
}

}  // namespace

const std::vector<Experiment>& experiments() {
  static const std::vector<Experiment> list = all_experiments();
  return list;
}

const Experiment& experiment(const std::string& name) {
  for (const Experiment& e : experiments())
    if (e.name == name) return e;
  throw std::out_of_range("no experiment '" + name + "'");
}

Scenario experiment_scenario(const Experiment& e) {
  Scenario s = load_scenario((data_dir() / "scenarios" / e.scenario).string());
  if (e.options) e.options(s);
  return s;
}

ExperimentResult run_experiment(
    const Experiment& e, const std::string& out, int seeds,
    const std::function<void(double, double)>& run_progress,
    const std::function<void(std::size_t, std::size_t)>& campaign_progress,
    const std::string& plant_base) {
  ExperimentResult r;
  r.experiment = &e;
  r.scenario = experiment_scenario(e);
  if (!plant_base.empty()) {
    r.scenario.plant_base = plant_base;
    r.scenario.plant_model.clear();
    if (std::string m = r.scenario.check(static_cast<int>(r.scenario.q0.size())); !m.empty())
      throw ScenarioError(fmt::format("--plant-base: {}", m));
  }
  const std::string dir = out + "/" + e.name;
  if (e.campaign)
    r.campaign = run_campaign(r.scenario, seeds, 0, dir, campaign_progress);
  else
    r.run = run_and_write(r.scenario, dir, true, run_progress);
  return r;
}

namespace {

const char* mark(bool ok) { return ok ? "met" : "**not met**"; }

// The joints and rotors against their limits in one run.
std::string run_limits_text(const LimitsMetrics& l) {
  std::string joints;
  for (const JointLimitMetrics& j : l.joints) {
    std::string parts;
    auto add = [&](const std::string& p) { parts += (parts.empty() ? "" : ", ") + p; };
    if (j.beyond_position_s > 0)
      add(fmt::format("beyond its position limit {:.2f} s (by up to {:.1f} deg)",
                      j.beyond_position_s, j.max_beyond_rad * 180 / 3.141592653589793));
    if (j.beyond_velocity_s > 0)
      add(fmt::format("|q_dot| up to {:.2f}x its limit", j.peak_rate_ratio));
    if (j.at_effort_s > 0) add(fmt::format("at its effort limit {:.2f} s", j.at_effort_s));
    if (!parts.empty())
      joints += fmt::format("{}{}: {}", joints.empty() ? "" : "; ", j.name, parts);
  }
  std::string rotors;
  for (size_t i = 0; i < l.rotors.size(); ++i)
    if (l.rotors[i].saturated_s > 0)
      rotors += fmt::format("{}rotor {} {:.3g} s", rotors.empty() ? "" : ", ", i + 1,
                            l.rotors[i].saturated_s);
  return fmt::format("{}; rotors ({}, {:g} N each) {}{}",
                     joints.empty() ? "joints within every limit" : joints, l.layout, l.max_thrust,
                     rotors.empty() ? "never saturated" : "saturated: " + rotors,
                     l.enforced ? fmt::format(" (limits applied; {} stop impacts)", l.stop_impacts)
                                : std::string(" (not applied)"));
}

std::string campaign_limits_text(const campaign::Result& c) {
  size_t violated = 0, saturated = 0, at_effort = 0;
  for (size_t k = 0; k < c.runs.size(); ++k) {
    violated += c.value(k, "limits_violated") > 0 ? 1 : 0;
    saturated += c.value(k, "rotors_saturated_s") > 0 ? 1 : 0;
    bool effort = false;
    for (const std::string& m : c.metrics)
      if (m.size() > 12 && m.compare(m.size() - 12, 12, "_at_effort_s") == 0)
        effort = effort || c.value(k, m) > 0;
    at_effort += effort ? 1 : 0;
  }
  return fmt::format(
      "{} of {} reach the target; {} take a joint beyond its position or velocity limit, {} "
      "saturate a rotor, {} reach a joint's effort limit",
      c.passed, c.runs.size(), violated, saturated, at_effort);
}

// REPORT.md's "Physical limits" section: each experiment with a limits variant, its criteria
// and its limits without and with the limits applied.
std::string limits_markdown(const std::vector<ExperimentResult>& results) {
  std::string md;
  for (const ExperimentResult& lim : results) {
    const std::string& base = lim.experiment->limits_of;
    if (base.empty()) continue;
    const ExperimentResult* unlimited = nullptr;
    for (const ExperimentResult& r : results)
      if (r.experiment->name == base) unlimited = &r;
    if (!unlimited) continue;
    if (md.empty())
      md +=
          "\n## Physical limits\n\n"
          "Each experiment again with the physical limits applied (`physical_limits: {enforce: "
          "true}`: the joints' stops, velocity and effort limits from the description, the "
          "thrust and body torques through the rotors of a quadrotor X, each saturated; "
          "docs/closed-loop.md, \"Physical limits\"), beside the run without them. The "
          "limits are measured in both.\n\n"
          "| experiment | | without the limits | with the limits |\n|---|---|---|---|\n";
    const int seeds = unlimited->campaign ? static_cast<int>(unlimited->campaign->runs.size()) : 0;
    std::string first =
        fmt::format("{} (`{}/`, `{}/`)", unlimited->experiment->title(unlimited->scenario, seeds),
                    base, lim.experiment->name);
    auto row = [&](const std::string& what, const std::string& a, const std::string& b) {
      md += fmt::format("| {} | {} | {} | {} |\n", first, what, a, b);
      first.clear();
    };
    if (unlimited->run && lim.run) {
      for (const Criterion& c : criteria())
        if (c.report && base == c.experiment) {
          const Verdict a = c.judge(unlimited->scenario, unlimited->run->summary);
          const Verdict b = c.judge(lim.scenario, lim.run->summary);
          row(c.id, fmt::format("{}: {}", mark(a.met), a.measured),
              fmt::format("{}: {}", mark(b.met), b.measured));
        }
      row("limits", run_limits_text(unlimited->run->summary.limits),
          run_limits_text(lim.run->summary.limits));
      if (lim.run->outcome.diverged) row("outcome", "", lim.run->outcome.message);
    } else if (unlimited->campaign && lim.campaign) {
      row("limits", campaign_limits_text(*unlimited->campaign),
          campaign_limits_text(*lim.campaign));
    }
  }
  return md;
}

}  // namespace

namespace {

std::string limits_text(const ExperimentResult& r) {
  if (r.campaign) return campaign_limits_text(*r.campaign);
  return run_limits_text(r.run->summary.limits);
}

// The deviations active in a run, each linked to its justification (REPORT.md is one folder
// below the repository's root).
std::string deviation_cell(const Scenario& s) {
  std::string cell;
  for (const ActiveDeviation& d : active_deviations(s))
    cell += fmt::format("{}[{}](../{})", cell.empty() ? "" : "; ", d.what, d.link);
  return cell.empty() ? "none" : cell;
}

}  // namespace

std::string report_markdown(const std::vector<ExperimentResult>& results) {
  std::string md = "# ars: the paper's four experiments, reproduced\n\n";
  md +=
      "Generated by `build/bin/ars reproduce --out results` (the README's main job) on the "
      "built-in reference model. Each row sets the paper's claim (section V) beside what this "
      "run measured; every figure comes from the run's summary.json in the folder named.\n\n";
  if (!results.empty() && results.front().scenario.plant_base == "quaternion")
    md +=
        "The plant integrated the quaternion-base twin of the model (the default); the "
        "controller, the sensors and the log keep the Euler angles.\n\n";
  else if (!results.empty())
    md += "The plant integrated the model on its Euler angles (`--plant-base euler_zyx`).\n\n";
  md +=
      "| experiment | the paper's claim | measured here | | what ran: deviations from the "
      "paper |\n|---|---|---|---|---|\n";
  for (const ExperimentResult& r : results) {
    const Experiment& e = *r.experiment;
    if (!e.limits_of.empty()) continue;  // in the "Physical limits" section
    const int seeds = r.campaign ? static_cast<int>(r.campaign->runs.size()) : 0;
    if (e.group) md += fmt::format("| **{}** | | | | |\n", e.group);
    std::string first = fmt::format("{} (`{}/`)", e.title(r.scenario, seeds), e.name);
    const std::string ran = deviation_cell(r.scenario);
    auto row = [&](const std::string& claim, const std::string& measured, const char* verdict) {
      md += fmt::format("|{}{} | {} | {} | {} | {} |\n", first.empty() ? "" : " ", first, claim,
                        measured, verdict, ran);
      first.clear();
    };
    if (r.run)
      for (const Criterion& c : criteria())
        if (c.report && std::string(e.judged_as()) == c.experiment) {
          const Verdict v = c.judge(r.scenario, r.run->summary);
          row(c.claim(r.scenario, r.run->summary), v.measured, mark(v.met));
        }
    for (const ReportedRow& reported : e.reported)
      row(reported.claim, reported.measured(r), "(reported)");
  }
  md +=
      "\nThe criteria in parentheses are the project's reading of the paper's figures "
      "(sim/criteria.cpp, docs/closed-loop.md, docs/visual-servo.md); the paper gives curves, "
      "not numbers. The last column lists what ran differently from the paper in that row's run "
      "(sim/deviations.cpp), each linked to its justification.\n";
  md += limits_markdown(results);
  md += "\n";
  for (const ExperimentResult& r : results) {
    const Experiment& e = *r.experiment;
    if (e.heading) md += e.heading;
    for (const ReportFigure& f : e.figures)
      md += fmt::format("![{}]({}/{})\n\n", f.caption, e.name, f.file);
  }
  return md;
}

}  // namespace ars::sim

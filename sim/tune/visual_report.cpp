#include "sim/tune/visual_report.hpp"

#include "sim/output.hpp"
#include "sim/simulation.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <stdexcept>

namespace ars::tune {

bool has_servo(const Job& job) {
  for (const sim::Scenario& s : job.scenarios)
    if (s.visual_servo.enabled) return true;
  return false;
}

std::string tuned_servo_text(const std::string& text, const std::string& file, const GainSet& g) {
  if (!g.servo) return text;
  const sim::Scenario before = sim::parse_scenario(text, file);
  if (!before.visual_servo.enabled) return text;
  // The visual_servo block: from its top-level key to the next top-level key.
  size_t begin = text.rfind("\nvisual_servo:", std::string::npos);
  begin = text.compare(0, 13, "visual_servo:") == 0 ? 0 : begin;
  if (begin == std::string::npos)
    throw std::runtime_error(fmt::format("{}: visual_servo: expected a top-level key", file));
  size_t end = text.find('\n', begin + 1);
  while (end != std::string::npos && end + 1 < text.size()) {
    const char c = text[end + 1];
    if (c != ' ' && c != '#' && c != '\n') break;
    end = text.find('\n', end + 1);
  }
  if (end == std::string::npos) end = text.size();
  std::string out = text;
  for (const ServoParameter& p : servo_parameters()) {
    const double value = p.get(g.visual);
    const std::string key = std::string(p.name) + ":";
    size_t at = begin;
    for (;;) {
      at = out.find(key, at + 1);
      if (at == std::string::npos || at >= end) break;
      const char prev = out[at - 1];
      if (prev == ' ' || prev == '{' || prev == ',' || prev == '\n') break;
    }
    if (at == std::string::npos || at >= end) {
      if (value == p.get(before.visual_servo.options)) continue;
      throw std::runtime_error(
          fmt::format("{}: visual_servo: expected a '{}' key to write the tuned value {} into, "
                      "found none",
                      file, p.name, value));
    }
    size_t v0 = at + key.size();
    while (v0 < out.size() && out[v0] == ' ') ++v0;
    size_t v1 = v0;
    while (v1 < out.size() && out[v1] != ',' && out[v1] != '}' && out[v1] != '#' && out[v1] != '\n')
      ++v1;
    while (v1 > v0 && out[v1 - 1] == ' ') --v1;
    const std::string number = fmt::format("{}", value);
    out.replace(v0, v1 - v0, number);
    end += number.size() - (v1 - v0);
  }
  // It must read back with exactly these options.
  const sim::Scenario after = sim::parse_scenario(out, file);
  for (const ServoParameter& p : servo_parameters())
    if (p.get(after.visual_servo.options) != p.get(g.visual))
      throw std::runtime_error(fmt::format(
          "{}: visual_servo: the tuned copy does not read back with the tuned {}", file, p.name));
  return out;
}

std::string servo_yaml(const GainSet& g) {
  std::string gain, weights, top;
  for (const ServoParameter& p : servo_parameters()) {
    std::string& to = std::string(p.section) == "gain"      ? gain
                      : std::string(p.section) == "weights" ? weights
                                                            : top;
    to += fmt::format("{}{}: {}", to.empty() ? "" : ", ", p.name, p.get(g.visual));
  }
  return fmt::format("gain: {{{}}}\nweights: {{{}}}\n{}\n", gain, weights, top);
}

namespace {

// NaN (a diverged run, a level never reached) sorts last, as infinitely bad.
double key(double x) { return std::isfinite(x) ? x : std::numeric_limits<double>::infinity(); }

double median(std::vector<double> x) {
  if (x.empty()) return std::nan("");
  for (double& v : x) v = key(v);
  std::sort(x.begin(), x.end());
  const size_t n = x.size();
  return n % 2 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]);
}

std::string cm(double m) { return std::isfinite(m) ? fmt::format("{:.3f} cm", 100 * m) : "never"; }
std::string sec(double s) { return std::isfinite(s) ? fmt::format("{:.2f} s", s) : "never"; }

struct ServoStats {
  int runs = 0, positioned = 0;
  double median_rms = 0;
  std::vector<double> median_time;  // per level
};

ServoStats servo_stats(const std::vector<RunCost>& runs) {
  ServoStats st;
  std::vector<double> rms;
  std::vector<std::vector<double>> times;
  for (const RunCost& c : runs) {
    if (!c.visual.present) continue;
    ++st.runs;
    st.positioned += c.visual.positioned;
    rms.push_back(c.diverged ? std::nan("") : c.visual.rms_final);
    times.resize(c.visual.time_to.size());
    for (size_t l = 0; l < c.visual.time_to.size(); ++l) times[l].push_back(c.visual.time_to[l]);
  }
  st.median_rms = median(rms);
  for (const std::vector<double>& t : times) st.median_time.push_back(median(t));
  return st;
}

std::string levels_text(const std::vector<double>& levels) {
  std::vector<std::string> t;
  for (double l : levels)
    t.push_back(l >= 0.01 ? fmt::format("{:g} cm", 100 * l) : fmt::format("{:g} mm", 1000 * l));
  return fmt::format("{}", fmt::join(t, ", "));
}

}  // namespace

std::string visual_validation_line(const ValidationRow& row) {
  const ServoStats a = servo_stats(row.start_runs), b = servo_stats(row.tuned_runs);
  if (a.runs == 0) return "";
  return fmt::format(
      "ars-tune validation '{}': positioned (fig5.positioned) start {}/{}, tuned {}/{}; median "
      "RMS 3D error start {}, tuned {}\n",
      row.condition, a.positioned, a.runs, b.positioned, b.runs, cm(a.median_rms),
      cm(b.median_rms));
}

std::string visual_section(const JobResult& r) {
  const Job& job = r.job;
  if (!has_servo(job)) return "";
  const VisualCostOptions& o = job.cost.visual;
  std::string s = "## Visual servo\n\n";
  s += fmt::format(
      "J_run = {:g} (RMS 3D error over the final window / tolerance)^2 + {:g} sum_l T_l / "
      "T_servo, T_l the smooth time above each level ({}; softness {:g} in ln(error)); "
      "\"positioned\" is the criterion fig5.positioned (RMS 3D error over the last {:g} s below "
      "{:g} cm, not diverged). Times are from the servo's start until the largest 3D error stays "
      "below the level (\"never\": not by the end).\n\n",
      o.rms_weight, o.time_weight, levels_text(o.levels), o.softness,
      job.scenarios.front().visual_servo.final_window,
      100 * job.scenarios.front().visual_servo.tolerance);
  s += "| training run | RMS start | RMS tuned |";
  for (double l : o.levels) s += fmt::format(" to {} start | tuned |", levels_text({l}));
  s += " positioned start / tuned |\n|---|---|---|";
  for (size_t l = 0; l < o.levels.size(); ++l) s += "---|---|";
  s += "---|\n";
  const std::vector<sim::Scenario> runs = training_runs(job);
  for (size_t i = 0; i < r.training_start.size() && i < runs.size(); ++i) {
    const VisualRunCost &a = r.training_start[i].visual, &b = r.training_tuned[i].visual;
    if (!a.present) continue;
    s += fmt::format("| {} seed {} | {} | {} |", runs[i].name, runs[i].seed, cm(a.rms_final),
                     cm(b.rms_final));
    for (size_t l = 0; l < a.time_to.size(); ++l)
      s += fmt::format(" {} | {} |", sec(a.time_to[l]), sec(b.time_to[l]));
    s += fmt::format(" {} / {} |\n", a.positioned ? "yes" : "no", b.positioned ? "yes" : "no");
  }
  if (r.validation.rows.empty()) return s + "\n";
  s += fmt::format(
      "\n### Validation on {} fresh seeds\n\n| condition | gains | positioned | median RMS 3D "
      "error |",
      job.validation.seeds.size());
  for (double l : o.levels) s += fmt::format(" median time to {} |", levels_text({l}));
  s += " failures | diverged | not positioned | joint position | joint velocity | joint effort | "
       "rotor saturation |\n|---|---|---|---|";
  for (size_t l = 0; l < o.levels.size(); ++l) s += "---|";
  s += "---|---|---|---|---|---|---|\n";
  for (const ValidationRow& row : r.validation.rows)
    for (int k = 0; k < 2; ++k) {
      const ServoStats st = servo_stats(k ? row.tuned_runs : row.start_runs);
      const ValidationStats& f = k ? row.tuned : row.start;
      s += fmt::format("| {} | {} | **{}/{}** | **{}** |", row.condition, k ? "tuned" : "start",
                       st.positioned, st.runs, cm(st.median_rms));
      for (double t : st.median_time) s += fmt::format(" {} |", sec(t));
      s += fmt::format(" {} | {} | {} | {} | {} | {} | {} |\n", f.failures, f.diverged,
                       f.not_positioned, f.joint_position, f.joint_velocity, f.joint_effort,
                       f.rotor_saturation);
    }
  const ValidationRow& nominal = r.validation.rows.front();
  const ServoStats a = servo_stats(nominal.start_runs), b = servo_stats(nominal.tuned_runs);
  s += fmt::format(
      "\nTargets at the nominal condition: positioned on at least as many fresh seeds as the "
      "start gains ({} vs {}): **{}**; a lower median RMS 3D error ({} vs {}): **{}**.\n\n",
      b.positioned, a.positioned, b.positioned >= a.positioned ? "met" : "NOT met",
      cm(b.median_rms), cm(a.median_rms),
      key(b.median_rms) < key(a.median_rms) ? "met" : "NOT met");
  s += "![RMS 3D error over the validation seeds](rms.png)\n\n"
       "![3D error of the best, median and worst validation run](response.png)\n\n";
  return s;
}

std::string write_visual_plots(const JobResult& r, const std::string& dir) {
  namespace fs = std::filesystem;
  const Job& job = r.job;
  if (!has_servo(job) || r.validation.rows.empty()) return "";
  const ValidationRow& row = r.validation.rows.front();
  const std::string tmp = dir + "/.visual_plots";
  fs::create_directories(tmp);
  // The RMS error's empirical distribution (diverged runs never count as below).
  std::string gp =
      "set terminal pngcairo noenhanced size 900,600\nset grid\nset output 'rms.png'\nset logscale "
      "x\n"
      "set xlabel 'RMS 3D error over the final window (m)'\nset ylabel 'fraction of seeds'\n"
      "set yrange [0:1.02]\nset key bottom right\n";
  gp += fmt::format("set arrow from {0},0 to {0},1.02 nohead dt 3 lc rgb 'black'\n",
                    job.scenarios.front().visual_servo.tolerance);
  gp += fmt::format("set title 'validation, {}: RMS 3D error, start (dashed) vs tuned'\n",
                    row.condition);
  std::string plot;
  for (int k = 0; k < 2; ++k) {
    std::vector<double> x;
    for (const RunCost& c : k ? row.tuned_runs : row.start_runs)
      x.push_back(c.diverged ? std::nan("") : c.visual.rms_final);
    std::sort(x.begin(), x.end(), [](double a, double b) { return key(a) < key(b); });
    std::string d;
    for (size_t i = 0; i < x.size(); ++i)
      if (std::isfinite(x[i]))
        d += fmt::format("{:.9g} {:.6g}\n", x[i], (i + 1.0) / static_cast<double>(x.size()));
    const std::string f = k ? "rms_tuned.dat" : "rms_start.dat";
    sim::write_file_atomically(tmp + "/" + f, d.empty() ? "nan nan\n" : d);
    plot += fmt::format("{}'{}' using 1:2 with steps lw 2 dt {} title '{}'",
                        plot.empty() ? "" : ", ", f, k ? 1 : 2, k ? "tuned" : "start");
  }
  gp += "plot " + plot + "\n";
  // Time responses: the best, median and worst run by RMS error, re-simulated with their logs.
  const size_t per = job.validation.seeds.size();
  std::string rplot;
  for (int k = 0; k < 2; ++k) {
    const std::vector<RunCost>& runs = k ? row.tuned_runs : row.start_runs;
    std::vector<size_t> order(runs.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    auto rms = [&](size_t i) {
      return key(runs[i].diverged ? std::nan("") : runs[i].visual.rms_final);
    };
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t a, size_t b) { return rms(a) < rms(b); });
    if (order.empty()) continue;
    const size_t picks[3] = {order.front(), order[order.size() / 2], order.back()};
    const char* names[3] = {"best", "median", "worst"};
    const char* colours[3] = {"#1a9850", "#2166ac", "#d73027"};
    for (int p = 0; p < 3; ++p) {
      const size_t i = picks[p];
      sim::Scenario sc = job.validation.conditions.front().apply(job.scenarios[i / per]);
      sc.seed = row.seeds[i];
      apply(k ? r.tuning.gains : job.start, sc);
      sim::Simulation sim(sc);
      sim.run();
      const sim::Log& log = sim.log();
      const size_t t_col = log.column("t"), e_col = log.column("err3d_max");
      std::string d;
      for (size_t j = 0; j < log.rows(); j += 20)
        d += fmt::format("{:.4f} {:.6g}\n", log.at(j, t_col), log.at(j, e_col));
      const std::string f = fmt::format("response_{}_{}.dat", k ? "tuned" : "start", names[p]);
      sim::write_file_atomically(tmp + "/" + f, d.empty() ? "nan nan\n" : d);
      rplot += fmt::format(
          "{}'{}' using 1:2 with lines lw {} dt {} lc rgb '{}' title '{} {} "
          "(seed {}, RMS {})'",
          rplot.empty() ? "" : ", ", f, k ? 2 : 1, k ? 1 : 2, colours[p], k ? "tuned" : "start",
          names[p], sc.seed, cm(runs[i].visual.rms_final));
    }
  }
  gp +=
      "set output 'response.png'\nunset arrow\nunset logscale x\nset logscale y\nset yrange "
      "[*:*]\nset xlabel 't (s)'\nset ylabel 'largest 3D error of the part points (m)'\n"
      "set key top right\nset title 'validation, " +
      row.condition + ": best, median, worst run, start (dashed) vs tuned'\n";
  gp += fmt::format(
      "set arrow from graph 0, first 0.01 to graph 1, first 0.01 nohead dt 3\n"
      "set arrow from graph 0, first 0.001 to graph 1, first 0.001 nohead dt 3\n");
  gp += "plot " + rplot + "\nunset output\n";
  sim::write_file_atomically(tmp + "/visual.gp", gp);
  const std::string cmd = fmt::format("cd '{}' && gnuplot visual.gp > gnuplot.log 2>&1", tmp);
  if (std::system(cmd.c_str()) != 0)
    return fmt::format("Visual plots skipped: gnuplot failed (see {}/gnuplot.log).", tmp);
  for (const char* f : {"rms.png", "response.png"}) {
    std::error_code ec;
    fs::rename(tmp + "/" + f, dir + "/" + f, ec);
    if (ec) return fmt::format("Visual plots skipped: gnuplot wrote no {}.", f);
  }
  fs::remove_all(tmp);
  return "Visual plots: rms.png, response.png.";
}

}  // namespace ars::tune

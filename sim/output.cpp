#include "sim/output.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <unistd.h>

namespace ars::sim {

void write_file_atomically(const std::string& path, const std::string& text) {
  const std::filesystem::path target(path);
  const std::filesystem::path tmp =
      target.parent_path() / fmt::format(".{}.tmp{}", target.filename().string(), getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(fmt::format("{}: cannot write", tmp.string()));
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    out.flush();
    if (!out) throw std::runtime_error(fmt::format("{}: write failed", tmp.string()));
  }
  std::error_code ec;
  std::filesystem::rename(tmp, target, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error(fmt::format("{}: cannot rename into place", path));
  }
}

std::string csv_text(const Simulation& sim) {
  const Log& log = sim.log();
  const Scenario& s = sim.scenario();
  const std::uint64_t* seeds = sim.sensors().stream_seeds();
  std::string out;
  out.reserve(log.values.size() * 12 + 4096);
  out += fmt::format("# ars sim: scenario '{}' ({}), model '{}', duration {} s, control {} Hz, "
                     "camera {} Hz, RK4 x {} per control period\n",
                     s.name, s.file, s.model, s.duration, s.control_rate, s.camera_rate,
                     s.plant_substeps);
  out += fmt::format("# seeds: scenario {}, noise {} (streams attitude {}, angular_velocity {}, "
                     "velocity {}, joint_angle {}, joint_rate {}), model_error {}\n",
                     s.seed, s.noise_seed(), seeds[0], seeds[1], seeds[2], seeds[3], seeds[4],
                     s.model_error_seed());
  out += fmt::format("# model error fraction {}, integral terms {}; frames: W world (z up), B body, "
                     "S camera; references held at the camera rate\n",
                     s.model_error, s.integral ? "on" : "off");
  if (sim.outcome().diverged) out += "# " + sim.outcome().message + "\n";
  for (size_t c = 0; c < log.columns.size(); ++c) out += (c ? "," : "") + log.columns[c];
  out += '\n';
  char buf[64];
  for (size_t r = 0; r < log.rows(); ++r) {
    for (size_t c = 0; c < log.columns.size(); ++c) {
      const auto res = fmt::format_to_n(buf, sizeof buf, "{:.9g}", log.at(r, c));
      if (c) out += ',';
      out.append(buf, res.size);
    }
    out += '\n';
  }
  return out;
}

namespace {

bool have_gnuplot() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

std::string plot_lines(const std::vector<std::pair<size_t, std::string>>& cols,
                       const std::string& extra = "") {
  std::string s = "plot ";
  for (size_t i = 0; i < cols.size(); ++i)
    s += fmt::format("{}'log.csv' every EVERY using 1:{} with lines lw 2 title '{}'", i ? ", " : "",
                     cols[i].first + 1, cols[i].second);
  return s + extra + "\n";
}

}  // namespace

PlotResult write_plots(const Simulation& sim, const std::string& dir) {
  PlotResult result;
  if (!have_gnuplot()) {
    result.message = "plots skipped: gnuplot not found on PATH (log.csv and summary.json written)";
    return result;
  }
  const Log& log = sim.log();
  const Scenario& sc = sim.scenario();
  const int n = sim.controller().model().num_joints();
  std::vector<std::string> files = {"velocity.png", "joint_rates.png", "thrust.png",
                                    "attitude.png"};
  const bool grasp = !sc.events.empty();
  if (grasp) files.push_back("grasp.png");
  std::string events;
  for (const PayloadEvent& e : sc.events)
    events += fmt::format("set arrow from {0},graph 0 to {0},graph 1 nohead dt 2 lc rgb 'gray40'\n",
                          e.time);

  std::string gp;
  gp += "set datafile separator ','\nset datafile commentschars '#'\nset key autotitle columnhead\n";
  gp += "set terminal pngcairo noenhanced size 1400,1000 font ',11'\nset grid\nset key top right\n";
  gp += "set xlabel 't [s]'\n";
  // Whole-run plots draw every 10th control step (100 Hz: finer than the camera clock);
  // the grasp zoom draws every step.
  gp += "EVERY = 10\n";
  auto out_file = [&](const std::string& f) {
    return fmt::format("set output '.{}.tmp'\n", f);
  };
  const std::string title = fmt::format("{}{}", sc.name, sc.integral ? "" : " (integral terms off)");
  // Velocities against their references: the paper's Fig. 2(a), (b).
  gp += out_file("velocity.png");
  gp += fmt::format("set multiplot layout 4,1 title '{}: velocities (true) and references'\n", title);
  gp += events;
  const char* axes[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    gp += fmt::format("set ylabel 'v_{} [m/s]'\n", a == 0 ? "x" : a == 1 ? "y" : "z");
    gp += plot_lines({{log.column(fmt::format("v_{}_W [m/s]", axes[a])), "true"},
                      {log.column(fmt::format("v_meas_{}_W [m/s]", axes[a])), "measured"},
                      {log.column(fmt::format("v_ref_{}_W [m/s]", axes[a])), "reference"}});
  }
  gp += "set ylabel 'omega_z [rad/s]'\n";
  gp += plot_lines({{log.column("omega_z_W [rad/s]"), "true (W z)"},
                    {log.column("omega_ref_z_W [rad/s]"), "reference"}});
  gp += "unset multiplot\n";
  // Joint rates: Fig. 2(c).
  gp += out_file("joint_rates.png");
  gp += fmt::format("set multiplot layout {},1 title '{}: joint rates and references'\n", n, title);
  for (int j = 1; j <= n; ++j) {
    gp += fmt::format("set ylabel 'qdot_{} [rad/s]'\n", j);
    gp += plot_lines({{log.column(fmt::format("qdot_{} [rad/s]", j)), "true"},
                      {log.column(fmt::format("qdot_ref_{} [rad/s]", j)), "reference"}});
  }
  gp += "unset multiplot\n";
  // Thrust.
  gp += out_file("thrust.png");
  gp += "set size 1,1\nset multiplot layout 2,1 title '" + title + ": thrust and torques'\n";
  gp += "set ylabel 'u [N]'\n";
  gp += plot_lines({{log.column("u [N]"), "thrust u"}});
  gp += "set ylabel 'torque [N m]'\n";
  {
    std::vector<std::pair<size_t, std::string>> cols;
    for (const char* e : {"roll", "pitch", "yaw"})
      cols.push_back({log.column(fmt::format("Gamma_{} [N m]", e)), fmt::format("Gamma_{}", e)});
    for (int j = 1; j <= n; ++j)
      cols.push_back({log.column(fmt::format("tau_{} [N m]", j)), fmt::format("tau_{}", j)});
    gp += plot_lines(cols);
  }
  gp += "unset multiplot\n";
  // Attitude and joint angles.
  gp += out_file("attitude.png");
  gp += "set multiplot layout 2,1 title '" + title + ": attitude and joint angles'\n";
  gp += "set ylabel 'attitude [deg]'\n";
  {
    std::string s = "plot ";
    int i = 0;
    for (const char* e : {"roll", "pitch", "yaw"})
      s += fmt::format("{}'log.csv' every EVERY using 1:(${}*180/pi) with lines lw 2 title '{}'", i++ ? ", " : "",
                       log.column(fmt::format("{} [rad]", e)) + 1, e);
    gp += s + "\n";
  }
  gp += "set ylabel 'joint angle [deg]'\n";
  {
    std::string s = "plot ";
    for (int j = 1; j <= n; ++j)
      s += fmt::format("{}'log.csv' every EVERY using 1:(${}*180/pi) with lines lw 2 title 'q_{}'",
                       j > 1 ? ", " : "", log.column(fmt::format("q_{} [rad]", j)) + 1, j);
    gp += s + "\n";
  }
  gp += "unset multiplot\n";
  // The grasp: v_z error, thrust and joint-rate errors around the first event (Fig. 3).
  if (grasp) {
    const PayloadEvent& e = sc.events.front();
    gp += out_file("grasp.png");
    gp += fmt::format("set xrange [{}:{}]\nEVERY = 1\n", std::max(0.0, e.time - 2), e.time + 8);
    gp += fmt::format("set multiplot layout 3,1 title '{}: the grasp of {} kg at t = {} s'\n", title,
                      e.mass, e.time);
    const double tol_vz = sc.metrics.tolerance * sc.references.v_W[2].amplitude;
    gp += "set ylabel 'v_z - v_z* [m/s]'\n";
    const size_t vz = log.column("v_z_W [m/s]") + 1, vzr = log.column("v_ref_z_W [m/s]") + 1;
    gp += fmt::format("plot 'log.csv' every EVERY using 1:(${}-${}) with lines lw 2 title 'v_z error', {} "
                      "dt 2 lc rgb 'red' title 'tolerance', {} dt 2 lc rgb 'red' notitle\n",
                      vz, vzr, tol_vz, -tol_vz);
    gp += "set ylabel 'u [N]'\n";
    gp += plot_lines({{log.column("u [N]"), "thrust u"}});
    gp += "set ylabel 'qdot - qdot* [rad/s]'\n";
    std::string s = "plot ";
    for (int j = 1; j <= n; ++j)
      s += fmt::format("{}'log.csv' every EVERY using 1:(${}-${}) with lines lw 2 title 'joint {}'",
                       j > 1 ? ", " : "", log.column(fmt::format("qdot_{} [rad/s]", j)) + 1,
                       log.column(fmt::format("qdot_ref_{} [rad/s]", j)) + 1, j);
    gp += s + "\n";
    gp += "unset multiplot\n";
  }
  gp += "unset output\n";

  write_file_atomically(dir + "/plots.gp", gp);
  const std::string cmd =
      fmt::format("cd '{}' && gnuplot plots.gp > .gnuplot.log 2>&1", dir);
  if (std::system(cmd.c_str()) != 0) {
    result.message = fmt::format("plots skipped: gnuplot failed (see {}/.gnuplot.log)", dir);
    return result;
  }
  std::string written;
  for (const std::string& f : files) {
    std::error_code ec;
    std::filesystem::rename(dir + "/." + f + ".tmp", dir + "/" + f, ec);
    if (ec) {
      result.message = fmt::format("plots skipped: gnuplot wrote no {}", f);
      return result;
    }
    written += (written.empty() ? "" : ", ") + f;
  }
  std::error_code ec;
  std::filesystem::remove(dir + "/.gnuplot.log", ec);
  result.written = true;
  result.message = "plots: " + written;
  return result;
}

}  // namespace ars::sim

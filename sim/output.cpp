#include "sim/output.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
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

std::string csv_header(const Simulation& sim) {
  const Log& log = sim.log();
  const Scenario& s = sim.scenario();
  const std::uint64_t* seeds = sim.sensors().stream_seeds();
  std::string out = fmt::format(
      "# ars sim: scenario '{}' ({}), model '{}', duration {} s, control {} Hz, "
      "camera {} Hz, RK4 x {} per control period\n",
      s.name, s.file, s.model, s.duration, s.control_rate, s.camera_rate, s.plant_substeps);
  out += fmt::format(
      "# seeds: scenario {}, noise {} (streams attitude {}, angular_velocity {}, "
      "velocity {}, joint_angle {}, joint_rate {}), model_error {}\n",
      s.seed, s.noise_seed(), seeds[0], seeds[1], seeds[2], seeds[3], seeds[4],
      s.model_error_seed());
  out += fmt::format(
      "# model error fraction {}, integral terms {}; frames: W world (z up), B body, "
      "S camera; references held at the camera rate\n",
      s.model_error, s.integral ? "on" : "off");
  const std::vector<LogColumn>& columns = log.columns();
  for (size_t c = 0; c < columns.size(); ++c) {
    if (c) out += ',';
    out += columns[c].header();
  }
  out += '\n';
  return out;
}

std::string csv_trailer(const Simulation& sim) {
  const Outcome& o = sim.outcome();
  return o.diverged || o.interrupted ? "# " + o.message + "\n" : "";
}

std::string csv_text(const Simulation& sim) {
  const Log& log = sim.log();
  std::string out = csv_header(sim);
  const std::size_t row_chars = log.columns().size() * kMaxValueChars + 1;
  std::string row(row_chars, '\0');
  out.reserve(out.size() + log.rows() * log.columns().size() * 12 + 4096);
  for (size_t r = 0; r < log.rows(); ++r)
    out.append(row.data(), format_csv_row(log, r, row.data()));
  return out + csv_trailer(sim);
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

std::string out_file(const std::string& f) { return fmt::format("set output '.{}.tmp'\n", f); }

// What one plot may have changed and the next must not inherit: back to the time-axis setup.
const char* const kResetAxes =
    "unset title\nunset arrow\nunset label\nunset object\nunset logscale\nunset y2tics\n"
    "unset y2label\nset ytics mirror\nset format y\nset size noratio\nset autoscale\n"
    "set lmargin -1\nset rmargin -1\nset key inside top right vertical maxrows auto\n"
    "set xlabel 't [s]'\n";

// Line colour k (1-based) of the visual-servo plots: gnuplot's default colours without its
// pale yellow (hard to see on white), cycling.
std::string colour(int k) {
  static const char* const c[] = {"#9400d3", "#009e73", "#56b4e9", "#e69f00",
                                  "#0072b2", "#e51e10", "#000000", "#a0522d"};
  return fmt::format("lc rgb '{}'", c[(k - 1) % 8]);
}

// Fixed side margins (character widths) for the stacked panels of one figure, so that their
// time axes line up whatever their tick labels and second axes.
const char* const kStackMargins = "set lmargin 12\nset rmargin 12\n";

// The visual servo's plots in the paper's terms (Figs. 4, 5): the image error and the gain,
// the 3D error, the weights W, the image-plane trajectories, the 3D paths and the joints
// against their limits. `axis_marks` sets the time axes (span, events, warm-up). Appends the PNG
// names to `files`. The servo's columns are 0 until its first update (used_points = 0, and
// the warm-up of a scenario with one): those rows plot as undefined (1/0), not as zeros.
std::string visual_servo_plots(const Simulation& sim, const std::string& title,
                               const std::string& axis_marks, std::vector<std::string>& files) {
  const Log& log = sim.log();
  const VisualServoScenario& vs = sim.scenario().visual_servo;
  const CameraIntrinsics& K = sim.camera()->intrinsics();
  const Eigen::Matrix3Xd& target_W = sim.camera()->target();
  const int n = sim.controller().model().num_joints();
  const int m = static_cast<int>(target_W.cols());
  const char* xy[2] = {"x", "y"};
  // gnuplot's 1-based column of a log column, and of column i of a log group.
  auto col = [&](const std::string& name) { return log.column(name) + 1; };
  auto gcol = [&](const LogGroup& g, size_t i) { return g[i] + 1; };
  const LogGroup &e_cols = log.group("e"), &err3d = log.group("err3d"), &w_q = log.group("W_q"),
                 &w_v = log.group("W_v"), &s_o = log.group("s_o"), &s_r = log.group("s_r"),
                 &p_W = log.group("p"), &p_E = log.group("p_E"), &q_cols = log.group("q");
  // Point i's (1-based) x (a = 0) or y (a = 1) in a point_xy group.
  auto xy_col = [&](const LogGroup& g, int i, int a) { return gcol(g, 2 * (i - 1) + a); };
  const size_t used = col("used_points");
  auto servo_only = [&](size_t c) { return fmt::format("(${}>0?${}:1/0)", used, c); };
  auto servo_positive = [&](size_t c) { return fmt::format("(${0}>0&&${1}>0?${1}:1/0)", used, c); };

  // The rows the servo ran in, and the image-plane extent of its points there (px).
  size_t first = log.rows(), last = 0, servo_rows = 0;
  double u_min = K.bounded() ? 0 : INFINITY, u_max = K.bounded() ? K.width : -INFINITY;
  double v_min = K.bounded() ? 0 : INFINITY, v_max = K.bounded() ? K.height : -INFINITY;
  std::vector<size_t> s_cols;  // s_o_i_x, s_o_i_y, s_r_i_x, s_r_i_y for i = 1..m
  for (int i = 1; i <= m; ++i)
    for (const LogGroup* who : {&s_o, &s_r})
      for (int a = 0; a < 2; ++a) s_cols.push_back(xy_col(*who, i, a));
  for (size_t r = 0; r < log.rows(); ++r) {
    if (!(log.at(r, used - 1) > 0)) continue;
    first = std::min(first, r), last = r, ++servo_rows;
    for (size_t k = 0; k < s_cols.size(); k += 2) {
      const double u = K.fx * log.at(r, s_cols[k] - 1) + K.cx;
      const double v = K.fy * log.at(r, s_cols[k + 1] - 1) + K.cy;
      u_min = std::min(u_min, u), u_max = std::max(u_max, u);
      v_min = std::min(v_min, v), v_max = std::max(v_max, v);
    }
  }
  const std::string time_marks = std::string(kResetAxes) + axis_marks;
  std::string gp;
  // Plots of the servo's own signals need at least two decimated rows of them (EVERY = 10);
  // gnuplot stops the script at a plot with no defined point.
  const bool servo_ran = servo_rows >= 20;
  double lambda_max = 0;
  for (size_t r = 0, c = col("lambda") - 1; r < log.rows(); ++r)
    lambda_max = std::max(lambda_max, log.at(r, c));

  if (servo_ran) {
    // The image error (28), each component, and its norm with the adaptive gain lambda.
    files.push_back("visual_error.png");
    gp += out_file("visual_error.png") + time_marks;
    gp += fmt::format(
        "set multiplot layout 2,1 title '{}: image error e = s_r - s_o (28) and the "
        "gain lambda'\n",
        title);
    gp += std::string(kStackMargins) +
          "set ylabel 'e_i [1] (normalised image)'\nset key top right maxrows 4\n";
    std::string s = "plot ";
    for (int i = 1; i <= m; ++i)
      for (int a = 0; a < 2; ++a)
        s += fmt::format(
            "{}'log.csv' every EVERY using 1:{} with lines lw 2 {} dt {} title "
            "'e_{}_{}'",
            s.size() > 5 ? ", " : "", servo_only(xy_col(e_cols, i, a)), colour(i), a + 1, i, xy[a]);
    gp += s + "\n";
    gp +=
        "set key top right maxrows 2\nset logscale y\nset format y '%g'\n"
        "set ylabel '||e|| [1] (log)'\nset ytics nomirror\nset y2tics\n"
        "set y2label 'lambda [1/s]'\n";
    gp += fmt::format("set y2range [0:{:.6g}]\n", 1.3 * lambda_max);  // headroom for the key
    gp += fmt::format(
        "plot 'log.csv' every EVERY using 1:{} axes x1y1 with lines lw 2 {} "
        "title '||e|| (left, log)', 'log.csv' every EVERY using 1:{} axes x1y2 with "
        "lines lw 2 {} title 'lambda (right)'\n",
        servo_positive(col("e_norm")), colour(1), servo_only(col("lambda")), colour(2));
    gp += "unset multiplot\n";
  }

  // The 3D distance between each part point and its target point.
  files.push_back("error_3d.png");
  gp += out_file("error_3d.png") + time_marks + kStackMargins;
  gp += fmt::format(
      "set multiplot layout 2,1 title '{}: 3D error between the part points and the target "
      "points'\n",
      title);
  {
    std::string s = "plot ";
    for (int i = 1; i <= m; ++i)
      s += fmt::format(
          "{0}'log.csv' every EVERY using 1:(${1}>0?${1}:1/0) with lines lw 2 {2} "
          "title 'point {3}'",
          i > 1 ? ", " : "", gcol(err3d, i - 1), colour(i), i);
    // On a linear scale first, as the paper plots it; then on a log scale, which shows the
    // last millimetres and the tolerance.
    gp += "set ylabel '|p_ri - p_oi| [m]'\nset key top right\n" + s + "\n";
    s += fmt::format(", {} with lines dt 2 lw 2 lc rgb 'red' title 'tolerance {} m'", vs.tolerance,
                     vs.tolerance);
    gp +=
        "set logscale y\nset format y '%g'\nset ylabel '|p_ri - p_oi| [m] (log)'\n"
        "set key bottom center\n" +
        s + "\n";
  }
  gp += "unset multiplot\n";

  if (servo_ran) {
    // The weights W of (30): the UAV's entries fall, the arm's rise as the part nears the
    // target (the paper's Fig. 4(c)); the UAV's share rho_uav on a log axis.
    files.push_back("weights.png");
    gp += out_file("weights.png") + time_marks;
    gp += fmt::format(
        "set multiplot layout 2,1 title '{}: the weights W of (30), UAV (solid) "
        "and arm (dashed)'\n",
        title);
    gp += std::string(kStackMargins) +
          "set rmargin 24\nset ylabel 'W_ii [1]'\nset yrange [0:1.05]\nset key outside right top\n";
    std::string s = "plot ";
    const char* uav[4] = {"v_x_S", "v_y_S", "v_z_S", "omega_z_S"};
    size_t uav_cols[4];
    for (int k = 0; k < 3; ++k) uav_cols[k] = gcol(w_v, k);
    uav_cols[3] = col("W_omega_z_S");
    // A weighting with one UAV weight draws it once (four coincident lines would show one).
    bool uav_equal = true;
    for (size_t r = first; r <= last && uav_equal; ++r)
      for (int k = 1; k < 4; ++k)
        uav_equal = uav_equal && log.at(r, uav_cols[k] - 1) == log.at(r, uav_cols[0] - 1);
    // The UAV's entries in black and greys, joint j in its colour of joints.png.
    const char* uav_colour[4] = {"#000000", "#808080", "#a0522d", "#c0c0c0"};
    if (uav_equal)
      s += fmt::format(
          "'log.csv' every EVERY using 1:{} with lines lw 3 lc rgb '{}' title 'UAV "
          "(4 equal)'",
          servo_only(uav_cols[0]), uav_colour[0]);
    for (int k = 0; k < 4 && !uav_equal; ++k)
      s += fmt::format(
          "{}'log.csv' every EVERY using 1:{} with lines lw 3 lc rgb '{}' "
          "title 'W_{}'",
          k ? ", " : "", servo_only(uav_cols[k]), uav_colour[k], uav[k]);
    for (int j = 1; j <= n; ++j)
      s += fmt::format(", 'log.csv' every EVERY using 1:{} with lines lw 2 dt 2 {} title 'W_q{}'",
                       servo_only(gcol(w_q, j - 1)), colour(j), j);
    gp += s + "\n";
    gp += "set autoscale y\nset logscale y\nset format y '%g'\nset ylabel 'rho_uav [1] (log)'\n";
    gp += fmt::format(
        "plot 'log.csv' every EVERY using 1:{} with lines lw 2 lc rgb '#000000' "
        "title 'rho_uav'\n",
        servo_positive(col("rho_uav")));
    gp += "unset multiplot\n";

    // The image plane: the target's measured points s_o and the part's pseudo-image points
    // s_r, in pixels, the v axis pointing down as in the image.
    files.push_back("image.png");
    gp += out_file("image.png") + kResetAxes;
    gp += fmt::format(
        "set title '{}: image-plane trajectories (target s_o solid, part s_r "
        "dashed)'\n",
        title);
    gp += "set xlabel 'u [px]'\nset ylabel 'v [px] (down)'\nset size ratio -1\n";
    const double pad = 0.04 * std::max(u_max - u_min, v_max - v_min);
    gp += fmt::format("set xrange [{:.6g}:{:.6g}]\nset yrange [{:.6g}:{:.6g}]\n", u_min - pad,
                      u_max + pad, v_max + pad, v_min - pad);
    if (K.bounded())
      gp += fmt::format(
          "set object 1 rectangle from 0,0 to {},{} fillstyle empty border lc rgb "
          "'black' lw 2 back\n",
          K.width, K.height);
    auto marks = [&](const char* name, size_t r) {
      std::string b = fmt::format("${} << EOD\nu,v\n", name);
      for (size_t k = 0; k < s_cols.size(); k += 2)
        b += fmt::format("{:.9g},{:.9g}\n", K.fx * log.at(r, s_cols[k] - 1) + K.cx,
                         K.fy * log.at(r, s_cols[k + 1] - 1) + K.cy);
      return b + "EOD\n";
    };
    gp += marks("image_start", first) + marks("image_end", last);
    gp += "set key outside right top\n";
    std::string s2 = "plot ";
    for (int i = 1; i <= m; ++i)
      for (const char* who : {"o", "r"}) {
        const LogGroup& g = who[0] == 'o' ? s_o : s_r;
        const size_t cx = xy_col(g, i, 0), cy = xy_col(g, i, 1);
        s2 += fmt::format(
            "{}'log.csv' every EVERY using (${}>0?{}*${}+{}:1/0):"
            "(${}>0?{}*${}+{}:1/0) with lines lw 2 {} dt {} title '{} {}'",
            s2.size() > 5 ? ", " : "", used, K.fx, cx, K.cx, used, K.fy, cy, K.cy, colour(i),
            who[0] == 'o' ? 1 : 2, who[0] == 'o' ? "target s_o" : "part s_r", i);
      }
    s2 +=
        ", $image_start using 1:2 with points pt 6 ps 2.5 lw 2 lc rgb 'black' title 'start', "
        "$image_end using 1:2 with points pt 7 ps 1.5 lc rgb 'black' title 'end'";
    gp += s2 + "\n";
  }

  // The paths in W: the UAV and the end effector, the target's points, equal axes.
  files.push_back("paths_3d.png");
  gp += out_file("paths_3d.png") + kResetAxes;
  gp += fmt::format("set title '{}: paths in W (z up)'\n", title);
  gp +=
      "set xlabel 'x_W [m]'\nset ylabel 'y_W [m]'\nset zlabel 'z_W [m]' rotate parallel\n"
      "set view 60,30,1.1\nset view equal xyz\nset xyplane relative 0\nset key top right\n";
  {
    const LogGroup* paths[2] = {&p_W, &p_E};
    std::string b = "$target << EOD\nx,y,z,i\n";
    for (int i = 0; i < m; ++i)
      b += fmt::format("{:.9g},{:.9g},{:.9g},{}\n", target_W(0, i), target_W(1, i), target_W(2, i),
                       i + 1);
    b += "EOD\n$path_start << EOD\nx,y,z\n";
    for (const LogGroup* g : paths)
      b += fmt::format("{:.9g},{:.9g},{:.9g}\n", log.at(0, (*g)[0]), log.at(0, (*g)[1]),
                       log.at(0, (*g)[2]));
    gp += b + "EOD\n";
    // One span on every axis (the box of the paths and the target, padded): a cube, which
    // `view equal xyz` draws whole (unequal ranges can run off the canvas).
    Eigen::Vector3d lo = target_W.rowwise().minCoeff(), hi = target_W.rowwise().maxCoeff();
    for (size_t r = 0; r < log.rows(); ++r)
      for (const LogGroup* g : paths)
        for (int a = 0; a < 3; ++a)
          lo(a) = std::min(lo(a), log.at(r, (*g)[a])), hi(a) = std::max(hi(a), log.at(r, (*g)[a]));
    const double half = 0.55 * (hi - lo).maxCoeff();
    const Eigen::Vector3d mid = (lo + hi) / 2;
    gp += fmt::format(
        "set xrange [{:.6g}:{:.6g}]\nset yrange [{:.6g}:{:.6g}]\nset zrange "
        "[{:.6g}:{:.6g}]\n",
        mid(0) - half, mid(0) + half, mid(1) - half, mid(1) + half, mid(2) - half, mid(2) + half);
    gp += fmt::format(
        "splot 'log.csv' every EVERY using {}:{}:{} with lines lw 2 {} title 'UAV "
        "p_W', 'log.csv' every EVERY using {}:{}:{} with lines lw 2 {} title 'end "
        "effector p_E', $target using 1:2:3 with points pt 7 ps 1.2 lc rgb 'red' "
        "title 'target points', $path_start using 1:2:3 with points pt 6 ps 2.5 lw 2 "
        "lc rgb 'black' title 'start'\n",
        gcol(p_W, 0), gcol(p_W, 1), gcol(p_W, 2), colour(1), gcol(p_E, 0), gcol(p_E, 1),
        gcol(p_E, 2), colour(2));
    gp += "set view noequal\nset view 60,30,1\nunset zlabel\n";
  }

  // The joint angles against their limits (the paper's Fig. 5 joint range).
  files.push_back("joints.png");
  gp += out_file("joints.png") + time_marks;
  gp += fmt::format(
      "set multiplot layout {},1 title '{}: joint angles and their limits "
      "(dashed)'\n",
      n, title);
  gp += "set key outside right top\nset lmargin 12\nset rmargin 30\n";
  const Eigen::VectorXd& lower = sim.servo()->lower();
  const Eigen::VectorXd& upper = sim.servo()->upper();
  const double deg = 180 / 3.141592653589793;
  for (int j = 1; j <= n; ++j) {
    // The range holds the path and the finite limits (continuous joints have none), with a
    // margin so that a limit never sits on the frame.
    const size_t c = gcol(q_cols, j - 1);
    const double lower_j = lower(j - 1), upper_j = upper(j - 1);
    const bool limited = std::isfinite(lower_j) && std::isfinite(upper_j);
    double lo = limited ? lower_j : INFINITY, hi = limited ? upper_j : -INFINITY;
    for (size_t r = 0; r < log.rows(); ++r)
      lo = std::min(lo, log.at(r, c - 1)), hi = std::max(hi, log.at(r, c - 1));
    const double margin = std::max(0.08 * (hi - lo), 1e-3);
    gp += fmt::format("set ylabel 'q_{} [deg]'\nset yrange [{:.6g}:{:.6g}]\n", j,
                      (lo - margin) * deg, (hi + margin) * deg);
    gp += fmt::format(
        "plot 'log.csv' every EVERY using 1:(${}*180/pi) with lines lw 2 {} title "
        "'q_{}'",
        c, colour(j), j);
    if (limited)
      gp += fmt::format(
          ", {1:.9g} with lines dt 2 lw 2 {0} title 'limits [{1:.0f}, {2:.0f}] deg', "
          "{2:.9g} with lines dt 2 lw 2 {0} notitle",
          colour(j), lower_j * deg, upper_j * deg);
    gp += "\n";
  }
  gp += "unset multiplot\n";
  return gp;
}

}  // namespace

PlotResult write_plots(const Simulation& sim, const std::string& dir) {
  PlotResult result;
  if (!have_gnuplot()) {
    result.message = "plots skipped: gnuplot not found on PATH (log.csv and summary.json written)";
    return result;
  }
  const Log& log = sim.log();
  // The scripts plot against gnuplot's column 1: the schema's first entry is the time.
  if (log.column("t") != 0) throw std::logic_error("log schema: 't' is not the first column");
  const Scenario& sc = sim.scenario();
  const int n = sim.controller().model().num_joints();
  std::vector<std::string> files = {"velocity.png", "joint_rates.png", "thrust.png",
                                    "attitude.png"};
  const bool grasp = !sc.events.empty();
  if (grasp) files.push_back("grasp.png");
  if (sc.flip.enabled) files.push_back("flip.png");
  if (sim.payload_estimator()) files.push_back("payload.png");
  // The payload events, marked "OG" (object grasped) as in the paper's Fig. 3.
  std::string events;
  for (const PayloadEvent& e : sc.events)
    events += fmt::format(
        "set arrow from {0},graph 0 to {0},graph 1 nohead dt 2 lc rgb 'gray40'\n"
        "set label 'OG' at {0},graph 0.92 offset 0.6,0 tc rgb 'gray25'\n",
        e.time);
  // The whole-run time axes: from 0 to where the data end (the duration, or the time a
  // diverged run stopped), the events, and the servo's start after a warm-up (labelled along
  // its line, on the warm-up's side, where the servo's signals are not drawn).
  const double t_end =
      sim.outcome().diverged && log.rows() ? log.at(log.rows() - 1, log.column("t")) : sc.duration;
  std::string axis = events;
  if (t_end > 0) axis += fmt::format("set xrange [0:{:.6g}]\n", t_end);
  if (sim.servo() && sc.visual_servo.warmup > 0)
    axis += fmt::format(
        "set arrow from {0},graph 0 to {0},graph 1 nohead dt 2 lw 1.5 lc rgb "
        "'dark-green'\nset label 'servo starts' at {0},graph 0.5 center "
        "rotate by 90 offset -1.5,0 tc rgb 'dark-green'\n",
        sc.visual_servo.warmup);
  const bool references = !sim.servo();  // sinusoidal references: their tracking errors
  if (references) files.push_back("tracking_error.png");

  std::string gp;
  gp +=
      "set datafile separator ','\nset datafile commentschars '#'\nset key autotitle columnhead\n";
  gp += "set terminal pngcairo noenhanced size 1400,1000 font ',11'\nset grid\nset key top right\n";
  gp += "set xlabel 't [s]'\n";
  // Whole-run plots draw every 10th control step (100 Hz: finer than the camera clock);
  // the grasp zoom draws every step.
  gp += "EVERY = 10\n";
  const std::string title =
      fmt::format("{}{}", sc.name, sc.integral ? "" : " (integral terms off)");
  // Velocities against their references: the paper's Fig. 2(a), (b).
  gp += out_file("velocity.png");
  gp +=
      fmt::format("set multiplot layout 4,1 title '{}: velocities (true) and references'\n", title);
  gp += axis;
  // The columns, by name, once.
  const LogGroup &v = log.group("v"), &v_meas = log.group("v_meas"), &v_ref = log.group("v_ref");
  const LogGroup &qdot = log.group("qdot"), &qdot_ref = log.group("qdot_ref");
  const LogGroup &gamma = log.group("Gamma"), &tau = log.group("tau");
  const LogGroup &attitude = log.group("attitude"), &q = log.group("q");
  const size_t u = log.column("u");
  for (int a = 0; a < 3; ++a) {
    gp += fmt::format("set ylabel 'v_{} [m/s]'\n", a == 0 ? "x" : a == 1 ? "y" : "z");
    gp += plot_lines({{v[a], "true"}, {v_meas[a], "measured"}, {v_ref[a], "reference"}});
  }
  gp += "set ylabel 'omega_z [rad/s]'\n";
  gp += plot_lines(
      {{log.column("omega_z_W"), "true (W z)"}, {log.column("omega_ref_z_W"), "reference"}});
  gp += "unset multiplot\n";
  // Joint rates: Fig. 2(c).
  gp += out_file("joint_rates.png");
  gp += fmt::format("set multiplot layout {},1 title '{}: joint rates and references'\n", n, title);
  for (int j = 1; j <= n; ++j) {
    gp += fmt::format("set ylabel 'qdot_{} [rad/s]'\n", j);
    gp += plot_lines({{qdot[j - 1], "true"}, {qdot_ref[j - 1], "reference"}});
  }
  gp += "unset multiplot\n";
  // The tracking errors of Fig. 2, where the curves above lie on top of each other.
  if (references) {
    gp += out_file("tracking_error.png");
    gp += fmt::format("set multiplot layout 2,1 title '{}: tracking errors (true - reference)'\n",
                      title);
    gp += "set ylabel 'UAV [m/s], [rad/s]'\n";
    std::string s = "plot ";
    for (int a = 0; a < 3; ++a)
      s += fmt::format("{}'log.csv' every EVERY using 1:(${}-${}) with lines lw 2 title 'v_{}'",
                       a ? ", " : "", v[a] + 1, v_ref[a] + 1,
                       a == 0   ? "x"
                       : a == 1 ? "y"
                                : "z");
    s += fmt::format(", '' every EVERY using 1:(${}-${}) with lines lw 2 title 'omega_z'\n",
                     log.column("omega_z_W") + 1, log.column("omega_ref_z_W") + 1);
    gp += s + "set ylabel 'joints [rad/s]'\n";
    s = "plot ";
    for (int j = 1; j <= n; ++j)
      s += fmt::format("{}'log.csv' every EVERY using 1:(${}-${}) with lines lw 2 title 'qdot_{}'",
                       j > 1 ? ", " : "", qdot[j - 1] + 1, qdot_ref[j - 1] + 1, j);
    gp += s + "\nunset multiplot\n";
  }
  // Thrust, the UAV's body torques and the arm's joint torques, one panel each.
  gp += out_file("thrust.png");
  gp += "set size 1,1\nset multiplot layout 3,1 title '" + title + ": thrust and torques'\n";
  gp += "set ylabel 'u [N]'\n";
  gp += plot_lines({{u, "thrust u"}});
  {
    std::vector<std::pair<size_t, std::string>> uav, arm;
    for (size_t k = 0; k < 3; ++k) uav.push_back({gamma[k], log.columns()[gamma[k]].name});
    for (int j = 1; j <= n; ++j) arm.push_back({tau[j - 1], log.columns()[tau[j - 1]].name});
    gp += "set ylabel 'UAV torque [N m]'\n" + plot_lines(uav);
    gp += "set ylabel 'joint torque [N m]'\n" + plot_lines(arm);
  }
  gp += "unset multiplot\n";
  // Attitude and joint angles.
  gp += out_file("attitude.png");
  gp += "set multiplot layout 2,1 title '" + title + ": attitude and joint angles'\n";
  gp += "set ylabel 'attitude [deg]'\n";
  {
    std::string s = "plot ";
    for (size_t k = 0; k < 3; ++k)
      s += fmt::format("{}'log.csv' every EVERY using 1:(${}*180/pi) with lines lw 2 title '{}'",
                       k ? ", " : "", attitude[k] + 1, log.columns()[attitude[k]].name);
    gp += s + "\n";
  }
  gp += "set ylabel 'joint angle [deg]'\n";
  {
    std::string s = "plot ";
    for (int j = 1; j <= n; ++j)
      s += fmt::format("{}'log.csv' every EVERY using 1:(${}*180/pi) with lines lw 2 title 'q_{}'",
                       j > 1 ? ", " : "", q[j - 1] + 1, j);
    gp += s + "\n";
  }
  gp += "unset multiplot\n";
  // The flip: the plant's quaternion, the body z axis's world z (-1: upside down), the turn
  // about the pitch axis (2 atan2(q_y, q_w) for a turn about y, continued), omega_B, thrust.
  if (sc.flip.enabled) {
    const LogGroup& qwb = log.group("q_WB");
    const LogGroup& omega = log.group("omega");
    const size_t w = qwb[0] + 1, x = qwb[1] + 1, y = qwb[2] + 1;
    gp += out_file("flip.png") + kResetAxes + "EVERY = 1\n";
    gp += fmt::format(
        "set arrow from {0},graph 0 to {0},graph 1 nohead dt 2 lc rgb 'gray40'\n"
        "set arrow from {1},graph 0 to {1},graph 1 nohead dt 2 lc rgb 'gray40'\n",
        sc.flip.start, sc.flip.end());
    gp += fmt::format(
        "set multiplot layout 3,1 title '{}: the flip ({} to {} s) on the quaternion "
        "plant'\n",
        title, sc.flip.start, sc.flip.end());
    gp += "set ylabel 'attitude'\n";
    gp += fmt::format(
        "plot 'log.csv' every EVERY using 1:(${0}) with lines lw 2 title 'q_WB_w', '' "
        "every EVERY using 1:(${1}) with lines lw 2 title 'q_WB_y', '' every EVERY "
        "using 1:(1-2*(${2}**2+${1}**2)) with lines lw 2 title 'up: R_WB(z, z)'\n",
        w, y, x);
    gp += "set ylabel 'omega_B [rad/s]'\n";
    gp += plot_lines({{omega[0], "omega_x_B"}, {omega[1], "omega_y_B"}, {omega[2], "omega_z_B"}});
    gp += "set ylabel 'input'\n";
    gp += plot_lines({{u, "thrust u [N]"}, {gamma[1], "body torque y [N m]"}});
    gp += "unset multiplot\nunset arrow\nEVERY = 10\n";
  }
  // The grasp: v_z error, thrust and joint-rate errors around the first event (Fig. 3).
  // The visual servo's own plots (Figs. 4, 5).
  if (sim.servo() && sim.camera()) gp += visual_servo_plots(sim, title, axis, files);
  if (grasp) {
    const PayloadEvent& e = sc.events.front();
    gp += out_file("grasp.png") + kResetAxes + events;
    gp += fmt::format("set xrange [{}:{}]\nEVERY = 1\n", std::max(0.0, e.time - 2), e.time + 8);
    gp += fmt::format("set multiplot layout 3,1 title '{}: the grasp of {} kg at t = {} s'\n",
                      title, e.mass, e.time);
    const double tol_vz = sc.metrics.tolerance * sc.references.v_W[2].amplitude;
    gp += "set ylabel 'v_z - v_z* [m/s]'\n";
    const size_t vz = v[2] + 1, vzr = v_ref[2] + 1;
    gp += fmt::format(
        "plot 'log.csv' every EVERY using 1:(${}-${}) with lines lw 2 title 'v_z error', {} "
        "dt 2 lc rgb 'red' title 'tolerance', {} dt 2 lc rgb 'red' notitle\n",
        vz, vzr, tol_vz, -tol_vz);
    gp += "set ylabel 'u [N]'\n";
    gp += plot_lines({{u, "thrust u"}});
    gp += "set ylabel 'qdot - qdot* [rad/s]'\n";
    std::string s = "plot ";
    for (int j = 1; j <= n; ++j)
      s += fmt::format("{}'log.csv' every EVERY using 1:(${}-${}) with lines lw 2 title 'joint {}'",
                       j > 1 ? ", " : "", qdot[j - 1] + 1, qdot_ref[j - 1] + 1, j);
    gp += s + "\n";
    gp += "unset multiplot\n";
  }
  // The payload estimate over time against the plant's payload, and around the first grasp
  // with the 5% band.
  if (sim.payload_estimator()) {
    const size_t est = log.column("payload_est") + 1, pay = log.column("payload_true") + 1;
    gp += out_file("payload.png") + kResetAxes + events + "EVERY = 10\n";
    gp += fmt::format("set multiplot layout 2,1 title '{}: the payload estimate (RLS)'\n", title);
    gp += "set ylabel 'payload [kg]'\n";
    gp += fmt::format(
        "plot 'log.csv' every EVERY using 1:{} with lines lw 2 title 'estimate', 'log.csv' every "
        "EVERY using 1:{} with lines lw 2 dt 2 title 'true (plant)'\n",
        est, pay);
    if (grasp) {
      const PayloadEvent& e = sc.events.front();
      gp += fmt::format("set xrange [{}:{}]\nEVERY = 1\n", std::max(0.0, e.time - 1), e.time + 3);
      gp += "set ylabel 'estimate - true [kg]'\n";
      gp += fmt::format(
          "plot 'log.csv' every EVERY using 1:(${}-${}) with lines lw 2 title 'estimate - true', "
          "{} dt 2 lc rgb 'red' title '5% of the grasped mass', {} dt 2 lc rgb 'red' notitle\n",
          est, pay, 0.05 * e.mass, -0.05 * e.mass);
    }
    gp += "unset multiplot\n";
  }
  gp += "unset output\n";

  write_file_atomically(dir + "/plots.gp", gp);
  const std::string cmd = fmt::format("cd '{}' && gnuplot plots.gp > .gnuplot.log 2>&1", dir);
  const bool gnuplot_ok = std::system(cmd.c_str()) == 0;
  // Every plot gnuplot wrote goes into place; the ones it did not are named.
  std::string written;
  for (const std::string& f : files) {
    std::error_code ec;
    const std::string tmp = dir + "/." + f + ".tmp";
    if (gnuplot_ok && std::filesystem::file_size(tmp, ec) > 0 && !ec) {
      std::filesystem::rename(tmp, dir + "/" + f, ec);
      if (!ec) {
        written += (written.empty() ? "" : ", ") + f;
        continue;
      }
    }
    std::filesystem::remove(tmp, ec);  // no half-written temporaries left behind
    result.failed.push_back(f);
  }
  if (!result.failed.empty()) {
    std::string failed;
    for (const std::string& f : result.failed) failed += (failed.empty() ? "" : ", ") + f;
    result.message = fmt::format("plots failed: {} ({}; see {}/.gnuplot.log){}", failed,
                                 gnuplot_ok ? "gnuplot wrote no image" : "gnuplot failed", dir,
                                 written.empty() ? "" : "; written: " + written);
    return result;
  }
  std::error_code ec;
  std::filesystem::remove(dir + "/.gnuplot.log", ec);
  result.written = true;
  result.message = "plots: " + written;
  return result;
}

const std::vector<std::string>& run_output_files() {
  static const std::vector<std::string> files = {
      "log.csv",          "log.csv.partial",    "summary.json", "plots.gp",     ".gnuplot.log",
      "velocity.png",     "joint_rates.png",    "thrust.png",   "attitude.png", "grasp.png",
      "visual_error.png", "error_3d.png",       "weights.png",  "image.png",    "paths_3d.png",
      "joints.png",       "tracking_error.png", "flip.png",     "payload.png"};
  return files;
}

}  // namespace ars::sim

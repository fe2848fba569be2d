#include "sim/flip.hpp"

#include "sim/plant.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <optional>
#include <stdexcept>

namespace ars::sim {

namespace {

constexpr double kPi = std::numbers::pi;

Eigen::Matrix3d euler_to_body_rate(double roll, double pitch) {
  const double sr = std::sin(roll), cr = std::cos(roll), sp = std::sin(pitch), cp = std::cos(pitch);
  Eigen::Matrix3d E;
  E << 1, 0, -sp, 0, cr, sr * cp, 0, -sr, cr * cp;
  return E;
}

// What a multirotor with an arm can apply: thrust along body z, body torques, joint torques.
struct Input {
  double thrust = 0;
  Eigen::Vector3d tau_B = Eigen::Vector3d::Zero();
  Eigen::VectorXd tau_q;
};

}  // namespace

FlipResult run_flip(const ars_kernels* quat, const ars_kernels* euler, const FlipOptions& opt) {
  if (quat->base_kind != ARS_BASE_QUATERNION)
    throw std::invalid_argument("run_flip: expected a quaternion-base model");
  const int n = quat->num_joints, nv = quat->nv;
  Eigen::VectorXd theta(quat->num_params);
  quat->default_parameters(theta.data());
  const double grav = theta[quat->params.gravity];

  Plant plant(quat, theta);
  Eigen::VectorXd xi = Eigen::VectorXd::Zero(quat->nq), nu = Eigen::VectorXd::Zero(nv);
  xi[3] = 1;
  plant.set_state(xi, nu);
  const Eigen::VectorXd q0 = xi.tail(n);

  Eigen::MatrixXd B(nv, nv);
  quat->mass_matrix(theta.data(), xi.data(), B.data());
  const double mass = B(0, 0), pitch_inertia = B(4, 4);
  const Eigen::VectorXd joint_inertia = B.diagonal().tail(n);  // the hold's scale per joint
  // Two pulses of +-tau for T/2 each turn the body by tau (T/2)^2 / I: one full turn.
  const double half = 0.5 * opt.flip_time;
  const double tau_flip = 2 * kPi * pitch_inertia / (half * half);

  // The input law from the attitude R_WB, omega_B, the joints and the time; g from the
  // quaternion model at that configuration (xq).
  Eigen::VectorXd g(nv), xq(quat->nq);
  Input in;
  in.tau_q.setZero(n);
  auto law = [&](double t, const Eigen::Matrix3d& R, const Eigen::Vector3d& omega,
                 const Eigen::VectorXd& q, const Eigen::VectorXd& q_dot) {
    const Eigen::Quaterniond qWB(R);
    xq << Eigen::Vector3d::Zero(), qWB.w(), qWB.x(), qWB.y(), qWB.z(), q;
    quat->gravity(theta.data(), xq.data(), g.data());
    const Eigen::Vector3d up = R.transpose() * Eigen::Vector3d::UnitZ();  // world up in B
    in.tau_B = g.segment<3>(3);
    in.tau_q =
        g.tail(n) - joint_inertia.cwiseProduct(opt.joint_kp * (q - q0) + opt.joint_kd * q_dot);
    if (t < opt.t_flip) {
      in.thrust = mass * grav;
    } else if (t < opt.t_flip + opt.flip_time) {
      in.thrust = opt.flip_thrust * mass * grav;
      in.tau_B.y() += t < opt.t_flip + half ? tau_flip : -tau_flip;
    } else {
      in.thrust = mass * grav / std::max(up.z(), 0.5);
      const Eigen::Vector3d e = Eigen::Vector3d::UnitZ().cross(up);  // tilt, body frame
      in.tau_B += pitch_inertia * (opt.attitude_kp * e - opt.attitude_kd * omega);
    }
  };

  FlipResult r;
  auto& c = r.columns;
  c = {"t [s]",
       "p_x_W [m]",
       "p_y_W [m]",
       "p_z_W [m]",
       "q_w",
       "q_x",
       "q_y",
       "q_z",
       "turn [rad]",
       "up_z",
       "omega_x_B [rad/s]",
       "omega_y_B [rad/s]",
       "omega_z_B [rad/s]",
       "thrust [N]",
       "tau_x_B [N m]",
       "tau_y_B [N m]",
       "tau_z_B [N m]"};
  for (int j = 0; j < n; ++j) c.push_back(fmt::format("q_{} [rad]", j + 1));
  c.push_back("quaternion_drift");
  c.push_back("euler_plant_pitch [rad]");
  const long steps = std::lround(opt.duration / opt.dt);
  r.values.reserve(static_cast<size_t>(steps + 1) * c.size());

  // The Euler plant on the same inputs.
  std::optional<Plant> euler_plant;
  Eigen::VectorXd ue(nv);
  if (euler) {
    euler_plant.emplace(euler, theta);
    euler_plant->set_state(Eigen::VectorXd::Zero(euler->nq), Eigen::VectorXd::Zero(nv));
  }
  bool euler_alive = euler != nullptr;

  Eigen::VectorXd u(nv);
  Eigen::Matrix3d R;
  double turn = 0;
  r.ok = true;
  for (long k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) * opt.dt;
    const Eigen::VectorXd& x = plant.state_xi();
    const Eigen::VectorXd& v = plant.state_nu();
    quat->body_rotation(x.data(), R.data());
    // The turn about the pitch axis, continued: atan2(R02, R22) is it for R = Ry(turn).
    const double a = std::atan2(R(0, 2), R(2, 2));
    turn = a + 2 * kPi * std::round((turn - a) / (2 * kPi));
    r.max_turn = std::max(r.max_turn, turn);
    r.min_up = std::min(r.min_up, R(2, 2));
    law(t, R, v.segment<3>(3), x.tail(n), v.tail(n));

    double euler_pitch = std::numeric_limits<double>::quiet_NaN();
    if (euler_alive) euler_pitch = euler_plant->xi()[4];
    auto put = [&](double value) { r.values.push_back(value); };
    put(t);
    for (int i = 0; i < 7; ++i) put(x[i]);
    put(turn);
    put(R(2, 2));
    for (int i = 3; i < 6; ++i) put(v[i]);
    put(in.thrust);
    for (int i = 0; i < 3; ++i) put(in.tau_B[i]);
    for (int j = 0; j < n; ++j) put(x[7 + j]);
    put(plant.quaternion_drift());
    put(euler_pitch);
    if (k == steps) break;

    u << in.thrust * R.col(2), in.tau_B, in.tau_q;
    if (!plant.step(u, opt.dt)) {
      r.ok = false;
      break;
    }
    if (euler_alive) {
      const Eigen::VectorXd& xe = euler_plant->xi();
      const Eigen::VectorXd& ve = euler_plant->xi_dot();
      Eigen::Matrix3d Re;
      euler->body_rotation(xe.data(), Re.data());
      const Eigen::Matrix3d E = euler_to_body_rate(xe[3], xe[4]);
      const Input keep = in;
      law(t, Re, E * ve.segment<3>(3), xe.tail(n), ve.tail(n));
      ue << in.thrust * Re.col(2), E.transpose() * in.tau_B, in.tau_q;
      in = keep;
      if (std::abs(xe[4]) <= 2 * kPi)
        r.euler_max_pitch = std::max(r.euler_max_pitch, std::abs(xe[4]));
      // Failed: the forward dynamics refused, or the angles ran away (|phi| > 2 pi).
      if (!euler_plant->step(ue, opt.dt) || !euler_plant->xi().allFinite() ||
          euler_plant->xi().segment<3>(3).cwiseAbs().maxCoeff() > 2 * kPi) {
        euler_alive = false;
        r.euler_failed_at = t;
      }
    }
  }
  r.drift = plant.quaternion_drift();
  quat->body_rotation(plant.state_xi().data(), R.data());
  r.final_tilt = std::acos(std::clamp(R(2, 2), -1.0, 1.0));
  return r;
}

std::string write_flip(const FlipResult& r, const std::string& dir) {
  namespace fs = std::filesystem;
  fs::create_directories(dir);
  auto write = [&](const std::string& name, const std::string& text) {
    const fs::path tmp = fs::path(dir) / ("." + name + ".tmp");
    {
      std::ofstream os(tmp, std::ios::binary | std::ios::trunc);
      os << text;
      if (!os) throw std::runtime_error(fmt::format("{}: cannot write", tmp.string()));
    }
    fs::rename(tmp, fs::path(dir) / name);
  };
  std::string csv;
  for (size_t i = 0; i < r.columns.size(); ++i) csv += (i ? "," : "") + r.columns[i];
  csv += "\n";
  for (size_t row = 0; row < r.rows(); ++row) {
    for (size_t i = 0; i < r.columns.size(); ++i)
      csv += fmt::format("{}{:.9g}", i ? "," : "", r.values[row * r.columns.size() + i]);
    csv += "\n";
  }
  write("flip.csv", csv);
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0)
    return fmt::format("{}/flip.csv written; plot skipped: gnuplot not found on PATH", dir);
  const size_t drift_col = r.columns.size() - 1;  // 1-based: the Euler pitch
  write("flip.gp",
        fmt::format(
            "set terminal pngcairo size 900,900\nset output '.flip.png.tmp'\n"
            "set datafile separator ','\nset key autotitle columnhead\nset multiplot layout 3,1\n"
            "set ylabel 'angle [deg]'\nset grid\n"
            "plot 'flip.csv' using 1:($9*180/pi) with lines title 'turn about the pitch axis "
            "(quaternion plant)', '' using 1:(${}*180/pi) with lines title 'pitch (Euler "
            "plant, until it fails)'\n"
            "set ylabel 'omega_B [rad/s]'\n"
            "plot 'flip.csv' using 1:11 with lines, '' using 1:12 with lines, '' using 1:13 "
            "with lines\n"
            "set ylabel 'input'\nset xlabel 't [s]'\n"
            "plot 'flip.csv' using 1:14 with lines, '' using 1:16 with lines\n"
            "unset multiplot\n",
            drift_col + 1));
  const std::string cmd = fmt::format("cd '{}' && gnuplot flip.gp > /dev/null 2>&1", dir);
  if (std::system(cmd.c_str()) != 0 || !fs::exists(fs::path(dir) / ".flip.png.tmp"))
    return fmt::format("{}/flip.csv written; plot skipped: gnuplot failed", dir);
  fs::rename(fs::path(dir) / ".flip.png.tmp", fs::path(dir) / "flip.png");
  return fmt::format("{}/flip.csv and flip.png written", dir);
}

}  // namespace ars::sim

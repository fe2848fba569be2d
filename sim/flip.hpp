// A flip: the aerial manipulator turns head over heels about its pitch axis, a manoeuvre the
// Euler-angle plant cannot follow (B is singular at pitch = 90 deg). It runs on the quaternion
// base (sim/plant.hpp) with feed-forward inputs a multirotor can produce: thrust along the
// body's z axis and body torques, the arm held by joint PD torques with gravity compensation.
//
//   hover (0 .. t_flip): thrust and torques that hold the start pose (the model's g);
//   flip (t_flip .. t_flip + T): a body torque +tau_y for T/2, then -tau_y for T/2, with
//     tau_y from the pitch inertia so the body turns one full turn; reduced thrust;
//   recovery (to the end): hover thrust and a quaternion attitude PD (body torques) that
//     brings the body upright and stops its rotation.
//
// The Euler-angle plant is given the same inputs (the body torque as u_phi = E^T tau_B) for
// comparison; it stops where its forward dynamics fails.
#pragma once

#include "ars_kernels.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace ars::sim {

struct FlipOptions {
  double dt = 1e-3;          ///< control and integration period, s
  double duration = 3.0;     ///< s
  double t_flip = 0.5;       ///< when the flip starts, s
  double flip_time = 0.4;    ///< the torque pulses' total length T, s
  double flip_thrust = 0.5;  ///< thrust during the flip, fraction of the hover thrust
  double attitude_kp = 40;   ///< recovery: body torque per rad of attitude error / pitch inertia
  double attitude_kd = 12;   ///< ... per rad/s
  double joint_kp = 100, joint_kd = 20;  ///< the arm's hold, 1/s^2 and 1/s (times B_jj)
};

struct FlipResult {
  std::vector<std::string> columns;
  std::vector<double> values;   ///< row-major
  double max_turn = 0;          ///< rad, the largest pitch-axis turn reached (2 pi: a full flip)
  double min_up = 1;            ///< min R_WB(2, 2): -1 is upside down
  double drift = 0;             ///< the quaternion renormalisation's largest correction
  double final_tilt = 0;        ///< rad, angle between the body z axis and the world's at the end
  double euler_failed_at = -1;  ///< s, when the Euler plant stopped (-1: it did not)
  double euler_max_pitch = 0;   ///< rad, the largest |pitch| the Euler plant reached
  bool ok = false;              ///< the quaternion plant ran to the end
  size_t rows() const { return columns.empty() ? 0 : values.size() / columns.size(); }
};

/// Runs the flip of the quaternion model `quat` (and, for comparison, the same inputs on its
/// Euler-angle counterpart `euler`, which may be null). No allocation per step beyond the log.
FlipResult run_flip(const ars_kernels* quat, const ars_kernels* euler, const FlipOptions& opt);

/// Writes DIR/flip.csv and, when gnuplot is on PATH, DIR/flip.png (atomically, each file).
/// Returns a one-line message on what was written.
std::string write_flip(const FlipResult& r, const std::string& dir);

}  // namespace ars::sim

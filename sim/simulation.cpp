#include "sim/simulation.hpp"

#include "runtime/geometry.hpp"
#include "sim/output.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace ars::sim {

namespace {

const ars_kernels* kernels_of(const Scenario& s) {
  const ars_kernels* k = find_model(s.model);
  if (!k)
    throw ScenarioError(
        fmt::format("{}: model: expected one of {}, found '{}'", s.file, known_models(), s.model));
  if (std::string m = s.check(k->num_joints); !m.empty())
    throw ScenarioError(fmt::format("{}: {}", s.file.empty() ? "(scenario)" : s.file, m));
  return k;
}

// The quaternion twin the plant integrates on (plant: {base: quaternion}), or nullptr.
const ars_kernels* plant_twin_of(const Scenario& s) {
  auto [twin, why] = plant_twin(s);
  if (!why.empty())
    throw ScenarioError(fmt::format("{}: plant: {}", s.file.empty() ? "(scenario)" : s.file, why));
  return twin;
}

Eigen::VectorXd default_theta(const ars_kernels* k) {
  Eigen::VectorXd theta(k->num_params);
  k->default_parameters(theta.data());
  return theta;
}

}  // namespace

runtime::BacksteppingController Simulation::make_controller(const Scenario& s,
                                                            const ars_kernels* kernels,
                                                            const Eigen::VectorXd& theta_true,
                                                            std::vector<BodyError>& factors) {
  Eigen::VectorXd theta = theta_true;
  theta(kernels->params.payload_mass) = 0;  // the controller never knows the payload
  factors = perturb_parameters(theta, kernels->params, s.model_error, s.model_error_seed());
  runtime::ControllerOptions options;
  options.dt = 1.0 / s.control_rate;
  options.min_thrust = s.min_thrust;
  // The camera {Rs} in the body from the model, the same R_BS the visual servo uses.
  Eigen::Vector3d p_BS;
  runtime::camera_in_body(kernels, p_BS, options.R_BS);
  const Eigen::Vector3d& o = s.kinematic_error.camera_rpy;  // the controller's mounting
  options.R_BS = options.R_BS * runtime::rotation_zyx(o(0), o(1), o(2));
  runtime::Gains gains = s.integral ? s.gains : s.gains.without_integral();
  return runtime::BacksteppingController(runtime::Model(kernels, theta), gains, options);
}

Simulation::Simulation(const Scenario& scenario) : Simulation(scenario, std::string()) {}

Simulation::Simulation(const Scenario& scenario, const std::string& log_dir)
    : scenario_(scenario),
      kernels_(kernels_of(scenario)),
      n_(kernels_->num_joints),
      dt_(1.0 / scenario.control_rate),
      total_steps_(std::lround(scenario.duration * scenario.control_rate)),
      camera_every_(std::lround(scenario.control_rate / scenario.camera_rate)),
      theta_true0_(default_theta(kernels_)),
      plant_(kernels_, theta_true0_, plant_twin_of(scenario)),
      controller_(make_controller(scenario, kernels_, theta_true0_, factors_)),
      sensors_(kernels_, scenario.noise, scenario.noise_seed()),
      measurement_(n_),
      reference_(n_),
      event_done_(scenario.events.size(), false) {
  if (scenario.visual_servo.enabled) {
    const VisualServoScenario& v = scenario.visual_servo;
    // The servo runs on the controller's side: it sees the camera and the sensors only.
    runtime::VisualServoOptions options = v.options;  // with the kinematic model error
    options.camera_position_offset = scenario.kinematic_error.camera_position;
    options.camera_rpy_offset = scenario.kinematic_error.camera_rpy;
    servo_.emplace(kernels_, options);
    camera_.emplace(plant_.integrated(), v.target, v.camera, v.noise, scenario.camera_seed());
  }
  if (scenario.physical.enforce) {
    // The actuators on the commands, the joint stops in the plant (sim/physical_limits.hpp).
    actuators_.emplace(kernels_, scenario.physical.rotors);
    plant_.set_joint_stops(actuators_->joints().lower, actuators_->joints().upper,
                           actuators_->joints().velocity);
  }
  if (scenario.payload_estimator.enabled) {
    // The estimator's payload-free model: the plant's description, or ars identify's estimate.
    const PayloadEstimatorScenario& e = scenario.payload_estimator;
    Eigen::VectorXd theta_b(kernels_->num_base_params);
    if (e.model == "plant") {
      Eigen::VectorXd theta = theta_true0_;
      theta(kernels_->params.payload_mass) = 0;
      kernels_->base_parameters(theta.data(), theta_b.data());
    } else {
      theta_b = Eigen::Map<const Eigen::VectorXd>(e.theta_b.data(),
                                                  static_cast<Eigen::Index>(e.theta_b.size()));
    }
    estimator_.emplace(kernels_, theta_b, e.options, dt_);
  }
  point_errors_.setZero(kernels_->num_points);
  part_S_.setZero(3, kernels_->num_points);
  // Initial state: at rest at the scenario's pose.
  Eigen::VectorXd xi = Eigen::VectorXd::Zero(kernels_->dof), xi_dot = xi;
  xi.head<3>() = scenario.position;
  xi.segment<3>(3) = scenario.attitude;
  xi.tail(n_) = scenario.q0;
  plant_.set_state(xi, xi_dot);
  sensors_.sample(plant_.xi(), plant_.xi_dot(), measurement_);
  offset_joints();
  controller_.reset(measurement_);
  if (scenario.flip.enabled) {
    // The flip's scales from the integrated model at the start: the pitch inertia about the
    // body's y axis and each joint's own inertia (the arm's hold).
    const ars_kernels* q = plant_.integrated();
    Eigen::MatrixXd B(q->nv, q->nv);
    q->mass_matrix(theta_true0_.data(), plant_.state_xi().data(), B.data());
    // The body turning freely (the arm held) about its y axis: its inertia with the
    // translation eliminated, B_yy - B_yt B_tt^-1 B_ty (the Schur complement).
    const Eigen::Matrix3d B_tt = B.topLeftCorner<3, 3>();
    const Eigen::Vector3d B_ty = B.block<3, 1>(0, 4);
    const double inertia = B(4, 4) - B_ty.dot(B_tt.ldlt().solve(B_ty));
    const double half = 0.5 * scenario.flip.duration;
    flip_torque_ = 2 * std::numbers::pi * scenario.flip.turns * inertia / (half * half);
    flip_pitch_inertia_ = inertia;
    flip_joint_inertia_ = B.diagonal().tail(n_);
    flip_u_.setZero(q->nv);
    flip_g_.setZero(q->nv);
    flip_q_hold_ = scenario.q0;
  }
  flip_state_ = controller_.state();
  hold_phi_ = measurement_.phi;
  hold_q_ = measurement_.q;
  if (servo_) servo_->reset_anchor(hold_q_);  // the anchor holds the start posture first
  define_columns();
  // The log's rows are reserved up front (the loop never allocates): refuse a run whose log
  // cannot be held, with the numbers, instead of failing with std::bad_alloc or a full disk.
  const std::string file = scenario.file.empty() ? "(scenario)" : scenario.file;
  const std::size_t rows = static_cast<std::size_t>(total_steps_ + 1);
  if (log_dir.empty()) {
    const std::size_t bytes = log_bytes_in_memory();
    const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
    if (pages > 0 && page > 0 &&
        bytes / static_cast<std::size_t>(page) > static_cast<std::size_t>(pages))
      throw ScenarioError(fmt::format(
          "{}: duration: expected a run whose log fits the memory ({:.3g} GB), found {} s at "
          "{} Hz: {} rows of {} columns, {:.3g} GB",
          file, static_cast<double>(pages) * static_cast<double>(page) / 1e9, scenario.duration,
          scenario.control_rate, rows, log_.columns().size(), static_cast<double>(bytes) / 1e9));
    log_.reserve(rows);
    return;
  }
  struct statvfs stats {};
  if (::statvfs(log_dir.c_str(), &stats) == 0) {
    const double free_bytes =
        static_cast<double>(stats.f_bavail) * static_cast<double>(stats.f_frsize);
    const double csv = static_cast<double>(log_bytes_on_disk()),
                 mapped = static_cast<double>(log_bytes_in_memory());
    if (csv + mapped > free_bytes)
      throw ScenarioError(fmt::format(
          "{}: duration: expected a run whose log fits the free space of {} ({:.3g} GB), found "
          "{} s at {} Hz: {} rows of {} columns, about {:.3g} GB for log.csv and {:.3g} GB for "
          "its rows while it runs",
          file, log_dir, free_bytes / 1e9, scenario.duration, scenario.control_rate, rows,
          log_.columns().size(), csv / 1e9, mapped / 1e9));
  }
  try {
    log_.reserve_on_disk(log_dir, rows);
  } catch (const std::runtime_error& e) {
    throw ScenarioError(fmt::format("{}: duration: {}", file, e.what()));
  }
  log_file_ = std::make_unique<LogFile>(log_dir, csv_header(*this), log_, kLogBlockRows);
}

// 8 bytes a value, and log.csv's text (about 13 bytes a value).
std::size_t Simulation::log_bytes_in_memory() const {
  return static_cast<std::size_t>(total_steps_ + 1) * log_.row_bytes();
}
std::size_t Simulation::log_bytes_on_disk() const {
  return static_cast<std::size_t>(total_steps_ + 1) * log_.columns().size() * 13 + 4096;
}

void Simulation::finish_log() {
  if (log_file_) log_file_->finish(log_, csv_trailer(*this));
}

void Simulation::define_columns() {
  log_ = Log(LogDims{n_, kernels_->num_points, servo_.has_value(),
                     actuators_ ? scenario_.physical.rotors.rotors() : 0});
  // The tracked channels: each reference column and its true value, found by name.
  const LogGroup &v_ref = log_.group("v_ref"), &v = log_.group("v");
  const LogGroup &qdot_ref = log_.group("qdot_ref"), &qdot = log_.group("qdot");
  const char* axes[3] = {"x", "y", "z"};
  const References& r = scenario_.references;
  for (int k = 0; k < 3; ++k)
    channels_.push_back({fmt::format("v_{}", axes[k]), "m/s", v_ref[k], v[k], r.v_W[k].amplitude});
  channels_.push_back({"omega_z", "rad/s", log_.column("omega_ref_z_W"), log_.column("omega_z_W"),
                       r.omega_z.amplitude});
  for (int j = 0; j < n_; ++j)
    channels_.push_back(
        {fmt::format("qdot_{}", j + 1), "rad/s", qdot_ref[j], qdot[j], r.q_dot[j].amplitude});
}

bool Simulation::check_divergence(double t, const Eigen::VectorXd& u_bar,
                                  const Eigen::Vector3d& omega_B, bool flipping) {
  const Eigen::VectorXd& xi = plant_.xi();
  const Eigen::VectorXd& xi_dot = plant_.xi_dot();
  const DivergenceLimits& L = scenario_.limits;
  const char* cause = nullptr;
  double value = 0, bound = 0;
  if (!xi.allFinite() || !xi_dot.allFinite()) {
    cause = "the state is not finite";
  } else if (!u_bar.allFinite()) {
    cause = "the controller's command is not finite";
  } else if (!flipping && (std::abs(xi(3)) > L.max_tilt || std::abs(xi(4)) > L.max_tilt)) {
    cause = std::abs(xi(4)) > L.max_tilt ? "|pitch| beyond the limit (T(phi) is singular at 90 deg)"
                                         : "|roll| beyond the limit";
    value = std::max(std::abs(xi(3)), std::abs(xi(4)));
    bound = L.max_tilt;
  } else if (xi_dot.head<3>().norm() > L.max_speed) {
    cause = "|bv| beyond the limit", value = xi_dot.head<3>().norm(), bound = L.max_speed;
  } else if (omega_B.norm() > L.max_angular_rate) {
    cause = "|omega_B| beyond the limit", value = omega_B.norm(), bound = L.max_angular_rate;
  } else if (xi_dot.tail(n_).cwiseAbs().maxCoeff() > L.max_joint_rate) {
    cause = "a joint rate beyond the limit";
    value = xi_dot.tail(n_).cwiseAbs().maxCoeff(), bound = L.max_joint_rate;
  } else if ((xi.head<3>() - scenario_.position).norm() > L.max_distance) {
    cause = "the distance from the start beyond the limit";
    value = (xi.head<3>() - scenario_.position).norm(), bound = L.max_distance;
  }
  if (!cause) return false;
  // Only on the way out: formatting allocates.
  Eigen::IOFormat fmt_vec(6, Eigen::DontAlignCols, ", ", ", ", "", "", "(", ")");
  std::ostringstream xs, vs;
  xs << xi.transpose().format(fmt_vec);
  vs << xi_dot.transpose().format(fmt_vec);
  outcome_.diverged = true;
  outcome_.message =
      bound > 0
          ? fmt::format("diverged at t = {:.3f} s: {} ({:.4g} > {:.4g}); xi = {}, xi_dot = {}", t,
                        cause, value, bound, xs.str(), vs.str())
          : fmt::format("diverged at t = {:.3f} s: {}; xi = {}, xi_dot = {}", t, cause, xs.str(),
                        vs.str());
  return true;
}

void Simulation::offset_joints() {
  // The controllers' joint zeros off the plant's (model_error.kinematic.joint_offsets).
  const Eigen::VectorXd& d = scenario_.kinematic_error.joint_offsets;
  if (d.size() == n_) measurement_.q += d;
}

void Simulation::update_point_errors() {
  if (!camera_) return;
  // The part's true points in W, from the camera frame: p_W = p_WS + R_WS p_S.
  Eigen::Vector3d p_WS;
  Eigen::Matrix3d R_WS;
  const Eigen::VectorXd& x = true_configuration();
  plant_.integrated()->camera_pose(x.data(), p_WS.data(), R_WS.data());
  plant_.integrated()->part_points_camera(x.data(), part_S_.data());
  for (Eigen::Index i = 0; i < part_S_.cols(); ++i)
    point_errors_(i) = (p_WS + R_WS * part_S_.col(i) - camera_->target().col(i)).norm();
}

bool Simulation::step() {
  if (ended_) return false;
  const double t = static_cast<double>(k_) * dt_;
  if (stop_ && *stop_ && k_ > 0) {
    // The rows up to the previous step are the log; formatting allocates, on the way out only.
    outcome_.interrupted = true;
    outcome_.message = fmt::format(
        "interrupted at t = {:.3f} s (signal {}) before the end of the "
        "run at {} s",
        outcome_.end_time, static_cast<int>(*stop_), scenario_.duration);
    ended_ = true;
    return false;
  }
  outcome_.end_time = t;

  // Events: the payload attaches to the plant only; the controller is not told.
  for (size_t i = 0; i < scenario_.events.size(); ++i)
    if (!event_done_[i] && t >= scenario_.events[i].time - 0.5 * dt_) {
      plant_.theta()(kernels_->params.payload_mass) += scenario_.events[i].mass;
      event_done_[i] = true;
    }

  // Sensors (1 kHz).
  sensors_.sample(plant_.xi(), plant_.xi_dot(), measurement_);
  offset_joints();

  // Camera clock: the high-level references update at the camera rate and are held.
  const bool warming_up = servo_ && t < scenario_.visual_servo.warmup - 0.5 * dt_;
  const bool anchored = servo_ && servo_->options().position_anchor > 0;
  if (warming_up) {
    // Pose hold on odometry before the servo starts (1/s on position, yaw and joints; with the
    // joint position anchor on, the joints hold the start posture through it instead).
    reference_.v_W = -odometry_;
    reference_.omega_z_W = -(measurement_.phi(2) - hold_phi_(2));
    if (anchored)
      reference_.q_dot = servo_->anchor(measurement_, dt_).q_dot;
    else
      reference_.q_dot = -(measurement_.q - hold_q_);
  } else if (k_ % camera_every_ == 0 || (servo_ && !servo_started_)) {
    if (servo_) {
      servo_started_ = true;
      const CameraFrame& frame = camera_->capture(true_configuration());
      reference_ = servo_->update(frame.measured, measurement_);
    } else {
      const References& r = scenario_.references;
      for (int a = 0; a < 3; ++a) reference_.v_W(a) = r.v_W[a].at(t);
      reference_.omega_z_W = r.omega_z.at(t);
      for (int j = 0; j < n_; ++j) reference_.q_dot(j) = r.q_dot[j].at(t);
    }
  } else if (servo_ && servo_->options().fast_compensation) {
    reference_ = servo_->refresh(measurement_);  // the gyro term of (30) at the control rate
  }
  // The joint position anchor at the control rate: the servo's rates plus k (q_ref - q).
  if (anchored && !warming_up) reference_ = servo_->anchor(measurement_, dt_);

  // The controller (1 kHz), or during a flip the manoeuvre's inputs (the controller resumes
  // after it from a reset on the measurement).
  const bool flipping = scenario_.flip.active(t);
  const Eigen::VectorXd* u_applied = &flip_u_;
  if (flipping) {
    if (!flip_started_) {
      flip_started_ = true;
      flip_state_ = controller_.state();  // same sizes: no allocation
      flip_q_hold_ = plant_.xi().tail(n_);
    }
    flip_inputs(t);
  } else {
    if (flip_started_ && !flip_done_) {
      flip_done_ = true;
      controller_.reset(measurement_);
    }
    // With payload_estimator.use, the controller's model carries the estimate so far.
    if (estimator_ && scenario_.payload_estimator.use)
      controller_.set_payload_mass(std::max(0.0, estimator_->mass()));
    u_applied = &controller_.step(measurement_, reference_);
    // The estimator reads what the controller reads and the input it commands.
    if (estimator_) estimator_->update(measurement_, *u_applied);
    // What the rotors and the joints' actuators can give of it.
    if (actuators_) u_applied = &actuators_->apply(*u_applied, plant_.xi(), plant_.xi_dot());
  }
  odometry_ += dt_ * measurement_.v_W;
  const runtime::ControllerState& cs = flipping ? flip_state_ : controller_.state();

  // The true angular velocity, omega_W = T phi_dot = R_WB omega_B (on the quaternion plant
  // from its state: omega_B itself).
  const Eigen::VectorXd& xi = plant_.xi();
  const Eigen::VectorXd& xi_dot = plant_.xi_dot();
  Eigen::Matrix3d R_WB;
  Eigen::Vector3d omega_W, omega_B;
  Eigen::Vector4d q_WB;
  if (plant_.integrated() != kernels_) {
    const Eigen::VectorXd& x = plant_.state_xi();
    plant_.integrated()->body_rotation(x.data(), R_WB.data());
    omega_B = plant_.state_nu().segment<3>(3);
    omega_W = R_WB * omega_B;
    q_WB = x.segment<4>(3);
  } else {
    Eigen::Matrix3d T;
    kernels_->body_rotation(xi.data(), R_WB.data());
    kernels_->euler_rate_matrix(xi.data(), T.data());
    omega_W = T * xi_dot.segment<3>(3);
    omega_B = R_WB.transpose() * omega_W;
    const Eigen::Quaterniond q(R_WB);
    q_WB << q.w(), q.x(), q.y(), q.z();
    if (q_WB[0] < 0) q_WB = -q_WB;
  }

  // The log row at t, filled by the schema's entries (sim/log_schema.cpp).
  if (logging_ || k_ == 0) {
    if (servo_) update_point_errors();
    LogSample row;
    row.t = t;
    row.xi = &xi, row.xi_dot = &xi_dot;
    row.omega_W = omega_W, row.omega_B = omega_B;
    row.q_WB = q_WB;
    row.measurement = &measurement_, row.reference = &reference_, row.controller = &cs;
    row.payload = plant_.theta()(kernels_->params.payload_mass);
    row.payload_estimate = estimator_ ? estimator_->mass() : 0;
    row.servo = servo_ ? &servo_->state() : nullptr;
    row.point_errors = &point_errors_;
    row.kernels = kernels_;
    if (actuators_)
      row.u_applied = &actuators_->applied(), row.rotor_thrust = &actuators_->rotor_thrust();
    log_.append(row);
    if (log_file_ && log_.rows() - log_file_->rows_written() >= kLogBlockRows &&
        !log_file_->write_rows(log_)) {
      // A full disk: stop now (formatting allocates, on the way out only).
      const std::size_t kept = log_file_->rows_written();
      outcome_.log_failed = true;
      outcome_.message = fmt::format(
          "{}: cannot write the log at t = {:.3f} s: {}; it holds the rows up to t = {:.3f} s",
          log_file_->path(), t, std::strerror(log_file_->error()),
          kept ? log_.at(kept - 1, log_.column("t")) : 0.0);
      ended_ = true;
      return false;
    }
  }

  if (check_divergence(t, *u_applied, omega_B, flipping)) {
    ended_ = true;
    return false;
  }
  // The plant over one control period, the input held.
  const bool stepped = flipping ? plant_.step_integrated(*u_applied, dt_, scenario_.plant_substeps)
                                : plant_.step(*u_applied, dt_, scenario_.plant_substeps);
  if (!stepped) {
    outcome_.diverged = true;
    outcome_.message = fmt::format("diverged at t = {:.3f} s: {}", t, plant_.reason());
    ended_ = true;
    return false;
  }
  ++k_;
  if (k_ >= total_steps_) {
    ended_ = true;
    return false;
  }
  return true;
}

void Simulation::flip_inputs(double t) {
  // Thrust along the body's z axis, body torques and joint torques, in the integrated
  // (quaternion) model's coordinates, from the true state; g at the true parameters.
  const FlipManoeuvre& f = scenario_.flip;
  const ars_kernels* q = plant_.integrated();
  const Eigen::VectorXd& x = plant_.state_xi();
  const Eigen::VectorXd& v = plant_.state_nu();
  Eigen::Matrix3d R;
  q->body_rotation(x.data(), R.data());
  q->gravity(plant_.theta().data(), x.data(), flip_g_.data());
  const double weight = flip_g_(2);  // the whole system's m g
  Eigen::Vector3d tau = flip_g_.segment<3>(3);
  double thrust;
  if (t < f.start + f.duration) {
    thrust = f.thrust * weight;
    tau.y() += t < f.start + 0.5 * f.duration ? flip_torque_ : -flip_torque_;
  } else {
    const Eigen::Vector3d up = R.transpose() * Eigen::Vector3d::UnitZ();  // world z in B
    thrust = weight / std::max(up.z(), 0.5);
    const Eigen::Vector3d tilt = Eigen::Vector3d::UnitZ().cross(up);
    tau += flip_pitch_inertia_ * (f.attitude_kp * tilt - f.attitude_kd * v.segment<3>(3));
  }
  flip_u_.head<3>() = thrust * R.col(2);
  flip_u_.segment<3>(3) = tau;
  flip_u_.tail(n_) =
      flip_g_.tail(n_) - flip_joint_inertia_.cwiseProduct(f.joint_kp * (x.tail(n_) - flip_q_hold_) +
                                                          f.joint_kd * v.tail(n_));
  // The log's controller columns show the inputs applied.
  flip_state_.u = thrust;
  flip_state_.tau.head<3>() = tau;
  flip_state_.tau.tail(n_) = flip_u_.tail(n_);
  flip_state_.u_bar.head<3>() = flip_u_.head<3>();  // the world force, on either base
}

Outcome Simulation::run(const std::function<void(double, double)>& progress) {
  const long every = std::max<long>(1, total_steps_ / 50);
  while (step())
    if (progress && k_ % every == 0) progress(static_cast<double>(k_) * dt_, scenario_.duration);
  if (progress) progress(outcome_.end_time, scenario_.duration);
  return outcome_;
}

}  // namespace ars::sim

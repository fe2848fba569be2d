#include "sim/log_schema.hpp"

#include "reference.h"  // ars_kernels

#include <fmt/format.h>

#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace ars::sim {

namespace {

using S = const LogSample&;
using O = LogSink&;
constexpr LogIndex scalar = LogIndex::scalar, axes = LogIndex::axes, euler = LogIndex::euler,
                   wxyz = LogIndex::wxyz, joints = LogIndex::joints, points = LogIndex::points,
                   point_xy = LogIndex::point_xy, rotors = LogIndex::rotors;

// The end effector's position in W (the visual servo's paths).
void end_effector(S s, O o) {
  Eigen::Vector3d p_WE;
  Eigen::Matrix3d R_WE;
  s.kernels->ee_pose(s.xi->data(), p_WE.data(), R_WE.data());
  o.put(p_WE);
}

}  // namespace

// The columns of log.csv, in order. n is the number of joints, m of the part's points.
// clang-format off
const std::vector<LogEntry>& log_schema() {
  static const std::vector<LogEntry> schema = {
    // key, pattern, index, unit, frame, source, visual servo only, fill
    {"t", "t", scalar, "s", "", "time at the control step", false,
     [](S s, O o) { o.put(s.t); }},
    // References (held at the camera rate), the controller's input.
    {"v_ref", "v_ref_{}_W", axes, "m/s", "W", "velocity reference bv*", false,
     [](S s, O o) { o.put(s.reference->v_W); }},
    {"omega_ref_z_W", "omega_ref_z_W", scalar, "rad/s", "W", "yaw-rate reference", false,
     [](S s, O o) { o.put(s.reference->omega_z_W); }},
    {"qdot_ref", "qdot_ref_{}", joints, "rad/s", "", "joint-rate reference q_dot*", false,
     [](S s, O o) { o.put(s.reference->q_dot); }},
    // The plant's true values of the tracked channels.
    {"v", "v_{}_W", axes, "m/s", "W", "true velocity (plant)", false,
     [](S s, O o) { o.put(s.xi_dot->head<3>()); }},
    {"omega_z_W", "omega_z_W", scalar, "rad/s", "W", "true yaw rate, z of T(phi) phi_dot", false,
     [](S s, O o) { o.put(s.omega_W.z()); }},
    {"qdot", "qdot_{}", joints, "rad/s", "", "true joint rates (plant)", false,
     [](S s, O o) { o.put(s.xi_dot->tail(s.xi_dot->size() - 6)); }},
    // The sensors.
    {"v_meas", "v_meas_{}_W", axes, "m/s", "W", "measured velocity (sensors)", false,
     [](S s, O o) { o.put(s.measurement->v_W); }},
    {"omega_meas", "omega_meas_{}_B", axes, "rad/s", "B", "measured angular velocity (IMU)", false,
     [](S s, O o) { o.put(s.measurement->omega_B); }},
    {"qdot_meas", "qdot_meas_{}", joints, "rad/s", "", "measured joint rates (encoders)", false,
     [](S s, O o) { o.put(s.measurement->q_dot); }},
    {"q_meas", "q_meas_{}", joints, "rad", "", "measured joint angles (encoders)", false,
     [](S s, O o) { o.put(s.measurement->q); }},
    // The plant's pose.
    {"p", "p_{}_W", axes, "m", "W", "true position of the body origin", false,
     [](S s, O o) { o.put(s.xi->head<3>()); }},
    {"attitude", "{}", euler, "rad", "W", "true ZYX Euler angles of R_WB", false,
     [](S s, O o) { o.put(s.xi->segment<3>(3)); }},
    {"attitude_meas", "{}_meas", euler, "rad", "W", "measured Euler angles (IMU)", false,
     [](S s, O o) { o.put(s.measurement->phi); }},
    {"omega", "omega_{}_B", axes, "rad/s", "B", "true angular velocity, R_WB^T T(phi) phi_dot",
     false, [](S s, O o) { o.put(s.omega_B); }},
    {"q_WB", "q_WB_{}", wxyz, "1", "W", "true attitude quaternion (the quaternion plant's state)",
     false, [](S s, O o) { o.put(s.q_WB); }},
    {"q", "q_{}", joints, "rad", "", "true joint angles (plant)", false,
     [](S s, O o) { o.put(s.xi->tail(s.xi->size() - 6)); }},
    // The controller, eqs. (4)-(27).
    {"u", "u", scalar, "N", "B", "thrust applied over the next period", false,
     [](S s, O o) { o.put(s.controller->u); }},
    {"F", "F_{}_W", axes, "N", "W", "thrust force u R_WB e3 applied, u_bar's first three, eq. (3)",
     false, [](S s, O o) { o.put(s.controller->u_bar.head<3>()); }},
    {"u_dot_star", "u_dot_star", scalar, "N/s", "", "thrust rate u_dot*, eq. (15)", false,
     [](S s, O o) { o.put(s.controller->u_dot_star); }},
    {"omega_star", "omega_star_{}_B", axes, "rad/s", "B", "desired body rates", false,
     [](S s, O o) { o.put(s.controller->omega_B_star); }},
    {"Gamma", "Gamma_{}", euler, "N m", "", "body torques Gamma of eq. (27)", false,
     [](S s, O o) { o.put(s.controller->tau.head<3>()); }},
    {"tau", "tau_{}", joints, "N m", "", "joint torques tau_a of eq. (27)", false,
     [](S s, O o) { o.put(s.controller->tau.tail(s.controller->tau.size() - 3)); }},
    {"delta1", "delta1_{}_W", axes, "m/s", "W", "velocity error delta1, eq. (4)", false,
     [](S s, O o) { o.put(s.controller->delta1); }},
    {"sigma1", "sigma1_{}_W", axes, "m", "W", "integral sigma1, eq. (4)", false,
     [](S s, O o) { o.put(s.controller->sigma1); }},
    {"delta2", "delta2_{}_W", axes, "m/s", "W", "error delta2, eq. (11)", false,
     [](S s, O o) { o.put(s.controller->delta2); }},
    {"sigma2", "sigma2_{}_W", axes, "m", "W", "integral sigma2, eq. (12)", false,
     [](S s, O o) { o.put(s.controller->sigma2); }},
    {"sigma_r_omega", "sigma_r_omega_{}_S", axes, "rad", "S", "integral sigma_r, eq. (26), omega",
     false, [](S s, O o) { o.put(s.controller->sigma_r.head<3>()); }},
    {"sigma_r_q", "sigma_r_q_{}", joints, "rad", "", "integral sigma_r, eq. (26), joints", false,
     [](S s, O o) { o.put(s.controller->sigma_r.tail(s.controller->sigma_r.size() - 3)); }},
    {"payload_true", "payload_true", scalar, "kg", "", "the plant's payload mass (events)", false,
     [](S s, O o) { o.put(s.payload); }},
    {"payload_est", "payload_est", scalar, "kg", "",
     "payload mass estimate, RLS on the regressor's payload column (0 without payload_estimator)",
     false, [](S s, O o) { o.put(s.payload_estimate); }},
    // The visual servo, eqs. (28)-(30), and the camera.
    {"e", "e_{}_{}", point_xy, "1", "", "image error e = s_r - s_o, eq. (28)", true,
     [](S s, O o) { o.put(s.servo->e); }},
    {"e_norm", "e_norm", scalar, "1", "", "||e||", true,
     [](S s, O o) { o.put(s.servo->error_norm); }},
    {"lambda", "lambda", scalar, "1/s", "", "the servo's gain", true,
     [](S s, O o) { o.put(s.servo->lambda); }},
    {"Z_mean", "Z_mean", scalar, "m", "S", "the target's mean measured depth", true,
     [](S s, O o) { o.put(s.servo->depth); }},
    {"compensation", "compensation", scalar, "1", "", "share c of the gyro term of (30)", true,
     [](S s, O o) { o.put(s.servo->compensation); }},
    {"rho_uav", "rho_uav", scalar, "1", "", "the UAV's share of W", true,
     [](S s, O o) { o.put(s.servo->rho); }},
    {"W_q", "W_q{}", joints, "1", "", "W's joint entries", true,
     [](S s, O o) { o.put(s.servo->W.head(s.servo->W.size() - 4)); }},
    {"W_v", "W_v_{}_S", axes, "1", "S", "W's UAV velocity entries", true,
     [](S s, O o) { o.put(s.servo->W.segment(s.servo->W.size() - 4, 3)); }},
    {"W_omega_z_S", "W_omega_z_S", scalar, "1", "S", "W's UAV yaw-rate entry", true,
     [](S s, O o) { o.put(s.servo->W(s.servo->W.size() - 1)); }},
    {"condition_JW", "condition_JW", scalar, "1", "", "condition number of J W^1/2", true,
     [](S s, O o) { o.put(s.servo->condition); }},
    {"used_points", "used_points", scalar, "1", "", "points in e and J (0 before the servo runs)",
     true, [](S s, O o) { o.put(s.servo->used_points); }},
    {"saturation", "saturation", scalar, "1", "", "scale of the servo's command (1: none)", true,
     [](S s, O o) { o.put(s.servo->saturation); }},
    {"s_r", "s_r_{}_{}", point_xy, "1", "S", "the part's pseudo-image points", true,
     [](S s, O o) { o.put_columns(s.servo->s_r); }},
    {"s_o", "s_o_{}_{}", point_xy, "1", "S", "the target's measured image points", true,
     [](S s, O o) { o.put_columns(s.servo->s_o); }},
    {"err3d", "err3d_{}", points, "m", "W", "true distance part point - target point", true,
     [](S s, O o) { o.put(*s.point_errors); }},
    {"err3d_max", "err3d_max", scalar, "m", "W", "the largest of err3d", true,
     [](S s, O o) { o.put(s.point_errors->maxCoeff()); }},
    {"p_E", "p_E_{}_W", axes, "m", "W", "true end-effector position", true, end_effector},
    // The physical limits (physical_limits.enforce): what the actuators applied.
    {"rotor_thrust", "rotor_thrust_{}", rotors, "N", "B",
     "rotor thrust applied (the allocation's demand saturated to [0, max])", kLimitedRuns,
     [](S s, O o) { o.put(*s.rotor_thrust); }},
    {"u_applied", "u_applied", scalar, "N", "B", "total thrust applied (sum of the rotors')",
     kLimitedRuns, [](S s, O o) { o.put(s.rotor_thrust->sum()); }},
    {"tau_applied", "tau_applied_{}", joints, "N m", "",
     "joint torques applied (within the effort and velocity limits)", kLimitedRuns,
     [](S s, O o) { o.put(s.u_applied->tail(s.u_applied->size() - 6)); }},
  };
  return schema;
}
// clang-format on

Log::Log(const LogDims& dims) {
  static const char* const xyz[3] = {"x", "y", "z"};
  static const char* const rpy[3] = {"roll", "pitch", "yaw"};
  for (const LogEntry& e : log_schema()) {
    if ((e.only == kServoRuns && !dims.visual_servo) || (e.only == kLimitedRuns && !dims.rotors))
      continue;
    const std::size_t first = columns_.size();
    auto add = [&](std::string name) {
      columns_.push_back({std::move(name), e.unit, e.frame, e.source});
    };
    const auto pattern = fmt::runtime(e.pattern);
    switch (e.index) {
      case LogIndex::scalar:
        add(e.pattern);
        break;
      case LogIndex::axes:
        for (const char* a : xyz) add(fmt::format(pattern, a));
        break;
      case LogIndex::euler:
        for (const char* a : rpy) add(fmt::format(pattern, a));
        break;
      case LogIndex::wxyz:
        for (const char* a : {"w", "x", "y", "z"}) add(fmt::format(pattern, a));
        break;
      case LogIndex::joints:
        for (int j = 1; j <= dims.joints; ++j) add(fmt::format(pattern, j));
        break;
      case LogIndex::points:
        for (int i = 1; i <= dims.points; ++i) add(fmt::format(pattern, i));
        break;
      case LogIndex::rotors:
        for (int i = 1; i <= dims.rotors; ++i) add(fmt::format(pattern, i));
        break;
      case LogIndex::point_xy:
        for (int i = 1; i <= dims.points; ++i)
          for (const char* a : {"x", "y"}) add(fmt::format(pattern, i, a));
        break;
    }
    for (const LogGroup& g : groups_)
      if (g.key == e.key) throw std::logic_error(fmt::format("log schema: key '{}' twice", e.key));
    groups_.push_back({e.key, first, columns_.size() - first});
    bound_.push_back({e.fill, first, columns_.size() - first, e.key});
  }
  for (std::size_t i = 0; i < columns_.size(); ++i)
    for (std::size_t k = 0; k < i; ++k)
      if (columns_[i].name == columns_[k].name)
        throw std::logic_error(fmt::format("log schema: column '{}' twice", columns_[i].name));
}

std::size_t Log::column(const std::string& name) const {
  for (std::size_t i = 0; i < columns_.size(); ++i)
    if (columns_[i].name == name || columns_[i].header() == name) return i;
  throw std::out_of_range("log has no column '" + name + "'");
}

const LogGroup& Log::group(const std::string& key) const {
  for (const LogGroup& g : groups_)
    if (g.key == key) return g;
  throw std::out_of_range("log has no column group '" + key + "'");
}

bool Log::has(const std::string& key) const {
  for (const LogGroup& g : groups_)
    if (g.key == key) return true;
  for (const LogColumn& c : columns_)
    if (c.name == key) return true;
  return false;
}

void Log::append(const LogSample& sample) {
  const std::size_t row = size_, width = columns_.size();
  double* out;
  if (disk_) {
    if (row + width > disk_->capacity)
      throw std::length_error(fmt::format("log: {} rows reserved on disk, all full",
                                          disk_->capacity / std::max<std::size_t>(1, width)));
    out = disk_->values + row;
  } else {
    memory_.resize(row + width);
    out = memory_.data() + row;
  }
  for (const Bound& b : bound_) {
    LogSink sink(out + b.first, b.width);
    b.fill(sample, sink);
    if (sink.filled() != b.width) {
      if (!disk_) memory_.resize(row);
      throw std::logic_error(fmt::format("log schema: entry '{}' filled {} values for {} columns",
                                         b.key, sink.filled(), b.width));
    }
  }
  size_ = row + width;
}

void Log::reserve_on_disk(const std::string& dir, std::size_t rows) {
  const std::size_t values = rows * columns_.size(), bytes = values * sizeof(double);
  if (size_ > values) throw std::length_error("log: reserve_on_disk below the rows held");
  const std::string path = fmt::format("{}/.log.rows.{}", dir, ::getpid());
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0)
    throw std::runtime_error(
        fmt::format("{}: cannot make the log's row file: {}", path, std::strerror(errno)));
  ::unlink(path.c_str());  // gone with the last descriptor and mapping
  const int err = bytes ? ::posix_fallocate(fd, 0, static_cast<off_t>(bytes)) : 0;
  if (err) {
    ::close(fd);
    throw std::runtime_error(fmt::format("{}: cannot allocate {:.3g} GB for the log's {} rows: {}",
                                         dir, static_cast<double>(bytes) / 1e9, rows,
                                         std::strerror(err)));
  }
  void* map = bytes ? ::mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0) : nullptr;
  const int map_errno = errno;
  ::close(fd);  // the mapping keeps the file
  if (map == MAP_FAILED)
    throw std::runtime_error(fmt::format("{}: cannot map the log's {} rows ({:.3g} GB): {}", dir,
                                         rows, static_cast<double>(bytes) / 1e9,
                                         std::strerror(map_errno)));
  auto d = std::make_shared<DiskRows>();
  d->values = static_cast<double*>(map);
  d->capacity = values;
  d->bytes = bytes;
  std::copy(data(), data() + size_, d->values);  // the rows so far move over
  disk_ = std::move(d);
  memory_ = {};
}

Log::DiskRows::~DiskRows() {
  if (values) ::munmap(values, bytes);
}

}  // namespace ars::sim

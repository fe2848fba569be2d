// The simulation log's schema: every column of log.csv with its name, unit, frame and source,
// and the function that fills it from one control step. The table in log_schema.cpp is the
// one place a column is defined: adding a column is one entry there. The simulator binds the
// schema once at set-up (the columns and their positions in the row); the readers (metrics,
// plots, the report, tests) look columns and groups up once by name, with a clear error when
// one is missing.
#pragma once

#include "runtime/backstepping.hpp"
#include "runtime/visual_servo.hpp"

#include <Eigen/Core>

#include <cstddef>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

struct ars_kernels;

namespace ars::sim {

/// What one log row is computed from: the state of the loop at one control step.
struct LogSample {
  double t = 0;                         ///< s
  const Eigen::VectorXd* xi = nullptr;  ///< the plant's true coordinates
  const Eigen::VectorXd* xi_dot = nullptr;
  Eigen::Vector3d omega_W = Eigen::Vector3d::Zero();  ///< true angular velocity in W
  Eigen::Vector3d omega_B = Eigen::Vector3d::Zero();  ///< ... in B
  Eigen::Vector4d q_WB{1, 0, 0, 0};                   ///< true attitude quaternion (w, x, y, z)
  const runtime::Measurement* measurement = nullptr;
  const runtime::Reference* reference = nullptr;
  const runtime::ControllerState* controller = nullptr;
  double payload = 0;           ///< the plant's payload mass, kg
  double payload_estimate = 0;  ///< the payload estimator's mass, kg (0 without one)
  const runtime::VisualServoState* servo = nullptr;  ///< null without a visual servo
  const Eigen::VectorXd* point_errors = nullptr;     ///< |p_ri - p_oi| per point, m
  const ars_kernels* kernels = nullptr;
  const Eigen::VectorXd* u_applied = nullptr;     ///< u_bar as applied (limits enforced)
  const Eigen::VectorXd* rotor_thrust = nullptr;  ///< the rotors' applied thrusts, N
};

/// The sizes a schema is bound to.
struct LogDims {
  int joints = 0;             ///< n
  int points = 0;             ///< m, the part's (and the target's) points
  bool visual_servo = false;  ///< the servo's columns are present
  int rotors = 0;             ///< r, the rotors' columns (physical limits enforced; else 0)
};

/// Where an entry's values go: exactly `width` of them, in the entry's column order.
class LogSink {
 public:
  LogSink(double* out, std::size_t width) : out_(out), width_(width) {}
  void put(double x) {
    if (filled_ < width_) out_[filled_] = x;
    ++filled_;
  }
  template <typename Derived>
  void put(const Eigen::DenseBase<Derived>& x) {
    for (Eigen::Index r = 0; r < x.rows(); ++r)
      for (Eigen::Index c = 0; c < x.cols(); ++c) put(x(r, c));
  }
  /// Column-major: the columns of a matrix one after the other (points, then their x, y).
  template <typename Derived>
  void put_columns(const Eigen::DenseBase<Derived>& x) {
    for (Eigen::Index c = 0; c < x.cols(); ++c)
      for (Eigen::Index r = 0; r < x.rows(); ++r) put(x(r, c));
  }
  std::size_t filled() const { return filled_; }

 private:
  double* out_;
  std::size_t width_, filled_ = 0;
};

/// How an entry's name pattern expands into columns.
enum class LogIndex {
  scalar,    ///< one column, the pattern itself
  axes,      ///< x, y, z
  euler,     ///< roll, pitch, yaw
  wxyz,      ///< w, x, y, z (a quaternion)
  joints,    ///< 1..n
  points,    ///< 1..m
  point_xy,  ///< (1, x), (1, y), ..., (m, y)
  rotors,    ///< 1..r
};

/// In which runs an entry's columns are present (LogEntry::only).
inline constexpr int kEveryRun = 0, kServoRuns = 1, kLimitedRuns = 2;

/// One entry of the schema: a scalar or a group of columns from one source.
struct LogEntry {
  const char* key;  ///< how readers find it: the group's name (the column's name for scalars)
  const char*
      pattern;  ///< the columns' names: fmt pattern with {} for the index (two for point_xy)
  LogIndex index;
  const char* unit;
  const char* frame;   ///< "W", "B", "S", or "" (joint space, image, scalars)
  const char* source;  ///< what the value is, and where it comes from
  int only;  ///< kEveryRun (false), kServoRuns (true: visual-servo runs), kLimitedRuns (limits on)
  void (*fill)(const LogSample&, LogSink&);
};

/// Every column of log.csv, in the file's order.
const std::vector<LogEntry>& log_schema();

/// One column, as bound.
struct LogColumn {
  std::string name, unit, frame, source;
  std::string header() const { return name + " [" + unit + "]"; }  ///< as in log.csv
};

/// A group of columns bound from one entry: column i of the group is first + i.
struct LogGroup {
  std::string key;
  std::size_t first = 0, width = 0;
  /// The index in the row of the group's column i; throws std::out_of_range when i >= width.
  std::size_t operator[](std::size_t i) const {
    if (i >= width)
      throw std::out_of_range("log group '" + key + "' has " + std::to_string(width) +
                              " columns, asked for " + std::to_string(i + 1));
    return first + i;
  }
};

/// The rows of a run, with the bound schema: columns (name, unit, frame, source) and row-major
/// values, held in memory (reserve) or in a file mapped into memory (reserve_on_disk: the heap
/// then holds none of them, whatever the run's duration).
class Log {
 public:
  Log() = default;
  /// Binds the schema to `dims`: the columns, the groups, the fill functions.
  explicit Log(const LogDims& dims);

  const std::vector<LogColumn>& columns() const { return columns_; }
  const std::vector<LogGroup>& groups() const { return groups_; }
  /// The values, rows() x columns, row-major.
  const double* data() const { return disk_ ? disk_->values : memory_.data(); }
  /// Number of complete rows.
  std::size_t rows() const { return columns_.empty() ? 0 : size_ / columns_.size(); }
  /// Value of row r, column c.
  double at(std::size_t r, std::size_t c) const { return data()[r * columns_.size() + c]; }
  /// Index of a column by its name (`u`) or its header (`u [N]`); throws std::out_of_range
  /// naming the column when absent.
  std::size_t column(const std::string& name) const;
  /// A group by its key (`q`, `v_ref`, ...; a scalar's key is its name); throws
  /// std::out_of_range naming the key when absent.
  const LogGroup& group(const std::string& key) const;
  /// Whether a column or group of that name exists (e.g. the servo's, in a velocity run).
  bool has(const std::string& key) const;

  /// Reserves `rows` rows in memory (the loop's appends then do not allocate).
  void reserve(std::size_t rows) { memory_.reserve(rows * columns_.size()); }
  /// Holds at most `rows` rows in a file of folder `dir`, mapped into memory: the file is
  /// unlinked as soon as it is made (it goes with the process, however that ends) and its
  /// space is allocated now, so a full disk fails here and not in the loop; the kernel pages
  /// the rows out as it needs. Appends then do not allocate. Throws std::runtime_error naming
  /// the folder, the bytes and the reason when the file cannot be made or its space allocated.
  void reserve_on_disk(const std::string& dir, std::size_t rows);
  /// The bytes one row takes in memory or in reserve_on_disk's file.
  std::size_t row_bytes() const { return columns_.size() * sizeof(double); }
  /// Appends one row filled from `sample` by every entry. No heap allocation within the
  /// reserved rows. Throws std::logic_error naming the entry when one fills a different number
  /// of values than its columns, and std::length_error when reserve_on_disk's rows are full.
  void append(const LogSample& sample);

 private:
  struct Bound {
    void (*fill)(const LogSample&, LogSink&);
    std::size_t first, width;
    const char* key;
  };
  // reserve_on_disk's mapping (unmapped by its destructor; copies of the log share it).
  struct DiskRows {
    double* values = nullptr;
    std::size_t capacity = 0;  // values
    std::size_t bytes = 0;
    ~DiskRows();
  };
  std::vector<LogColumn> columns_;
  std::vector<LogGroup> groups_;
  std::vector<Bound> bound_;
  std::vector<double> memory_;
  std::shared_ptr<DiskRows> disk_;
  std::size_t size_ = 0;  // values held
};

}  // namespace ars::sim

// The closed loop on one deterministic multi-rate schedule: the plant (true parameters,
// RK4), the sensors and the controller at the control rate, the references sampled at the
// camera rate and held, payload events, divergence detection, and an in-memory log (one row
// per control step, storage reserved up front so the loop never allocates).
#pragma once

#include "runtime/backstepping.hpp"
#include "runtime/payload_estimator.hpp"
#include "runtime/visual_servo.hpp"
#include "sim/camera.hpp"
#include "sim/log_file.hpp"
#include "sim/log_schema.hpp"
#include "sim/model_error.hpp"
#include "sim/physical_limits.hpp"
#include "sim/plant.hpp"
#include "sim/scenario.hpp"
#include "sim/sensors.hpp"

#include <Eigen/Core>

#include <csignal>
#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace ars::sim {

/// A tracked channel: its reference and true-value columns and its amplitude.
struct Channel {
  std::string name;                              ///< e.g. "v_z"
  std::string unit;                              ///< e.g. "m/s"
  size_t reference_column = 0, true_column = 0;  ///< the log's columns
  double amplitude = 0;  ///< the reference's amplitude (the scale of the 2% criteria)
};

/// How a run ended.
struct Outcome {
  bool diverged = false;
  bool interrupted = false;  ///< stopped by a signal (SIGINT, SIGTERM) before the end
  bool log_failed = false;   ///< log.csv could not be written on (a full disk): stopped at once
  std::string message;  ///< when diverged, interrupted or log_failed: the time, the cause (...)
  double end_time = 0;  ///< s, the last logged time
};

/// One closed-loop run of a scenario.
class Simulation {
 public:
  /// Builds the plant (true parameters), the controller's model (with the scenario's model
  /// error), the sensors and the log. Throws ScenarioError when the scenario is inconsistent.
  explicit Simulation(const Scenario& scenario);
  /// The same, with the log on disk in folder `log_dir`: its rows in a file mapped into memory
  /// (Log::reserve_on_disk) and log.csv written as the run goes (sim/log_file.hpp: every
  /// kLogBlockRows rows, into log_dir/log.csv.partial; finish_log completes it). Throws
  /// ScenarioError, with the numbers, when the log cannot fit the folder's free space.
  Simulation(const Scenario& scenario, const std::string& log_dir);
  /// The rows log.csv receives at a time while the run goes (what a kill can lose at most).
  static constexpr std::size_t kLogBlockRows = 256;

  /// Runs to the scenario's duration or to divergence. `progress(t, duration)` is called
  /// about every 2% of the simulated time (may be empty).
  Outcome run(const std::function<void(double, double)>& progress = {});
  /// One control period: events, sensors, references (camera clock: the sinusoids, or the
  /// camera's frame and the visual servo's update), controller, log row,
  /// divergence check, plant integration. Returns false when the run has ended (duration
  /// reached or diverged). No heap allocation.
  bool step();

  /// The rows logged so far (one per control step).
  const Log& log() const { return log_; }
  /// The tracked channels (v_x, v_y, v_z, omega_z, qdot_1..n) and their log columns.
  const std::vector<Channel>& channels() const { return channels_; }
  /// How the run ended (so far).
  const Outcome& outcome() const { return outcome_; }
  /// The scenario being run.
  const Scenario& scenario() const { return scenario_; }
  /// The plant (true state and parameters).
  const Plant& plant() const { return plant_; }
  /// The plant, mutable (tests that drive the parts by hand).
  Plant& plant() { return plant_; }
  /// The controller (its model, gains and last state).
  const runtime::BacksteppingController& controller() const { return controller_; }
  /// The parameters the controller uses (num_params x 1).
  const Eigen::VectorXd& controller_theta() const { return controller_.model().theta(); }
  /// The model-error factors drawn per body.
  const std::vector<BodyError>& model_error_factors() const { return factors_; }
  /// The plant's parameters at the start (before any payload event).
  const Eigen::VectorXd& true_theta_initial() const { return theta_true0_; }
  /// The sensors (for the seeds).
  const Sensors& sensors() const { return sensors_; }
  /// The control period, s.
  double dt() const { return dt_; }
  /// Turns the per-step log on (default) or off (benchmarks: the loop alone).
  void set_logging(bool on) { logging_ = on; }
  /// A flag a signal handler sets (non-zero: stop): the run then ends at the next control step
  /// as interrupted, with its log up to there. Read once per step, no allocation.
  void set_stop_flag(const volatile std::sig_atomic_t* flag) { stop_ = flag; }
  /// The bytes the run's rows take in memory (or in the mapped file), and log.csv (about).
  std::size_t log_bytes_in_memory() const;
  std::size_t log_bytes_on_disk() const;
  /// log.csv as it is being written (the constructor with a log folder; nullptr otherwise).
  const LogFile* log_file() const { return log_file_.get(); }
  /// Writes log.csv's remaining rows and the outcome's comment line and renames it to
  /// log_dir/log.csv (after the run; the constructor with a log folder). Throws LogWriteError.
  void finish_log();
  /// The number of control steps taken.
  long steps() const { return k_; }
  /// The visual servo and the camera (scenarios with visual_servo; nullptr otherwise).
  const runtime::VisualServo* servo() const { return servo_ ? &*servo_ : nullptr; }
  const Camera* camera() const { return camera_ ? &*camera_ : nullptr; }
  /// The payload estimator (scenarios with payload_estimator; nullptr otherwise).
  const runtime::PayloadEstimator* payload_estimator() const {
    return estimator_ ? &*estimator_ : nullptr;
  }
  /// The actuators' limits (scenarios with physical_limits.enforce; nullptr otherwise).
  const Actuators* actuators() const { return actuators_ ? &*actuators_ : nullptr; }
  /// The true 3D distance between each part point and its target point (m), now.
  const Eigen::VectorXd& point_errors() const { return point_errors_; }

 private:
  static runtime::BacksteppingController make_controller(const Scenario& s,
                                                         const ars_kernels* kernels,
                                                         const Eigen::VectorXd& theta_true,
                                                         std::vector<BodyError>& factors);
  void define_columns();
  // `flipping`: no tilt bound (a flip's attitude has none).
  bool check_divergence(double t, const Eigen::VectorXd& u_bar, const Eigen::Vector3d& omega_B,
                        bool flipping);
  void flip_inputs(double t);  // the manoeuvre's inputs at t into flip_u_
  void update_point_errors();
  /// The true geometry (the camera's image, the part's points) comes from the kernels the
  /// plant integrates, on their configuration: a plant from another description (other link
  /// lengths, plant.model_library) moves the real part where the controllers' model does not.
  const Eigen::VectorXd& true_configuration() const {
    return plant_.integrated() != kernels_ ? plant_.state_xi() : plant_.xi();
  }
  void offset_joints();  // the kinematic error's joint offsets on measurement_.q

  Scenario scenario_;
  const ars_kernels* kernels_;
  int n_;
  double dt_;
  long total_steps_, camera_every_;
  long k_ = 0;
  Eigen::VectorXd theta_true0_;
  std::vector<BodyError> factors_;
  Plant plant_;
  runtime::BacksteppingController controller_;
  Sensors sensors_;
  runtime::Measurement measurement_;
  runtime::Reference reference_;
  std::vector<bool> event_done_;
  std::optional<runtime::VisualServo> servo_;
  std::optional<Camera> camera_;
  std::optional<runtime::PayloadEstimator> estimator_;
  std::optional<Actuators> actuators_;
  Eigen::VectorXd point_errors_;
  Eigen::Vector3d odometry_ = Eigen::Vector3d::Zero();  // integral of the measured velocity
  Eigen::Vector3d hold_phi_ = Eigen::Vector3d::Zero();  // the measured attitude at t = 0
  Eigen::VectorXd hold_q_;                              // the measured joints at t = 0
  bool servo_started_ = false;
  Eigen::Matrix3Xd part_S_;
  Log log_;
  std::vector<Channel> channels_;
  Outcome outcome_;
  bool ended_ = false;
  bool logging_ = true;
  // The flip (scenario.flip): its scales, inputs and the log's view of them.
  double flip_torque_ = 0, flip_pitch_inertia_ = 0;
  Eigen::VectorXd flip_joint_inertia_, flip_u_, flip_g_, flip_q_hold_;
  runtime::ControllerState flip_state_;
  bool flip_started_ = false, flip_done_ = false;
  const volatile std::sig_atomic_t* stop_ = nullptr;
  std::unique_ptr<LogFile> log_file_;
};

}  // namespace ars::sim

// A closed-loop scenario: the model, gains, references, rates, noise, model error, events,
// duration and seed of one run, read from a strict YAML file (every key known, every value
// typed; errors name the file, the line, the key, what was expected and what was found).
#pragma once

#include "io/error.hpp"
#include "runtime/gains.hpp"
#include "runtime/payload_estimator.hpp"
#include "runtime/visual_servo.hpp"
#include "sim/camera.hpp"
#include "sim/physical_limits.hpp"
#include "sim/sensors.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace ars::sim {

/// The one error type of scenario files; its message is a single line, e.g.
///   scenarios/x.yaml:12: references.v_z.period: expected a period >= 0 s, found -3
class ScenarioError : public io::InputError {
 public:
  using io::InputError::InputError;
};

/// offset + amplitude sin(2 pi t / period + phase); period 0 means the constant offset.
struct Sinusoid {
  double offset = 0;     ///< value at rest (unit of the channel)
  double amplitude = 0;  ///< the channel's reference amplitude (unit of the channel)
  double period = 0;     ///< s
  double phase = 0;      ///< rad
  /// The value at time t (s).
  double at(double t) const;
};

/// The velocity references of the run (section III of the paper).
struct References {
  Sinusoid v_W[3];              ///< bv* x, y, z in W, m/s
  Sinusoid omega_z;             ///< bw_z*, about W's z axis, rad/s
  std::vector<Sinusoid> q_dot;  ///< q_dot*, rad/s, one per joint
};

/// At `time`, a point mass `mass` attaches at the end effector of the plant only.
struct PayloadEvent {
  double time = 0;  ///< s
  double mass = 0;  ///< kg
};

/// Bounds whose violation stops the run as diverged.
struct DivergenceLimits {
  double max_tilt =
      1.3962634015954636;        ///< |roll|, |pitch| bound, rad (80 deg; T is singular at 90)
  double max_speed = 20;         ///< |bv|, m/s
  double max_angular_rate = 20;  ///< |omega_B|, rad/s
  double max_joint_rate = 30;    ///< |q_dot_i|, rad/s
  double max_distance = 1000;    ///< |p_W| from the start, m
};

/// Kinematic model error (scenario key `model_error.kinematic`): where the controller's and the
/// servo's model of the arm and the camera differ from the plant's. The generated kinematics
/// have the link lengths compiled in (theta holds inertial parameters, the payload and gravity
/// only), so what can differ is what the controllers add to the kernels: the camera mounting
/// they use (an offset from the description's, runtime::VisualServoOptions) and the joints'
/// zero positions (the controllers read q + joint_offsets where the plant is at q).
struct KinematicError {
  Eigen::Vector3d camera_position = Eigen::Vector3d::Zero();  ///< m, body frame
  Eigen::Vector3d camera_rpy = Eigen::Vector3d::Zero();       ///< rad, about the camera's axes
  Eigen::VectorXd joint_offsets;                              ///< rad, n (empty: none)
  bool any() const {
    return !camera_position.isZero(0) || !camera_rpy.isZero(0) ||
           (joint_offsets.size() > 0 && !joint_offsets.isZero(0));
  }
};

/// The physical limits (scenario key `physical_limits:`, sim/physical_limits.hpp). Every run's
/// summary reports the joints against the description's limits and the rotor thrusts the
/// commands demand of `rotors`; with `enforce` the plant also applies them: the joint stops,
/// the joints' effort and velocity limits, the rotors' saturation. Off by default (the paper's
/// set-up).
struct PhysicalLimitsScenario {
  bool enforce = false;
  RotorLayout rotors = named_rotor_layout("quad_x");
};

/// How summary.json measures the run.
struct MetricsOptions {
  double transient = 2;       ///< RMS errors are taken after this time, s
  double tolerance = 0.02;    ///< recovered = |error| within tolerance x amplitude
  double recovery_limit = 3;  ///< the recovery time a run must meet (pass flags), s
  double thrust_window = 4;   ///< thrust averaged over this long before the grasp, s
  double thrust_lag = 25;     ///< ... and over the same window this much later, s
};

/// The visual-servo part of a scenario (section IV of the paper): when enabled, the servo
/// computes the low-level controller's references at the camera rate from the camera's image
/// of the target, in place of the sinusoidal references.
struct VisualServoScenario {
  bool enabled = false;
  Eigen::Matrix3Xd target;  ///< the target's points in W (3 x m), m
  CameraIntrinsics camera;
  ImageNoise noise;
  runtime::VisualServoOptions options;
  /// s: before the servo starts, the UAV holds its pose on odometry (v* = -(p_hat - p_hat0) / s
  /// with p_hat the integral of the measured velocity, the yaw and the joints likewise), so
  /// that the controller's integral terms settle on the plant's hover before the servo runs
  /// (a real flight would start from a settled hover). 0: the servo starts at t = 0.
  double warmup = 0;
  double tolerance = 1e-3;  ///< m: the 3D error under which the part has reached the target
  double final_window = 5;  ///< s: RMS 3D error over the run's last final_window seconds
};

/// A flip about the body's pitch axis (scenario key `flip:`; needs the quaternion plant): at
/// `start` the paper's controller hands over to feed-forward inputs a multirotor can produce,
/// thrust along the body's z axis and body torques: +tau_y for duration/2, then -tau_y for
/// duration/2, tau_y sized by the pitch inertia B(4, 4) for `turns` turns; then `recovery`
/// seconds of a tilt PD on the body torques (on the true attitude); the arm is held by joint PD
/// torques with gravity compensation throughout. Then the controller takes over again (reset on
/// the measurement).
struct FlipManoeuvre {
  bool enabled = false;
  double start = 1;         ///< s
  double duration = 0.6;    ///< the two torque pulses together, s
  double thrust = 0.5;      ///< thrust during the pulses, fraction of the hover thrust
  double turns = 1;         ///< turns about the pitch axis
  double recovery = 1.5;    ///< s of the tilt PD after the pulses
  double attitude_kp = 40;  ///< 1/s^2: body torque per rad of tilt, per unit pitch inertia
  double attitude_kd = 12;  ///< 1/s: ... per rad/s of omega_B
  double joint_kp = 100;    ///< 1/s^2 (times B_jj)
  double joint_kd = 20;     ///< 1/s (times B_jj)
  double end() const { return start + duration + recovery; }
  /// Whether the manoeuvre has the inputs at time t (s).
  bool active(double t) const { return enabled && t >= start && t < end(); }
};

/// The payload estimator (scenario key `payload_estimator:`): the grasped mass online
/// (runtime/payload_estimator.hpp), logged as payload_est; with `use`, the controller's model
/// takes the estimate as its payload mass at every control step.
struct PayloadEstimatorScenario {
  bool enabled = false;
  /// "plant": the payload-free base parameters of the plant's description (a perfect
  /// identification); otherwise the path of an `ars identify` identification.json (relative
  /// to the scenario file), whose estimates are used.
  std::string model = "plant";
  std::vector<double> theta_b;  ///< the identification's estimates (model != "plant")
  runtime::PayloadEstimatorOptions options;
  bool use = false;
};

/// One run.
struct Scenario {
  std::string file;         ///< where it was read from ("" when built in code)
  std::string name;         ///< short name
  std::string description;  ///< what it shows
  std::string model = "reference";
  std::string model_library;  ///< the shared library the model was loaded from ("" built in)
  /// The base the plant integrates on (`plant: {base: ...}`): "quaternion" (the model's
  /// quaternion twin `plant_model`, sim/plant.hpp: no singularity) or "euler_zyx" (the model
  /// itself). A scenario file that does not say it gets the quaternion plant when its model's
  /// twin is known, else the Euler plant (load_scenario()).
  std::string plant_base = "quaternion";
  std::string plant_model;  ///< the quaternion twin (default: model + "_quat")
  /// The shared library plant_model was loaded from (`plant: {model_library: PATH}`; "" built
  /// in or the scenario's own): a plant with other link lengths, joint axes or part points
  /// than the controllers' model, the kinematic errors the kernels compile in.
  std::string plant_model_library;
  double duration = 50;        ///< s
  std::uint64_t seed = 1;      ///< the seed every stream derives from
  double control_rate = 1000;  ///< Hz (controller and sensors)
  double camera_rate = 25;     ///< Hz (references sampled, zero-order hold)
  int plant_substeps = 1;      ///< RK4 steps per control period
  runtime::Gains gains = runtime::Gains::paper_velocity_control();
  std::string gains_preset = "paper_velocity_control";
  double min_thrust = 0.1;                               ///< N
  Eigen::Vector3d position{0, 0, 0}, attitude{0, 0, 0};  ///< initial p_W (m), phi (rad)
  Eigen::VectorXd q0;                                    ///< initial joints, rad
  References references;
  SensorNoise noise;
  double model_error = 0;  ///< fraction (0.3 = 30%)
  KinematicError kinematic_error;
  std::vector<PayloadEvent> events;
  DivergenceLimits limits;
  PhysicalLimitsScenario physical;
  MetricsOptions metrics;
  bool integral = true;  ///< false: every integral gain zeroed (the alpha = 0 comparison)
  VisualServoScenario visual_servo;
  FlipManoeuvre flip;
  PayloadEstimatorScenario payload_estimator;

  /// Seeds of the noise and the model error, derived from `seed`.
  std::uint64_t noise_seed() const;
  std::uint64_t model_error_seed() const;
  std::uint64_t camera_seed() const;
  /// The model the plant integrates: `model`, or on the quaternion base plant_model (default
  /// model + "_quat").
  std::string plant_name() const {
    if (plant_base != "quaternion") return model;
    return plant_model.empty() ? model + "_quat" : plant_model;
  }
  /// Empty when the scenario is consistent with a model of `num_joints` joints, else one line.
  std::string check(int num_joints) const;
};

/// Reads a scenario file. Throws ScenarioError (one line: file:line: key: expected ..., found ...).
Scenario load_scenario(const std::string& path);
/// Reads a gains file: a map in the schema of a scenario's `controller.gains` (what
/// `ars tune` writes as gains.yaml). Throws ScenarioError (one line: file:line: key: ...).
runtime::Gains load_gains(const std::string& path);
/// Parses scenario text; `file` names it in messages.
Scenario parse_scenario(const std::string& text, const std::string& file);

/// The kernel table of a model: built into this binary ("reference", "reference_quat"), or
/// loaded before with load_model_library(); nullptr if unknown. Thread-safe.
const ars_kernels* find_model(const std::string& name);
/// The model the plant of `s` integrates on when `s.plant_base` is "quaternion" (its
/// plant_model, or model + "_quat"), checked to be the quaternion base of the same arm and
/// parameters; {nullptr, ""} on the Euler base; {nullptr, why} (one clause) when it does not fit.
std::pair<const ars_kernels*, std::string> plant_twin(const Scenario& s);
/// The names find_model() knows, comma-separated.
std::string known_models();
/// Loads the generated kernels of model `name` from a shared library (ars_add_model(... MODULE),
/// or `cc -O2 -shared -fPIC NAME.c -o libars_model_NAME.so` beside ars-gen's NAME.json): its
/// `ars_NAME_kernels` table, of this build's kernel ABI, then known to find_model(name). The
/// library stays loaded. Loading a library runs its code: before that, the library must lie in
/// a folder restrict_model_libraries() allows (when it was called), be a regular file, and
/// have its manifest NAME.json beside it naming the model and this build's kernel ABI.
/// Returns an empty string, or why it cannot (one clause: expected ..., found ...).
std::string load_model_library(const std::string& path, const std::string& name);

/// From now on load_model_library() refuses libraries outside `folders` (none: any folder);
/// the commands' --library-dir DIR.
void restrict_model_libraries(const std::vector<std::string>& folders);

}  // namespace ars::sim

// The onboard camera as a sensor: a pinhole on the UAV (its pose from the model's kernels)
// that sees the target's world points at the camera rate, with optional pixel intrinsics and
// field of view, and white Gaussian noise on the image coordinates and the depths. Points that
// leave the image or pass behind the camera are reported as not visible (the visual servo then
// leaves them out), never silently used.
#pragma once

#include "runtime/visual_servo.hpp"
#include "sim/rng.hpp"

#include "ars_kernels.h"

#include <Eigen/Core>

#include <cstdint>
#include <string>

namespace ars::sim {

/// Pinhole intrinsics: pixel u = fx x + cx, v = fy y + cy for normalised (x, y).
struct CameraIntrinsics {
  double fx = 320, fy = 320;  ///< focal lengths, px (640 x 480 at 90 deg horizontal field of view)
  double cx = 320, cy = 240;  ///< principal point, px
  double width = 640, height = 480;  ///< image size, px; 0 x 0: unbounded (no field of view)
  double min_depth = 0.05;           ///< points nearer than this (or behind) are not visible, m

  std::string check() const;
  bool bounded() const { return width > 0 && height > 0; }
};

/// Standard deviations of the camera's noise.
struct ImageNoise {
  double image = 0;  ///< each normalised image coordinate (1 cm at 1 m: 0.01), dimensionless
  double depth = 0;  ///< each depth, m
  std::string check() const;
};

/// What the camera saw at one frame, the truth beside the measurement.
struct CameraFrame {
  runtime::TargetObservation measured;  ///< noisy s, Z and the visibility flags
  Eigen::Matrix2Xd s_true;              ///< noise-free normalised coordinates
  Eigen::VectorXd Z_true;               ///< noise-free depths, m
  Eigen::Matrix2Xd pixels;              ///< noise-free pixel coordinates
  int visible = 0;                      ///< number of visible points
};

class Camera {
 public:
  /// A camera of model `kernels` looking at `target_W` (3 x m world points).
  Camera(const ars_kernels* kernels, const Eigen::Matrix3Xd& target_W, CameraIntrinsics intrinsics,
         ImageNoise noise, std::uint64_t seed);

  /// One frame at the true state xi. No heap allocation.
  const CameraFrame& capture(const Eigen::VectorXd& xi);

  const CameraFrame& frame() const { return frame_; }
  const Eigen::Matrix3Xd& target() const { return target_W_; }
  const CameraIntrinsics& intrinsics() const { return intrinsics_; }
  /// The seeds of the image and depth noise streams.
  std::uint64_t image_seed() const { return seeds_[0]; }
  std::uint64_t depth_seed() const { return seeds_[1]; }
  /// Frames so far, and frames in which at least one point was not visible.
  long frames() const { return frames_; }
  long frames_with_lost_points() const { return lost_frames_; }

 private:
  const ars_kernels* kernels_;
  Eigen::Matrix3Xd target_W_;
  CameraIntrinsics intrinsics_;
  ImageNoise noise_;
  std::uint64_t seeds_[2];
  Rng rng_[2];
  CameraFrame frame_;
  long frames_ = 0, lost_frames_ = 0;
};

}  // namespace ars::sim

#include "sim/camera.hpp"

#include <fmt/format.h>

#include <cmath>

namespace ars::sim {

std::string CameraIntrinsics::check() const {
  auto positive = [](double x) { return std::isfinite(x) && x > 0; };
  if (!positive(fx) || !positive(fy))
    return fmt::format("fx, fy: expected focal lengths > 0 px, found {}, {}", fx, fy);
  if (!std::isfinite(width) || !std::isfinite(height) || width < 0 || height < 0 ||
      (width > 0) != (height > 0))
    return fmt::format(
        "width, height: expected both > 0 px (or both 0: "
        "unbounded), found {} x {}",
        width, height);
  if (!std::isfinite(cx) || !std::isfinite(cy))
    return fmt::format("cx, cy: expected finite px, found {}, {}", cx, cy);
  if (!positive(min_depth)) return fmt::format("min_depth: expected > 0 m, found {}", min_depth);
  return {};
}

std::string ImageNoise::check() const {
  if (!std::isfinite(image) || image < 0)
    return fmt::format("image: expected a standard deviation >= 0, found {}", image);
  if (!std::isfinite(depth) || depth < 0)
    return fmt::format("depth: expected a standard deviation >= 0 m, found {}", depth);
  return {};
}

Camera::Camera(const ars_kernels* kernels, const Eigen::Matrix3Xd& target_W,
               CameraIntrinsics intrinsics, ImageNoise noise, std::uint64_t seed)
    : kernels_(kernels), target_W_(target_W), intrinsics_(intrinsics), noise_(noise) {
  for (int i = 0; i < 2; ++i) {
    seeds_[i] = Rng::derive(seed, static_cast<std::uint64_t>(i));
    rng_[i] = Rng(seeds_[i]);
  }
  const int m = static_cast<int>(target_W.cols());
  frame_.measured = runtime::TargetObservation(m);
  frame_.s_true.setZero(2, m);
  frame_.Z_true.setZero(m);
  frame_.pixels.setZero(2, m);
}

const CameraFrame& Camera::capture(const Eigen::VectorXd& xi) {
  Eigen::Vector3d p_WS;
  Eigen::Matrix3d R_WS;
  kernels_->camera_pose(xi.data(), p_WS.data(), R_WS.data());
  const CameraIntrinsics& K = intrinsics_;
  runtime::TargetObservation& out = frame_.measured;
  frame_.visible = 0;
  for (Eigen::Index i = 0; i < target_W_.cols(); ++i) {
    const Eigen::Vector3d P = R_WS.transpose() * (target_W_.col(i) - p_WS);
    const double Z = P.z();
    const Eigen::Vector2d s = Z > 0 ? Eigen::Vector2d(P.head<2>() / Z) : Eigen::Vector2d::Zero();
    const Eigen::Vector2d px(K.fx * s.x() + K.cx, K.fy * s.y() + K.cy);
    bool visible = Z >= K.min_depth;
    if (visible && K.bounded())
      visible = px.x() >= 0 && px.x() <= K.width && px.y() >= 0 && px.y() <= K.height;
    frame_.s_true.col(i) = s;
    frame_.Z_true(i) = Z;
    frame_.pixels.col(i) = px;
    // Every stream draws for every point and frame, so one noise switched on leaves the others'
    // sequences unchanged.
    const double nx = rng_[0].normal(), ny = rng_[0].normal(), nz = rng_[1].normal();
    out.visible(i) = visible ? 1 : 0;
    out.s.col(i) = s + noise_.image * Eigen::Vector2d(nx, ny);
    out.Z(i) = Z + noise_.depth * nz;
    frame_.visible += visible ? 1 : 0;
  }
  ++frames_;
  if (frame_.visible < target_W_.cols()) ++lost_frames_;
  return frame_;
}

}  // namespace ars::sim

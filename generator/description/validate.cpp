#include "description/validate.hpp"

#include "description/error.hpp"

#include <Eigen/Eigenvalues>
#include <fmt/format.h>

#include <cmath>
#include <set>

namespace ars::gen {
namespace {

// Tolerances of the checks. Loaders build rotations from rpy and normalise axes in double
// precision, which leaves errors near 1e-16; 1e-9 accepts those and rejects real mistakes.
constexpr double kRotationTolerance = 1e-9;   // max |R^T R - I|
constexpr double kAxisTolerance = 1e-9;       // | |axis| - 1 |
constexpr double kSymmetryTolerance = 1e-9;   // max |I - I^T|, relative to max |I|
// Principal moments read from files with 4-8 significant digits: a flat plate, for which
// I1 + I2 = I3 holds exactly, must not fail by its rounding.
constexpr double kTriangleTolerance = 1e-6;   // relative to the largest principal moment

bool all_finite(const Eigen::MatrixXd& m) { return m.allFinite(); }

std::string vec_str(const Eigen::Vector3d& v) {
  return fmt::format("[{:.6g}, {:.6g}, {:.6g}]", v.x(), v.y(), v.z());
}

bool is_c_identifier(const std::string& s) {
  if (s.empty()) return false;
  auto alpha = [](char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; };
  if (!alpha(s[0])) return false;
  for (char c : s)
    if (!alpha(c) && !(c >= '0' && c <= '9')) return false;
  return true;
}

// "expected ..., found ..." for a pose that is not a proper rigid transform, or "".
std::string pose_problem(const Pose& X) {
  if (!all_finite(X.R) || !all_finite(X.p))
    return fmt::format("expected finite numbers in the pose, found p = {}", vec_str(X.p));
  const double orth = (X.R.transpose() * X.R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  const double det = X.R.determinant();
  if (orth > kRotationTolerance || det <= 0)
    return fmt::format("expected a rotation (orthonormal, det +1), found max|R^T R - I| = {:.3g}, "
                       "det {:.6g}",
                       orth, det);
  return "";
}

[[noreturn]] void fail(const Model& model, const std::string& key, const std::string& what) {
  throw DescriptionError(fmt::format("{}: {}: {}", model.source, key, what));
}

}  // namespace

std::string inertia_problem(const Inertia& inertia) {
  const double m = inertia.mass;
  const Eigen::Matrix3d& I = inertia.I_com;

  // Finite numbers, mass >= 0.
  if (!std::isfinite(m)) return fmt::format("expected a finite mass, found {}", m);
  if (m < 0) return fmt::format("expected a mass >= 0, found {:.6g}", m);
  if (!all_finite(inertia.com))
    return fmt::format("expected a finite centre of mass, found {}", vec_str(inertia.com));
  if (!all_finite(I)) return "expected a finite inertia, found a non-finite entry";

  // Symmetry: I_com is a symmetric tensor.
  const double scale = I.cwiseAbs().maxCoeff();
  const double asym = (I - I.transpose()).cwiseAbs().maxCoeff();
  if (asym > kSymmetryTolerance * scale)
    return fmt::format("expected a symmetric inertia, found ixy {:.6g} / iyx {:.6g}, ixz {:.6g} / "
                       "izx {:.6g}, iyz {:.6g} / izy {:.6g}",
                       I(0, 1), I(1, 0), I(0, 2), I(2, 0), I(1, 2), I(2, 1));

  // A massless body is a dummy frame: no inertia either.
  if (m == 0) {
    if (scale != 0)
      return fmt::format("expected zero inertia for a body of mass 0 (a massless dummy), found "
                         "ixx {:.6g}, iyy {:.6g}, izz {:.6g}, ixy {:.6g}, ixz {:.6g}, iyz {:.6g}",
                         I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2));
    return "";
  }

  // Principal moments: positive, and each at most the sum of the other two.
  const Eigen::Vector3d lambda =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I, Eigen::EigenvaluesOnly).eigenvalues();
  if (lambda[0] <= 0)
    return fmt::format("expected a positive definite inertia, found eigenvalues {:.4g}, {:.4g}, "
                       "{:.4g}",
                       lambda[0], lambda[1], lambda[2]);
  if (lambda[0] + lambda[1] < lambda[2] * (1 - kTriangleTolerance))
    return fmt::format("expected principal moments with I1 + I2 >= I3 (triangle inequality), "
                       "found {:.4g} + {:.4g} < {:.4g}",
                       lambda[0], lambda[1], lambda[2]);
  return "";
}

void validate(const Model& model) {
  // Model-wide scalars.
  if (!is_c_identifier(model.name))
    fail(model, "name", fmt::format("expected a C identifier ([A-Za-z_][A-Za-z0-9_]*), found '{}'",
                                    model.name));
  if (!std::isfinite(model.gravity) || model.gravity < 0)
    fail(model, "gravity", fmt::format("expected a finite number >= 0, found {}", model.gravity));

  // The multirotor body: it carries everything, so it must have a mass.
  const std::string base_key = fmt::format("body '{}'", model.base.name);
  if (const std::string p = inertia_problem(model.base.inertia); !p.empty())
    fail(model, base_key, p);
  if (model.base.inertia.mass <= 0)
    fail(model, base_key, fmt::format("expected a mass > 0 for the multirotor body, found {:.6g}",
                                      model.base.inertia.mass));

  // The chain: one body per joint.
  if (model.joints.empty()) fail(model, "arm", "expected at least one joint, found none");
  if (model.links.size() != model.joints.size())
    fail(model, "arm", fmt::format("expected one link per joint, found {} joints and {} links",
                                   model.joints.size(), model.links.size()));

  // Joints: names, frames, axes, limits.
  std::set<std::string> joint_names;
  for (const Joint& joint : model.joints) {
    const std::string key = fmt::format("joint '{}'", joint.name);
    if (joint.name.empty()) fail(model, "joint", "expected a name, found an empty string");
    if (!joint_names.insert(joint.name).second)
      fail(model, key, "expected a unique joint name, found it twice");
    if (const std::string p = pose_problem(joint.X_parent_joint); !p.empty())
      fail(model, key + ": origin", p);
    if (!all_finite(joint.axis) || joint.axis.norm() == 0)
      fail(model, key + ": axis", fmt::format("expected a nonzero finite axis, found {}",
                                              vec_str(joint.axis)));
    if (std::abs(joint.axis.norm() - 1) > kAxisTolerance)
      fail(model, key + ": axis", fmt::format("expected a unit axis, found {} (norm {:.17g})",
                                              vec_str(joint.axis), joint.axis.norm()));
    if (std::isnan(joint.lower) || std::isnan(joint.upper))
      fail(model, key + ": limit", "expected numbers, found NaN");
    if (joint.type == JointType::kRevolute &&
        (!std::isfinite(joint.lower) || !std::isfinite(joint.upper)))
      fail(model, key + ": limit",
           fmt::format("expected finite limits for a revolute joint, found [{}, {}]", joint.lower,
                       joint.upper));
    if (joint.lower > joint.upper)
      fail(model, key + ": limit", fmt::format("expected lower <= upper, found lower {:.6g} > "
                                               "upper {:.6g}",
                                               joint.lower, joint.upper));
    if (!std::isfinite(joint.velocity) || joint.velocity < 0 || !std::isfinite(joint.effort) ||
        joint.effort < 0)
      fail(model, key + ": limit",
           fmt::format("expected finite velocity and effort >= 0, found velocity {}, effort {}",
                       joint.velocity, joint.effort));
  }

  // Links: unique names (the parameter names are built from them), physical inertias.
  std::set<std::string> body_names = {model.base.name};
  for (const Body& link : model.links) {
    const std::string key = fmt::format("link '{}'", link.name);
    if (link.name.empty()) fail(model, "link", "expected a name, found an empty string");
    if (!body_names.insert(link.name).second)
      fail(model, key, "expected a body name used once (including the base), found it twice");
    if (const std::string p = inertia_problem(link.inertia); !p.empty()) fail(model, key, p);
  }

  // The frames of the visual servo and the payload.
  if (const std::string p = pose_problem(model.X_base_camera); !p.empty())
    fail(model, "camera", p);
  if (const std::string p = pose_problem(model.X_tip_ee); !p.empty())
    fail(model, "end_effector", p);
  if (model.part_points_ee.empty())
    fail(model, "part_points", "expected at least one point, found none");
  for (size_t i = 0; i < model.part_points_ee.size(); ++i)
    if (!all_finite(model.part_points_ee[i]))
      fail(model, fmt::format("part_points[{}]", i),
           fmt::format("expected finite numbers, found {}", vec_str(model.part_points_ee[i])));
  if (!std::isfinite(model.payload_mass) || model.payload_mass < 0)
    fail(model, "payload.mass",
         fmt::format("expected a finite mass >= 0, found {}", model.payload_mass));
  if (!all_finite(model.payload_point_ee))
    fail(model, "payload.xyz",
         fmt::format("expected finite numbers, found {}", vec_str(model.payload_point_ee)));
}

}  // namespace ars::gen

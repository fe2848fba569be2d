// Checks of the derived model (symbolic/model_checks.hpp).
#include "symbolic/model_checks.hpp"

#include "description/parameters.hpp"
#include "description/validate.hpp"

#include <Eigen/Eigenvalues>
#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>

namespace ars::gen::sym {
namespace {

// The smallest eigenvalue of the diagonally scaled B that still counts as positive definite.
constexpr double kMinScaledEigenvalue = 1e-12;

// The body a velocity coordinate moves first: the base for the 6 base coordinates, else the
// link of joint i - 6.
std::string body_key(const Model& model, int coordinate) {
  if (coordinate < 6) return fmt::format("body '{}'", model.base.name);
  const size_t j = static_cast<size_t>(coordinate - 6);
  return fmt::format("link '{}'", printable(model.links[j].name));
}

std::string coordinate_name(const Model& model, int coordinate) {
  static const char* const kBase[] = {"x", "y", "z", "roll", "pitch", "yaw"};
  if (model.base_kind == BaseKind::kQuaternion) {
    static const char* const kNu[] = {"v_x", "v_y", "v_z", "omega_x", "omega_y", "omega_z"};
    if (coordinate < 6) return kNu[coordinate];
  } else if (coordinate < 6) {
    return kBase[coordinate];
  }
  return fmt::format("joint '{}'",
                     printable(model.joints[static_cast<size_t>(coordinate - 6)].name));
}

std::string configuration_text(const std::vector<double>& xi, size_t sample) {
  if (sample == 0) return "xi = 0";
  std::string s;
  for (size_t i = 0; i < xi.size(); ++i) s += fmt::format("{}{:.3g}", i ? ", " : "", xi[i]);
  return "xi = [" + s + "]";
}

}  // namespace

std::string parameter_range_problem(const Model& model, bool single_precision) {
  const double float_max = std::numeric_limits<float>::max();
  const auto problem = [&](double v) -> std::string {
    if (!std::isfinite(v)) return fmt::format("expected a finite value, found {}", v);
    if (single_precision && std::abs(v) > float_max)
      return fmt::format(
          "expected a value within the float range (|x| <= {:g}) for --float, "
          "found {:g}",
          float_max, v);
    return "";
  };
  const std::vector<double> theta = default_parameters(model);
  const std::vector<std::string> names = parameter_names(model);
  for (size_t i = 0; i < theta.size(); ++i)
    if (const std::string p = problem(theta[i]); !p.empty())
      return fmt::format(
          "parameter {} (theta[{}], from the description's masses and centres of "
          "mass): {}",
          printable(names[i]), i, p);
  for (const Joint& joint : model.joints) {
    const std::string key = fmt::format("joint '{}': limit", printable(joint.name));
    for (const double v : {joint.lower, joint.upper, joint.velocity, joint.effort})
      if (!std::isinf(v))  // a continuous joint's limits are +-inf by design
        if (const std::string p = problem(v); !p.empty()) return key + ": " + p;
  }
  return "";
}

std::vector<std::vector<double>> sample_configurations(const Model& model, int count) {
  const bool quaternion = model.base_kind == BaseKind::kQuaternion;
  const size_t nq = static_cast<size_t>(model.nq());
  const size_t first_joint = quaternion ? 7 : 6;
  std::vector<std::vector<double>> out;
  std::vector<double> zero(nq, 0.0);
  if (quaternion) zero[3] = 1.0;
  out.push_back(zero);
  std::uint64_t state = 0x9e3779b97f4a7c15ull;  // splitmix64: the same samples everywhere
  auto uniform = [&](double lo, double hi) {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    z ^= z >> 31;
    return lo + (hi - lo) * static_cast<double>(z >> 11) * 0x1.0p-53;
  };
  for (int k = 1; k < count; ++k) {
    std::vector<double> xi(nq, 0.0);
    for (int i = 0; i < 3; ++i) xi[static_cast<size_t>(i)] = uniform(-1, 1);
    if (quaternion) {
      Eigen::Vector4d q(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
      q = q.norm() > 1e-3 ? Eigen::Vector4d(q.normalized()) : Eigen::Vector4d(1, 0, 0, 0);
      for (int i = 0; i < 4; ++i) xi[static_cast<size_t>(3 + i)] = q[i];
    } else {
      xi[3] = uniform(-std::numbers::pi, std::numbers::pi);
      xi[4] = uniform(-1.2, 1.2);  // |pitch| well below pi/2, where E(phi) is singular
      xi[5] = uniform(-std::numbers::pi, std::numbers::pi);
    }
    for (size_t j = 0; j < model.joints.size(); ++j) {
      const Joint& joint = model.joints[j];
      const bool bounded = std::isfinite(joint.lower) && std::isfinite(joint.upper);
      xi[first_joint + j] = bounded ? uniform(joint.lower, joint.upper)
                                    : uniform(-std::numbers::pi, std::numbers::pi);
    }
    out.push_back(xi);
  }
  return out;
}

std::string mass_matrix_problem(const Model& model, const SymbolicModel& sm) {
  const std::vector<double> theta = default_parameters(model);
  const int n = sm.dof;
  const std::vector<double> xi_dot(static_cast<size_t>(n), 0.0);
  const std::vector<std::vector<double>> samples = sample_configurations(model, 5);
  for (size_t s = 0; s < samples.size(); ++s) {
    Inputs in;
    in.theta = theta.data();
    in.xi = samples[s].data();
    in.xi_dot = xi_dot.data();
    const std::vector<double> values = evaluate(sm.graph, sm.mass_matrix, in);
    Eigen::MatrixXd B(n, n);
    for (int c = 0; c < n; ++c)
      for (int r = 0; r < n; ++r) B(r, c) = values[static_cast<size_t>(c * n + r)];
    const std::string where = configuration_text(samples[s], s);
    const std::string expected =
        "expected a model that can be simulated (the mass matrix B positive definite)";
    if (!B.allFinite())
      return fmt::format("{}: {}, found a non-finite entry in B at {}", body_key(model, 0),
                         expected, where);
    for (int i = 0; i < n; ++i)
      if (!(B(i, i) > 0)) {
        const std::string moved = i >= 6
                                      ? fmt::format(
                                            " (link '{}' and the links beyond it are massless, and "
                                            "no payload mass lies off its axis)",
                                            printable(model.links[static_cast<size_t>(i - 6)].name))
                                      : "";
        return fmt::format("{}: {}, found B singular at {}: {} moves no mass{}", body_key(model, i),
                           expected, where, coordinate_name(model, i), moved);
      }
    const Eigen::VectorXd d = B.diagonal().cwiseSqrt().cwiseInverse();
    const Eigen::MatrixXd S = d.asDiagonal() * B * d.asDiagonal();
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (S + S.transpose()));
    if (eig.info() != Eigen::Success || !(eig.eigenvalues()[0] > kMinScaledEigenvalue)) {
      int worst = 0;
      eig.eigenvectors().col(0).cwiseAbs().maxCoeff(&worst);
      return fmt::format(
          "{}: {}, found B not positive definite at {} (the smallest eigenvalue "
          "of B scaled by its diagonal is {:.3g}, below {:g}, along {})",
          body_key(model, worst), expected, where, eig.eigenvalues()[0], kMinScaledEigenvalue,
          coordinate_name(model, worst));
    }
  }
  return "";
}

}  // namespace ars::gen::sym

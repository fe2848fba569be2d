#include "support/random_states.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <numbers>

namespace ars::test {
namespace {

constexpr double kPi = std::numbers::pi;

bool has_limits(const gen::Joint& joint) {
  return joint.type == gen::JointType::kRevolute && std::isfinite(joint.lower) &&
         std::isfinite(joint.upper) && joint.lower < joint.upper;
}
double lower_limit(const gen::Joint& joint) { return has_limits(joint) ? joint.lower : -kPi; }
double upper_limit(const gen::Joint& joint) { return has_limits(joint) ? joint.upper : kPi; }

gen::Inertia perturbed(const gen::Inertia& inertia, Rng& rng) {
  gen::Inertia out = inertia;
  if (inertia.mass == 0.0) return out;  // a pure frame stays one
  out.mass *= rng.uniform(0.7, 1.3);
  out.com += rng.uniform(3, -0.01, 0.01);
  const Eigen::Vector3d w = rng.uniform(3, -0.17, 0.17);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
  out.I_com = rng.uniform(0.7, 1.3) * R * inertia.I_com * R.transpose();
  out.I_com = 0.5 * (out.I_com + out.I_com.transpose()).eval();
  return out;
}

}  // namespace

Eigen::VectorXd random_configuration(const gen::Model& model, Rng& rng) {
  Eigen::VectorXd xi(model.dof());
  xi.head<3>() = rng.uniform(3, -2.0, 2.0);
  xi[3] = rng.uniform(-kPi, kPi);
  xi[4] = rng.uniform(-1.4, 1.4);
  xi[5] = rng.uniform(-kPi, kPi);
  for (size_t i = 0; i < model.joints.size(); ++i)
    xi[6 + i] = rng.uniform(lower_limit(model.joints[i]), upper_limit(model.joints[i]));
  return xi;
}

Eigen::VectorXd random_velocity(const gen::Model& model, Rng& rng, double scale) {
  return rng.uniform(model.dof(), -scale, scale);
}

std::vector<NamedConfiguration> special_configurations(const gen::Model& model) {
  const int n = static_cast<int>(model.joints.size());
  // A generic pose for the coordinates a configuration does not pin.
  Eigen::VectorXd generic(model.dof());
  generic.head<6>() << 0.3, -0.4, 1.2, 0.35, -0.25, 0.8;
  for (int i = 0; i < n; ++i) {
    const gen::Joint& joint = model.joints[i];
    generic[6 + i] = lower_limit(joint) + (0.3 + 0.4 * i / std::max(1, n - 1)) *
                                              (upper_limit(joint) - lower_limit(joint));
  }
  std::vector<NamedConfiguration> out;
  out.push_back({"all zero (arm along its zero pose)", Eigen::VectorXd::Zero(model.dof())});
  for (double sign : {+1.0, -1.0}) {
    Eigen::VectorXd xi = generic;
    xi[4] = sign * (kPi / 2 - 1e-3);
    out.push_back({sign > 0 ? "pitch = +(pi/2 - 1e-3)" : "pitch = -(pi/2 - 1e-3)", xi});
    xi[4] = sign * kPi / 2;
    out.push_back({sign > 0 ? "pitch = +pi/2" : "pitch = -pi/2", xi, true});
  }
  Eigen::VectorXd lower = generic, upper = generic;
  for (int i = 0; i < n; ++i) {
    lower[6 + i] = lower_limit(model.joints[i]);
    upper[6 + i] = upper_limit(model.joints[i]);
  }
  out.push_back({"joints at their lower limits", lower});
  out.push_back({"joints at their upper limits", upper});
  return out;
}

std::vector<TestState> test_states(const gen::Model& model, std::uint64_t seed, int random) {
  Rng rng(seed);
  std::vector<TestState> out;
  for (const NamedConfiguration& c : special_configurations(model))
    out.push_back({c.name, c.xi, random_velocity(model, rng), c.singular});
  for (int k = 0; k < random; ++k) {
    Eigen::VectorXd xi = random_configuration(model, rng);
    out.push_back({"random state " + std::to_string(k), xi, random_velocity(model, rng)});
  }
  return out;
}

gen::Model perturbed_model(const gen::Model& model, Rng& rng, double payload_mass) {
  gen::Model out = model;
  out.base.inertia = perturbed(model.base.inertia, rng);
  for (gen::Body& link : out.links) link.inertia = perturbed(link.inertia, rng);
  out.payload_mass = payload_mass;
  return out;
}

}  // namespace ars::test

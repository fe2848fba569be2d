// Deterministic test inputs: a seeded PRNG, random states of a model, the singular and
// near-singular configurations every dynamics test visits, and perturbed parameters.
#pragma once

#include "description/model.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace ars::test {

// Uniform doubles from std::mt19937_64. The conversion (53 high bits) is written out because
// std::uniform_real_distribution's algorithm differs between standard libraries.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  double uniform(double lo, double hi) {
    const double u = static_cast<double>(engine_() >> 11) * 0x1.0p-53;  // [0, 1)
    return lo + (hi - lo) * u;
  }
  Eigen::VectorXd uniform(int size, double lo, double hi) {
    Eigen::VectorXd v(size);
    for (int i = 0; i < size; ++i) v[i] = uniform(lo, hi);
    return v;
  }

 private:
  std::mt19937_64 engine_;
};

// xi: position in [-2, 2]^3 m, roll and yaw in [-pi, pi], pitch in [-1.4, 1.4] rad (up to
// ~80 deg; closer to the singularity is in special_configurations), each joint within its
// limits ([-pi, pi] when continuous or unlimited).
Eigen::VectorXd random_configuration(const gen::Model& model, Rng& rng);

// xi_dot with every entry in [-scale, scale] (m/s, rad/s).
Eigen::VectorXd random_velocity(const gen::Model& model, Rng& rng, double scale = 2.0);

struct NamedConfiguration {
  std::string name;
  Eigen::VectorXd xi;
  bool singular = false;  // B loses rank here (gimbal lock): PSD, not PD
};

// The configurations tests must visit on purpose: all zero (arm stretched along its zero
// pose), pitch at +-(pi/2 - 1e-3) (near gimbal lock: T and B badly conditioned), pitch at
// exactly +-pi/2 (singular), every joint at its lower and at its upper limit.
std::vector<NamedConfiguration> special_configurations(const gen::Model& model);

// A state at which a test evaluates the dynamics.
struct TestState {
  std::string name;
  Eigen::VectorXd xi, xi_dot;
  bool singular = false;  // as NamedConfiguration::singular
};

// The special configurations, then `random` random configurations, each with a random
// velocity (random_velocity with scale 2), all drawn from Rng(seed).
std::vector<TestState> test_states(const gen::Model& model, std::uint64_t seed, int random = 6);

// The model with each body's mass scaled by [0.7, 1.3], its CoM moved by up to 1 cm per axis,
// its inertia about the CoM scaled by [0.7, 1.3] and turned by up to ~0.3 rad, and the payload
// mass set to `payload_mass`: different, still physical parameters for the kernels' theta.
gen::Model perturbed_model(const gen::Model& model, Rng& rng, double payload_mass = 0.15);

}  // namespace ars::test

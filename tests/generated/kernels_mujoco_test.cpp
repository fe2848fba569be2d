// The generated dynamics kernels against MuJoCo (the model exported by to_mjcf()), for every
// generated model, at the special configurations and at random states.
//
// Tolerance: 1e-10 norm-wise relative (||A - E|| / max(||E||, 1e-14)) for B, C xi_dot + g and
// g. Both sides are exact algorithms evaluated in double precision (the kernels' closed-form
// expressions; MuJoCo's composite-rigid-body and recursive Newton–Euler recursions on the
// exact exported inertias), so they differ by rounding only, a few 1e-16 times the condition
// of the sums involved; 1e-10 leaves room for the cancellations in large expressions while
// catching any modelling error (a wrong inertia entry or frame is >= 1e-6).
#ifdef ARS_WITH_MUJOCO

#include "model_kernels.hpp"

#include "description/parameters.hpp"
#include "support/matchers.hpp"
#include "support/mujoco_oracle.hpp"
#include "support/random_states.hpp"

#include <catch2/catch.hpp>

namespace ars::test {
namespace {

constexpr double kMujocoTol = 1e-10;
constexpr int kRandomStates = 10;

void check_against_mujoco(const Kernels& k, const std::vector<double>& theta, std::uint64_t seed) {
  MujocoOracle mujoco(k.model(), theta);
  for (const TestState& s : test_states(k.model(), seed, kRandomStates)) {
    INFO("state: " << s.name << "\nxi = " << s.xi.transpose()
                   << "\nxi_dot = " << s.xi_dot.transpose());
    CHECK_THAT(k.mass_matrix(theta, s.xi), IsApproxRel(mujoco.mass_matrix(s.xi), kMujocoTol));
    CHECK_THAT(k.bias(theta, s.xi, s.xi_dot), IsApproxRel(mujoco.bias(s.xi, s.xi_dot), kMujocoTol));
    CHECK_THAT(Eigen::MatrixXd(k.coriolis(theta, s.xi, s.xi_dot) + k.gravity(theta, s.xi)),
               IsApproxRel(mujoco.bias(s.xi, s.xi_dot), kMujocoTol));
    CHECK_THAT(k.gravity(theta, s.xi), IsApproxRel(mujoco.gravity(s.xi), kMujocoTol));
  }
}

}  // namespace

TEST_CASE("generated vs MuJoCo: default parameters", "[generated][mujoco]") {
  for (const KernelApi& api : generated_models()) {
    DYNAMIC_SECTION(api.name) {
      const Kernels k(api);
      check_against_mujoco(k, k.default_parameters(), 0xc0001);
    }
  }
}

TEST_CASE("generated vs MuJoCo: perturbed parameters with a payload", "[generated][mujoco]") {
  for (const KernelApi& api : generated_models()) {
    DYNAMIC_SECTION(api.name) {
      const Kernels k(api);
      Rng rng(0xc0002);
      check_against_mujoco(k, gen::default_parameters(perturbed_model(k.model(), rng, 0.15)),
                           0xc0003);
    }
  }
}

}  // namespace ars::test

#endif  // ARS_WITH_MUJOCO

// The C ABI of every generated model around the kernels: the ars_kernels table (its ABI
// version, sizes and every field pointing at the model's own entry point of that name) and
// the description's constants (joint limits).
#include "model_kernels.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <string>

namespace ars::test {

TEST_CASE("generated: the kernel table holds the model's entry points, ABI 2", "[generated][abi]") {
  STATIC_REQUIRE(ARS_KERNEL_ABI_VERSION == 2);
  for (const KernelApi& api : generated_models()) {
    DYNAMIC_SECTION(api.name) {
      const ars_kernels* t = api.kernels();
      REQUIRE(t != nullptr);
      CHECK(t->abi_version == 2);
      CHECK(std::string(t->name) == api.name);
      CHECK(t->dof == api.dof);
      CHECK(t->num_joints == api.dof - 6);
      CHECK(t->num_params == api.num_params);
      CHECK(t->num_points == api.num_points);
      // The table is initialised by position: a field out of order points at a sibling.
      CHECK(t->default_parameters == api.default_parameters);
      CHECK(t->mass_matrix == api.mass_matrix);
      CHECK(t->coriolis == api.coriolis);
      CHECK(t->coriolis_matrix == api.coriolis_matrix);
      CHECK(t->gravity == api.gravity);
      CHECK(t->bias == api.bias);
      CHECK(t->forward_dynamics == api.forward_dynamics);
      CHECK(t->energy == api.energy);
      CHECK(t->body_rotation == api.body_rotation);
      CHECK(t->ee_pose == api.ee_pose);
      CHECK(t->part_points_camera == api.part_points_camera);
      CHECK(t->part_jacobian_camera == api.part_jacobian_camera);
      CHECK(t->euler_rate_matrix == api.euler_rate_matrix);
      CHECK(t->euler_rate_matrix_dot == api.euler_rate_matrix_dot);
      CHECK(t->camera_pose == api.camera_pose);
      CHECK(t->joint_limits == api.joint_limits);
    }
  }
}

TEST_CASE("generated: joint limits are the description's", "[generated][abi]") {
  // Printed with %.17g, the limits parse back to the very doubles of the description: exact.
  for (const KernelApi& api : generated_models()) {
    DYNAMIC_SECTION(api.name) {
      const Kernels k(api);
      const std::vector<gen::Joint>& joints = k.model().joints;
      const Kernels::JointLimits limits = k.joint_limits();
      REQUIRE(limits.lower.size() == static_cast<Eigen::Index>(joints.size()));
      for (size_t i = 0; i < joints.size(); ++i) {
        const Eigen::Index j = static_cast<Eigen::Index>(i);
        INFO("joint " << joints[i].name);
        CHECK(limits.lower[j] == joints[i].lower);
        CHECK(limits.upper[j] == joints[i].upper);
        CHECK(limits.velocity[j] == joints[i].velocity);
        CHECK(limits.lower[j] < limits.upper[j]);  // a real range, not an unset pair
      }
    }
  }
}

}  // namespace ars::test

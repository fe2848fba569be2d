// The rotation helpers against the generated kernels and the cross product.
#include "runtime/geometry.hpp"

#include "reference.h"

#include <catch2/catch.hpp>

#include <Eigen/Geometry>

#include <random>

TEST_CASE("rotation_zyx is the kernels' R_WB and skew is the cross product", "[geometry]") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-3, 3);
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::VectorXd xi = Eigen::VectorXd::Zero(11);
    xi.segment<3>(3) << u(rng), 0.5 * u(rng), u(rng);
    Eigen::Matrix3d R_WB;
    ars_reference_body_rotation(xi.data(), R_WB.data());
    CHECK((ars::runtime::rotation_zyx(xi(3), xi(4), xi(5)) - R_WB).norm() < 1e-14);
    const Eigen::Vector3d a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng));
    CHECK((ars::runtime::skew(a) * b - a.cross(b)).norm() < 1e-14);
  }
}

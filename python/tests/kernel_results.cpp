// The C++ side of tests/test_kernels.py: the reference model's kernels called through their
// typed C API (reference.h) at a few deterministic states, printed as JSON (17 significant
// digits, matrices column-major) for the Python module's results to be compared with.
#include "reference.h"

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace {

void print(const char* name, const double* x, int n, bool last = false) {
  std::printf("\"%s\": [", name);
  for (int i = 0; i < n; ++i) std::printf("%s%.17g", i ? ", " : "", x[i]);
  std::printf("]%s", last ? "" : ", ");
}

}  // namespace

int main() {
  constexpr int n = ARS_REFERENCE_DOF, p = ARS_REFERENCE_NUM_PARAMS, j = ARS_REFERENCE_NUM_JOINTS;
  constexpr int points = ARS_REFERENCE_NUM_POINTS;
  std::vector<double> theta(p);
  ars_reference_default_parameters(theta.data());
  theta[p - 2] = 0.15;  // the payload mass, 150 g
  std::printf("{");
  print("theta", theta.data(), p);
  std::printf("\"cases\": [");
  for (int c = 0; c < 3; ++c) {
    std::vector<double> xi(n), xi_dot(n), u_bar(n);
    for (int i = 0; i < n; ++i) {
      xi[i] = 0.3 * std::sin(1.7 * i + c);
      xi_dot[i] = 0.5 * std::cos(0.9 * i - 2.0 * c);
      u_bar[i] = (i == 2 ? 25.0 : 0.2 * std::sin(i + 3.0 * c));
    }
    std::vector<double> B(n * n), C(n * n), h(n), g(n), cv(n), a(n), TU(2), R(9), p3(3), R3(9),
        pS(3 * points), J(3 * points * j), T(9), Td(9);
    std::printf("%s{", c ? ", " : "");
    print("xi", xi.data(), n);
    print("xi_dot", xi_dot.data(), n);
    print("u_bar", u_bar.data(), n);
    ars_reference_mass_matrix(theta.data(), xi.data(), B.data());
    print("mass_matrix", B.data(), n * n);
    ars_reference_coriolis(theta.data(), xi.data(), xi_dot.data(), cv.data());
    print("coriolis", cv.data(), n);
    ars_reference_coriolis_matrix(theta.data(), xi.data(), xi_dot.data(), C.data());
    print("coriolis_matrix", C.data(), n * n);
    ars_reference_gravity(theta.data(), xi.data(), g.data());
    print("gravity", g.data(), n);
    ars_reference_bias(theta.data(), xi.data(), xi_dot.data(), h.data());
    print("bias", h.data(), n);
    ars_reference_energy(theta.data(), xi.data(), xi_dot.data(), TU.data());
    print("energy", TU.data(), 2);
    const int status = ars_reference_forward_dynamics(theta.data(), xi.data(), xi_dot.data(),
                                                      u_bar.data(), a.data());
    print("forward_dynamics", a.data(), n);
    std::printf("\"forward_dynamics_status\": %d, ", status);
    ars_reference_body_rotation(xi.data(), R.data());
    print("body_rotation", R.data(), 9);
    ars_reference_ee_pose(xi.data(), p3.data(), R3.data());
    print("ee_pose.p_WE", p3.data(), 3);
    print("ee_pose.R_WE", R3.data(), 9);
    ars_reference_camera_pose(xi.data(), p3.data(), R3.data());
    print("camera_pose.p_WS", p3.data(), 3);
    print("camera_pose.R_WS", R3.data(), 9);
    ars_reference_part_points_camera(xi.data(), pS.data());
    print("part_points_camera", pS.data(), 3 * points);
    ars_reference_part_jacobian_camera(xi.data(), J.data());
    print("part_jacobian_camera", J.data(), 3 * points * j);
    ars_reference_euler_rate_matrix(xi.data(), T.data());
    print("euler_rate_matrix", T.data(), 9);
    ars_reference_euler_rate_matrix_dot(xi.data(), xi_dot.data(), Td.data());
    print("euler_rate_matrix_dot", Td.data(), 9, true);
    std::printf("}");
  }
  std::printf("]}\n");
  return 0;
}

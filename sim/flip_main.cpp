// ars-flip --out DIR: the flip of the reference model on the quaternion base (sim/flip.hpp),
// logged (DIR/flip.csv) and plotted (DIR/flip.png), with the Euler plant for comparison.
#include "reference.h"
#include "reference_quat.h"
#include "sim/flip.hpp"

#include <fmt/format.h>

#include <cstring>
#include <exception>
#include <numbers>

int main(int argc, char** argv) {
  if (argc != 3 || std::strcmp(argv[1], "--out") != 0) {
    fmt::print(stderr, "usage: ars-flip --out DIR\n");
    return 2;
  }
  try {
    const ars::sim::FlipResult r =
        ars::sim::run_flip(ars_reference_quat_kernels(), ars_reference_kernels(), {});
    fmt::print("{}\n", ars::sim::write_flip(r, argv[2]));
    const double deg = 180 / std::numbers::pi;
    fmt::print(
        "quaternion plant: {} to the end; turned {:.1f} deg about the pitch axis "
        "(body z down to {:.3f}); quaternion renormalisation <= {:.2e}; tilt at the end "
        "{:.2f} deg\n",
        r.ok ? "ran" : "FAILED before", r.max_turn * deg, r.min_up, r.drift, r.final_tilt * deg);
    if (r.euler_failed_at >= 0)
      fmt::print("Euler plant: failed at t = {:.3f} s, |pitch| up to {:.2f} deg\n",
                 r.euler_failed_at, r.euler_max_pitch * deg);
    else
      fmt::print("Euler plant: ran to the end, |pitch| up to {:.2f} deg\n",
                 r.euler_max_pitch * deg);
    return r.ok ? 0 : 1;
  } catch (const std::exception& e) {
    fmt::print(stderr, "ars-flip: error: {}\n", e.what());
    return 1;
  }
}

// `ars-tune JOB.yaml --out DIR [--quiet]`: the same as `ars tune` (sim/tune/cli.hpp).
#include "sim/campaign/engine.hpp"
#include "sim/tune/cli.hpp"

#include <fmt/format.h>

#include <string>

int main(int argc, char** argv) {
  if (const std::string problem = ars::campaign::launch_problem(); !problem.empty()) {
    fmt::print(stderr, "ars-tune: {}\n", problem);
    return 2;
  }
  const ars::campaign::MpiSession mpi(argc, argv);  // under mpirun or srun: every rank
  return ars::tune::tune_main(argc, argv);
}

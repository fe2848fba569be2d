// `ars-tune JOB.yaml --out DIR [--quiet]`: the same as `ars tune` (sim/tune/cli.hpp).
#include "sim/campaign/engine.hpp"
#include "sim/tune/cli.hpp"

int main(int argc, char** argv) {
  const ars::campaign::MpiSession mpi(argc, argv);  // under mpirun or srun: every rank
  return ars::tune::tune_main(argc, argv);
}

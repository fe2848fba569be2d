// `ars-tune JOB.yaml --out DIR [--quiet]`: the same as `ars tune` (sim/tune/cli.hpp).
#include "sim/tune/cli.hpp"

int main(int argc, char** argv) { return ars::tune::tune_main(argc, argv); }

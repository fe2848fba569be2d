// The gain-tuning command line, shared by `ars tune` and `ars-tune`.
#pragma once

namespace ars::tune {

// Runs one job from the command line: argv[0] is the command's name, then JOB.yaml --out DIR
// [--quiet]. Returns the exit status: 0 when the tuned gains hold (38) with the margin, 4 when
// the job is infeasible (the message names the form), 3 when the tuned gains do not hold (38)
// with the margin, 2 for bad usage or input (one line on stderr).
int tune_command(int argc, char** argv);

}  // namespace ars::tune

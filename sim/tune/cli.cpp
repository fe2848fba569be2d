// The gain-tuning command line, `ars tune` (and `ars-tune`): one tuning job.
//
//   ars tune JOB.yaml --out DIR [--quiet]
//
// Prints Ipopt's iteration log (stdout) and one progress line per iteration (stderr); writes
// DIR/gains.yaml, DIR/<scenario>_tuned.yaml, DIR/report.md, DIR/history.csv and DIR/*.png.
// Exit status: 0 when the tuned gains hold (38) with the margin, 4 when the job is infeasible
// (its bounds contradict (38): the message names the form), 3 when the tuned gains do not hold
// (38) with the margin, 2 for bad usage or input (one line on stderr).
#include "sim/tune/cli.hpp"

#include "sim/campaign/engine.hpp"
#include "sim/tune/job.hpp"
#include "sim/tune/report.hpp"
#include "sim/tune/tuner.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <string>

namespace {

constexpr const char* kUsage =
    "usage: ars tune JOB.yaml --out DIR [--quiet]   (or ars-tune JOB.yaml --out DIR)\n"
    "  tunes the controller's gains with Ipopt on the job's training runs under the stability\n"
    "  bound (38), evaluates them on the held-out seeds, and writes DIR/gains.yaml,\n"
    "  DIR/<scenario>_tuned.yaml, DIR/report.md, DIR/history.csv and DIR/*.png (jobs/*.yaml).\n";

}  // namespace

namespace ars::tune {

int tune_command(int argc, char** argv) {
  std::string job_path, out_dir;
  bool quiet = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc) out_dir = argv[++i];
    else if (a == "--quiet") quiet = true;
    else if (a == "--help" || a == "-h") {
      fmt::print("{}", kUsage);
      return 0;
    } else if (!a.empty() && a[0] != '-' && job_path.empty()) job_path = a;
    else {
      fmt::print(stderr, "ars tune: expected a job file and --out DIR, found '{}'\n{}", a, kUsage);
      return 2;
    }
  }
  if (job_path.empty() || out_dir.empty()) {
    fmt::print(stderr, "ars tune: expected a job file and --out DIR\n{}", kUsage);
    return 2;
  }
  try {
    // Under MPI every rank runs the same optimiser on the same costs (the evaluations spread over
    // the ranks, sim/campaign/engine.hpp); rank 0 alone prints and writes.
    const bool root = campaign::rank() == 0;
    ars::tune::Job job = ars::tune::load_job(job_path);
    if (quiet || !root) job.ipopt.print_level = 0;
    const ars::tune::JobResult r = ars::tune::run_job(job, quiet || !root ? nullptr : stderr);
    if (!root) return r.bound_holds ? 0 : 3;
    const std::string files = ars::tune::write_outputs(r, out_dir);
    fmt::print("ars-tune {}: held-out cost {:.5e} -> {:.5e} ({:+.1f}%) over {} runs ({} "
               "diverged with the tuned gains); (38) with "
               "margin {:.3g}: {} (slacks {:.4f}, {:.4f}, {:.4f}); Ipopt {} after {} iterations; "
               "job wall time {:.1f} s\n  outputs in {}: {}\n",
               job.name, r.held_out_start, r.held_out_tuned, -100 * r.reduction, r.held_out.size(),
               r.held_out_diverged_tuned, r.constraints.margin, r.bound_holds ? "holds" : "VIOLATED", r.tuning.slacks[0],
               r.tuning.slacks[1], r.tuning.slacks[2], r.tuning.status, r.tuning.iterations, r.wall,
               out_dir, files);
    return r.bound_holds ? 0 : 3;
  } catch (const ars::tune::InfeasibleError& e) {
    if (campaign::rank() != 0) return 4;
    fmt::print(stderr, "ars tune: {}: infeasible job: {}\n", job_path, e.what());
    return 4;
  } catch (const std::exception& e) {
    if (campaign::rank() != 0) return 2;
    fmt::print(stderr, "ars tune: {}\n", e.what());
    return 2;
  }
}

}  // namespace ars::tune

// The gain-tuning command line, `ars tune` (and `ars-tune`): one tuning job.
//
//   ars tune JOB.yaml --out DIR [--quiet]
//
// Prints Ipopt's iteration log (stdout) and one progress line per iteration (stderr); writes
// DIR/gains.yaml, DIR/<scenario>_tuned.yaml, DIR/report.md, DIR/history.csv and DIR/*.png.
// Exit status: 0 when the tuned gains hold (38) with the margin, 4 when the job is infeasible
// (its bounds contradict (38): the message names the form; or no point meets a time-domain
// specification: the message and the report name it), 3 when the tuned gains do not hold
// (38) with the margin, 2 for bad usage or input (one line on stderr, io/cli.hpp).
#include "io/cli.hpp"
#include "sim/tune/cli.hpp"

#include "sim/campaign/engine.hpp"
#include "sim/cli_options.hpp"
#include "sim/scenario.hpp"
#include "sim/tune/job.hpp"
#include "sim/tune/report.hpp"
#include "sim/tune/tuner.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <string>

namespace ars::tune {
namespace {

// The options of a tuning job, on `ars tune` and on `ars-tune`.
void add_options(CLI::App& app, TuneArgs& a) {
  app.add_option("JOB", a.job_path, "the tuning job (jobs/*.yaml)")->required()->type_name("FILE");
  app.add_option("--out", a.out_dir, "the output folder")->required()->type_name("DIR");
  app.add_flag("--quiet", a.quiet, "print nothing but errors and warnings (no Ipopt log)");
  ars::sim::add_library_dir_option(app, a.library_dirs);
}

constexpr const char* kDescription =
    "Tunes the controller's gains with Ipopt on the job's training runs under the stability\n"
    "bound (38), evaluates them on the held-out seeds, and writes DIR/gains.yaml,\n"
    "DIR/<scenario>_tuned.yaml, DIR/report.md, DIR/history.csv and DIR/*.png. Exit status 4:\n"
    "the job's bounds contradict (38), or a time-domain specification cannot be met; 3: the\n"
    "tuned gains do not hold (38) with the margin or the inner loop's rho <= 1.";

}  // namespace

CLI::App* add_tune(CLI::App& app, TuneArgs& args) {
  CLI::App* tune = app.add_subcommand("tune", kDescription);
  add_options(*tune, args);
  return tune;
}

int tune_main(int argc, char** argv) {
  CLI::App app(kDescription, "ars-tune");
  TuneArgs args;
  add_options(app, args);
  if (const int status = ars::io::parse(app, argc, argv); status >= 0) return status;
  return tune_command(args);
}

int tune_command(const TuneArgs& args) {
  const std::string& job_path = args.job_path;
  const std::string& out_dir = args.out_dir;
  const bool quiet = args.quiet;
  try {
    // Under MPI every rank runs the same optimiser on the same costs (the evaluations spread over
    // the ranks, sim/campaign/engine.hpp); rank 0 alone prints and writes.
    const bool root = campaign::rank() == 0;
    if (!args.library_dirs.empty()) sim::restrict_model_libraries(args.library_dirs);
    ars::tune::Job job = ars::tune::load_job(job_path);
    if (quiet || !root) job.ipopt.print_level = 0;
    const ars::tune::JobResult r = ars::tune::run_job(job, quiet || !root ? nullptr : stderr);
    const bool holds = r.bound_holds && r.inner_holds;
    if (!root) return !r.spec_unmet.empty() ? 4 : holds ? 0 : 3;
    const std::string files = ars::tune::write_outputs(r, out_dir);
    if (!r.spec_unmet.empty()) {
      // The report is written (it names the constraint too); the job failed its specification.
      fmt::print(stderr, "ars tune: {}: infeasible job: {} (report in {})\n", job_path,
                 r.spec_unmet, out_dir);
      return 4;
    }
    if (!quiet)
      fmt::print(
          "ars-tune {}: held-out cost {:.5e} -> {:.5e} ({:+.1f}%) over {} runs ({} "
          "diverged with the tuned gains); (38) with "
          "margin {:.3g}: {} (slacks {:.4f}, {:.4f}, {:.4f}); inner loop rho <= 1: {}; Ipopt {} "
          "after {} iterations; job wall time {:.1f} s\n  outputs in {}: {}\n",
          job.name, r.held_out_start, r.held_out_tuned, -100 * r.reduction, r.held_out.size(),
          r.held_out_diverged_tuned, r.constraints.margin, r.bound_holds ? "holds" : "VIOLATED",
          r.tuning.slacks[0], r.tuning.slacks[1], r.tuning.slacks[2],
          r.inner.cases.empty() ? "not a constraint"
          : r.inner_holds       ? fmt::format("holds ({:.6f})", r.tuning.inner_rho)
                                : fmt::format("VIOLATED ({:.6f})", r.tuning.inner_rho),
          r.tuning.wall_stop.empty()
              ? r.tuning.status
              : fmt::format("{} (ipopt.max_wall_time {})", r.tuning.status, r.tuning.wall_stop),
          r.tuning.iterations, r.wall, out_dir, files);
    return holds ? 0 : 3;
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

// ars campaign CAMPAIGN.yaml --out DIR [--jobs J] [--resume] [--quiet]
// ars campaign SCENARIO.yaml --seeds N --out DIR [--jobs J] [--resume] [--quiet]
//
// Exit status: 0 when every run is in and the outputs are written, 2 for bad usage or input
// (one line on stderr, before any run and before any output folder), 5 when runs are missing
// (named on stderr; resume with --resume).
#include "sim/campaign/cli.hpp"

#include "io/cli.hpp"
#include "sim/campaign/engine.hpp"
#include "sim/cli_options.hpp"
#include "sim/scenario.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <unistd.h>

namespace ars::campaign {

namespace {

constexpr const char* kDescription =
    "Runs a campaign: a campaign file's scenario over its seeds and sweep points, judged by its\n"
    "criterion (docs/campaigns.md), or a scenario over seeds 1..N (--seeds), on J threads per\n"
    "process and, under mpirun or srun, over every rank. Writes DIR/runs.csv, DIR/summary.json\n"
    "(success rate with its 95% Wilson interval and metric quantiles per sweep point), the\n"
    "plots, and DIR/journal.tsv (one line per finished run); --resume keeps the journal's runs\n"
    "and runs only the missing ones. Exit status 5: runs are missing (named on stderr).";

}  // namespace

void print_result(const Campaign& c, const Result& r, const std::string& dir) {
  const auto [lo, hi] = wilson_interval(r.passed, r.runs.size());
  fmt::print(
      "ars campaign {}: {} of {} runs pass ({:.0f}%, 95% Wilson interval [{:.0f}%, "
      "{:.0f}%]); criterion: {}\n",
      r.name, r.passed, r.runs.size(), 100 * r.share, 100 * lo, 100 * hi, c.criterion.text());
  const size_t ran = r.runs.size() - r.resumed;
  fmt::print("  {} runs ({} from the journal) on {} rank(s) x {} thread(s) in {:.1f} s wall{}\n",
             ran, r.resumed, r.ranks, r.threads, r.wall_seconds,
             r.wall_seconds > 0 && ran > 0
                 ? fmt::format(", {:.3f} runs per core-second",
                               ran / (r.wall_seconds * r.ranks * r.threads))
                 : "");
  if (r.local_runs > 0 && ran > 0) {
    // Per run: the simulation against everything else rank 0 spent on it.
    const double per_run = r.simulation_seconds / r.local_runs;
    const double other = (r.setup_seconds + r.journal_seconds + r.output_seconds) / ran;
    fmt::print(
        "  per run: simulation {:.3f} s (rank 0's threads); setup, journal and outputs "
        "{:.4f} s ({:.2f}% of a run: setup {:.3f} s, journal {:.3f} s, outputs and plots "
        "{:.3f} s in all)\n",
        per_run, other, 100 * other / per_run, r.setup_seconds, r.journal_seconds,
        r.output_seconds);
  }
  if (c.axes.empty() && r.runs.size() <= 50 && !c.criterion.conditions.empty()) {
    const std::string& m = c.criterion.conditions.front().metric;
    for (size_t i = 0; i < r.runs.size(); ++i)
      fmt::print("    seed {:3d}: {} {:.4g} {}{}\n", r.runs[i].seed, m, r.value(i, m),
                 r.runs[i].passed ? "pass" : "FAIL", r.runs[i].diverged ? " (diverged)" : "");
  }
  fmt::print("  {}\n  outputs in {}\n", r.plot_message, dir);
}

CLI::App* add_campaign(CLI::App& app, CampaignArgs& a) {
  CLI::App* c = app.add_subcommand("campaign", kDescription);
  c->add_option("FILE", a.file, "a campaign file (campaigns/*.yaml) or a scenario file")
      ->required()
      ->type_name("FILE");
  c->add_option("--out", a.out_dir, "the output folder")->required()->type_name("DIR");
  c->add_option("--seeds", a.seeds, "with a scenario file: seeds 1..N (default 20)")
      ->check(ars::io::positive_integer())
      ->type_name("N");
  c->add_option("--jobs", a.jobs, "threads per process (default: one per core)")
      ->check(ars::io::positive_integer())
      ->type_name("J");
  c->add_flag("--resume", a.resume, "keep the runs of DIR/journal.tsv, run the missing ones");
  c->add_flag("--quiet", a.quiet, "print nothing but errors and warnings");
  ars::sim::add_library_dir_option(*c, a.library_dirs);
  return c;
}

int campaign_command(const CampaignArgs& args) {
  const bool root = rank() == 0;
  const std::string &file = args.file, &out_dir = args.out_dir;
  const int seeds = args.seeds, jobs = args.jobs;
  const bool quiet = args.quiet, resume = args.resume;
  try {
    if (!args.library_dirs.empty()) sim::restrict_model_libraries(args.library_dirs);
    const auto parse_start = std::chrono::steady_clock::now();
    Campaign c;
    if (is_campaign_file(file)) {
      if (seeds)
        throw CampaignError(
            fmt::format("--seeds: expected none with a campaign file ({} "
                        "states its seeds), found {}",
                        file, seeds));
      c = load_campaign(file);
    } else {
      c = seeds_campaign(sim::load_scenario(file), seeds ? seeds : 20);
    }
    const double parse_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - parse_start).count();
    const bool tty = isatty(fileno(stderr));
    Options options;
    options.out = out_dir;
    options.threads = jobs;
    options.resume = resume;
    options.missing = [&](const std::vector<size_t>& runs) {
      std::string list;
      for (size_t k = 0; k < runs.size() && k < 50; ++k)
        list += fmt::format("{}{}", k ? ", " : "", runs[k]);
      fmt::print(stderr,
                 "ars campaign {}: resuming: {} of {} runs in {}/journal.tsv; missing {}{}{}\n",
                 c.name, c.runs() - runs.size(), c.runs(), out_dir, runs.size() ? "runs " : "none",
                 list, runs.size() > 50 ? ", ..." : "");
    };
    options.progress = [&](size_t done, size_t total) {
      if (!quiet)
        fmt::print(stderr, "{}ars campaign {}: {} / {} runs done{}", tty ? "\r" : "", c.name, done,
                   total, tty && done < total ? "" : "\n");
    };
    Result r = run(c, options);
    r.setup_seconds += parse_seconds;  // reading the campaign file and every sweep point
    if (!root) return 0;
    if (resume && !quiet)
      fmt::print(stderr, "ars campaign {}: resumed with {} of {} runs from {}/journal.tsv\n",
                 c.name, r.resumed, c.runs(), out_dir);
    if (!r.complete) {
      std::string list;
      for (size_t i = 0; i < r.missing.size() && i < 50; ++i)
        list += fmt::format("{}{}", i ? ", " : "", r.missing[i]);
      fmt::print(stderr,
                 "ars campaign {}: {} of {} runs missing (runs {}{}); no statistics "
                 "written; run again with --resume\n",
                 c.name, r.missing.size(), c.runs(), list, r.missing.size() > 50 ? ", ..." : "");
      return 5;
    }
    if (!quiet) print_result(c, r, out_dir);
    return 0;
  } catch (const std::exception& e) {
    if (root) fmt::print(stderr, "ars campaign: {}\n", e.what());
    return 2;
  }
}

}  // namespace ars::campaign

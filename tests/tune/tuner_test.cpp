// A whole job end to end on short runs: the workspace bound, a few Ipopt iterations on real
// simulations, the held-out evaluation, and every output file (the tuned scenario reads back
// with the tuned gains). Runs of 1.5 s keep it to a few seconds.
#include "sim/tune/tuner.hpp"

#include "sim/tune/report.hpp"
#include "support/command.hpp"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

using namespace ars::tune;
using Catch::Matchers::Contains;

TEST_CASE("a short job tunes, holds (38), and writes every output", "[tuner]") {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(ARS_BINARY_DIR) / "tests" / "tune_job_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const Job job =
      load_job(ars::test::write_short_fig3_job(dir,
                                               "ipopt: {max_iter: 3, print_level: 0}\n"
                                               "gradient: {scheme: forward, threads: 2}\n")
                   .string());
  const JobResult r = run_job(job, nullptr);
  CHECK(r.bound_holds);
  CHECK(r.constraints.hold(r.tuning.gains.outer));
  CHECK(r.workspace.beta > 0);
  // The scenario's 150 g grasp is in the workspace: the bound covers every payload the scenario
  // can carry, and it is the worst case.
  CHECK(r.workspace.payload_beta == 0.15);
  CHECK(r.tuning.cost <= r.tuning.start_cost);
  REQUIRE(r.held_out.size() == 1);
  CHECK(r.held_out[0].seed == 101);
  CHECK(std::isfinite(r.held_out_start));
  // The inner loop's cutting-plane rounds: the last search ran at the result, and the verdict
  // agrees with a fresh search there.
  REQUIRE_FALSE(r.inner_rounds.empty());
  const double fresh =
      job_inner_stability(job, {{"fresh", r.tuning.gains.inner}}).worst(r.tuning.gains.inner);
  CHECK(r.inner_search_worst == fresh);
  CHECK(r.inner_holds == (fresh <= 1 && r.inner.hold(r.tuning.gains.inner)));

  const std::string files = write_outputs(r, (dir / "out").string());
  CHECK_THAT(files, Contains("gains.yaml"));
  for (const char* f :
       {"gains.yaml", "fig3_velocity_robust_tuned.yaml", "report.md", "history.csv"})
    CHECK(fs::exists(dir / "out" / f));
  const ars::sim::Scenario tuned =
      ars::sim::load_scenario((dir / "out" / "fig3_velocity_robust_tuned.yaml").string());
  CHECK(tuned.gains.outer.k1 == r.tuning.gains.outer.k1);
  CHECK(tuned.gains.inner.K_r(7) == r.tuning.gains.inner.K_r(7));
  CHECK(tuned.duration == 1.5);
}

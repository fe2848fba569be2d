// The Fig. 3 job's inner-loop cases found before the solve (inner_stability.probes), and the
// gradient check at the result (gradient.check) against an independent finer reference.
#include "sim/tune/objective.hpp"
#include "sim/tune/report.hpp"
#include "sim/tune/tuner.hpp"
#include "support/command.hpp"
#include "support/job_errors.hpp"
#include "tune/per_joint_fig3_job.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

using namespace ars::tune;
using Catch::Matchers::Contains;

namespace {

// The shipped job's result of 2026-12-17 (last session's timed run): its 12 cases held rho <= 1
// there, and the search at the result found 1.353.
ars::runtime::InnerGains earlier_result(const Job& job) {
  ars::runtime::InnerGains g = job.start.inner;
  const double K[5] = {845.3766971206422, 420.9948798940525, 708.524918719167, 1080.3052354131855,
                       1425.5596403732088};
  const double a[5] = {10219.837090970264, 96448.99453263759, 87378.26991125112, 99864.58808433694,
                       99836.79766213453};
  for (int i = 0; i < 5; ++i) g.K_r(3 + i) = K[i], g.alpha_r(3 + i) = a[i];
  return g;
}

}  // namespace

TEST_CASE("the probes find before the solve the worst case that the start's probes missed",
          "[inner][tuner]") {
  Job job = per_joint_fig3_job();
  REQUIRE(job.inner_probes > 0);
  const ars::runtime::InnerGains at = earlier_result(job);
  const double searched = job_inner_stability(job, {{"at", at}}).worst(at);
  CHECK(searched > 1.3);
  // With the probes (random gain sets in the box and the warm start) the constraint's own cases
  // already break at those gains, by about as much as the search at them finds.
  const InnerStability with = job_inner_stability(job);
  CHECK(with.worst(at) > 1);
  CHECK(with.worst(at) >= 0.99 * searched);
  // The three probes alone (the start, the upper bounds, the integral's corner) held there.
  job.inner_probes = 0;
  job.initial.reset();
  const InnerStability without = job_inner_stability(job);
  CHECK(without.worst(at) <= 1);
  CHECK(without.cases.size() < with.cases.size());
}

TEST_CASE("inner_stability.probes and gradient.check parse, bad values are one line", "[job]") {
  const std::string head = "name: t\nscenarios: [" ARS_SOURCE_DIR
                           "/scenarios/fig3_velocity_robust.yaml]\n"
                           "training: {seeds: [1, 2]}\nheld_out: {seeds: [3]}\n"
                           "vary: {\"K_r[7]\": [100, 1200]}\n";
  const Job j =
      parse_job(head + "inner_stability: {probes: 7}\ngradient: {check: true}\n", "j.yaml");
  CHECK(j.inner_probes == 7);
  CHECK(j.gradient.check);
  CHECK_FALSE(parse_job(head, "j.yaml").gradient.check);
  CHECK(ars::test::error_of(head + "inner_stability: {probes: -1}\n") ==
        "j.yaml:6: inner_stability.probes: expected an integer in [0, 1000], found -1");
  CHECK_THAT(ars::test::error_of(head + "gradient: {check: 3}\n"),
             Contains("j.yaml:6: gradient.check: expected"));
}

TEST_CASE("the gradient check at the result agrees with a Richardson reference", "[tuner]") {
  namespace fs = std::filesystem;
  const fs::path dir = ars::test::fresh_folder(fs::path(ARS_BINARY_DIR) / "tests", "tune_check");
  ars::test::write_short_scenario(dir / "short.yaml", "fig3_velocity_robust", "1.5",
                                  {{"{time: 9,", "{time: 1,"}, {"transient: 2", "transient: 0.5"}});
  std::ofstream(dir / "job.yaml") << "name: short\n"
                                     "scenarios: [short.yaml]\n"
                                     "training: {seeds: [11, 13]}\n"
                                     "held_out: {seeds: [101]}\n"
                                     "cost: {transient: 0.5}\n"
                                     "vary:\n  k1: [1, 10]\n  alpha1: [1, 100]\n"
                                     "stability: {margin: 0.1, samples: 16}\n"
                                     "ipopt: {max_iter: 1, print_level: 0}\n"
                                     "gradient: {scheme: forward, threads: 2, check: true}\n";
  const Job job = load_job((dir / "job.yaml").string());
  const JobResult r = run_job(job, nullptr);
  REQUIRE(r.gradient_forward.size() == 2);
  REQUIRE(r.gradient_central.size() == 2);

  // The reference: Richardson's extrapolation of central differences at h/2 and h/4, from an
  // objective of its own on the same training runs.
  TrackingObjective f(training_runs(job), job.cost_transient, 2);
  const double h = job.gradient.step, scale = 1 / r.tuning.start_cost;
  for (size_t i = 0; i < 2; ++i) {
    auto central = [&](double step) {
      GainSet p = r.tuning.gains, m = r.tuning.gains;
      const GainVariable& v = job.variables[i];
      v.set(p, v.get(r.tuning.gains) * std::exp(step));
      v.set(m, v.get(r.tuning.gains) * std::exp(-step));
      const std::vector<double> c = f({p, m});
      return scale * (c[0] - c[1]) / (2 * step);
    };
    const double ref = (4 * central(h / 4) - central(h / 2)) / 3;
    INFO("variable " << job.variables[i].name() << ": forward " << r.gradient_forward[i]
                     << ", central " << r.gradient_central[i] << ", reference " << ref);
    REQUIRE(std::abs(ref) > 0);
    CHECK(std::abs(r.gradient_central[i] - ref) <= 1e-3 * std::abs(ref));
    // The forward difference is the coarser of the two: its error is the check's point.
    CHECK(std::abs(r.gradient_forward[i] - ref) >= std::abs(r.gradient_central[i] - ref));
  }
  write_outputs(r, (dir / "out").string());
  CHECK_THAT(ars::test::slurp(dir / "out" / "report.md"),
             Contains("forward differences against central ones"));
}

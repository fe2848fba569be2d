// Time-domain specifications (sim/tune/specs.hpp): their samples against the run's own metrics
// (sim/metrics.hpp, an independent reading of the same log: peak joint rate, rotor demand,
// recovery time, peak error), the KS envelope against the direct formula over every sample, the
// job file's one-line errors, and a specification no gains can meet ending the job with exit 4
// and a report naming it.
#include "sim/tune/specs.hpp"

#include "sim/metrics.hpp"
#include "sim/physical_limits.hpp"
#include "sim/tune/cli.hpp"
#include "sim/tune/job.hpp"
#include "support/command.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

using namespace ars::tune;
using Catch::Matchers::Contains;

namespace {

namespace fs = std::filesystem;

// A 3 s copy of the Fig. 3 scenario, the grasp at 1 s, the transient 0.5 s and the recovery
// band 20% of the amplitude (which v_z is back within before the end).
fs::path short_scenario(const fs::path& dir) {
  const fs::path p = dir / "short.yaml";
  ars::test::write_short_scenario(p, "fig3_velocity_robust", "3",
                                  {{"{time: 9,", "{time: 1,"},
                                   {"transient: 2", "transient: 0.5"},
                                   {"tolerance: 0.02", "tolerance: 0.2"}});
  return p;
}

Spec make(Spec::Kind kind, const std::string& channel = "") {
  Spec s;
  s.kind = kind;
  s.channel = channel;
  return s;
}

}  // namespace

TEST_CASE("specification samples agree with the run's metrics", "[specs]") {
  const fs::path dir = ars::test::fresh_folder(fs::path(ARS_BINARY_DIR) / "tests", "specs_test");
  ars::sim::Scenario sc = ars::sim::load_scenario(short_scenario(dir).string());
  sc.seed = 11;
  ars::sim::Simulation sim(sc);
  sim.run();
  REQUIRE_FALSE(sim.outcome().diverged);
  const ars::sim::Summary summary = ars::sim::compute_summary(sim);

  std::vector<Spec> specs = {make(Spec::Kind::joint_velocity), make(Spec::Kind::rotor_thrust),
                             make(Spec::Kind::overshoot, "v_z"), make(Spec::Kind::recovery, "v_z")};
  specs[2].limit = 0.5;
  // The recovery window from the metrics' own recovery time: just after it every sample holds,
  // just before it one does not.
  const ars::sim::ChannelEventMetrics* vz = nullptr;
  for (const auto& c : summary.events.at(0).channels)
    if (c.name == "v_z") vz = &c;
  REQUIRE(vz);
  REQUIRE(vz->recovery_time > 0.05);
  REQUIRE(vz->recovered);
  Spec late = specs[3], early = specs[3];
  late.within = vz->recovery_time + 0.002;
  early.within = vz->recovery_time - 0.002;
  specs[3] = late;
  specs.push_back(early);
  specs.back().channel = "v_z";
  const std::vector<SpecSample> s = spec_samples(specs, sim, sc.metrics.transient);
  REQUIRE(s.size() == specs.size());

  // Joint rates: max (q_dot / v)^2 is the square of the metrics' peak rate ratio.
  double peak = 0;
  for (const auto& j : summary.limits.joints)
    if (std::isfinite(j.peak_rate_ratio)) peak = std::max(peak, j.peak_rate_ratio);
  CHECK(s[0].max == Approx(peak * peak).epsilon(1e-12));
  // Rotors: max ((f - F/2) / (F/2))^2 over the metrics' smallest and largest demand.
  const double F = summary.limits.max_thrust;
  double rotor = 0;
  for (const auto& r : summary.limits.rotors)
    for (double f : {r.min_demand, r.max_demand})
      rotor = std::max(rotor, std::pow((f - F / 2) / (F / 2), 2));
  CHECK(s[1].max == Approx(rotor).epsilon(1e-12));
  // The peak error after the transient: the channel's max_abs.
  double max_abs = -1;
  for (const auto& c : summary.channels)
    if (c.name == "v_z") max_abs = c.max_abs;
  CHECK(std::sqrt(s[2].max) * 0.5 * sc.references.v_W[2].amplitude ==
        Approx(max_abs).epsilon(1e-12));
  CHECK(s[3].max <= 1);
  CHECK(s[4].max > 1);
  // Each run's KS sum counts its samples near the maximum: at least the maximum's own 1.
  for (const SpecSample& x : s) CHECK(x.sum >= 1);
}

TEST_CASE("the KS envelope of several runs is the direct formula over all samples", "[specs]") {
  // Two runs' samples, accumulated per run as (max, sum exp(rho (x - max))).
  const std::vector<std::vector<double>> runs = {{0.5, 0.9, 0.3}, {0.95, 0.2}};
  for (double rho : {1.0, 20.0, 100.0}) {
    std::vector<SpecSample> per;
    double direct = 0, top = 0;
    size_t n = 0;
    for (const auto& r : runs) {
      SpecSample s;
      s.max = *std::max_element(r.begin(), r.end());
      for (double x : r) s.sum += std::exp(rho * (x - s.max)), direct += std::exp(rho * x), ++n;
      top = std::max(top, s.max);
      per.push_back(s);
    }
    direct = std::log(direct) / rho;
    const double ks = spec_envelope(per, rho);
    CHECK(ks == Approx(direct).epsilon(1e-12));
    CHECK(ks >= top);
    CHECK(ks <= top + std::log(static_cast<double>(n)) / rho + 1e-12);
    CHECK(spec_maximum(per) == 0.95);
  }
  // A diverged run makes the envelope NaN: the optimiser's evaluation error.
  CHECK(std::isnan(spec_envelope({{0.5, 1}, {std::nan(""), 0}}, 10)));
}

TEST_CASE("specification errors in a job are one line", "[specs]") {
  const std::string scenario = ARS_SOURCE_DIR "/scenarios/fig3_velocity_robust.yaml";
  auto error_of = [&](const std::string& specs) {
    try {
      parse_job("name: t\nscenarios: [" + scenario +
                    "]\ntraining: {seeds: [1, 2], duration: 10}\nheld_out: {seeds: [3]}\n"
                    "vary: {k1: [1, 10]}\nspecs:\n" +
                    specs,
                "j.yaml");
    } catch (const JobError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  CHECK(error_of("  - {kind: settling, channel: v_z}\n") ==
        "j.yaml:7: specs[0].kind: expected recovery, overshoot, joint_position, joint_velocity "
        "or rotor_thrust, found 'settling'");
  CHECK(error_of("  - {kind: recovery, channel: v_q}\n") ==
        "j.yaml:7: specs[0].channel: expected v_x, v_y, v_z, omega_z or qdot_1..qdot_5, found "
        "'v_q'");
  // The grasp at 9 s plus 3 s does not fit in 10 s training runs.
  CHECK_THAT(error_of("  - {kind: recovery, channel: v_z}\n"),
             Contains("expected a recovery window inside the training runs, found the window "
                      "after the event at 9 s + 3 s does not fit in the runs' 10 s"));
  CHECK(error_of("  - {kind: joint_velocity, margin: 0.1, limit: 2}\n") ==
        "j.yaml:7: specs[0].limit: expected no limit for a joint_velocity specification, found "
        "2");
  CHECK(error_of("  - {kind: overshoot, channel: v_z}\n") ==
        "j.yaml:7: specs[0].limit: expected a fraction of the amplitude (required), found none");
  CHECK(error_of("  - {kind: rotor_thrust, margin: 0.05}\n") == "(no error)");
}

TEST_CASE("a specification no gains can meet ends the job with exit 4 naming it", "[specs]") {
  const fs::path dir = ars::test::fresh_folder(fs::path(ARS_BINARY_DIR) / "tests", "specs_exit4");
  short_scenario(dir);
  // v_z back within 1e-4 of its amplitude (0.05 mm/s) 0.1 s after a 150 g grasp: the bounds of
  // k1 allow nothing close (the dip alone is centimetres per second).
  std::ofstream(dir / "job.yaml") << "name: impossible\n"
                                     "scenarios: [short.yaml]\n"
                                     "training: {seeds: [11]}\n"
                                     "held_out: {seeds: [101]}\n"
                                     "cost: {transient: 0.5}\n"
                                     "specs:\n"
                                     "  - {kind: recovery, channel: v_z, tolerance: 1e-4, "
                                     "within: 0.1}\n"
                                     "vary: {k1: [1, 10]}\n"
                                     "stability: {samples: 16}\n"
                                     "ipopt: {max_iter: 4, print_level: 0}\n"
                                     "gradient: {scheme: forward, threads: 2}\n";
  TuneArgs args;
  args.job_path = (dir / "job.yaml").string();
  args.out_dir = (dir / "out").string();
  args.quiet = true;
  CHECK(tune_command(args) == 4);
  const std::string report = ars::test::slurp(dir / "out" / "report.md");
  CHECK_THAT(report, Contains("**Not met**: specification 'recovery v_z' cannot be met"));
  CHECK_THAT(report, Contains("| recovery v_z |"));
}

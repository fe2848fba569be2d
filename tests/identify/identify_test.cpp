// ars identify: the base parameters of the excitation run against the plant's own values (the
// kernels' base_parameters of the plant's theta, which the estimate never reads), a wrong
// parameter set flagged, and the bad inputs (missing columns, too little excitation).
#include "sim/identify/identify.hpp"
#include "sim/scenario.hpp"
#include "sim/simulation.hpp"
#include "support/command.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>

namespace fs = std::filesystem;
using namespace ars;

namespace {

// The chi-squared 99.9% quantile for 45 degrees of freedom (Wilson-Hilferty: 80.2).
constexpr double kChi2_999_45 = 80.1;

const ars_kernels* reference() { return sim::find_model("reference"); }

sim::Simulation& excitation_run() {
  static sim::Simulation sim = [] {
    sim::Simulation s(
        sim::load_scenario(ARS_SOURCE_DIR "/scenarios/identification_excitation.yaml"));
    s.run();
    return s;
  }();
  return sim;
}

identify::Estimate estimate(bool measured) {
  const ars_kernels* k = reference();
  REQUIRE(k->num_base_params == 45);
  identify::Options o;
  o.measured = measured;
  std::vector<std::string> cols = identify::needed_columns(k->num_joints, measured);
  cols.push_back("payload_true");
  return identify::identify(identify::table_of(excitation_run().log(), cols, "(excitation)"), k, o);
}

}  // namespace

TEST_CASE("the excitation run's base parameters lie within 3 sigma of the plant's", "[identify]") {
  REQUIRE_FALSE(excitation_run().outcome().diverged);
  {
    // The sensors' noisy states (the plant's true ones: docs/identification.md).
    const identify::Estimate e = estimate(true);
    INFO("chi2 " << e.chi2(e.truth) << ", outside " << e.outside_3sigma(e.truth));
    REQUIRE(e.has_truth);
    CHECK(e.payload == 0);
    // The truth is the plant's: the total mass is the sum of the description's masses.
    Eigen::VectorXd theta(reference()->num_params);
    reference()->default_parameters(theta.data());
    double mass = 0;
    for (int b = 0; b < reference()->params.num_bodies; ++b)
      mass += theta(ars_body_parameter(&reference()->params, b, ARS_BODY_M));
    CHECK(e.truth(0) == Approx(mass).epsilon(1e-12));
    CHECK(std::abs(e.theta_b(0) - mass) < 3 * e.sigma(0));
    // Every parameter: the chi-squared of the whole vector below its 99.9% quantile, which an
    // estimate with a bias beyond its covariance exceeds, and at most one of the 45 outside
    // 3 sigma (0.12 expected).
    CHECK(e.chi2(e.truth) < kChi2_999_45);
    CHECK(e.outside_3sigma(e.truth) <= 1);
    CHECK((e.sigma.array() > 0).all());
  }
}

TEST_CASE("a wrong parameter set is flagged: link 3 10% heavier, link 5's CoM 1 cm off",
          "[identify]") {
  const ars_kernels* k = reference();
  const identify::Estimate e = estimate(true);
  Eigen::VectorXd theta(k->num_params);
  k->default_parameters(theta.data());
  for (int wrong = 0; wrong < 2; ++wrong) {
    Eigen::VectorXd th = theta;
    if (wrong == 0)
      th(ars_body_parameter(&k->params, 3, ARS_BODY_M)) *= 1.1;
    else
      th(ars_body_parameter(&k->params, 5, ARS_BODY_MCX)) +=
          0.01 * th(ars_body_parameter(&k->params, 5, ARS_BODY_M));
    Eigen::VectorXd tb(k->num_base_params);
    k->base_parameters(th.data(), tb.data());
    INFO("wrong set " << wrong << ": chi2 " << e.chi2(tb));
    CHECK(e.outside_3sigma(tb) >= 1);
    CHECK(e.chi2(tb) > 10 * kChi2_999_45);
  }
}

TEST_CASE("too little excitation: a hover log is rank-deficient, named in one line", "[identify]") {
  sim::Scenario s = sim::load_scenario(ARS_SOURCE_DIR "/scenarios/identification_excitation.yaml");
  s.duration = 12;
  s.noise = {};
  s.model_error = 0;
  s.references = sim::References{};
  s.references.q_dot.assign(5, sim::Sinusoid{});
  sim::Simulation sim(s);
  sim.run();
  const ars_kernels* k = reference();
  try {
    identify::identify(identify::table_of(sim.log(), identify::needed_columns(5, true), "hover"), k,
                       identify::Options{});
    FAIL("no error");
  } catch (const identify::IdentifyError& err) {
    const std::string m = err.what();
    CHECK_THAT(m, Catch::StartsWith("hover: too little excitation: the regressor stack is "
                                    "rank-deficient"));
    CHECK(m.find('\n') == std::string::npos);
  }
}

TEST_CASE("ars identify: outputs, and bad logs are one line with exit status 2",
          "[identify][cli]") {
  const fs::path d = test::fresh_folder(fs::path(ARS_BINARY_DIR) / "test-identify", "cli");
  const std::string ars =
      std::string("cd '").append(d.string()).append("' && ").append(ARS_BINARY_DIR "/bin/ars");
  // A log without the needed columns.
  std::ofstream(d / "bad.csv") << "# a log\nt [s],roll [rad]\n0,0\n0.001,0\n";
  test::CommandResult r = test::run_command(ars + " identify bad.csv --out out", d);
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Catch::StartsWith("ars identify: bad.csv: expected the columns identification "
                                      "needs, found none named roll_meas, pitch_meas"));
  CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  CHECK_FALSE(fs::exists(d / "out"));
  // A short excitation run: the estimate with the manifest's names, atomically written.
  test::write_short_scenario(d / "s.yaml", "identification_excitation", "20");
  r = test::run_command(ars + " sim s.yaml --out run --no-plots --quiet", d);
  REQUIRE(r.status == 0);
  r = test::run_command(ars + " identify run/log.csv --out id --no-plots", d);
  CHECK(r.status == 0);
  CHECK_THAT(r.out, Catch::Contains("45 base parameters of 'reference'"));
  const std::string json = test::slurp(d / "id" / "identification.json");
  CHECK_THAT(json, Catch::Contains("\"name\": \"base.m + link1.m + link2.m + link3.m + link4.m + "
                                   "link5.m + payload.m\""));
  CHECK_THAT(json, Catch::Contains("\"outside_3sigma\""));
  for (const auto& e : fs::directory_iterator(d / "id"))
    CHECK(e.path().filename().string().find(".tmp") == std::string::npos);
  // A window without excitation: one line, exit 2.
  r = test::run_command(ars + " identify run/log.csv --out id2 --from 0 --to 0.5", d);
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Catch::StartsWith("ars identify: run/log.csv: too few samples"));
}

// Tuning jobs that cannot be tuned as written: a start that diverges is named like ars sim names
// a divergence, a training duration longer than a scenario is refused, equal bounds are
// refused.
#include "sim/tune/job.hpp"
#include "sim/tune/tuner.hpp"

#include "support/job_errors.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>

using namespace ars::tune;
using ars::test::error_of;
using Catch::Matchers::Contains;

namespace {

const std::string kScenario = ARS_SOURCE_DIR "/scenarios/fig3_velocity_robust.yaml";

}  // namespace

TEST_CASE("hardening 15: equal bounds and a training longer than its scenario are refused",
          "[job][hardening]") {
  const std::string head = "name: t\nscenarios: [" + kScenario + "]\n";
  CHECK(
      error_of(head + "training: {seeds: [1, 2]}\nheld_out: {seeds: [3]}\nvary: {k1: [3, 3]}\n") ==
      "j.yaml:5: vary.k1: expected bounds 0 < lower < upper (the tuner works on log(gain); a "
      "gain held fixed is set in the scenario's gains, not in vary), found [3, 3]");
  // Fig. 3 lasts 50 s.
  CHECK(error_of(head + "training: {seeds: [1, 2], duration: 60}\nheld_out: {seeds: [3]}\n"
                        "vary: {k1: [1, 10]}\n") ==
        "j.yaml:3: training.duration: expected a duration <= 50 s (the duration of scenario "
        "'fig3_velocity_robust': training runs are shortened, never lengthened), found 60");
  CHECK(error_of(head + "training: {seeds: [1, 2], duration: 50}\nheld_out: {seeds: [3]}\n"
                        "vary: {k1: [1, 10]}\n") == "(no error)");
}

TEST_CASE("hardening 15: starting gains that diverge name the run, the time and the cause",
          "[tuner][hardening]") {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(ARS_BINARY_DIR) / "test-tune-hardening";
  fs::remove_all(dir);
  fs::create_directories(dir);
  // A reference the controller cannot follow within a 0.2 rad tilt: it diverges in seconds.
  std::ofstream(dir / "d.yaml") << "name: d\nduration: 5\nreferences:\n  v_x: {offset: 4}\n"
                                   "limits: {max_tilt: 0.2}\n";
  std::ofstream(dir / "job.yaml") << "name: j\nscenarios: [d.yaml]\n"
                                     "training: {seeds: [7, 8]}\nheld_out: {seeds: [9]}\n"
                                     "vary: {k1: [1, 10]}\n"
                                     "stability: {samples: 4}\n";
  const Job job = load_job((dir / "job.yaml").string());
  try {
    run_job(job, nullptr);
    FAIL("run_job accepted starting gains that diverge");
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    CHECK_THAT(what, Contains((dir / "job.yaml").string() +
                              ": the starting gains fail on training run 1 of 2 (scenario 'd', "
                              "seed 7): diverged at t = "));
    CHECK_THAT(what, Contains("|pitch| beyond the limit"));
    CHECK(std::count(what.begin(), what.end(), '\n') == 0);
  }
}

// The 1 kHz loop never allocates: plant, sensors, controller and the log row, also when the log
// goes to disk as the run goes (its rows in a mapped file, log.csv written in blocks). Global
// operator new is replaced in this test binary and counts while a flag is set.
#include "helpers.hpp"
#include "sim/scenario.hpp"
#include "sim/output.hpp"
#include "sim/simulation.hpp"

#include "support/count_allocations.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

using ars::test::allocations;
using ars::test::counting;

namespace {

// What the loop allocated from its second step to the run's end (the first row, checked against
// the columns, is taken before counting).
struct CountedRun {
  long steps = 0;
  long allocations = 0;
};
CountedRun count_allocations_to_end(ars::sim::Simulation& sim) {
  REQUIRE(sim.step());
  allocations = 0;
  counting = true;
  CountedRun run;
  while (sim.step()) ++run.steps;
  counting = false;
  run.allocations = allocations;
  return run;
}

}  // namespace

TEST_CASE("5000 closed-loop steps (with noise, model error, an event, the log) allocate nothing",
          "[simulation][allocation]") {
  ars::sim::Scenario s = ars::sim::testing::moving(5);
  s.noise.velocity = 0.05;
  s.noise.angular_velocity = 0.08;
  s.model_error = 0.3;
  s.events.push_back({1.0, 0.15});
  ars::sim::Simulation sim(s);
  counting = true;  // the counter counts
  ::operator delete(::operator new(16));
  counting = false;
  REQUIRE(allocations == 1);
  const CountedRun run = count_allocations_to_end(sim);
  CHECK(run.steps > 4990);
  CHECK(run.allocations == 0);
  CHECK_FALSE(sim.outcome().diverged);
}

TEST_CASE("the loop writing log.csv as it goes (20 blocks of rows to disk) allocates nothing",
          "[simulation][allocation][log_file]") {
  const std::filesystem::path dir =
      std::filesystem::path(ARS_BINARY_DIR) / "tests" / "allocation_log_file";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  ars::sim::Scenario s = ars::sim::testing::moving(5);
  s.noise.velocity = 0.05;
  s.model_error = 0.3;
  s.events.push_back({1.0, 0.15});
  ars::sim::Simulation sim(s, dir.string());
  REQUIRE(sim.log_file() != nullptr);
  const auto file_size = [&] { return std::filesystem::file_size(dir / "log.csv.partial"); };
  const auto header = file_size();
  const CountedRun run = count_allocations_to_end(sim);
  CHECK(run.steps > 4990);
  CHECK(run.allocations == 0);
  CHECK_FALSE(sim.outcome().diverged);
  CHECK_FALSE(sim.outcome().log_failed);
  // The blocks went to the file while the loop ran: all rows but the last block's remainder.
  const std::size_t rows = sim.log().rows(), block = ars::sim::Simulation::kLogBlockRows;
  CHECK(sim.log_file()->rows_written() == rows / block * block);
  CHECK(file_size() > header + 19 * block * sim.log().columns().size() * 2);
  sim.finish_log();
  CHECK_FALSE(std::filesystem::exists(dir / "log.csv.partial"));
  // log.csv is the whole run's text, as csv_text builds it from the rows in memory.
  std::ifstream in(dir / "log.csv");
  std::ostringstream text;
  text << in.rdbuf();
  const std::string csv = text.str();
  CHECK(csv == ars::sim::csv_text(sim));
  // Every row once, in order: row k at t = k ms.
  std::istringstream lines(csv);
  std::string line;
  std::size_t k = 0, bad = 0;
  while (std::getline(lines, line)) {
    if (line.empty() || line[0] == '#' || line[0] == 't') continue;
    if (std::abs(std::stod(line.substr(0, line.find(','))) - 1e-3 * static_cast<double>(k)) > 1e-9)
      ++bad;
    ++k;
  }
  CHECK(k == rows);
  CHECK(bad == 0);
}

TEST_CASE(
    "the loop with the payload estimator, its estimate used by the controller, allocates "
    "nothing",
    "[simulation][allocation][payload_estimator]") {
  ars::sim::Scenario s = ars::sim::testing::moving(5);
  s.noise.velocity = 0.05;
  s.noise.angular_velocity = 0.08;
  s.noise.attitude = 0.03;
  s.model_error = 0.3;
  s.events.push_back({2.0, 0.15});
  s.payload_estimator.enabled = true;
  s.payload_estimator.use = true;
  ars::sim::Simulation sim(s);
  const CountedRun run = count_allocations_to_end(sim);
  CHECK(run.steps > 4990);
  CHECK(run.allocations == 0);
  REQUIRE(sim.payload_estimator() != nullptr);
  CHECK(std::abs(sim.payload_estimator()->mass() - 0.15) < 0.05);
}

TEST_CASE("the visual-servo loop (camera frames, servo updates, 1 kHz control) allocates nothing",
          "[simulation][allocation][visual_servo]") {
  for (bool fast : {false, true}) {
    ars::sim::Scenario s =
        ars::sim::load_scenario(ARS_SOURCE_DIR "/scenarios/fig5_visual_servo_robust.yaml");
    s.duration = 8;  // 3 s of warm-up, then 5 s of servo: 125 camera frames
    s.visual_servo.warmup = 3;
    s.visual_servo.options.fast_compensation = fast;
    ars::sim::Simulation sim(s);
    const CountedRun run = count_allocations_to_end(sim);
    INFO("fast compensation " << fast);
    CHECK(run.steps > 7990);
    CHECK(run.allocations == 0);
    REQUIRE(sim.camera() != nullptr);
    CHECK(sim.camera()->frames() >= 124);
    CHECK(sim.servo()->state().used_points == 4);
  }
}

TEST_CASE(
    "the loop with the physical limits on (stops hit, rotors and joints saturated) "
    "allocates nothing",
    "[simulation][allocation][limits]") {
  ars::sim::Scenario s = ars::sim::testing::moving(3);
  s.references.q_dot[4] = {5, 0, 0, 0};  // the wrist roll into its velocity limit and its stop
  s.events.push_back({1.0, 0.15});
  s.physical.enforce = true;
  ars::sim::Simulation sim(s);
  CHECK(count_allocations_to_end(sim).allocations == 0);
  INFO(sim.outcome().message);
  CHECK_FALSE(sim.outcome().diverged);  // (the message allocates on the way out)
  CHECK(sim.plant().stop_impacts() > 0);
  CHECK(sim.plant().velocity_clamps() > 0);
  REQUIRE(sim.actuators() != nullptr);
}

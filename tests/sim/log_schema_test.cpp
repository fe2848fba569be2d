// The log schema: every row is filled by name from the loop's state. Each named column is held
// to the value it names, read from the parts of the simulation directly (the plant's state
// before the step, the controller's and the servo's state after it), and lookups of a missing
// column or group fail with an error naming it.
#include "helpers.hpp"
#include "sim/output.hpp"
#include "sim/scenario.hpp"
#include "sim/simulation.hpp"

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include <set>
#include <string>

using namespace ars::sim;

namespace {

// The value of `name` in the last row.
double last(const Log& log, const std::string& name) {
  return log.at(log.rows() - 1, log.column(name));
}

}  // namespace

TEST_CASE("each log column holds the value it names", "[simulation][log]") {
  Scenario s = load_scenario(ARS_SOURCE_DIR "/scenarios/fig5_visual_servo_robust.yaml");
  s.visual_servo.warmup = 0.02;  // the servo runs from the 20th step
  s.events.push_back({0.03, 0.15});
  Simulation sim(s);
  const int n = sim.controller().model().num_joints();
  const char* axes[3] = {"x", "y", "z"};
  const char* euler[3] = {"roll", "pitch", "yaw"};
  for (int k = 0; k < 60; ++k) {
    const Eigen::VectorXd xi = sim.plant().xi(), xi_dot = sim.plant().xi_dot();
    const double payload = sim.plant().theta()(sim.plant().theta().size() - 2);
    REQUIRE(sim.step());
    const Log& log = sim.log();
    REQUIRE(log.rows() == static_cast<size_t>(k + 1));
    CHECK(last(log, "t") == Approx(k * sim.dt()).margin(1e-12));
    for (int a = 0; a < 3; ++a) {
      CHECK(last(log, fmt::format("p_{}_W", axes[a])) == xi(a));
      CHECK(last(log, fmt::format("v_{}_W", axes[a])) == xi_dot(a));
      CHECK(last(log, euler[a]) == xi(3 + a));
      CHECK(last(log, fmt::format("delta1_{}_W", axes[a])) == sim.controller().state().delta1(a));
      CHECK(last(log, fmt::format("omega_star_{}_B", axes[a])) ==
            sim.controller().state().omega_B_star(a));
      CHECK(last(log, fmt::format("Gamma_{}", euler[a])) == sim.controller().state().tau(a));
      CHECK(last(log, fmt::format("sigma_r_omega_{}_S", axes[a])) ==
            sim.controller().state().sigma_r(a));
      CHECK(last(log, fmt::format("W_v_{}_S", axes[a])) == sim.servo()->state().W(n + a));
    }
    for (int j = 0; j < n; ++j) {
      CHECK(last(log, fmt::format("q_{}", j + 1)) == xi(6 + j));
      CHECK(last(log, fmt::format("qdot_{}", j + 1)) == xi_dot(6 + j));
      CHECK(last(log, fmt::format("tau_{}", j + 1)) == sim.controller().state().tau(3 + j));
      CHECK(last(log, fmt::format("sigma_r_q_{}", j + 1)) ==
            sim.controller().state().sigma_r(3 + j));
      CHECK(last(log, fmt::format("W_q{}", j + 1)) == sim.servo()->state().W(j));
    }
    CHECK(last(log, "u") == sim.controller().state().u);
    CHECK(last(log, "payload_true") == sim.plant().theta()(sim.plant().theta().size() - 2));
    CHECK(last(log, "W_omega_z_S") == sim.servo()->state().W(n + 3));
    CHECK(last(log, "e_norm") == sim.servo()->state().error_norm);
    CHECK(last(log, "used_points") == sim.servo()->state().used_points);
    const auto& vs = sim.servo()->state();
    for (int i = 0; i < vs.s_r.cols(); ++i)
      for (int a = 0; a < 2; ++a) {
        CHECK(last(log, fmt::format("e_{}_{}", i + 1, axes[a])) == vs.e(2 * i + a));
        CHECK(last(log, fmt::format("s_r_{}_{}", i + 1, axes[a])) == vs.s_r(a, i));
        CHECK(last(log, fmt::format("s_o_{}_{}", i + 1, axes[a])) == vs.s_o(a, i));
      }
    if (k == 59) {
      CHECK(payload == Approx(0.15));  // the event at 30 ms shows in the log from that row on
      CHECK(vs.used_points == 4);
    }
  }
}

TEST_CASE("the log's columns: units, frames, groups and lookups", "[simulation][log]") {
  Simulation velocity(testing::moving(0.01));
  Simulation servo(load_scenario(ARS_SOURCE_DIR "/scenarios/fig4_visual_servo_ideal.yaml"));
  const Log& v = velocity.log();
  const Log& s = servo.log();
  // The servo's columns are appended to the velocity run's, in the same order.
  REQUIRE(s.columns().size() > v.columns().size());
  for (size_t c = 0; c < v.columns().size(); ++c) CHECK(s.columns()[c].name == v.columns()[c].name);
  CHECK(v.column("t") == 0);
  CHECK_FALSE(v.has("e_norm"));
  CHECK(s.has("e_norm"));
  std::set<std::string> names;
  for (const LogColumn& c : s.columns()) {
    INFO(c.name);
    CHECK(names.insert(c.name).second);
    CHECK_FALSE(c.unit.empty());
    CHECK_FALSE(c.source.empty());
    CHECK((c.frame.empty() || c.frame == "W" || c.frame == "B" || c.frame == "S"));
    // A name with a frame suffix is in that frame.
    for (const char* f : {"W", "B", "S"})
      if (c.name.size() > 2 && c.name.substr(c.name.size() - 2) == std::string("_") + f)
        CHECK(c.frame == f);
    CHECK(s.column(c.header()) == s.column(c.name));
  }
  // A group is its columns in order.
  const LogGroup& q = s.group("q");
  REQUIRE(q.width == 5);
  for (size_t j = 0; j < 5; ++j) CHECK(s.columns()[q[j]].name == fmt::format("q_{}", j + 1));
  CHECK(s.group("u").width == 1);
  CHECK(s.group("e").width == 8);
  // Missing columns fail with their name.
  CHECK_THROWS_WITH(v.column("e_norm"), "log has no column 'e_norm'");
  CHECK_THROWS_WITH(v.group("W_q"), "log has no column group 'W_q'");
  CHECK_THROWS_WITH(q[5], "log group 'q' has 5 columns, asked for 6");
  // log.csv's header line is the columns' headers.
  const std::string csv = csv_text(velocity);
  std::string header;
  for (const LogColumn& c : v.columns()) {
    if (!header.empty()) header += ',';
    header += c.header();
  }
  CHECK_THAT(csv, Catch::Contains("\n" + header + "\n"));
  CHECK_THAT(header, Catch::StartsWith("t [s],v_ref_x_W [m/s],v_ref_y_W [m/s]"));
}

// The visual servo in the closed loop: the paper's Fig. 4 and Fig. 5 criteria, the camera's
// visibility reports, determinism, the campaign, the joint position anchor against the paper's
// law under model error, and the scenario format's visual_servo part.
#include "criteria_helpers.hpp"
#include "helpers.hpp"
#include "sim/experiments.hpp"
#include "sim/metrics.hpp"
#include "sim/output.hpp"
#include "sim/reproduce.hpp"
#include "sim/scenario.hpp"
#include "sim/simulation.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <string>
#include <unistd.h>

using namespace ars::sim;
using ars::sim::testing::check_criterion;

namespace {

// The experiments of `ars reproduce` (sim/reproduce.cpp), as they run there.
Scenario fig4() { return experiment_scenario(experiment("fig4")); }
Scenario fig5() { return experiment_scenario(experiment("fig5")); }

Summary run_summary(const Scenario& s, Outcome* outcome = nullptr) {
  Simulation sim(s);
  const Outcome o = sim.run();
  if (outcome) *outcome = o;
  return compute_summary(sim);
}

VisualServoMetrics run(const Scenario& s, Outcome* outcome = nullptr) {
  return *run_summary(s, outcome).visual_servo;
}

}  // namespace

TEST_CASE("Fig. 4: from about 5 m the part reaches the target within 1 mm in 50 s",
          "[visual_servo][paper]") {
  const Scenario s = fig4();
  Outcome o;
  const Summary summary = run_summary(s, &o);
  const VisualServoMetrics& v = *summary.visual_servo;
  INFO("start " << v.initial_distance << " m, 3D error " << v.error3d_start << " -> "
                << v.error3d_end << " m, below 1 mm from " << v.time_to_tolerance << " s");
  REQUIRE_FALSE(o.diverged);
  check_criterion("fig4.start", s, summary);
  check_criterion("fig4.reach", s, summary);
  // The visual error converges.
  check_criterion("fig4.visual_error", s, summary);
  // W: the UAV's weights start high and fall while the arm's rise (Fig. 4(c)).
  check_criterion("fig4.weights", s, summary);
  check_criterion("fig4.joints_and_view", s, summary);
  // W moves without jumps: no joint's entry changes by more than 0.05 from a camera frame to
  // the next (with the hard direction switch, 0.46 in this run).
  INFO("largest change of a joint's W entry per frame " << v.max_weight_step);
  CHECK(v.max_weight_step < 0.05);
}

TEST_CASE(
    "Fig. 5: thrust, attitude and joints stay in the paper's ranges under noise and 30% "
    "model error",
    "[visual_servo][paper]") {
  const Scenario s = fig5();
  Outcome o;
  const Summary summary = run_summary(s, &o);
  const VisualServoMetrics& v = *summary.visual_servo;
  INFO("thrust [" << v.thrust_min << ", " << v.thrust_max << "] N, tilt " << v.max_tilt_deg
                  << " deg, RMS 3D error over the last 5 s " << v.rms3d_final << " m");
  REQUIRE_FALSE(o.diverged);
  check_criterion("fig5.thrust", s, summary);
  check_criterion("fig5.tilt", s, summary);
  check_criterion("fig5.joints", s, summary);
  // The part is positioned on the target: RMS 3D error over the last 5 s below 2 cm.
  check_criterion("fig5.positioned", s, summary);
  CHECK(std::isfinite(v.thrust_variation));
  // Under the image and gyro noise W still moves by at most 0.2 per frame (0.49 with the hard
  // direction switch).
  INFO("largest change of a joint's W entry per frame " << v.max_weight_step);
  CHECK(v.max_weight_step < 0.2);
}

TEST_CASE("c = 1: the gyro compensation of (30) converges from near the target, not from afar",
          "[visual_servo][paper_law]") {
  // Fig. 4 with the gyro term compensated in full (the paper's c = 1), started on the line from
  // the target to the shipped start: from a depth of 1.3 m it reaches the target, from 2.7 m
  // it does not (campaigns/fig4_compensation_depth.yaml sweeps the depths; docs/visual-servo.md
  // "Why c = 1 fails here"). The depth-limited c of the shipped scenario reaches it from both.
  for (double depth_limit : {0.0, 0.45})
    for (double scale : {0.3, 0.6}) {
      Scenario s = fig4();
      s.position = Eigen::Vector3d(-1.0, 0.8, 4.6) * scale;
      s.visual_servo.options.compensation_depth = depth_limit;
      Outcome o;
      const VisualServoMetrics v = run(s, &o);
      INFO("compensation_depth " << depth_limit << ", start depth " << v.initial_depth
                                 << " m: RMS 3D error over the last 5 s " << v.rms3d_final);
      REQUIRE_FALSE(o.diverged);
      CHECK(v.reached == (depth_limit > 0 || scale < 0.5));
    }
}

TEST_CASE("norm(e) converges: a run that loses the target or diverges does not count",
          "[visual_servo][paper_law][criteria]") {
  // The paper's law as written, from 5 m, loses the target within a second (REPORT.md's
  // paper's-law rows): its servo then stops with e = 0, which once read as convergence.
  Scenario s = experiment_scenario(experiment("fig4_paper_law"));
  s.duration = 3;
  Outcome o;
  const Summary summary = run_summary(s, &o);
  const VisualServoMetrics& v = *summary.visual_servo;
  const Verdict verdict = criterion("fig4.visual_error").judge(s, summary);
  INFO("norm(e) " << v.error_norm_start << " -> " << v.error_norm_end << ", diverged " << o.diverged
                  << ", every point at the end " << v.all_points_at_end << ": "
                  << verdict.measured);
  REQUIRE((o.diverged || !v.all_points_at_end));
  CHECK_FALSE(verdict.met);
  // The same judge on the shipped Fig. 4, cut where it has not converged yet, says not met
  // for the decay, and the short run keeps every point in view.
  Scenario short4 = fig4();
  short4.duration = 8;
  const Summary s4 = run_summary(short4);
  CHECK(s4.visual_servo->all_points_at_end);
  CHECK_FALSE(criterion("fig4.visual_error").judge(short4, s4).met);
}

TEST_CASE("equal seeds give byte-identical visual-servo logs, another seed differs",
          "[visual_servo][determinism]") {
  Scenario s = fig5();
  s.duration = 6, s.visual_servo.warmup = 1;
  auto text = [](const Scenario& sc) {
    Simulation sim(sc);
    sim.run();
    return csv_text(sim);
  };
  const std::string a = text(s), b = text(s);
  CHECK(a == b);
  s.seed += 1;
  CHECK(text(s) != a);
}

TEST_CASE("points outside the field of view are reported and left out", "[visual_servo][camera]") {
  Scenario s = fig4();
  s.duration = 1;
  // A narrow camera: the target, about 17 deg off the optical axis at the start, is outside.
  s.visual_servo.camera.fx = s.visual_servo.camera.fy = 3000;  // 12 deg horizontal field of view
  Simulation sim(s);
  sim.run();
  REQUIRE(sim.camera() != nullptr);
  CHECK(sim.camera()->frames() == 25);
  CHECK(sim.camera()->frames_with_lost_points() == 25);
  CHECK(sim.camera()->frame().visible == 0);
  CHECK(sim.servo()->state().used_points == 0);
  CHECK(sim.servo()->state().target_lost);
  // The servo stopped: zero references, the UAV hovers in place.
  CHECK(sim.plant().xi_dot().head<3>().norm() < 1e-3);
}

TEST_CASE("a campaign runs the seeds in parallel and counts the runs that reach the target",
          "[visual_servo][campaign]") {
  Scenario s = fig4();
  s.duration = 4;
  s.visual_servo.tolerance = 4.4;  // after 4 s some seeds are inside this, none is at 1 mm
  // A folder of this process's own (test binaries of two builds may run at the same time).
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("ars_campaign_test_" + std::to_string(::getpid())))
          .string();
  const ars::campaign::Result c = run_campaign(s, 3, 2, dir);
  REQUIRE(c.runs.size() == 3);
  CHECK(c.threads == 2);
  size_t reached = 0;
  for (size_t i = 0; i < c.runs.size(); ++i) {
    CHECK(c.runs[i].seed == i + 1);
    // Each run equals the same seed run alone (the threads share nothing), and passes exactly
    // when it reaches the target.
    Scenario one = s;
    one.seed = c.runs[i].seed;
    const VisualServoMetrics alone = run(one);
    CHECK(alone.rms3d_final == c.value(i, "rms3d_final_m"));
    CHECK(c.runs[i].passed == alone.reached);
    reached += alone.reached;
  }
  CHECK(c.passed == reached);
  CHECK(c.share == Approx(reached / 3.0));
  CHECK(std::filesystem::exists(dir + "/runs.csv"));
  CHECK(std::filesystem::exists(dir + "/summary.json"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("the visual_servo part of a scenario: one-line errors", "[visual_servo][scenario]") {
  auto error_of = [](const std::string& text) { return testing::error_of(text, "v.yaml"); };
  const std::string head = "name: v\nduration: 1\nvisual_servo:\n";
  const std::string square = "  target: {square: {center: [0, 0, 0], side: 0.2}}\n";
  CHECK(error_of(head + square) == "(no error)");
  CHECK(error_of(head +
                 "  target: {points: [[0, 0, 0]], square: {center: [0, 0, 0], side: 0.2}}\n") ==
        "v.yaml:4: visual_servo.target: expected exactly one of points (a list of [x, y, z] in W) "
        "or square, found a map");
  CHECK(error_of(head + "  target: {points: [[0, 0, 0], [1, 0, 0]]}\n") ==
        "v.yaml:4: visual_servo.target: expected 4 target points (one per part point of the "
        "model), found a map");
  CHECK(error_of(head + square + "  gain: {lambda_min: 2}\n") ==
        "v.yaml:4: visual_servo: gain.lambda_min: expected in (0, lambda_max = 1], found 2");
  CHECK(error_of(head + square + "  camera: {fx: -3}\n") ==
        "v.yaml:5: visual_servo.camera.fx: expected a value > 0 px, found -3");
  CHECK(error_of(head + square + "  position_anchor: -2\n") ==
        "v.yaml:5: visual_servo.position_anchor: expected a value >= 0 1/s, found -2");
  CHECK(error_of(head + square + "  position_anchor: fast\n") ==
        "v.yaml:5: visual_servo.position_anchor: expected a finite number, found 'fast'; write a "
        "decimal, pi, or a product/quotient like -5*pi/6");
  CHECK(parse_scenario(head + square + "  position_anchor: 0\n", "v.yaml")
            .visual_servo.options.position_anchor == 0);
  CHECK(parse_scenario(head + square, "v.yaml").visual_servo.options.position_anchor == 10);
  CHECK(error_of(head + square + "references: {v_x: {amplitude: 1, period: 2}}\n") ==
        "v.yaml:5: references: expected no velocity references with visual_servo (the servo "
        "computes them), found some");
}

TEST_CASE(
    "the campaign's diagnosis scenario is Fig. 5 under the paper's law (no joint position "
    "anchor) with only the joints' alpha_r changed",
    "[visual_servo][scenario]") {
  const Scenario a = fig5();
  const Scenario b = load_scenario(ARS_SOURCE_DIR "/scenarios/fig5_stiff_joints.yaml");
  CHECK(a.visual_servo.options.position_anchor == 10);
  CHECK(b.visual_servo.options.position_anchor == 0);
  CHECK(a.gains.outer.k1 == b.gains.outer.k1);
  CHECK(a.gains.outer.alpha1 == b.gains.outer.alpha1);
  CHECK(a.gains.outer.k2 == b.gains.outer.k2);
  CHECK(a.gains.outer.alpha2 == b.gains.outer.alpha2);
  CHECK(a.gains.inner.K_r == b.gains.inner.K_r);
  CHECK(a.gains.inner.alpha_r.head<3>() == b.gains.inner.alpha_r.head<3>());
  CHECK(a.gains.inner.alpha_r.tail<5>() == Eigen::VectorXd::Constant(5, 10.0));
  CHECK(b.gains.inner.alpha_r.tail<5>() == Eigen::VectorXd::Constant(5, 100.0));
  CHECK(a.noise.attitude == b.noise.attitude);
  CHECK(a.noise.angular_velocity == b.noise.angular_velocity);
  CHECK(a.noise.velocity == b.noise.velocity);
  CHECK(a.model_error == b.model_error);
  CHECK(a.visual_servo.noise.image == b.visual_servo.noise.image);
  CHECK(a.visual_servo.noise.depth == b.visual_servo.noise.depth);
  CHECK(a.visual_servo.target == b.visual_servo.target);
  CHECK(a.position == b.position);
  CHECK(a.q0 == b.q0);
  CHECK(a.duration == b.duration);
  CHECK(a.visual_servo.warmup == b.visual_servo.warmup);
}

TEST_CASE("the joint position anchor holds the arm's posture under 30% model error",
          "[visual_servo][anchor]") {
  // The warm-up of Fig. 5 alone (seed 6): the joints are asked to hold the start posture. With
  // the paper's law (anchor off) the joints' soft integral (alpha_r / K_r = 0.1/s) lets the
  // 30% gravity-load error sag q3 by about 0.47 rad in 5 s; the anchor keeps it near 0.06 rad.
  auto worst_sag = [](double anchor) {
    Scenario s = fig5();
    s.seed = 6, s.duration = 5;
    s.visual_servo.options.position_anchor = anchor;
    Simulation sim(s);
    REQUIRE_FALSE(sim.run().diverged);
    const Log& log = sim.log();
    double worst = 0;
    for (int j = 0; j < 5; ++j) {
      const size_t c = log.column("q_" + std::to_string(j + 1) + " [rad]");
      for (size_t r = 0; r < log.rows(); ++r)
        worst = std::max(worst, std::abs(log.at(r, c) - s.q0(j)));
    }
    return worst;
  };
  const double off = worst_sag(0), on = worst_sag(10);
  INFO("largest joint deviation from the start posture: off " << off << " rad, on " << on
                                                              << " rad");
  CHECK(off > 0.3);
  CHECK(on < 0.1);
}

TEST_CASE("the joint position anchor: Fig. 5 seeds the paper's law loses reach the target",
          "[visual_servo][anchor]") {
  // Seeds 3, 6 and 11 of the Fig. 5 campaign: with the paper's law (anchor off) the arm sags
  // and the servo gives up (final RMS 3D error 1.9, 4.1 and 2.3 m); with the anchor each ends
  // within 2 cm, its joints within their limits.
  for (std::uint64_t seed : {3, 6, 11}) {
    Scenario s = fig5();
    s.seed = seed;
    s.visual_servo.options.position_anchor = 0;
    const VisualServoMetrics off = run(s);
    s.visual_servo.options.position_anchor = 10;
    Outcome o;
    const VisualServoMetrics on = run(s, &o);
    INFO("seed " << seed << ": RMS 3D error over the last 5 s, off " << off.rms3d_final << " m, on "
                 << on.rms3d_final << " m");
    CHECK_FALSE(off.reached);
    CHECK(off.rms3d_final > 0.5);
    REQUIRE_FALSE(o.diverged);
    CHECK(on.reached);
    CHECK(on.joints_within_limits);
  }
}

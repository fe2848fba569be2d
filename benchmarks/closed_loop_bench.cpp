// The paper's 50 s closed loop (scenarios/fig2_velocity_ideal.yaml: plant RK4 at 1 kHz on the
// generated forward dynamics, sensors, the integral-backstepping controller at 1 kHz, the
// references at 25 Hz) timed on one core, with its parts beside it as baselines. The counter
// "realtime_x" is simulated time over wall time (UseRealTime); the target is >= 1000. The CPU
// column shows the same loop's CPU time (lower than wall time on a loaded machine).
#include "runtime/backstepping.hpp"
#include "sim/plant.hpp"
#include "sim/scenario.hpp"
#include "sim/simulation.hpp"

#include "reference.h"
#include "reference_quat.h"

#include <benchmark/benchmark.h>

namespace {

const ars::sim::Scenario& fig2() {
  static const ars::sim::Scenario s =
      ars::sim::load_scenario(ARS_SOURCE_DIR "/scenarios/fig2_velocity_ideal.yaml");
  return s;
}

// The whole loop, 50 s simulated, with or without the in-memory log.
void closed_loop_50s(benchmark::State& state) {
  const bool logging = state.range(0) != 0;
  double simulated = 0;
  for (auto _ : state) {
    state.PauseTiming();
    ars::sim::Simulation sim(fig2());
    sim.set_logging(logging);
    state.ResumeTiming();
    while (sim.step()) {
    }
    simulated += sim.outcome().end_time;
    if (sim.outcome().diverged) state.SkipWithError("the closed loop diverged");
  }
  state.counters["realtime_x"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
  state.counters["us_per_step"] = benchmark::Counter(
      simulated * 1000, benchmark::Counter::kIsRate | benchmark::Counter::kInvert,
      benchmark::Counter::OneK::kIs1000);
}
BENCHMARK(closed_loop_50s)
    ->Arg(0)
    ->Arg(1)
    ->ArgName("log")
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// Baseline: one controller step alone.
void controller_step(benchmark::State& state) {
  const ars_kernels* k = ars_reference_kernels();
  ars::runtime::BacksteppingController c(ars::runtime::Model(k),
                                         ars::runtime::Gains::paper_velocity_control());
  ars::runtime::Measurement m(k->num_joints);
  m.q << 0, -0.8, 1.0, -0.6, 0;
  ars::runtime::Reference r(k->num_joints);
  r.v_W << 0.1, 0.1, 0.1;
  c.reset(m);
  for (auto _ : state) benchmark::DoNotOptimize(c.step(m, r).data());
}
BENCHMARK(controller_step)->Unit(benchmark::kNanosecond);

// Baseline: one RK4 step of the plant (four forward-dynamics calls), on the Euler base
// (base:0) and on the quaternion twin (base:1, the state and the input mapped to the Euler
// model's coordinates as the simulator uses it). The state is reset every 1000 steps (the arm
// swings under gravity in between), so that the reset's cost does not count.
void plant_rk4_step(benchmark::State& state) {
  const ars_kernels* k = ars_reference_kernels();
  Eigen::VectorXd theta(k->num_params);
  k->default_parameters(theta.data());
  ars::sim::Plant p(k, theta, state.range(0) != 0 ? ars_reference_quat_kernels() : nullptr);
  Eigen::VectorXd xi = Eigen::VectorXd::Zero(k->dof), v = xi, u = xi;
  xi.tail(5) << 0, -0.8, 1.0, -0.6, 0;
  p.set_state(xi, v);
  u(2) = 2.04 * 9.81;
  int steps = 0;
  for (auto _ : state) {
    if (++steps == 1000) p.set_state(xi, v), steps = 0;
    benchmark::DoNotOptimize(p.step(u, 1e-3));
  }
}
BENCHMARK(plant_rk4_step)->Arg(0)->Arg(1)->ArgName("base")->Unit(benchmark::kNanosecond);

}  // namespace

BENCHMARK_MAIN();

// The reference model's kernels against MuJoCo on the same model, in one run.
//
// MuJoCo's timings include the kinematic steps its quantities need: the mass matrix is
// mj_kinematics + mj_comPos + mj_crb (left in MuJoCo's sparse form, which favours MuJoCo);
// the bias forces add mj_comVel and mj_rne without accelerations; the forward step is
// mj_forward. After the runs, the ratios the project's targets are stated in are printed.
//
// The quaternion base (generated/reference_quat) against MuJoCo's free joint on the same arm
// (the exported MJCF with one free joint), at the same physical state as the Euler runs.
#include "reference.h"
#include "reference_quat.h"

#include "description/loader.hpp"
#include "description/mjcf_export.hpp"
#include "description/parameters.hpp"
#include "support/mujoco_oracle.hpp"

#include <Eigen/Geometry>
#include <benchmark/benchmark.h>
#include <mujoco/mujoco.h>

#include <cmath>

#include <cstdio>
#include <map>
#include <random>
#include <set>
#include <string>
#include <vector>

namespace {

constexpr int N = ARS_REFERENCE_DOF;

struct Fixture {
  ars::gen::Model model = ars::gen::load_description(ARS_SOURCE_DIR "/models/reference.yaml");
  std::vector<double> theta = ars::gen::default_parameters(model);
  ars::test::MujocoOracle oracle{model, theta};
  mjData* d = mj_makeData(oracle.model());
  std::vector<double> xi, xi_dot, u_bar;
  std::vector<int> map = ars::gen::mjcf_coordinate_map(model);

  Fixture() {
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-0.8, 0.8);
    for (int i = 0; i < N; ++i) {
      xi.push_back(u(rng));
      xi_dot.push_back(u(rng));
      u_bar.push_back(u(rng));
    }
    for (int i = 0; i < N; ++i) {
      d->qpos[map[i]] = xi[i];
      d->qvel[map[i]] = xi_dot[i];
      d->qfrc_applied[map[i]] = u_bar[i];
    }
  }
  ~Fixture() { mj_deleteData(d); }
};

Fixture& fx() {
  static Fixture f;
  return f;
}
const mjModel* mjm() { return fx().oracle.model(); }

// The same state on the quaternion base: q_WB of Rz Ry Rx, nu = (p_dot, E(phi) phi_dot, q_dot),
// and the free joint's qpos = xi, qvel = nu, qfrc = u_bar (the same numbers as the Euler one's).
struct QuatFixture {
  ars::gen::Model model = ars::gen::load_description(ARS_SOURCE_DIR "/models/reference_quat.yaml");
  std::vector<double> theta = ars::gen::default_parameters(model);
  ars::test::MujocoOracle oracle{model, theta};
  mjData* d = mj_makeData(oracle.model());
  std::vector<double> xi, nu, u_bar;

  QuatFixture() {
    const Fixture& e = fx();
    const double roll = e.xi[3], pitch = e.xi[4], yaw = e.xi[5];
    const Eigen::Quaterniond q(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()));
    xi = {e.xi[0], e.xi[1], e.xi[2], q.w(), q.x(), q.y(), q.z()};
    xi.insert(xi.end(), e.xi.begin() + 6, e.xi.end());
    nu = e.xi_dot;
    const double rd = e.xi_dot[3], pd = e.xi_dot[4], yd = e.xi_dot[5];
    nu[3] = rd - std::sin(pitch) * yd;
    nu[4] = std::cos(roll) * pd + std::sin(roll) * std::cos(pitch) * yd;
    nu[5] = -std::sin(roll) * pd + std::cos(roll) * std::cos(pitch) * yd;
    u_bar = e.u_bar;
    for (int i = 0; i < ARS_REFERENCE_QUAT_NQ; ++i) d->qpos[i] = xi[i];
    for (int i = 0; i < ARS_REFERENCE_QUAT_NV; ++i) {
      d->qvel[i] = nu[i];
      d->qfrc_applied[i] = u_bar[i];
    }
  }
  ~QuatFixture() { mj_deleteData(d); }
};

QuatFixture& qx() {
  static QuatFixture f;
  return f;
}
const mjModel* mjq() { return qx().oracle.model(); }

void quat_mass_matrix(benchmark::State& s) {
  double B[N * N];
  for (auto _ : s) {
    ars_reference_quat_mass_matrix(qx().theta.data(), qx().xi.data(), B);
    benchmark::DoNotOptimize(B);
  }
}
void mujoco_free_mass_matrix(benchmark::State& s) {
  for (auto _ : s) {
    mj_kinematics(mjq(), qx().d);
    mj_comPos(mjq(), qx().d);
    mj_crb(mjq(), qx().d);
    benchmark::DoNotOptimize(qx().d->qM);
  }
}
void quat_bias(benchmark::State& s) {
  double h[N];
  for (auto _ : s) {
    ars_reference_quat_bias(qx().theta.data(), qx().xi.data(), qx().nu.data(), h);
    benchmark::DoNotOptimize(h);
  }
}
void mujoco_free_bias(benchmark::State& s) {
  for (auto _ : s) {
    mj_kinematics(mjq(), qx().d);
    mj_comPos(mjq(), qx().d);
    mj_comVel(mjq(), qx().d);
    mj_rne(mjq(), qx().d, 0, qx().d->qfrc_bias);
    benchmark::DoNotOptimize(qx().d->qfrc_bias);
  }
}
void quat_forward_dynamics(benchmark::State& s) {
  double a[N];
  for (auto _ : s) {
    benchmark::DoNotOptimize(ars_reference_quat_forward_dynamics(
        qx().theta.data(), qx().xi.data(), qx().nu.data(), qx().u_bar.data(), a));
    benchmark::DoNotOptimize(a);
  }
}
// libm's sin and cos of the five joint angles of the same state, one glibc sincos call each, as
// the kernels made them before they had their own routine (ars_sincos_n, docs/kernels.md), for
// comparison. (Through a pointer: g++ would split a direct sincos call into separate sin and
// cos calls.)
void quat_joint_sincos(benchmark::State& s) {
  void (*const volatile libm_sincos)(double, double*, double*) = ::sincos;
  double sc[2 * ARS_REFERENCE_QUAT_NUM_JOINTS];
  for (auto _ : s) {
    const double* q = qx().xi.data() + 7;
    for (int j = 0; j < ARS_REFERENCE_QUAT_NUM_JOINTS; ++j)
      libm_sincos(q[j], &sc[2 * j], &sc[2 * j + 1]);
    benchmark::DoNotOptimize(sc);
  }
}
void mujoco_free_forward(benchmark::State& s) {
  for (auto _ : s) {
    mj_forward(mjq(), qx().d);
    benchmark::DoNotOptimize(qx().d->qacc);
  }
}

void ars_mass_matrix(benchmark::State& s) {
  double B[N * N];
  for (auto _ : s) {
    ars_reference_mass_matrix(fx().theta.data(), fx().xi.data(), B);
    benchmark::DoNotOptimize(B);
  }
}
void mujoco_mass_matrix(benchmark::State& s) {
  for (auto _ : s) {
    mj_kinematics(mjm(), fx().d);
    mj_comPos(mjm(), fx().d);
    mj_crb(mjm(), fx().d);
    benchmark::DoNotOptimize(fx().d->qM);
  }
}
void ars_bias(benchmark::State& s) {
  double h[N];
  for (auto _ : s) {
    ars_reference_bias(fx().theta.data(), fx().xi.data(), fx().xi_dot.data(), h);
    benchmark::DoNotOptimize(h);
  }
}
void mujoco_bias(benchmark::State& s) {
  for (auto _ : s) {
    mj_kinematics(mjm(), fx().d);
    mj_comPos(mjm(), fx().d);
    mj_comVel(mjm(), fx().d);
    mj_rne(mjm(), fx().d, 0, fx().d->qfrc_bias);
    benchmark::DoNotOptimize(fx().d->qfrc_bias);
  }
}
void ars_coriolis(benchmark::State& s) {
  double c[N];
  for (auto _ : s) {
    ars_reference_coriolis(fx().theta.data(), fx().xi.data(), fx().xi_dot.data(), c);
    benchmark::DoNotOptimize(c);
  }
}
void ars_coriolis_matrix(benchmark::State& s) {
  double C[N * N];
  for (auto _ : s) {
    ars_reference_coriolis_matrix(fx().theta.data(), fx().xi.data(), fx().xi_dot.data(), C);
    benchmark::DoNotOptimize(C);
  }
}
void ars_gravity(benchmark::State& s) {
  double g[N];
  for (auto _ : s) {
    ars_reference_gravity(fx().theta.data(), fx().xi.data(), g);
    benchmark::DoNotOptimize(g);
  }
}
void ars_forward_dynamics(benchmark::State& s) {
  double a[N];
  for (auto _ : s) {
    benchmark::DoNotOptimize(ars_reference_forward_dynamics(
        fx().theta.data(), fx().xi.data(), fx().xi_dot.data(), fx().u_bar.data(), a));
    benchmark::DoNotOptimize(a);
  }
}
void mujoco_forward(benchmark::State& s) {
  for (auto _ : s) {
    mj_forward(mjm(), fx().d);
    benchmark::DoNotOptimize(fx().d->qacc);
  }
}

// Inverse dynamics, the dynamics' derivatives, the step and the regressor.
std::vector<double> xi_ddot_of_fixture() {
  std::vector<double> a(N);
  ars_reference_forward_dynamics(fx().theta.data(), fx().xi.data(), fx().xi_dot.data(),
                                 fx().u_bar.data(), a.data());
  return a;
}
void ars_inverse_dynamics(benchmark::State& s) {
  const std::vector<double> a = xi_ddot_of_fixture();
  double tau[N];
  for (auto _ : s) {
    ars_reference_inverse_dynamics(fx().theta.data(), fx().xi.data(), fx().xi_dot.data(), a.data(),
                                   tau);
    benchmark::DoNotOptimize(tau);
  }
}
void ars_inverse_dynamics_derivatives(benchmark::State& s) {
  const std::vector<double> a = xi_ddot_of_fixture();
  double dq[N * N], dv[N * N];
  for (auto _ : s) {
    ars_reference_inverse_dynamics_derivatives(fx().theta.data(), fx().xi.data(),
                                               fx().xi_dot.data(), a.data(), dq, dv);
    benchmark::DoNotOptimize(dq);
    benchmark::DoNotOptimize(dv);
  }
}
void ars_forward_dynamics_derivatives(benchmark::State& s) {
  double a[N], dq[N * N], dv[N * N], B_inv[N * N];
  for (auto _ : s) {
    benchmark::DoNotOptimize(ars_reference_forward_dynamics_derivatives(
        fx().theta.data(), fx().xi.data(), fx().xi_dot.data(), fx().u_bar.data(), a, dq, dv,
        B_inv));
    benchmark::DoNotOptimize(B_inv);
  }
}
// What an MPC user of MuJoCo 2.2 has: central differences of mj_forward in qpos, qvel and
// qfrc_applied (2 (2 nv + nv) calls; MuJoCo 2.2 has no mjd_transitionFD).
void mujoco_forward_differences(benchmark::State& s) {
  mjData* d = fx().d;
  const int nv = mjm()->nv;
  std::vector<double> J(static_cast<size_t>(nv * 3 * nv)), plus(nv);
  const double h = 1e-6;
  for (auto _ : s) {
    int col = 0;
    for (double* x : {d->qpos, d->qvel, d->qfrc_applied})
      for (int j = 0; j < nv; ++j, ++col) {
        const double x0 = x[j];
        x[j] = x0 + h;
        mj_forward(mjm(), d);
        for (int i = 0; i < nv; ++i) plus[i] = d->qacc[i];
        x[j] = x0 - h;
        mj_forward(mjm(), d);
        for (int i = 0; i < nv; ++i) J[i + nv * col] = (plus[i] - d->qacc[i]) / (2 * h);
        x[j] = x0;
      }
    benchmark::DoNotOptimize(J.data());
  }
}
void ars_step(benchmark::State& s) {
  const double dt = 1e-3;
  double xi[N], xi_dot[N];
  for (auto _ : s) {
    benchmark::DoNotOptimize(ars_reference_step(
        fx().theta.data(), fx().xi.data(), fx().xi_dot.data(), fx().u_bar.data(), &dt, xi, xi_dot));
    benchmark::DoNotOptimize(xi);
  }
}
void ars_step_derivatives(benchmark::State& s) {
  const double dt = 1e-3;
  double xi[N], xi_dot[N], A[4 * N * N], B_u[2 * N * N];
  for (auto _ : s) {
    benchmark::DoNotOptimize(ars_reference_step_derivatives(fx().theta.data(), fx().xi.data(),
                                                            fx().xi_dot.data(), fx().u_bar.data(),
                                                            &dt, xi, xi_dot, A, B_u));
    benchmark::DoNotOptimize(A);
  }
}
void ars_regressor(benchmark::State& s) {
  const std::vector<double> a = xi_ddot_of_fixture();
  double Y[N * ARS_REFERENCE_NUM_PARAMS];
  for (auto _ : s) {
    ars_reference_regressor(fx().theta.data(), fx().xi.data(), fx().xi_dot.data(), a.data(), Y);
    benchmark::DoNotOptimize(Y);
  }
}

BENCHMARK(ars_mass_matrix);
BENCHMARK(mujoco_mass_matrix);
BENCHMARK(ars_bias);
BENCHMARK(mujoco_bias);
BENCHMARK(ars_coriolis);
BENCHMARK(ars_coriolis_matrix);
BENCHMARK(ars_gravity);
BENCHMARK(ars_forward_dynamics);
BENCHMARK(mujoco_forward);
BENCHMARK(ars_inverse_dynamics);
BENCHMARK(ars_inverse_dynamics_derivatives);
BENCHMARK(ars_forward_dynamics_derivatives);
BENCHMARK(mujoco_forward_differences);
BENCHMARK(ars_step);
BENCHMARK(ars_step_derivatives);
BENCHMARK(ars_regressor);
BENCHMARK(quat_mass_matrix);
BENCHMARK(mujoco_free_mass_matrix);
BENCHMARK(quat_bias);
BENCHMARK(mujoco_free_bias);
BENCHMARK(quat_forward_dynamics);
BENCHMARK(mujoco_free_forward);
BENCHMARK(quat_joint_sincos);

// Keeps each benchmark's CPU time per iteration (ns) for the ratio table: CPU time, not wall
// time, so that preemption on a shared machine does not enter the ratios. With
// --benchmark_repetitions the median of the repetitions is used.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      const std::string name = r.run_name.str();
      if (r.run_type == Run::RT_Aggregate) {
        if (r.aggregate_name == "median") ns_[name] = r.GetAdjustedCPUTime(), median_.insert(name);
      } else if (!median_.count(name)) {
        ns_[name] = r.GetAdjustedCPUTime();
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }
  void print_ratios() const {
    auto ratio = [&](const char* slow, const char* fast) {
      auto a = ns_.find(slow), b = ns_.find(fast);
      return a == ns_.end() || b == ns_.end() || b->second <= 0 ? 0.0 : a->second / b->second;
    };
    std::printf("\nratios (same run; target in brackets)\n");
    std::printf("  mujoco_mass_matrix / ars_mass_matrix        %6.2fx  [>= 6]\n",
                ratio("mujoco_mass_matrix", "ars_mass_matrix"));
    std::printf("  mujoco_bias / ars_bias (C xi_dot + g)       %6.2fx  [>= 6]\n",
                ratio("mujoco_bias", "ars_bias"));
    std::printf("  mujoco_forward / ars_forward_dynamics       %6.2fx  [>= 3]\n",
                ratio("mujoco_forward", "ars_forward_dynamics"));
    std::printf("  ars_coriolis_matrix / ars_coriolis          %6.2fx  [<= 4]\n",
                ratio("ars_coriolis_matrix", "ars_coriolis"));
    std::printf("  ars_inverse_dynamics / ars_bias             %6.2fx  [<= 1.3]\n",
                ratio("ars_inverse_dynamics", "ars_bias"));
    std::printf("  ars_forward_dynamics_derivatives / ars_forward_dynamics %6.2fx  [<= 4]\n",
                ratio("ars_forward_dynamics_derivatives", "ars_forward_dynamics"));
    std::printf("  mujoco_forward_differences / ars_forward_dynamics_derivatives %6.2fx  [>= 20]\n",
                ratio("mujoco_forward_differences", "ars_forward_dynamics_derivatives"));
    std::printf("  ars_step_derivatives / ars_step             %6.2fx  [<= 5]\n",
                ratio("ars_step_derivatives", "ars_step"));
    std::printf("  ars_regressor / ars_inverse_dynamics        %6.2fx  [<= 3]\n",
                ratio("ars_regressor", "ars_inverse_dynamics"));
    std::printf("quaternion base (free joint in MuJoCo)\n");
    std::printf("  mujoco_free_mass_matrix / quat_mass_matrix  %6.2fx  [>= 8]\n",
                ratio("mujoco_free_mass_matrix", "quat_mass_matrix"));
    std::printf("  mujoco_free_bias / quat_bias                %6.2fx  [>= 8]\n",
                ratio("mujoco_free_bias", "quat_bias"));
    std::printf("  mujoco_free_forward / quat_forward_dynamics %6.2fx  [>= 8]\n",
                ratio("mujoco_free_forward", "quat_forward_dynamics"));
    std::printf("  ars_mass_matrix / quat_mass_matrix          %6.2fx  [>= 1]\n",
                ratio("ars_mass_matrix", "quat_mass_matrix"));
    std::printf("  ars_bias / quat_bias                        %6.2fx  [>= 1]\n",
                ratio("ars_bias", "quat_bias"));
    std::printf("  ars_forward_dynamics / quat_forward_dynamics %5.2fx  [>= 1]\n",
                ratio("ars_forward_dynamics", "quat_forward_dynamics"));
    std::printf(
        "  quat_joint_sincos / quat_forward_dynamics   %6.2f   (libm's sincos of the joints)\n",
        ratio("quat_joint_sincos", "quat_forward_dynamics"));
  }

 private:
  std::map<std::string, double> ns_;
  std::set<std::string> median_;
};

}  // namespace

int main(int argc, char** argv) {
  // Defaults, which the command line overrides: on a shared machine whole runs of one
  // benchmark are sometimes slowed by half (a neighbour on the core), so each benchmark is
  // repeated, the repetitions interleaved at random with the others', and the ratios taken
  // between medians.
  std::vector<char*> args = {argv[0]};
  std::string d1 = "--benchmark_min_time=0.2", d2 = "--benchmark_repetitions=7",
              d3 = "--benchmark_enable_random_interleaving=true",
              d4 = "--benchmark_report_aggregates_only=true";
  for (std::string* d : {&d1, &d2, &d3, &d4}) args.push_back(d->data());
  for (int i = 1; i < argc; ++i) args.push_back(argv[i]);
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  argc = n;
  argv = args.data();
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  fx();  // load and compile the models before timing
  qx();
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  reporter.print_ratios();
  benchmark::Shutdown();
  return 0;
}

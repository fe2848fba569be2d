// The reference model's dynamics kernels with and without the AVX clone, side by side in one
// run (built and run by avx_clone_compare.sh: ars_g_* is the generic code, ars_c_* the same
// source with every dynamics kernel cloned). Google Benchmark with repetitions interleaved at
// random; CPU time; the printed ratios are between medians.
#include "ars_kernels.h"

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <set>
#include <string>
#include <vector>

extern "C" {
const ars_kernels* ars_g_reference_kernels(void);
const ars_kernels* ars_c_reference_kernels(void);
const ars_kernels* ars_g_reference_quat_kernels(void);
const ars_kernels* ars_c_reference_quat_kernels(void);
const ars_kernels_f* ars_g_reference_kernels_f(void);
const ars_kernels_f* ars_c_reference_kernels_f(void);
const ars_kernels_f* ars_g_reference_quat_kernels_f(void);
const ars_kernels_f* ars_c_reference_quat_kernels_f(void);
}

namespace {

// Inputs and output buffers of one model in one precision (the same numbers for both codes).
template <class T>
struct State {
  std::vector<T> theta, xi, v, a, dt{T(1e-3)};
  std::vector<T> o1 = std::vector<T>(4096), o2 = o1, o3 = o1, o4 = o1;
  template <class K>
  explicit State(const K* k) {
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-0.8, 0.8);
    theta.resize(static_cast<size_t>(k->num_params));
    k->default_parameters(theta.data());
    for (int i = 0; i < k->nq; ++i) xi.push_back(T(u(rng)));
    for (int i = 0; i < k->nv; ++i) v.push_back(T(u(rng))), a.push_back(T(u(rng)));
    if (k->nq > k->nv) {  // a unit quaternion at xi[3..6]
      double n = 0;
      for (int i = 3; i < 7; ++i) n += double(xi[i]) * double(xi[i]);
      for (int i = 3; i < 7; ++i) xi[i] = T(xi[i] / std::sqrt(n));
    }
  }
};

const char* const kKernels[] = {"mass_matrix",
                                "coriolis",
                                "coriolis_matrix",
                                "gravity",
                                "bias",
                                "energy",
                                "forward_dynamics",
                                "inverse_dynamics",
                                "inverse_dynamics_derivatives",
                                "forward_dynamics_derivatives",
                                "step",
                                "step_derivatives",
                                "regressor",
                                "base_regressor"};

template <class K, class T>
void add(const std::string& tag, const K* k, State<T>* s) {
  auto reg = [&](const char* name, auto call) {
    benchmark::RegisterBenchmark((tag + "/" + name).c_str(), [call, s](benchmark::State& st) {
      for (auto _ : st) {
        call(*s);
        benchmark::DoNotOptimize(s->o1.data());
        benchmark::ClobberMemory();
      }
    });
  };
  using S = State<T>;
  reg("mass_matrix", [f = k->mass_matrix](S& s) { f(s.theta.data(), s.xi.data(), s.o1.data()); });
  reg("coriolis",
      [f = k->coriolis](S& s) { f(s.theta.data(), s.xi.data(), s.v.data(), s.o1.data()); });
  reg("coriolis_matrix",
      [f = k->coriolis_matrix](S& s) { f(s.theta.data(), s.xi.data(), s.v.data(), s.o1.data()); });
  reg("gravity", [f = k->gravity](S& s) { f(s.theta.data(), s.xi.data(), s.o1.data()); });
  reg("bias", [f = k->bias](S& s) { f(s.theta.data(), s.xi.data(), s.v.data(), s.o1.data()); });
  reg("energy", [f = k->energy](S& s) { f(s.theta.data(), s.xi.data(), s.v.data(), s.o1.data()); });
  reg("forward_dynamics", [f = k->forward_dynamics](S& s) {
    f(s.theta.data(), s.xi.data(), s.v.data(), s.a.data(), s.o1.data());
  });
  reg("inverse_dynamics", [f = k->inverse_dynamics](S& s) {
    f(s.theta.data(), s.xi.data(), s.v.data(), s.a.data(), s.o1.data());
  });
  reg("inverse_dynamics_derivatives", [f = k->inverse_dynamics_derivatives](S& s) {
    f(s.theta.data(), s.xi.data(), s.v.data(), s.a.data(), s.o1.data(), s.o2.data());
  });
  reg("forward_dynamics_derivatives", [f = k->forward_dynamics_derivatives](S& s) {
    f(s.theta.data(), s.xi.data(), s.v.data(), s.a.data(), s.o1.data(), s.o2.data(), s.o3.data(),
      s.o4.data());
  });
  if (k->step) {
    reg("step", [f = k->step](S& s) {
      f(s.theta.data(), s.xi.data(), s.v.data(), s.a.data(), s.dt.data(), s.o1.data(), s.o2.data());
    });
    reg("step_derivatives", [f = k->step_derivatives](S& s) {
      f(s.theta.data(), s.xi.data(), s.v.data(), s.a.data(), s.dt.data(), s.o1.data(), s.o2.data(),
        s.o3.data(), s.o4.data());
    });
  }
  reg("regressor", [f = k->regressor](S& s) {
    f(s.theta.data(), s.xi.data(), s.v.data(), s.a.data(), s.o1.data());
  });
  reg("base_regressor", [f = k->base_regressor](S& s) {
    f(s.theta.data(), s.xi.data(), s.v.data(), s.a.data(), s.o1.data());
  });
}

// Each benchmark's median CPU time per iteration (ns); a single run's without repetitions.
class MedianReporter : public benchmark::ConsoleReporter {
 public:
  std::map<std::string, double> ns;
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      const std::string name = r.run_name.str();
      if (r.run_type == Run::RT_Aggregate) {
        if (r.aggregate_name == "median") ns[name] = r.GetAdjustedCPUTime(), median_.insert(name);
      } else if (!median_.count(name)) {
        ns[name] = r.GetAdjustedCPUTime();
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }

 private:
  std::set<std::string> median_;
};

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> args = {argv[0]};
  std::string d1 = "--benchmark_min_time=0.1", d2 = "--benchmark_repetitions=5",
              d3 = "--benchmark_enable_random_interleaving=true",
              d4 = "--benchmark_report_aggregates_only=true";
  for (std::string* d : {&d1, &d2, &d3, &d4}) args.push_back(d->data());
  for (int i = 1; i < argc; ++i) args.push_back(argv[i]);
  int n = static_cast<int>(args.size());
  State<double> ed(ars_g_reference_kernels()), ed2 = ed, qd(ars_g_reference_quat_kernels()),
                                               qd2 = qd;
  State<float> ef(ars_g_reference_kernels_f()), ef2 = ef, qf(ars_g_reference_quat_kernels_f()),
                                                qf2 = qf;
  add("euler_double/generic", ars_g_reference_kernels(), &ed);
  add("euler_double/clone", ars_c_reference_kernels(), &ed2);
  add("quat_double/generic", ars_g_reference_quat_kernels(), &qd);
  add("quat_double/clone", ars_c_reference_quat_kernels(), &qd2);
  add("euler_float/generic", ars_g_reference_kernels_f(), &ef);
  add("euler_float/clone", ars_c_reference_kernels_f(), &ef2);
  add("quat_float/generic", ars_g_reference_quat_kernels_f(), &qf);
  add("quat_float/clone", ars_c_reference_quat_kernels_f(), &qf2);
  benchmark::Initialize(&n, args.data());
  if (benchmark::ReportUnrecognizedArguments(n, args.data())) return 1;
  MedianReporter rep;
  benchmark::RunSpecifiedBenchmarks(&rep);
  benchmark::Shutdown();
  const char* const variants[] = {"euler_double", "quat_double", "euler_float", "quat_float"};
  auto at = [&](const std::string& name) {
    auto it = rep.ns.find(name);
    return it == rep.ns.end() ? 0.0 : it->second;
  };
  std::printf("\nmedian CPU time, generic and with the AVX clone (same run)\n");
  for (const char* kernel : kKernels)
    for (const char* v : variants) {
      const double g = at(std::string(v) + "/generic/" + kernel);
      const double c = at(std::string(v) + "/clone/" + kernel);
      if (g > 0 && c > 0)
        std::printf("  %-30s %-13s %8.0f %8.0f ns  clone/generic %5.2f\n", kernel, v, g, c, c / g);
    }
  const char* const pairs[][2] = {{"inverse_dynamics", "bias"},
                                  {"forward_dynamics_derivatives", "forward_dynamics"},
                                  {"step_derivatives", "step"},
                                  {"regressor", "inverse_dynamics"},
                                  {"coriolis_matrix", "coriolis"}};
  std::printf("\nratios: both generic, both cloned\n");
  for (const char* v : variants)
    for (const auto& p : pairs) {
      auto r = [&](const char* code) {
        const std::string base = std::string(v) + "/" + code + "/";
        const double den = at(base + p[1]);
        return den > 0 ? at(base + p[0]) / den : 0.0;
      };
      if (r("generic") > 0)
        std::printf("  %-13s %s / %s  %5.2fx  %5.2fx\n", v, p[0], p[1], r("generic"), r("clone"));
    }
  return 0;
}

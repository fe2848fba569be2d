// How the generator scales with the arm: synthetic arms of n revolute joints (n = 1..10 by
// default; axes alternating z, y, x, full inertias, off-axis CoMs) on the reference quadrotor
// body. For each n: generation time, operation counts of the main kernels (and of inverse
// dynamics, its derivatives, the forward-dynamics derivatives and the regressor; the base
// parameters' count), source size, the operations of the largest emitted C function (kernels
// above --max-function-ops are split), and what the C compiler takes on the kernels at -O2
// (each source under /usr/bin/time): the wall time of the whole compile, the CPU time (user +
// system, all processes) and the peak memory of the largest compiler process. With
// --translation-units N the parts are in N sources, compiled --jobs J at a time (default 2).
// --cflags may be given more than once: every flag set compiles the same sources (a row each).
// With --time-kernels the objects of each flag set are linked into a shared library (all compiled
// with -fPIC), and every double-precision kernel of each library is timed on the same inputs,
// the libraries taking turns (a second table: time per call and the ratio to the first flag set,
// measured side by side in one run), and whether its outputs are bit-identical to the first
// flag set's on the same inputs. Prints Markdown tables.
//
//   build/bin/ars-bench-scaling [--max-joints N | --joints N,M,...] [--max-function-ops N]
//                               [--translation-units N] [--jobs J] [--cflags FLAGS]...
//                               [--time-kernels] [--no-compile]
#include "description/model.hpp"
#include "emit/generate.hpp"
#include "emit/kernels.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>

#include <dlfcn.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <utility>

namespace {

ars::gen::Model synthetic_arm(int n) {
  using ars::gen::Body;
  using ars::gen::Joint;
  ars::gen::Model m;
  m.name = fmt::format("synthetic{}", n);
  m.source = m.name + " (in code)";
  m.source_hash = "synthetic";
  m.base.name = "base";
  m.base.inertia.mass = 1.5;
  m.base.inertia.com << 0.002, -0.001, 0.004;
  m.base.inertia.I_com << 0.015, 2e-5, -1.5e-4, 2e-5, 0.0155, 3e-5, -1.5e-4, 3e-5, 0.028;
  const Eigen::Vector3d axes[3] = {Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY(),
                                   Eigen::Vector3d::UnitX()};
  for (int i = 0; i < n; ++i) {
    Joint j;
    j.name = fmt::format("q{}", i + 1);
    j.lower = -2.5, j.upper = 2.5;
    j.axis = axes[i % 3];
    if (i == 0) {
      j.X_parent_joint.R = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
      j.X_parent_joint.p << 0, 0, -0.05;
    } else {
      j.X_parent_joint.p << 0, 0, 0.08;
    }
    m.joints.push_back(j);
    Body b;
    b.name = fmt::format("link{}", i + 1);
    b.inertia.mass = 0.1;
    b.inertia.com << 0.003, -0.002, 0.04;
    b.inertia.I_com << 6e-5, 1e-6, -2e-6, 1e-6, 5.8e-5, 1.5e-6, -2e-6, 1.5e-6, 2e-5;
    m.links.push_back(b);
  }
  m.X_base_camera.R = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()).toRotationMatrix();
  m.X_base_camera.p << 0.1, 0, -0.05;
  m.part_points_ee = {{0.1, 0.1, 0}, {-0.1, 0.1, 0}, {-0.1, -0.1, 0}, {0.1, -0.1, 0}};
  return m;
}

// The numbers of a comma-separated list ("20,30").
std::vector<int> numbers(const std::string& list) {
  std::vector<int> out;
  for (size_t at = 0; at < list.size();) {
    const size_t end = std::min(list.find(',', at), list.size());
    out.push_back(std::atoi(list.substr(at, end - at).c_str()));
    at = end + 1;
  }
  return out;
}

// A kernel's entry point called with its arrays in signature order (inputs, then outputs);
// every argument is an array of doubles.
template <size_t>
using Array = double*;
template <size_t... I>
void call_with(void* f, bool returns_status, std::vector<std::vector<double>>& a,
               std::index_sequence<I...>) {
  if (returns_status)
    (void)reinterpret_cast<int (*)(Array<I>...)>(f)(a[I].data()...);
  else
    reinterpret_cast<void (*)(Array<I>...)>(f)(a[I].data()...);
}
// Returns false for a signature of more arrays than it has a cast for (8).
template <size_t N = 1>
bool call_kernel(void* f, bool returns_status, std::vector<std::vector<double>>& a) {
  if (a.size() == N) return call_with(f, returns_status, a, std::make_index_sequence<N>{}), true;
  if constexpr (N < 8)
    return call_kernel<N + 1>(f, returns_status, a);
  else
    return false;
}

// Times every double-precision kernel of the model in each library (same inputs; the libraries
// take turns, 7 rounds, the fastest round per library kept) and prints a table.
int time_kernels(const ars::gen::Model& model, const ars::gen::Generated& gen,
                 const std::vector<std::string>& libraries, const std::vector<std::string>& flags) {
  namespace emit = ars::gen::emit;
  std::vector<void*> handles;
  for (const std::string& lib : libraries) {
    void* h = dlopen(lib.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!h) {
      fmt::print(stderr, "ars-bench-scaling: cannot load {}: {}\n", lib, dlerror());
      return 1;
    }
    handles.push_back(h);
  }
  const emit::ModelSizes sizes = emit::model_sizes(model, gen.num_base_params);
  std::vector<double> theta(static_cast<size_t>(sizes.num_params));
  {
    auto f = reinterpret_cast<void (*)(double*)>(dlsym(
        handles.front(),
        emit::kernel_symbol(model.name, "default_parameters", emit::Precision::kDouble).c_str()));
    if (!f) return fmt::print(stderr, "ars-bench-scaling: no default_parameters\n"), 1;
    f(theta.data());
  }
  std::string head = "| n | kernel | ops |", rule = "|---|---|---|";
  for (size_t k = 0; k < flags.size(); ++k) {
    head += fmt::format(" {} (us) |", flags[k]);
    rule += "---|";
  }
  for (size_t k = 1; k < flags.size(); ++k) {
    head += fmt::format(" {} / {} |", flags[k], flags.front());
    rule += "---|";
  }
  if (flags.size() > 1) head += " outputs bit-identical |", rule += "---|";
  fmt::print("\n{}\n{}\n", head, rule);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> small(-0.4, 0.4);
  for (const emit::KernelDescriptor& d : emit::kernel_descriptors()) {
    if (d.provided && !d.provided(model)) continue;
    const std::string symbol = emit::kernel_symbol(model.name, d.name, emit::Precision::kDouble);
    std::vector<std::vector<double>> args;
    for (const std::string& in : d.inputs) {
      const emit::Arg& a = emit::input_descriptor(in).arg;
      std::vector<double> v(static_cast<size_t>(a.rows.resolve(sizes) * a.cols.resolve(sizes)));
      if (in == "theta")
        v = theta;
      else if (in == "dt")
        v.assign(v.size(), 1e-3);
      else
        for (double& x : v) x = small(rng);
      args.push_back(v);
    }
    for (const emit::Arg& a : d.outputs)
      args.emplace_back(static_cast<size_t>(a.rows.resolve(sizes) * a.cols.resolve(sizes)), 0.0);
    std::vector<void*> fs;
    for (void* h : handles) fs.push_back(dlsym(h, symbol.c_str()));
    if (std::find(fs.begin(), fs.end(), nullptr) != fs.end() || d.name == "default_parameters")
      continue;
    using clock = std::chrono::steady_clock;
    auto seconds_for = [&](void* f, long calls) {
      const auto t0 = clock::now();
      for (long i = 0; i < calls; ++i) call_kernel(f, d.returns_status, args);
      return std::chrono::duration<double>(clock::now() - t0).count();
    };
    // Each library's outputs on the same inputs, against the first's, bit for bit.
    bool identical = true;
    {
      const size_t outputs = d.outputs.size(), first = args.size() - outputs;
      std::vector<std::vector<double>> reference;
      for (size_t k = 0; k < fs.size(); ++k) {
        for (size_t i = first; i < args.size(); ++i) args[i].assign(args[i].size(), 0.0);
        if (!call_kernel(fs[k], d.returns_status, args)) break;
        const std::vector<std::vector<double>> out(args.begin() + static_cast<long>(first),
                                                   args.end());
        if (k == 0) reference = out;
        for (size_t i = 0; i < out.size() && k > 0; ++i)
          identical = identical && std::memcmp(out[i].data(), reference[i].data(),
                                               out[i].size() * sizeof(double)) == 0;
      }
    }
    if (!call_kernel(fs.front(), d.returns_status, args)) continue;
    long calls = 1;  // about 20 ms a round on the first library
    while (seconds_for(fs.front(), calls) < 0.02 && calls < (1L << 30)) calls *= 2;
    std::vector<double> best(fs.size(), 1e300);
    for (int round = 0; round < 7; ++round)
      for (size_t k = 0; k < fs.size(); ++k)
        best[k] = std::min(best[k], seconds_for(fs[k], calls) / static_cast<double>(calls));
    int ops = -1;
    for (const auto& r : gen.kernels)
      if (r.symbol == symbol) ops = r.ops.total();
    std::string row = fmt::format("| {} | {} | {} |", model.joints.size(), d.name, ops);
    for (double t : best) row += fmt::format(" {:.3g} |", 1e6 * t);
    for (size_t k = 1; k < best.size(); ++k) row += fmt::format(" {:.2f} |", best[k] / best[0]);
    if (fs.size() > 1) row += identical ? " yes |" : " **no** |";
    fmt::print("{}\n", row);
    std::fflush(stdout);
  }
  for (void* h : handles) dlclose(h);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> joints;
  bool compile = true, timing = false;
  int max_function_ops = ars::gen::kMaxFunctionOps, translation_units = 1, jobs = 2;
  std::vector<std::string> flag_sets;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--max-joints" && i + 1 < argc) {
      joints.clear();
      for (int n = 1; n <= std::atoi(argv[i + 1]); ++n) joints.push_back(n);
    }
    if (a == "--joints" && i + 1 < argc) joints = numbers(argv[i + 1]);
    if (a == "--max-function-ops" && i + 1 < argc) max_function_ops = std::atoi(argv[i + 1]);
    if (a == "--no-compile") compile = false;
    if (a == "--translation-units" && i + 1 < argc) translation_units = std::atoi(argv[i + 1]);
    if (a == "--jobs" && i + 1 < argc) jobs = std::max(1, std::atoi(argv[i + 1]));
    if (a == "--cflags" && i + 1 < argc) flag_sets.push_back(argv[i + 1]);
    if (a == "--time-kernels") timing = true;
  }
  if (flag_sets.empty()) flag_sets.push_back("-O2");
  if (joints.empty())
    for (int n = 1; n <= 10; ++n) joints.push_back(n);
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "ars_scaling";
  fs::create_directories(dir);
  {  // the ABI header the generated sources include
    const ars::gen::GeneratedFile abi = ars::gen::generate_abi_header(dir.string());
    std::ofstream(dir / abi.name, std::ios::binary) << abi.contents;
  }

  fmt::print(
      "| n | dof | generation (ms) | B ops | C xi_dot ops | g ops | C matrix ops | forward dyn. "
      "ops "
      "| inverse dyn. ops | ID derivatives ops | FD derivatives ops | regressor ops | base params "
      "| .c size (KiB) | largest function ops | sources | flags | cc wall (s) | cc CPU (s) | cc "
      "peak memory (MiB) |\n");
  fmt::print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  fmt::print(stderr, "ars-bench-scaling: compiling with {}, {} at a time{}\n", ARS_C_COMPILER, jobs,
             timing ? " (-fPIC, linked into a shared library per flag set)" : "");
  for (const int n : joints) {
    const ars::gen::Model model = synthetic_arm(n);
    ars::gen::GenerateOptions options{model.source, dir.string()};
    options.max_function_ops = max_function_ops;
    options.translation_units = translation_units;
    const ars::gen::Generated gen = ars::gen::generate(model, options);
    ars::gen::write_atomically(gen, dir.string());
    auto ops = [&](const std::string& suffix) {
      for (const auto& k : gen.kernels)
        if (k.symbol == "ars_" + model.name + "_" + suffix) return k.ops.total();
      return -1;
    };
    int largest = 0;
    for (const auto& k : gen.kernels) largest = std::max(largest, k.max_function_ops);
    std::vector<fs::path> sources;
    double c_bytes = 0;
    for (const auto& f : gen.files)
      if (f.name.size() > 2 && f.name.substr(f.name.size() - 2) == ".c") {
        sources.push_back(dir / f.name);
        c_bytes += static_cast<double>(f.contents.size());
      }
    std::vector<std::string> libraries;
    for (size_t set = 0; set < flag_sets.size(); ++set) {
      const std::string cflags = flag_sets[set] + (timing ? " -fPIC" : "");
      const fs::path out = dir / fmt::format("set{}", set);
      fs::create_directories(out);
      // Each source's compiler under /usr/bin/time (GNU time): wall seconds, user and system
      // seconds and the peak resident set of the compiler (cc1), in KiB; `jobs` at a time,
      // one script per source, run by xargs.
      const fs::path list = out / "compile.list";
      std::vector<fs::path> objects;
      {
        std::ofstream names(list);
        for (const fs::path& src : sources) {
          const fs::path obj = out / (src.filename().string() + ".o");
          objects.push_back(obj);
          const std::string sh = obj.string() + ".sh";
          std::ofstream(sh) << fmt::format(
              "exec /usr/bin/time -f '%e %U %S %M' -o \"{0}.time\" \"{1}\" {2} -std=c99 -c "
              "\"{3}\" -o \"{0}\"\n",
              obj.string(), ARS_C_COMPILER, cflags, src.string());
          names << sh << "\n";
        }
      }
      const std::string cmd = fmt::format("xargs -P {} -n 1 sh < \"{}\"", jobs, list.string());
      const auto t0 = std::chrono::steady_clock::now();
      const int rc = compile ? std::system(cmd.c_str()) : 0;
      const double compile_s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      double cpu_s = 0, peak_kib = 0;
      bool measured = true;
      for (const fs::path& obj : objects) {
        if (!compile) break;
        double wall = 0, user = 0, sys = 0, kib = 0;
        std::ifstream(obj.string() + ".time") >> wall >> user >> sys >> kib;
        measured = measured && wall > 0;
        cpu_s += user + sys;
        peak_kib = std::max(peak_kib, kib);
      }
      if (rc != 0 || !measured) {
        fmt::print(stderr, "ars-bench-scaling: compiling {} failed (or /usr/bin/time is missing)\n",
                   sources.front().string());
        return 1;
      }
      fmt::print(
          "| {} | {} | {:.1f} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} of {} | {:.0f} | "
          "{} | {} | {} | {} | {} | {} |\n",
          n, model.dof(), 1e3 * gen.seconds, ops("mass_matrix"), ops("coriolis"), ops("gravity"),
          ops("coriolis_matrix"), ops("forward_dynamics"), ops("inverse_dynamics"),
          ops("inverse_dynamics_derivatives"), ops("forward_dynamics_derivatives"),
          ops("regressor"), gen.num_base_params, ars::gen::emit::model_sizes(model, 0).num_params,
          c_bytes / 1024.0, largest, sources.size(), flag_sets[set],
          compile ? fmt::format("{:.2f}", compile_s) : std::string("-"),
          compile ? fmt::format("{:.2f}", cpu_s) : std::string("-"),
          compile ? fmt::format("{:.0f}", peak_kib / 1024.0) : std::string("-"));
      std::fflush(stdout);
      if (timing && compile) {
        const fs::path lib = out / fmt::format("lib{}.so", model.name);
        std::string link =
            fmt::format("\"{}\" -shared -Wl,-Bsymbolic -o \"{}\"", ARS_C_COMPILER, lib.string());
        for (const fs::path& obj : objects) link += fmt::format(" \"{}\"", obj.string());
        link += " -lm";
        if (std::system(link.c_str()) != 0) {
          fmt::print(stderr, "ars-bench-scaling: linking {} failed\n", lib.string());
          return 1;
        }
        libraries.push_back(lib.string());
      }
    }
    if (timing && compile && time_kernels(model, gen, libraries, flag_sets) != 0) return 1;
  }
  return 0;
}

// How the generator scales with the arm: synthetic arms of n revolute joints (n = 1..10 by
// default; axes alternating z, y, x, full inertias, off-axis CoMs) on the reference quadrotor
// body. For each n: generation time, operation counts of the main kernels (and of inverse
// dynamics, its derivatives, the forward-dynamics derivatives and the regressor; the base
// parameters' count), source size, the operations of the largest emitted C function (kernels
// above --max-function-ops are split), and what the C compiler takes on the kernels at -O2
// (each source under /usr/bin/time): the wall time of the whole compile, the CPU time (user +
// system, all processes) and the peak memory of the largest compiler process. With
// --translation-units N the parts are in N sources, compiled --jobs J at a time (default 2).
// Prints a Markdown table.
//
//   build/bin/ars-bench-scaling [--max-joints N | --joints N,M,...] [--max-function-ops N]
//                               [--translation-units N] [--jobs J] [--cflags FLAGS]
//                               [--no-compile]
#include "description/model.hpp"
#include "emit/generate.hpp"
#include "emit/kernels.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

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

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> joints;
  bool compile = true;
  int max_function_ops = ars::gen::kMaxFunctionOps, translation_units = 1, jobs = 2;
  std::string cflags = "-O2";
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
    if (a == "--cflags" && i + 1 < argc) cflags = argv[i + 1];
  }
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
      "| .c size (KiB) | largest function ops | sources | cc wall (s) | cc CPU (s) | cc peak "
      "memory (MiB) |\n");
  fmt::print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  fmt::print(stderr, "ars-bench-scaling: compiling with {} {}, {} at a time\n", ARS_C_COMPILER,
             cflags, jobs);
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
    // Each source's compiler under /usr/bin/time (GNU time): wall seconds, user and system
    // seconds and the peak resident set of the compiler (cc1), in KiB; `jobs` at a time.
    std::vector<fs::path> sources;
    double c_bytes = 0;
    for (const auto& f : gen.files)
      if (f.name.size() > 2 && f.name.substr(f.name.size() - 2) == ".c") {
        sources.push_back(dir / f.name);
        c_bytes += static_cast<double>(f.contents.size());
      }
    // One script per source, run by xargs `jobs` at a time.
    const fs::path list = dir / "compile.list";
    {
      std::ofstream names(list);
      for (const fs::path& src : sources) {
        const std::string sh = src.string() + ".sh";
        std::ofstream(sh) << fmt::format(
            "exec /usr/bin/time -f '%e %U %S %M' -o \"{0}.time\" \"{1}\" {2} -std=c99 -c "
            "\"{0}\" -o \"{0}.o\"\n",
            src.string(), ARS_C_COMPILER, cflags);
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
    for (const fs::path& src : sources) {
      if (!compile) break;
      double wall = 0, user = 0, sys = 0, kib = 0;
      std::ifstream(src.string() + ".time") >> wall >> user >> sys >> kib;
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
        "| {} | {} | {:.1f} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} of {} | {:.0f} | {} "
        "| {} | {} | {} | {} |\n",
        n, model.dof(), 1e3 * gen.seconds, ops("mass_matrix"), ops("coriolis"), ops("gravity"),
        ops("coriolis_matrix"), ops("forward_dynamics"), ops("inverse_dynamics"),
        ops("inverse_dynamics_derivatives"), ops("forward_dynamics_derivatives"), ops("regressor"),
        gen.num_base_params, ars::gen::emit::model_sizes(model, 0).num_params, c_bytes / 1024.0,
        largest, sources.size(), compile ? fmt::format("{:.2f}", compile_s) : std::string("-"),
        compile ? fmt::format("{:.2f}", cpu_s) : std::string("-"),
        compile ? fmt::format("{:.0f}", peak_kib / 1024.0) : std::string("-"));
    std::fflush(stdout);
  }
  return 0;
}

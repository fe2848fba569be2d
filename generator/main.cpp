// ars-gen: generate the dynamic-model kernels of an aerial manipulator.
//
//   ars-gen DESCRIPTION.yaml --out DIR [--float] [--max-function-ops N]
//           [--translation-units N] [--mjcf FILE.xml] [--allow-singular] [--quiet]
//   ars-gen DESCRIPTION.yaml --check DIR [--float] [--max-function-ops N]
//           [--translation-units N] [--quiet]
//   ars-gen --abi DIR
//
// Loads and validates the description, derives B, C, g and the kinematics by Euler-Lagrange,
// writes DIR/NAME.{h,c,hpp,json} (with --float NAME_float.{h,c}, with --translation-units N
// NAME_parts1.c ... NAME_parts<N-1>.c) and the --mjcf file as one
// set (ars::gen::replace_files), and prints each kernel's operation count and generation time.
// --abi DIR writes the model-independent ABI header DIR/ars_kernels.h. Any error is one line on
// stderr and a non-zero exit; nothing is written. --quiet prints nothing but errors and warnings.
#include "description/error.hpp"
#include "description/loader.hpp"
#include "description/mjcf_export.hpp"
#include "emit/generate.hpp"
#include "io/cli.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace {

struct Args {
  std::string description, out, mjcf, check, abi;
  bool quiet = false, single_precision = false, allow_singular = false;
  int max_function_ops = ars::gen::kMaxFunctionOps;
  int translation_units = 1;
};

// The command line into `a`; returns -1 to go on, else the exit status (0 after --help).
int parse(int argc, char** argv, Args& a) {
  CLI::App app(
      "Generates the dynamic-model kernels of an aerial manipulator: DIR/NAME.h, NAME.c,\n"
      "NAME.hpp and NAME.json from the description (YAML, docs/description.md).",
      "ars-gen");
  app.add_option("DESCRIPTION", a.description, "the description file")->type_name("FILE.yaml");
  app.add_option("--out", a.out, "write the model's files into DIR")->type_name("DIR");
  app.add_option("--check", a.check,
                 "write nothing; exit 1 if DIR's files are not what --out DIR would write")
      ->type_name("DIR");
  app.add_flag("--float", a.single_precision,
               "also NAME_float.h and NAME_float.c: the kernels in single precision (_f)");
  app.add_option("--mjcf", a.mjcf, "also export the model as MuJoCo MJCF (default parameters)")
      ->type_name("FILE.xml");
  app.add_flag("--quiet", a.quiet, "print nothing but errors and warnings");
  app.add_flag("--allow-singular", a.allow_singular,
               "generate a model whose mass matrix is singular (it cannot be simulated) with a "
               "warning instead of an error");
  app.add_option("--max-function-ops", a.max_function_ops,
                 fmt::format("split a kernel of more operations into C functions of at most N "
                             "each (bounds the C compiler's time and memory); 0: never (default "
                             "{})",
                             ars::gen::kMaxFunctionOps))
      ->type_name("N")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--translation-units", a.translation_units,
                 fmt::format("write the split kernels' parts into NAME_parts1.c ... "
                             "NAME_parts<N-1>.c beside NAME.c, for a parallel build (1..{}; "
                             "default 1: all in NAME.c)",
                             ars::gen::kMaxTranslationUnits))
      ->type_name("N")
      ->check(ars::io::positive_integer(ars::gen::kMaxTranslationUnits));
  app.add_option("--abi", a.abi,
                 "write DIR/ars_kernels.h, the kernel table's type (without a description)")
      ->type_name("DIR");
  app.set_version_flag("--version", ars::gen::generator_version(),
                       "print the release and the generator's revision, then exit");
  if (const int status = ars::io::parse(app, argc, argv); status >= 0) return status;
  if (!a.abi.empty() && a.description.empty() && a.out.empty() && a.check.empty()) return -1;
  if (a.description.empty()) {
    fmt::print(stderr, "{}\n", ars::io::usage_error(app, "", "expected a DESCRIPTION, found none"));
    return 2;
  }
  if (a.out.empty() == a.check.empty()) {
    fmt::print(stderr, "{}\n",
               ars::io::usage_error(app, "",
                                    fmt::format("expected one of --out DIR, --check DIR, "
                                                "found {}",
                                                a.out.empty() ? "none" : "both")));
    return 2;
  }
  return -1;
}

std::string read_all(const std::string& path) {
  std::ifstream is(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(is), std::istreambuf_iterator<char>());
}

// A path as the banners name it: relative to the current folder when it lies below it, else
// absolute, lexically normal and without a trailing slash, so that ./models/x.yaml, the
// absolute path and models/x.yaml/ give the same files (and --check the same verdict).
std::string label(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path cwd = fs::current_path(ec);
  fs::path p = fs::absolute(path, ec).lexically_normal();
  if (!p.has_filename() && p.has_parent_path() && p != p.root_path()) p = p.parent_path();
  if (!cwd.empty()) {
    const fs::path rel = p.lexically_relative(cwd.lexically_normal());
    if (!rel.empty() && *rel.begin() != "..") return rel.generic_string();
  }
  return p.generic_string();
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  if (const int status = parse(argc, argv, args); status >= 0) return status;
  try {
    if (!args.abi.empty()) {
      ars::gen::Generated abi;
      abi.files = {ars::gen::generate_abi_header(label(args.abi))};
      ars::gen::write_atomically(abi, args.abi);
      if (!args.quiet) fmt::print("ars-gen {}: wrote {}/ars_kernels.h\n", ARS_VERSION, args.abi);
      return 0;
    }
    const ars::gen::Model model = ars::gen::load_description(args.description);
    const std::string& dir = args.check.empty() ? args.out : args.check;
    const ars::gen::GenerateOptions options{label(args.description), label(dir),
                                            args.single_precision,   args.allow_singular,
                                            args.max_function_ops,   args.translation_units};
    const ars::gen::Generated gen = ars::gen::generate(model, options);
    for (const std::string& w : gen.warnings) fmt::print(stderr, "ars-gen: warning: {}\n", w);
    if (!args.check.empty()) {
      // The files --out DIR would write, compared byte for byte with DIR's, and none of the
      // model's files that --out DIR would remove.
      const std::string again = fmt::format("run build/bin/ars-gen {} --out {}{}", args.description,
                                            args.check, ars::gen::generate_flags(options));
      for (const ars::gen::GeneratedFile& f : gen.files) {
        const std::string path = args.check + "/" + f.name;
        if (read_all(path) != f.contents) {
          fmt::print(stderr, "ars-gen: {} is stale: {}\n", path, again);
          return 1;
        }
      }
      for (const std::string& name : gen.owned) {
        const bool written = std::any_of(gen.files.begin(), gen.files.end(),
                                         [&](const auto& f) { return f.name == name; });
        const std::string path = args.check + "/" + name;
        if (!written && std::filesystem::exists(std::filesystem::symlink_status(path))) {
          fmt::print(stderr, "ars-gen: {} is stale (this generation does not write it): {}\n", path,
                     again);
          return 1;
        }
      }
      if (!args.quiet)
        fmt::print("ars-gen: {} is up to date with {}\n", args.check, args.description);
      return 0;
    }
    std::vector<ars::gen::OutputFile> extra;
    if (!args.mjcf.empty()) extra.push_back({args.mjcf, ars::gen::to_mjcf(model)});
    ars::gen::write_atomically(gen, args.out, extra);
    if (!args.quiet) {
      fmt::print("ars-gen {}: model '{}' ({} dof: 6 + {} joints), from {}\n",
                 ars::gen::generator_version(), model.name, model.dof(), model.joints.size(),
                 args.description);
      for (const std::string& note : model.notes) fmt::print("  note: {}\n", note);
      fmt::print("  {:<44} {:>6} {:>6} {:>5} {:>5} {:>7} {:>9}\n", "kernel", "mul", "add", "div",
                 "trig", "total", "time");
      for (const ars::gen::KernelReport& k : gen.kernels)
        fmt::print("  {:<44} {:>6} {:>6} {:>5} {:>5} {:>7} {:>7.2f}ms\n", k.symbol, k.ops.mul,
                   k.ops.add, k.ops.div, k.ops.trig, k.ops.total(), 1e3 * k.seconds);
      fmt::print("  generated in {:.3f} s: ", gen.seconds);
      for (size_t i = 0; i < gen.files.size(); ++i)
        fmt::print("{}{}/{} ({} bytes)", i ? ", " : "", args.out, gen.files[i].name,
                   gen.files[i].contents.size());
      fmt::print("\n");
    }
    return 0;
  } catch (const ars::gen::DescriptionError& e) {
    fmt::print(stderr, "ars-gen: error: {}\n", ars::io::one_line(e.what()));
    return 1;
  } catch (const std::exception& e) {
    fmt::print(stderr, "ars-gen: error: {}\n",
               ars::io::one_line(args.description + ": " + e.what()));
    return 1;
  }
}

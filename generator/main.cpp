// ars-gen: generate the dynamic-model kernels of an aerial manipulator.
//
//   ars-gen DESCRIPTION.yaml --out DIR [--float] [--mjcf FILE.xml] [--quiet]
//   ars-gen DESCRIPTION.yaml --check DIR [--float]
//   ars-gen --abi DIR
//
// Loads and validates the description, derives B, C, g and the kinematics by Euler-Lagrange,
// writes DIR/NAME.{h,c,hpp,json} (and with --float NAME_float.{h,c}) atomically, and prints each kernel's operation count and
// generation time. --abi DIR writes the model-independent ABI header DIR/ars_kernels.h.
// Any error is one line on stderr and a non-zero exit; nothing is written.
#include "description/error.hpp"
#include "description/loader.hpp"
#include "description/mjcf_export.hpp"
#include "emit/generate.hpp"
#include "io/cli.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace {

struct Args {
  std::string description, out, mjcf, check, abi;
  bool quiet = false, single_precision = false;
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
  app.add_flag("--quiet", a.quiet, "print nothing but errors");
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
               ars::io::usage_error(app, "", fmt::format("expected one of --out DIR, --check DIR, "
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

void write_text_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream os(tmp, std::ios::binary | std::ios::trunc);
    os << text;
    if (!os) throw std::runtime_error(fmt::format("{}: cannot write", tmp));
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  if (const int status = parse(argc, argv, args); status >= 0) return status;
  try {
    if (!args.abi.empty()) {
      ars::gen::write_atomically({{ars::gen::generate_abi_header(args.abi)}, {}, 0.0}, args.abi);
      if (!args.quiet) fmt::print("ars-gen {}: wrote {}/ars_kernels.h\n", ARS_VERSION, args.abi);
      return 0;
    }
    const ars::gen::Model model = ars::gen::load_description(args.description);
    if (!args.check.empty()) {
      // The files --out DIR would write, compared byte for byte with DIR's.
      const ars::gen::Generated gen =
          ars::gen::generate(model, {args.description, args.check, args.single_precision});
      for (const ars::gen::GeneratedFile& f : gen.files) {
        const std::string path = args.check + "/" + f.name;
        if (read_all(path) != f.contents) {
          fmt::print(stderr, "ars-gen: {} is stale: run build/bin/ars-gen {} --out {}{}\n", path,
                     args.description, args.check, args.single_precision ? " --float" : "");
          return 1;
        }
      }
      fmt::print("ars-gen: {} is up to date with {}\n", args.check, args.description);
      return 0;
    }
    const ars::gen::Generated gen =
        ars::gen::generate(model, {args.description, args.out, args.single_precision});
    ars::gen::write_atomically(gen, args.out);
    if (!args.mjcf.empty()) write_text_atomically(args.mjcf, ars::gen::to_mjcf(model));
    if (!args.quiet) {
      fmt::print("ars-gen {}: model '{}' ({} dof: 6 + {} joints), from {}\n",
                 ars::gen::generator_version(),
                 model.name, model.dof(), model.joints.size(), args.description);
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
    fmt::print(stderr, "ars-gen: error: {}\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    fmt::print(stderr, "ars-gen: error: {}: {}\n", args.description, e.what());
    return 1;
  }
}

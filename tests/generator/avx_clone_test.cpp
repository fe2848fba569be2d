// Kernels defined with an AVX clone (emit::BuiltBody::avx_clone, ARS_AVX_CLONE) compute bitwise
// what their generic code computes: every cloned kernel of the reference model, double and
// float, on both bases, compiled here three ways (as shipped, the generic code only, the AVX
// code only) and evaluated at the same seeded states. Which kernels are cloned is read from the
// generated sources (their ARS_AVX_CLONE lines), so a kernel cloned later is compared too.
#include "description/loader.hpp"
#include "description/parameters.hpp"
#include "emit/c_emitter.hpp"
#include "emit/generate.hpp"
#include "emit/kernels.hpp"
#include "support/command.hpp"

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using ars::test::fresh_folder;
using ars::test::run_command;

namespace {

const fs::path kScratch = fs::path(ARS_BINARY_DIR) / "test-gen-avx-clone";

// The four sources the test compiles: model, file, symbol suffix, C type.
struct Source {
  std::string model, file, suffix, type;
};
const std::vector<Source> kSources = {{"reference", "reference", "", "double"},
                                      {"reference", "reference_float", "_f", "float"},
                                      {"reference_quat", "reference_quat", "", "double"},
                                      {"reference_quat", "reference_quat_float", "_f", "float"}};

void generate(const std::string& name, const fs::path& out) {
  const ars::gen::Model model =
      ars::gen::load_description(std::string(ARS_SOURCE_DIR) + "/models/" + name + ".yaml");
  ars::gen::GenerateOptions options{"models/" + name + ".yaml", "out"};
  options.single_precision = true;
  ars::gen::write_atomically(ars::gen::generate(model, options), out.string());
}

// The symbols defined after an ARS_AVX_CLONE line in `c`.
std::set<std::string> cloned_symbols(const std::string& c) {
  std::set<std::string> out;
  for (size_t at = c.find("\nARS_AVX_CLONE\n"); at != std::string::npos;
       at = c.find("\nARS_AVX_CLONE\n", at + 1)) {
    const size_t name = c.find(' ', at + 15) + 1;
    out.insert(c.substr(name, c.find('(', name) - name));
  }
  return out;
}

// The cloned kernels cut out of the generated sources (the macro's definition and the double
// kernels' sin and cos routine once, then each definition from its ARS_AVX_CLONE line to its
// closing brace): a smaller file to compile.
std::string cloned_kernels(const fs::path& dir) {
  std::string out = "#include <math.h>\n";
  for (const Source& s : kSources) out += "#include \"" + s.file + ".h\"\n";
  bool macro = false;
  for (const Source& s : kSources) {
    const std::string c = ars::test::slurp(dir / (s.file + ".c"));
    const size_t first = c.find("\n#ifndef ARS_AVX_CLONE\n");
    REQUIRE(first != std::string::npos);
    if (!macro) {
      const std::string end = "#ifndef ARS_AVX_CLONE\n#define ARS_AVX_CLONE\n#endif\n";
      out += c.substr(first, c.find(end, first) + end.size() - first);
      REQUIRE(c.find(ars::gen::emit::sincos_routine()) != std::string::npos);
      out += ars::gen::emit::sincos_routine();
      macro = true;
    }
    for (size_t at = c.find("\nARS_AVX_CLONE\n"); at != std::string::npos;
         at = c.find("\nARS_AVX_CLONE\n", at + 1))
      out += c.substr(at, c.find("\n}\n", at) + 3 - at);
  }
  return out;
}

// A driver that calls every cloned kernel at four seeded states (the description's default
// parameters, unit quaternions) and prints, for each, its status and each output's count of
// nonzero entries and FNV-1a hash of its bytes: equal lines are equal bits. `called` gets
// the symbols it calls.
std::string driver(const fs::path& dir, std::set<std::string>* called) {
  std::ostringstream d;
  d << "#include <math.h>\n#include <stdio.h>\n#include <string.h>\n";
  for (const Source& s : kSources) d << "#include \"" + s.file + ".h\"\n";
  d << R"(enum { N = 4096 };
static unsigned seed = 2024u;
static double next(void) {
  seed = seed * 1103515245u + 12345u;
  return ((seed >> 8) % 2000) / 1000.0 - 1.0;
}
#define REPORT(T, name, status, n)                                                         \
  do {                                                                                     \
    int o_, i_;                                                                            \
    printf("%s status %d", name, status);                                                  \
    for (o_ = 0; o_ < (n); ++o_) {                                                         \
      unsigned long long h_ = 14695981039346656037ull;                                     \
      const unsigned char* b_ = (const unsigned char*)out_##T[o_];                         \
      int nz_ = 0;                                                                         \
      for (i_ = 0; i_ < N; ++i_) nz_ += out_##T[o_][i_] != 0;                              \
      for (i_ = 0; i_ < (int)sizeof out_##T[o_]; ++i_) h_ = (h_ ^ b_[i_]) * 1099511628211ull; \
      printf(" %d:%016llx", nz_, h_);                                                      \
    }                                                                                      \
    printf("\n");                                                                          \
  } while (0)
static double out_double[4][N];
static float out_float[4][N];
)";
  for (const Source& s : kSources) {
    const ars::gen::Model model =
        ars::gen::load_description(std::string(ARS_SOURCE_DIR) + "/models/" + s.model + ".yaml");
    const std::vector<double> theta = ars::gen::default_parameters(model);
    const std::set<std::string> cloned = cloned_symbols(ars::test::slurp(dir / (s.file + ".c")));
    const bool quat = model.base_kind == ars::gen::BaseKind::kQuaternion;
    std::string theta_init;
    for (double t : theta) theta_init += fmt::format("({}){:a}, ", s.type, t);
    d << "static void run_" << s.file << "(void) {\n"
      << "  static const " << s.type << " theta[] = {" << theta_init << "};\n"
      << "  " << s.type << " xi[32], xi_dot[32], xi_ddot[32], u_bar[32], dt[1] = {1e-3f};\n"
      << "  int trial, i;\n  double norm;\n  (void)xi_ddot, (void)u_bar, (void)dt;\n"
      << "  for (trial = 0; trial < 4; ++trial) {\n"
      << "    for (i = 0; i < 32; ++i)\n"
      << "      xi[i] = next(), xi_dot[i] = next(), xi_ddot[i] = next(), u_bar[i] = next();\n";
    if (quat)
      d << "    norm = sqrt(xi[3] * xi[3] + xi[4] * xi[4] + xi[5] * xi[5] + xi[6] * xi[6]);\n"
        << "    for (i = 3; i < 7; ++i) xi[i] = xi[i] / norm;\n";
    else
      d << "    norm = 0;\n    (void)norm;\n";
    for (const ars::gen::emit::KernelDescriptor& k : ars::gen::emit::kernel_descriptors()) {
      const std::string symbol = "ars_" + s.model + "_" + k.name + s.suffix;
      if (!cloned.count(symbol)) continue;
      called->insert(symbol);
      std::string args;
      for (const std::string& in : k.inputs) args += in + ", ";
      for (size_t o = 0; o < k.outputs.size(); ++o)
        args += fmt::format("out_{}[{}]{}", s.type, o, o + 1 < k.outputs.size() ? ", " : "");
      const std::string call =
          k.returns_status ? symbol + "(" + args + ")" : "(" + symbol + "(" + args + "), 0)";
      d << "    memset(out_" << s.type << ", 0, sizeof out_" << s.type << ");\n"
        << "    REPORT(" << s.type << ", \"" << symbol << "\", " << call << ", " << k.outputs.size()
        << ");\n";
    }
    d << "  }\n}\n";
  }
  d << "int main(void) {\n";
  for (const Source& s : kSources) d << "  run_" << s.file << "();\n";
  d << "  return 0;\n}\n";
  return d.str();
}

// The driver built with the cloned kernels and `defines` (this build's C compiler, every
// warning an error), and what it printed.
std::string evaluate(const fs::path& dir, const std::string& defines) {
  const fs::path exe = dir / "driver";
  const std::string cc = std::string(ARS_CC) + " -std=gnu99 -O2 -Wall -Wextra -Werror " + defines +
                         " -I" + dir.string() + " -I" + ARS_SOURCE_DIR + "/generated/abi " +
                         (dir / "cloned.c").string() + " " + (dir / "driver.c").string() +
                         " -lm -o " + exe.string();
  const ars::test::CommandResult built = run_command(cc, dir);
  INFO(cc);
  INFO(built.err);
  REQUIRE(built.status == 0);
  const ars::test::CommandResult run = run_command(exe.string(), dir);
  REQUIRE(run.status == 0);
  return run.out;
}

}  // namespace

TEST_CASE("kernels with an AVX clone: the same bits as their generic code",
          "[generator][avx_clone]") {
  const fs::path dir = fresh_folder(kScratch, "models");
  generate("reference", dir);
  generate("reference_quat", dir);
  // The clone attribute is defined, and the regressor (at least) carries it, in double and
  // float, on both bases (so the comparison below compares two codes where the compiler
  // supports clones).
  std::set<std::string> cloned;
  for (const Source& s : kSources) {
    INFO(s.file);
    const std::string c = ars::test::slurp(dir / (s.file + ".c"));
    CHECK(c.find("#define ARS_AVX_CLONE __attribute__((target_clones(\"avx\", \"default\")))") !=
          std::string::npos);
    const std::set<std::string> here = cloned_symbols(c);
    CHECK(here.count("ars_" + s.model + "_regressor" + s.suffix) == 1);
    cloned.insert(here.begin(), here.end());
  }
  std::set<std::string> called;
  std::ofstream(dir / "driver.c") << driver(dir, &called);
  std::ofstream(dir / "cloned.c") << cloned_kernels(dir);
  // Every cloned kernel is a descriptor's and is called.
  CHECK(called == cloned);

  const std::string shipped = evaluate(dir, "");
  const std::string generic = evaluate(dir, "-DARS_AVX_CLONE=");
  // One line per kernel and state; each kernel succeeded and wrote every output.
  std::istringstream lines(shipped);
  int count = 0;
  for (std::string line; std::getline(lines, line); ++count) {
    INFO(line);
    CHECK(line.find(" status 0 ") != std::string::npos);
    CHECK(line.find(" 0:") == std::string::npos);
  }
  CHECK(count == 4 * static_cast<int>(cloned.size()));
  CHECK(shipped == generic);
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
  if (__builtin_cpu_supports("avx")) {
    const std::string avx = evaluate(dir, "'-DARS_AVX_CLONE=__attribute__((target(\"avx\")))'");
    CHECK(avx == generic);
  } else {
    WARN("this CPU has no AVX: the AVX code was not run");
  }
#endif
}

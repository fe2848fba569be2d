// Kernels defined with an AVX clone (emit::BuiltBody::avx_clone, ARS_AVX_CLONE: the regressor)
// compute bitwise what their generic code computes: the reference model's double and float
// kernels on both bases, compiled here three ways (as shipped, the generic code only, the AVX
// code only) and evaluated at the same seeded states.
#include "description/loader.hpp"
#include "emit/c_emitter.hpp"
#include "emit/generate.hpp"
#include "support/command.hpp"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <string>

namespace fs = std::filesystem;
using ars::test::fresh_folder;
using ars::test::run_command;

namespace {

const fs::path kScratch = fs::path(ARS_BINARY_DIR) / "test-gen-avx-clone";

constexpr const char* kDriver = R"(#include "reference.h"
#include "reference_float.h"
#include "reference_quat.h"
#include "reference_quat_float.h"
#include <stdio.h>
enum { NV = ARS_REFERENCE_NV, NP = ARS_REFERENCE_NUM_PARAMS, NQ = ARS_REFERENCE_QUAT_NQ };
static void put(const char* name, const double* v, int n) {
  int i;
  printf("%s", name);
  for (i = 0; i < n; ++i) printf(" %a", v[i]);
  printf("\n");
}
static void put_f(const char* name, const float* v, int n) {
  int i;
  printf("%s", name);
  for (i = 0; i < n; ++i) printf(" %a", (double)v[i]);
  printf("\n");
}
int main(void) {
  static double theta[NP], xi[NQ], v[NV], a[NV], Y[NV * NP];
  static float theta_f[NP], xi_f[NQ], v_f[NV], a_f[NV], Y_f[NV * NP];
  unsigned s = 2024u;
  int trial, i;
  for (i = 0; i < NP; ++i) {
    s = s * 1103515245u + 12345u; theta[i] = ((s >> 8) % 2000) / 100.0;
    theta_f[i] = (float)theta[i];
  }
  for (trial = 0; trial < 4; ++trial) {
    for (i = 0; i < NQ; ++i) {
      s = s * 1103515245u + 12345u; xi[i] = ((s >> 8) % 2000) / 1000.0 - 1.0;
      xi_f[i] = (float)xi[i];
    }
    for (i = 0; i < NV; ++i) {
      s = s * 1103515245u + 12345u; v[i] = ((s >> 8) % 2000) / 1000.0 - 1.0;
      s = s * 1103515245u + 12345u; a[i] = ((s >> 8) % 2000) / 1000.0 - 1.0;
      v_f[i] = (float)v[i], a_f[i] = (float)a[i];
    }
    ars_reference_regressor(theta, xi, v, a, Y), put("Y", Y, NV * NP);
    ars_reference_regressor_f(theta_f, xi_f, v_f, a_f, Y_f), put_f("Y_f", Y_f, NV * NP);
    ars_reference_quat_regressor(theta, xi, v, a, Y), put("Yq", Y, NV * NP);
    ars_reference_quat_regressor_f(theta_f, xi_f, v_f, a_f, Y_f), put_f("Yq_f", Y_f, NV * NP);
  }
  return 0;
}
)";

void generate(const std::string& name, const fs::path& out) {
  const ars::gen::Model model =
      ars::gen::load_description(std::string(ARS_SOURCE_DIR) + "/models/" + name + ".yaml");
  ars::gen::GenerateOptions options{"models/" + name + ".yaml", "out"};
  options.single_precision = true;
  ars::gen::write_atomically(ars::gen::generate(model, options), out.string());
}

// The cloned kernels cut out of the generated sources (the macro's definition and the double
// kernels' sin and cos routine once, then each definition from its ARS_AVX_CLONE line to its
// closing brace): a small file to compile.
std::string cloned_kernels(const fs::path& dir) {
  std::string out =
      "#include \"reference.h\"\n#include \"reference_float.h\"\n"
      "#include \"reference_quat.h\"\n#include \"reference_quat_float.h\"\n"
      "#include <math.h>\n";
  bool macro = false;
  for (const char* f :
       {"reference.c", "reference_float.c", "reference_quat.c", "reference_quat_float.c"}) {
    const std::string c = ars::test::slurp(dir / f);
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
  // The regressor is emitted with the clone attribute, in double and float, on both bases (so
  // the comparison below compares two codes where the compiler supports clones).
  for (const char* f :
       {"reference.c", "reference_float.c", "reference_quat.c", "reference_quat_float.c"}) {
    INFO(f);
    const std::string c = ars::test::slurp(dir / f);
    CHECK(c.find("#define ARS_AVX_CLONE __attribute__((target_clones(\"avx\", \"default\")))") !=
          std::string::npos);
    CHECK(c.find("ARS_AVX_CLONE\nvoid ars_reference_") != std::string::npos);
  }
  std::ofstream(dir / "driver.c") << kDriver;
  std::ofstream(dir / "cloned.c") << cloned_kernels(dir);

  const std::string shipped = evaluate(dir, "");
  const std::string generic = evaluate(dir, "-DARS_AVX_CLONE=");
  CHECK(shipped.size() > 4 * 11 * 62 * 4);  // four kernels' outputs at four states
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

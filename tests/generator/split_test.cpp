// Large kernels are emitted as static functions of a bounded number of operations
// (GenerateOptions::max_function_ops, emit::SplitOptions): every function of the emitted C stays
// within the budget, and the split kernels compute bitwise what the unsplit ones compute (both
// compiled here and evaluated at the same seeded states).
#include "description/loader.hpp"
#include "emit/generate.hpp"
#include "support/command.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using ars::test::fresh_folder;
using ars::test::run_command;

namespace {

const fs::path kScratch = fs::path(ARS_BINARY_DIR) / "test-gen-split";

ars::gen::Generated generate_reference(int max_function_ops, const fs::path& out,
                                       int translation_units = 1) {
  const ars::gen::Model model =
      ars::gen::load_description(std::string(ARS_SOURCE_DIR) + "/models/reference.yaml");
  ars::gen::GenerateOptions options{"models/reference.yaml", "out"};
  options.max_function_ops = max_function_ops;
  options.translation_units = translation_units;
  ars::gen::Generated gen = ars::gen::generate(model, options);
  ars::gen::write_atomically(gen, out.string());
  return gen;
}

struct Function {
  std::string signature;
  // statements `const double tK = ...;`, one operation each, and the sines and cosines of an
  // `ars_sincos_n(tK, m);` batch, one each (the distinct tK[j], j >= m, the function reads)
  int operations = 0;
};

// Every function definition of a generated C source, with its operations; not the sin and cos
// routine the kernels call (emit::sincos_routine, tests/generator/sincos_test.cpp).
std::vector<Function> functions_of(const std::string& c) {
  std::vector<Function> out;
  std::istringstream in(c);
  bool inside = false, routine = false;
  std::map<std::string, int> batches;  // tK -> m
  std::set<std::string> trig;          // the batches' tK[j], j >= m, read
  const std::regex batch_call(R"(^  ars_sincos_n\((t\d+), (\d+)\);$)"), entry(R"((t\d+)\[(\d+)\])");
  for (std::string line; std::getline(in, line);) {
    if (!inside && !line.empty() && line.back() == '{' && line.find('(') != std::string::npos &&
        line.rfind("  ", 0) != 0) {
      routine = line.find("ars_sincos_n(") != std::string::npos;
      if (!routine) out.push_back({line, 0});
      inside = true;
    } else if (inside && line == "}") {
      if (!routine) out.back().operations += static_cast<int>(trig.size());
      inside = false, batches.clear(), trig.clear();
    } else if (inside && !routine) {
      std::smatch m;
      if (line.rfind("  const double t", 0) == 0) ++out.back().operations;
      if (std::regex_match(line, m, batch_call)) batches[m[1].str()] = std::stoi(m[2].str());
      for (auto it = std::sregex_iterator(line.begin(), line.end(), entry);
           it != std::sregex_iterator(); ++it) {
        const auto b = batches.find((*it)[1].str());
        if (b != batches.end() && std::stoi((*it)[2].str()) >= b->second)
          trig.insert((*it)[0].str());
      }
    }
  }
  return out;
}

// Whether a function is a split kernel's part (SYMBOL_partK).
bool is_part(const Function& f) {
  for (size_t at = f.signature.find("_part"); at != std::string::npos;
       at = f.signature.find("_part", at + 1))
    if (at + 5 < f.signature.size() &&
        std::isdigit(static_cast<unsigned char>(f.signature[at + 5])))
      return true;
  return false;
}

// A program that evaluates the kernels of `reference.c` at seeded states and prints every
// output in hexadecimal floating point (exact).
constexpr const char* kDriver = R"(#include "reference.h"
#include <stdio.h>
static void put(const char* name, const double* v, int n) {
  int i;
  printf("%s", name);
  for (i = 0; i < n; ++i) printf(" %a", v[i]);
  printf("\n");
}
int main(void) {
  const ars_kernels* k = ars_reference_kernels();
  enum { NV = ARS_REFERENCE_NV, NP = ARS_REFERENCE_NUM_PARAMS, NB = ARS_REFERENCE_NUM_BASE_PARAMS };
  static double theta[NP], xi[NV], v[NV], a[NV], u[NV], dt = 1e-3;
  static double B[NV * NV], C[NV * NV], h[NV], c[NV], g[NV], tau[NV], TU[2];
  static double d1[NV * NV], d2[NV * NV], d3[NV * NV], x1[NV], x2[NV];
  static double A[4 * NV * NV], Bu[2 * NV * NV], Y[NV * NP], Yb[NV * NB], tb[NB];
  unsigned s = 12345u;
  int trial, i;
  k->default_parameters(theta);
  for (trial = 0; trial < 3; ++trial) {
    for (i = 0; i < NV; ++i) {
      s = s * 1103515245u + 12345u; xi[i] = ((s >> 8) % 2000) / 1000.0 - 1.0;
      s = s * 1103515245u + 12345u; v[i] = ((s >> 8) % 2000) / 1000.0 - 1.0;
      s = s * 1103515245u + 12345u; a[i] = ((s >> 8) % 2000) / 1000.0 - 1.0;
      s = s * 1103515245u + 12345u; u[i] = ((s >> 8) % 2000) / 100.0 - 10.0;
    }
    k->mass_matrix(theta, xi, B), put("B", B, NV * NV);
    k->coriolis(theta, xi, v, c), put("c", c, NV);
    k->coriolis_matrix(theta, xi, v, C), put("C", C, NV * NV);
    k->gravity(theta, xi, g), put("g", g, NV);
    k->bias(theta, xi, v, h), put("h", h, NV);
    k->energy(theta, xi, v, TU), put("TU", TU, 2);
    printf("fd %d\n", k->forward_dynamics(theta, xi, v, u, x1)), put("a", x1, NV);
    k->inverse_dynamics(theta, xi, v, a, tau), put("tau", tau, NV);
    k->inverse_dynamics_derivatives(theta, xi, v, a, d1, d2), put("dtau", d1, NV * NV),
        put("dtau_v", d2, NV * NV);
    printf("fdd %d\n", k->forward_dynamics_derivatives(theta, xi, v, u, x1, d1, d2, d3));
    put("da", d1, NV * NV), put("da_v", d2, NV * NV), put("Binv", d3, NV * NV);
    printf("step %d\n", k->step_derivatives(theta, xi, v, u, &dt, x1, x2, A, Bu));
    put("x", x1, NV), put("xd", x2, NV), put("A", A, 4 * NV * NV), put("Bu", Bu, 2 * NV * NV);
    k->regressor(theta, xi, v, a, Y), put("Y", Y, NV * NP);
    k->base_regressor(theta, xi, v, a, Yb), put("Yb", Yb, NV * NB);
    k->base_parameters(theta, tb), put("tb", tb, NB);
  }
  return 0;
}
)";

// Builds `dir`'s `sources` with the driver (this build's C compiler, every warning an error)
// and returns what it printed.
std::string evaluate(const fs::path& dir,
                     const std::vector<std::string>& sources = {"reference.c"}) {
  std::ofstream(dir / "driver.c") << kDriver;
  std::string files;
  for (const std::string& f : sources) files += (dir / f).string() + " ";
  const std::string cc = std::string(ARS_CC) + " -std=c99 -O1 -Wall -Wextra -Werror -I" +
                         (dir.string()) + " -I" + ARS_SOURCE_DIR + "/generated/abi " + files +
                         (dir / "driver.c").string() + " -lm -o " + (dir / "driver").string();
  const ars::test::CommandResult built = run_command(cc, dir);
  INFO(built.err);
  REQUIRE(built.status == 0);
  const ars::test::CommandResult run = run_command((dir / "driver").string(), dir);
  REQUIRE(run.status == 0);
  return run.out;
}

}  // namespace

TEST_CASE("split kernels: no function above the budget, the same values as unsplit",
          "[generator][split]") {
  constexpr int kBudget = 300;
  const fs::path whole = fresh_folder(kScratch, "whole"), split = fresh_folder(kScratch, "split");
  const ars::gen::Generated g0 = generate_reference(0, whole);
  const ars::gen::Generated gs = generate_reference(kBudget, split);

  // Unsplit, kernels exceed the budget (the test means something); split, none does.
  const std::vector<Function> f0 = functions_of(ars::test::slurp(whole / "reference.c"));
  const std::vector<Function> fs_ = functions_of(ars::test::slurp(split / "reference.c"));
  auto largest = [](const std::vector<Function>& f) {
    return std::max_element(
               f.begin(), f.end(),
               [](const Function& a, const Function& b) { return a.operations < b.operations; })
        ->operations;
  };
  CHECK(largest(f0) > 10 * kBudget);
  for (const Function& f : fs_) {
    INFO(f.signature);
    CHECK(f.operations <= kBudget);
  }
  CHECK(fs_.size() > f0.size() + 50);
  // The report says the same, kernel by kernel, and the operation counts do not change.
  REQUIRE(g0.kernels.size() == gs.kernels.size());
  for (size_t i = 0; i < gs.kernels.size(); ++i) {
    INFO(gs.kernels[i].symbol);
    CHECK(gs.kernels[i].ops.total() == g0.kernels[i].ops.total());
    CHECK(gs.kernels[i].max_function_ops <= kBudget);
    CHECK(g0.kernels[i].functions == 1);
    if (g0.kernels[i].max_function_ops > kBudget) CHECK(gs.kernels[i].functions > 1);
  }
  // The banner says how to regenerate the split files.
  CHECK(ars::test::slurp(split / "reference.c").find("--max-function-ops 300") !=
        std::string::npos);

  // The same values, bit for bit, at three seeded states.
  const std::string v0 = evaluate(whole), vs = evaluate(split);
  CHECK(std::count(v0.begin(), v0.end(), '\n') == 3 * 23);
  CHECK(v0.find("nan") == std::string::npos);
  CHECK(vs == v0);
}

TEST_CASE("split kernels: regeneration is byte-identical", "[generator][split]") {
  const fs::path a = fresh_folder(kScratch, "again_a"), b = fresh_folder(kScratch, "again_b");
  generate_reference(500, a);
  generate_reference(500, b);
  for (const char* f : {"reference.c", "reference.h", "reference.hpp", "reference.json"}) {
    INFO(f);
    CHECK(ars::test::slurp(a / f) == ars::test::slurp(b / f));
  }
}

TEST_CASE("split kernels in several translation units: the same values, the file set follows",
          "[generator][split]") {
  constexpr int kBudget = 300;
  const fs::path whole = fresh_folder(kScratch, "tu_whole"), tu = fresh_folder(kScratch, "tu");
  generate_reference(0, whole);
  const ars::gen::Generated g = generate_reference(kBudget, tu, 4);
  const std::vector<std::string> sources = {"reference.c", "reference_parts1.c",
                                            "reference_parts2.c", "reference_parts3.c"};
  // The manifest lists the sources; reference.c defines no part, the parts files do, each
  // within the budget and with a share of the operations.
  const std::string manifest = ars::test::slurp(tu / "reference.json");
  CHECK(manifest.find(R"("sources": ["reference.c", "reference_parts1.c", "reference_parts2.c", )"
                      R"("reference_parts3.c"])") != std::string::npos);
  const std::string main_c = ars::test::slurp(tu / "reference.c");
  for (const Function& f : functions_of(main_c)) {
    INFO(f.signature);
    CHECK_FALSE(is_part(f));
  }
  CHECK(main_c.find("--translation-units 4") != std::string::npos);
  int total_ops = 0, kernel_ops = 0;
  std::vector<int> file_ops;
  for (size_t k = 1; k < sources.size(); ++k) {
    INFO(sources[k]);
    const std::vector<Function> fns = functions_of(ars::test::slurp(tu / sources[k]));
    int ops = 0;
    for (const Function& f : fns) {
      INFO(f.signature);
      CHECK(is_part(f));
      CHECK(f.operations <= kBudget);
      ops += f.operations;
    }
    file_ops.push_back(ops);
    total_ops += ops;
  }
  for (const ars::gen::KernelReport& r : g.kernels)
    if (r.functions > 1) kernel_ops += r.ops.total();
  CHECK(total_ops >= kernel_ops);  // every split kernel's operations are in the parts files
  for (const int ops : file_ops) {
    CHECK(ops > total_ops / 6);  // about a third each
    CHECK(ops < total_ops / 2);
  }
  // Bit for bit the unsplit kernels' values.
  const std::string v0 = evaluate(whole), vt = evaluate(tu, sources);
  CHECK(std::count(v0.begin(), v0.end(), '\n') == 3 * 23);
  CHECK(vt == v0);

  // Regenerated into the same folder with fewer units: the extra parts files are removed.
  generate_reference(kBudget, tu, 2);
  CHECK(fs::exists(tu / "reference_parts1.c"));
  CHECK_FALSE(fs::exists(tu / "reference_parts2.c"));
  CHECK_FALSE(fs::exists(tu / "reference_parts3.c"));
  CHECK(evaluate(tu, {"reference.c", "reference_parts1.c"}) == v0);
  generate_reference(kBudget, tu, 1);
  CHECK_FALSE(fs::exists(tu / "reference_parts1.c"));
}

// The double kernels' sin and cos (emit::sincos_routine, ars_sincos_n): the emitted C, compiled
// here with this build's C compiler (every warning an error) into a driver, against long double
// sinl and cosl (64-bit significands) over millions of angles, and against libm where it falls
// back to libm; its error is stated in units in the last place of the double result.
#include "emit/c_emitter.hpp"
#include "support/command.hpp"

#include <catch2/catch.hpp>

#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using ars::test::fresh_folder;
using ars::test::run_command;

namespace {

const fs::path kScratch = fs::path(ARS_BINARY_DIR) / "test-gen-sincos";

// Reads doubles from argv[1] and writes each one's sin and cos (in pairs) to argv[2], the angles
// passed to ars_sincos_n argv[3] at a time (the last batch shorter).
constexpr const char* kDriver = R"(
#include <stdio.h>
#include <stdlib.h>

int main(int argc, char** argv) {
  FILE* in = fopen(argv[1], "rb");
  FILE* out = fopen(argv[2], "wb");
  const int batch = atoi(argv[3]);
  double* v = (double*)malloc(3 * (size_t)batch * sizeof(double));
  int n, j;
  (void)argc;
  while ((n = (int)fread(v, sizeof(double), (size_t)batch, in)) > 0) {
    ars_sincos_n(v, n);
    for (j = 0; j < n; ++j) {
      fwrite(&v[n + j], sizeof(double), 1, out);
      fwrite(&v[2 * n + j], sizeof(double), 1, out);
    }
  }
  free(v);
  return fclose(out) != 0;
}
)";

// The driver built from the emitted routine in `dir` (with `flags` added), its path.
fs::path build_driver(const fs::path& dir, const std::string& flags = "") {
  std::ofstream(dir / "driver.c") << "#include <math.h>\n"
                                  << ars::gen::emit::sincos_routine() << kDriver;
  const fs::path exe = dir / "driver";
  const ars::test::CommandResult built =
      run_command(std::string(ARS_CC) + " -std=c99 -O2 -Wall -Wextra -Wpedantic -Werror " + flags +
                      " " + (dir / "driver.c").string() + " -lm -o " + exe.string(),
                  dir);
  INFO(built.err);
  REQUIRE(built.status == 0);
  return exe;
}

struct SinCos {
  std::vector<double> s, c;
};

SinCos evaluate(const fs::path& exe, const fs::path& dir, const std::vector<double>& x, int batch) {
  {
    std::ofstream in(dir / "x.bin", std::ios::binary);
    in.write(reinterpret_cast<const char*>(x.data()),
             static_cast<std::streamsize>(x.size() * sizeof(double)));
  }
  const ars::test::CommandResult run =
      run_command(exe.string() + " " + (dir / "x.bin").string() + " " + (dir / "sc.bin").string() +
                      " " + std::to_string(batch),
                  dir);
  REQUIRE(run.status == 0);
  std::vector<double> sc(2 * x.size());
  std::ifstream out(dir / "sc.bin", std::ios::binary);
  out.read(reinterpret_cast<char*>(sc.data()),
           static_cast<std::streamsize>(sc.size() * sizeof(double)));
  REQUIRE(out.gcount() == static_cast<std::streamsize>(sc.size() * sizeof(double)));
  SinCos r;
  for (size_t i = 0; i < x.size(); ++i) r.s.push_back(sc[2 * i]), r.c.push_back(sc[2 * i + 1]);
  return r;
}

std::uint64_t bits(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

// |got - exact| in units of the last place of the double nearest `exact` (the spacing of the
// doubles at its magnitude; the smallest subnormal at 0).
double ulps(double got, long double exact) {
  const double r = std::fabs(static_cast<double>(exact));
  const double spacing =
      r == 0.0 ? std::numeric_limits<double>::denorm_min() : std::nextafter(r, INFINITY) - r;
  return static_cast<double>(std::fabs(static_cast<long double>(got) - exact) / spacing);
}

// The routine's range without libm (sincos_routine): |x| <= 3200.
constexpr double kBound = 3200.0;

// Angles for the error measurement: uniform in [-100, 100]; the doubles within 32 of each
// multiple of pi/4 up to the bound (where the reduction cancels most); tiny magnitudes down to
// the subnormals; the angle of the range nearest a multiple of pi/2 (45.553093477052, 2^-60.5
// from 29 pi/2).
std::vector<double> accuracy_angles() {
  std::vector<double> x;
  std::mt19937_64 rng(15);
  std::uniform_real_distribution<double> uniform(-100.0, 100.0);
  for (int i = 0; i < 2000000; ++i) x.push_back(uniform(rng));
  const long double quarter_pi = 0.785398163397448309615660845819875721L;
  for (int k = -4074; k <= 4074; ++k) {
    double c = static_cast<double>(k * quarter_pi);
    if (std::fabs(c) > kBound) continue;
    double up = c, down = c;
    x.push_back(c);
    for (int j = 0; j < 32; ++j) {
      up = std::nextafter(up, INFINITY), down = std::nextafter(down, -INFINITY);
      x.push_back(up), x.push_back(down);
    }
  }
  for (int e = -1074; e <= 0; ++e)
    for (double m : {1.0, 1.3, 1.7})
      if (std::ldexp(m, e) > 0.0) x.push_back(std::ldexp(m, e)), x.push_back(-std::ldexp(m, e));
  x.push_back(45.553093477052);
  x.push_back(-45.553093477052);
  x.push_back(kBound);
  x.push_back(-kBound);
  return x;
}

}  // namespace

TEST_CASE("sincos: the emitted routine is within 1 ulp of sinl and cosl up to |x| = 3200",
          "[generator][sincos]") {
  const fs::path dir = fresh_folder(kScratch, "accuracy");
  const fs::path exe = build_driver(dir);
  const std::vector<double> x = accuracy_angles();
  REQUIRE(x.size() > 2500000);
  const SinCos r = evaluate(exe, dir, x, 1024);
  double max_sin = 0.0, max_cos = 0.0, at_sin = 0.0, at_cos = 0.0;
  size_t differ_from_libm = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    const long double xl = x[i];
    const double es = ulps(r.s[i], std::sin(xl)), ec = ulps(r.c[i], std::cos(xl));
    if (es > max_sin) max_sin = es, at_sin = x[i];
    if (ec > max_cos) max_cos = ec, at_cos = x[i];
    differ_from_libm += r.s[i] != std::sin(x[i]) || r.c[i] != std::cos(x[i]);
  }
  INFO("max sin error " << max_sin << " ulp at " << at_sin << ", max cos error " << max_cos
                        << " ulp at " << at_cos << "; " << differ_from_libm << " of " << x.size()
                        << " angles differ from libm");
  CHECK(max_sin <= 1.0);
  CHECK(max_cos <= 1.0);
  // The measurement sees the difference: the routine is not libm's sin and cos.
  CHECK(differ_from_libm > 0);
  // sin x = x and cos x = 1 for tiny x, the sign kept (+-0 in the next test).
  for (size_t i = 0; i < x.size(); ++i)
    if (std::fabs(x[i]) < 1e-9) {
      INFO("x = " << x[i]);
      REQUIRE(bits(r.s[i]) == bits(x[i]));
      REQUIRE(r.c[i] == 1.0);
    }
}

TEST_CASE("sincos: past the bound, at inf and NaN the routine is libm's sin and cos",
          "[generator][sincos]") {
  const fs::path dir = fresh_folder(kScratch, "fallback");
  const fs::path exe = build_driver(dir);
  const double inf = std::numeric_limits<double>::infinity(),
               nan = std::numeric_limits<double>::quiet_NaN();
  // In one batch with angles in range, so that each is handled on its own.
  const std::vector<double> x = {0.5,
                                 std::nextafter(kBound, inf),
                                 -std::nextafter(kBound, inf),
                                 1e4,
                                 -3e5,
                                 1e6,
                                 1e22,
                                 -1e300,
                                 DBL_MAX,
                                 0.0,
                                 -0.0,
                                 inf,
                                 -inf,
                                 nan,
                                 -nan,
                                 2.0,
                                 kBound,
                                 -kBound};
  const SinCos r = evaluate(exe, dir, x, static_cast<int>(x.size()));
  for (size_t i = 0; i < x.size(); ++i) {
    INFO("x = " << x[i]);
    if (std::isnan(x[i]) || std::isinf(x[i])) {
      CHECK(std::isnan(r.s[i]));
      CHECK(std::isnan(r.c[i]));
    } else if (std::fabs(x[i]) > kBound) {
      CHECK(bits(r.s[i]) == bits(std::sin(x[i])));
      CHECK(bits(r.c[i]) == bits(std::cos(x[i])));
    } else {
      CHECK(ulps(r.s[i], std::sin(static_cast<long double>(x[i]))) <= 1.0);
      CHECK(ulps(r.c[i], std::cos(static_cast<long double>(x[i]))) <= 1.0);
    }
  }
  // sin(-0) = -0, sin(0) = 0, cos(+-0) = 1.
  CHECK(bits(r.s[9]) == bits(0.0));
  CHECK(bits(r.s[10]) == bits(-0.0));
  CHECK(r.c[9] == 1.0);
  CHECK(r.c[10] == 1.0);
}

TEST_CASE("sincos: the same bits whatever the batch (vector lanes, the odd last angle)",
          "[generator][sincos]") {
  const fs::path dir = fresh_folder(kScratch, "batches");
  const fs::path exe = build_driver(dir);
  std::vector<double> x;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> uniform(-kBound, kBound);
  for (int i = 0; i < 20001; ++i) x.push_back(uniform(rng));
  x[5] = 1e9;  // a fallback in the first batches
  const SinCos one = evaluate(exe, dir, x, 1);
  for (int batch : {2, 5, 6, 1024}) {
    INFO("batch " << batch);
    const SinCos r = evaluate(exe, dir, x, batch);
    size_t differ = 0;
    for (size_t i = 0; i < x.size(); ++i)
      differ += bits(r.s[i]) != bits(one.s[i]) || bits(r.c[i]) != bits(one.c[i]);
    CHECK(differ == 0);
  }
}

TEST_CASE("sincos: the routine compiles as C++, and with -ffast-math it is libm's",
          "[generator][sincos]") {
  const fs::path dir = fresh_folder(kScratch, "languages");
  std::ofstream(dir / "routine.cpp")
      << "#include <math.h>\n"
      << ars::gen::emit::sincos_routine() << "void f(double* v) { ars_sincos_n(v, 2); }\n";
  for (const char* std : {"-std=c++11", "-std=c++20"}) {
    const ars::test::CommandResult built =
        run_command(std::string(ARS_CXX) + " " + std +
                        " -O2 -Wall -Wextra -Wpedantic -Wshadow -Wold-style-cast -Werror -c " +
                        (dir / "routine.cpp").string() + " -o " + (dir / "routine.o").string(),
                    dir);
    INFO(std << ": " << built.err);
    CHECK(built.status == 0);
  }
  // -ffast-math would fold the reduction's exact steps away: the routine is then sin and cos.
  const fs::path exe = build_driver(dir, "-ffast-math");
  const std::vector<double> x = {0.3, -1.2, 2.5, 1e6, 45.553093477052};
  const SinCos r = evaluate(exe, dir, x, 5);
  for (size_t i = 0; i < x.size(); ++i) {
    INFO("x = " << x[i]);
    CHECK(ulps(r.s[i], std::sin(static_cast<long double>(x[i]))) <= 1.0);
    CHECK(ulps(r.c[i], std::cos(static_cast<long double>(x[i]))) <= 1.0);
  }
}

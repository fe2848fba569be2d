// A seeded mutation fuzzer over the shipped descriptions (models/*.yaml) and URDFs
// (../shared/models/*.urdf). Every case is a mutated copy run through ars-gen; for every case
// either ars-gen exits 0 and its kernels compile (this build's C compiler, every warning an
// error) and evaluate finite with B positive definite at xi = 0 (Cholesky, in the compiled
// program), or it prints one line on stderr and exits 1 with the output folder untouched.
// Four shards of kCasesPerShard cases, each its own CTest test; a case is reproducible from
// its number alone (ARS_FUZZ_CASES=N to change the count). Statistics go to
// <build>/test-gen-fuzz/stats-K.txt.
#include "support/command.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using ars::test::CommandResult;
using ars::test::run_command;
using ars::test::slurp;

namespace {

constexpr int kShards = 4;
constexpr int kCasesPerShard = 75;

const fs::path kScratch = fs::path(ARS_BINARY_DIR) / "test-gen-fuzz";

std::string shq(const fs::path& p) { return "'" + p.string() + "'"; }

struct Rng {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  size_t below(size_t n) { return n == 0 ? 0 : static_cast<size_t>(next() % n); }
  template <class T>
  const T& pick(const std::vector<T>& v) {
    return v[below(v.size())];
  }
};

// A seed document: its file name and text; a URDF seed is flown by a fixed description.
struct Seed {
  std::string name, text;
  bool urdf;
};

std::vector<Seed> seeds() {
  std::vector<Seed> out;
  for (const char* f : {"reference.yaml", "z1_quad.yaml"}) {
    std::string text = slurp(fs::path(ARS_SOURCE_DIR) / "models" / f);
    // The Z1's URDF beside the case, unmutated.
    const std::string from = "../../shared/models/unitree_z1.urdf";
    if (const size_t at = text.find(from); at != std::string::npos)
      text.replace(at, from.size(), "unitree_z1.urdf");
    out.push_back({f, text, false});
  }
  for (const auto& e : fs::directory_iterator(fs::path(ARS_SHARED_DIR) / "models"))
    if (e.path().extension() == ".urdf")
      out.push_back({e.path().filename().string(), slurp(e.path()), true});
  std::sort(out.begin(), out.end(), [](const Seed& a, const Seed& b) { return a.name < b.name; });
  return out;
}

const std::vector<std::string> kNumbers = {
    "0",      "-0",    "1",   "-1",  "1e-300", "1e300",    "-1e300", "1e160", "1e8",
    "3.5e38", "1e-45", "nan", "inf", "-inf",   "pi*1e308", "0x10",   "1e999", "-5",
    "2",      "1e6",   "1e7", "0.5", "''",     "[]",       "{}",     "abc",   "1/0"};
const std::vector<std::string> kNames = {
    "int",         "math",  "a*/b", "x/*y",   "class",     "errno",
    "Eigen",       "_x",    "a b",  "'q\"1'", "\"a\\nb\"", std::string(300, 'a'),
    "ars_kernels", "linux", "q1",   "link1",  "''",        "é"};
const std::vector<std::string> kInserts = {
    "*/",     "/*",    "\n---\n", "\n...\n", "&a ", "*a",   "{",    "]]",   "'",
    "\"",     "\t",    "\n  ",    "?\?/",    "\\",  "\x01", "\xff", "<!--", "<link name='x'/>",
    "<joint", "&amp;", "\0"};

bool is_number_char(char c) {
  return (c >= '0' && c <= '9') || c == '.' || c == 'e' || c == '-' || c == '+';
}

// Spans of `text` that look like numbers, and like names (after "name:" / name=").
std::vector<std::pair<size_t, size_t>> number_spans(const std::string& text) {
  std::vector<std::pair<size_t, size_t>> out;
  for (size_t i = 0; i < text.size();) {
    if (text[i] >= '0' && text[i] <= '9') {
      size_t j = i;
      while (j < text.size() && is_number_char(text[j])) ++j;
      out.push_back({i, j - i});
      i = j;
    } else {
      ++i;
    }
  }
  return out;
}
std::vector<std::pair<size_t, size_t>> name_spans(const std::string& text) {
  std::vector<std::pair<size_t, size_t>> out;
  for (const std::string key : {"name: ", "name=\"", "link=\"", "_link: "}) {
    for (size_t at = text.find(key); at != std::string::npos; at = text.find(key, at + 1)) {
      const size_t start = at + key.size();
      size_t end = start;
      while (end < text.size() && text[end] != '"' && text[end] != '\n' && text[end] != ' ' &&
             text[end] != '}')
        ++end;
      if (end > start) out.push_back({start, end - start});
    }
  }
  return out;
}

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}
std::string join_lines(const std::vector<std::string>& lines) {
  std::string out;
  for (const std::string& l : lines) out += l + "\n";
  return out;
}

// One to four mutations of `text`; `what` says which, for the failure message.
std::string mutate(std::string text, Rng& rng, std::string& what) {
  const size_t count = 1 + rng.below(4);
  for (size_t m = 0; m < count; ++m) {
    switch (rng.below(7)) {
      case 0: {  // a number replaced by an interesting one
        const auto spans = number_spans(text);
        if (spans.empty()) break;
        const auto [at, n] = rng.pick(spans);
        const std::string v = rng.pick(kNumbers);
        what += "number@" + std::to_string(at) + "=" + v + " ";
        text.replace(at, n, v);
        break;
      }
      case 1: {  // a name replaced
        const auto spans = name_spans(text);
        if (spans.empty()) break;
        const auto [at, n] = rng.pick(spans);
        const std::string v = rng.pick(kNames);
        what += "name@" + std::to_string(at) + " ";
        text.replace(at, n, v);
        break;
      }
      case 2: {  // a line deleted
        std::vector<std::string> lines = split_lines(text);
        if (lines.empty()) break;
        const size_t k = rng.below(lines.size());
        what += "delete-line " + std::to_string(k + 1) + " ";
        lines.erase(lines.begin() + static_cast<long>(k));
        text = join_lines(lines);
        break;
      }
      case 3: {  // a line duplicated
        std::vector<std::string> lines = split_lines(text);
        if (lines.empty()) break;
        const size_t k = rng.below(lines.size());
        what += "duplicate-line " + std::to_string(k + 1) + " ";
        lines.insert(lines.begin() + static_cast<long>(k), lines[k]);
        text = join_lines(lines);
        break;
      }
      case 4: {  // two lines swapped
        std::vector<std::string> lines = split_lines(text);
        if (lines.size() < 2) break;
        const size_t a = rng.below(lines.size()), b = rng.below(lines.size());
        what += "swap-lines " + std::to_string(a + 1) + "," + std::to_string(b + 1) + " ";
        std::swap(lines[a], lines[b]);
        text = join_lines(lines);
        break;
      }
      case 5: {  // a byte replaced
        if (text.empty()) break;
        const size_t at = rng.below(text.size());
        const char c = static_cast<char>(rng.below(256));
        what += "byte@" + std::to_string(at) + " ";
        text[at] = c;
        break;
      }
      default: {  // a string inserted
        const std::string v = rng.pick(kInserts);
        const size_t at = rng.below(text.size() + 1);
        what += "insert@" + std::to_string(at) + " ";
        text.insert(at, v.empty() ? std::string(1, '\0') : v);
        break;
      }
    }
  }
  return text;
}

// The description that flies a URDF seed: the Z1's chain on a quadrotor.
std::string urdf_description(const std::string& urdf_file) {
  return "name: fuzz_urdf\n"
         "body: {mass: 3.0, inertia: {ixx: 0.045, iyy: 0.048, izz: 0.085}}\n"
         "arm:\n"
         "  mount: {xyz: [0, 0, -0.05], rpy: [pi, 0, 0]}\n"
         "  urdf: " +
         urdf_file +
         "\n"
         "  root_link: link00\n"
         "  tip_link: link06\n";
}

// The C program every successful case is compiled with: B at xi = 0 finite and positive
// definite (Cholesky), and the bias, forward dynamics and end-effector pose finite.
std::string harness(const std::string& name) {
  return "#include \"" + name +
         ".h\"\n"
         "#include <math.h>\n#include <stdio.h>\n#include <stdlib.h>\n"
         "int main(void) {\n"
         "  const ars_kernels* k = ars_" +
         name +
         "_kernels();\n"
         "  int nv = k->nv, i, j, c;\n"
         "  double* theta = calloc((size_t)k->num_params, sizeof(double));\n"
         "  double* xi = calloc((size_t)k->nq, sizeof(double));\n"
         "  double* v = calloc((size_t)nv, sizeof(double));\n"
         "  double* u = calloc((size_t)nv, sizeof(double));\n"
         "  double* h = calloc((size_t)nv, sizeof(double));\n"
         "  double* a = calloc((size_t)nv, sizeof(double));\n"
         "  double* B = calloc((size_t)(nv * nv), sizeof(double));\n"
         "  double p[3], R[9];\n"
         "  k->default_parameters(theta);\n"
         "  k->mass_matrix(theta, xi, B);\n"
         "  for (i = 0; i < nv * nv; ++i) if (!isfinite(B[i])) { puts(\"B not finite\"); return 3; "
         "}\n"
         "  for (i = 0; i < nv; ++i) v[i] = 0.1;\n"
         "  u[0] = 10;\n"
         "  k->bias(theta, xi, v, h);\n"
         "  for (i = 0; i < nv; ++i) if (!isfinite(h[i])) { puts(\"bias not finite\"); return 3; "
         "}\n"
         "  if (k->forward_dynamics(theta, xi, v, u, a) != 0) { puts(\"forward_dynamics failed\"); "
         "return 3; }\n"
         "  for (i = 0; i < nv; ++i) if (!isfinite(a[i])) { puts(\"xi_ddot not finite\"); return "
         "3; }\n"
         "  k->ee_pose(xi, p, R);\n"
         "  for (i = 0; i < 3; ++i) if (!isfinite(p[i])) { puts(\"ee_pose not finite\"); return 3; "
         "}\n"
         "  /* Cholesky of B (column-major, lower triangle in place). */\n"
         "  for (j = 0; j < nv; ++j) {\n"
         "    double d = B[j + j * nv];\n"
         "    for (c = 0; c < j; ++c) d -= B[j + c * nv] * B[j + c * nv];\n"
         "    if (!(d > 0)) { printf(\"B not positive definite at column %d\\n\", j); return 4; }\n"
         "    d = sqrt(d);\n"
         "    B[j + j * nv] = d;\n"
         "    for (i = j + 1; i < nv; ++i) {\n"
         "      double s = B[i + j * nv];\n"
         "      for (c = 0; c < j; ++c) s -= B[i + c * nv] * B[j + c * nv];\n"
         "      B[i + j * nv] = s / d;\n"
         "    }\n"
         "  }\n"
         "  puts(\"ok\");\n"
         "  return 0;\n"
         "}\n";
}

struct Stats {
  int cases = 0, generated = 0, rejected = 0, compiled = 0;
  std::map<std::string, int> by_seed_ok, by_seed_rejected;
  double seconds = 0;
};

// The model's name from a generated folder: the one NAME.h beside NAME.c.
std::string generated_name(const fs::path& out) {
  for (const auto& e : fs::directory_iterator(out))
    if (e.path().extension() == ".c" && !e.path().stem().string().ends_with("_float"))
      return e.path().stem().string();
  return "";
}

void run_shard(int shard) {
  const std::vector<Seed> all = seeds();
  REQUIRE(all.size() >= 3);
  const char* env = std::getenv("ARS_FUZZ_CASES");
  const int per_shard = env ? std::max(1, std::atoi(env) / kShards) : kCasesPerShard;
  const fs::path root = kScratch / ("shard" + std::to_string(shard));
  fs::remove_all(root);
  fs::create_directories(root);
  Stats st;
  const auto start = std::chrono::steady_clock::now();
  const std::string z1_urdf = slurp(fs::path(ARS_SHARED_DIR) / "models" / "unitree_z1.urdf");
  for (int c = 0; c < per_shard; ++c) {
    const int number = shard * per_shard + c;
    Rng rng{0x5eed0000ull + static_cast<std::uint64_t>(number)};
    const Seed& seed = rng.pick(all);
    std::string what;
    const std::string mutated = mutate(seed.text, rng, what);
    const fs::path dir = root / ("case" + std::to_string(number));
    fs::create_directories(dir);
    fs::path description;
    if (seed.urdf) {
      std::ofstream(dir / seed.name, std::ios::binary) << mutated;
      description = dir / "fuzz.yaml";
      std::ofstream(description, std::ios::binary) << urdf_description(seed.name);
    } else {
      description = dir / seed.name;
      std::ofstream(description, std::ios::binary) << mutated;
      std::ofstream(dir / "unitree_z1.urdf", std::ios::binary) << z1_urdf;
    }
    // The output folder holds an earlier file: an error must leave it as it was.
    const fs::path out = dir / "out";
    fs::create_directories(out);
    std::ofstream(out / "earlier.txt") << "kept\n";
    const std::map<std::string, std::string> before = ars::test::folder_snapshot(out);
    INFO("case " << number << " (seed " << seed.name << ": " << what << ") in " << dir.string());
    const CommandResult r = run_command("timeout 120 " + shq(ARS_GEN_EXE) + " " + shq(description) +
                                            " --out " + shq(out) + " --quiet",
                                        dir);
    ++st.cases;
    INFO("stderr: " << r.err);
    if (r.status == 0) {
      ++st.generated;
      ++st.by_seed_ok[seed.name];
      CHECK(r.err.empty());
      const std::string name = generated_name(out);
      REQUIRE_FALSE(name.empty());
      std::ofstream(dir / "harness.c") << harness(name);
      const CommandResult cc = run_command(
          std::string(ARS_CC) + " -std=c11 -O0 -Wall -Werror -I" + shq(out) + " -I" +
              shq(fs::path(ARS_SOURCE_DIR) / "generated/abi") + " " + shq(out / (name + ".c")) +
              " " + shq(dir / "harness.c") + " -lm -o " + shq(dir / "harness"),
          dir);
      INFO("cc: " << cc.err);
      REQUIRE(cc.status == 0);
      ++st.compiled;
      const CommandResult run = run_command(shq(dir / "harness"), dir);
      INFO("harness: " << run.out);
      CHECK(run.status == 0);
      CHECK(run.out == "ok\n");
      if (run.status == 0) fs::remove_all(dir);  // keep only what failed
    } else {
      ++st.rejected;
      ++st.by_seed_rejected[seed.name];
      CHECK(r.status == 1);
      CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
      CHECK(r.err.rfind("ars-gen: error: ", 0) == 0);
      CHECK(ars::test::folder_snapshot(out) == before);
      if (r.status == 1 && ars::test::folder_snapshot(out) == before) fs::remove_all(dir);
    }
  }
  st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::ostringstream report;
  report << "shard " << shard << ": " << st.cases << " cases, " << st.generated
         << " generated (all compiled and evaluated: " << st.compiled << "), " << st.rejected
         << " rejected with one line, " << st.seconds << " s\n";
  for (const Seed& s : all)
    report << "  " << s.name << ": " << st.by_seed_ok[s.name] << " generated, "
           << st.by_seed_rejected[s.name] << " rejected\n";
  std::ofstream(kScratch / ("stats-" + std::to_string(shard) + ".txt")) << report.str();
  WARN(report.str());
}

}  // namespace

TEST_CASE("fuzz: mutated descriptions and URDFs, shard 1 of 4", "[fuzz]") { run_shard(0); }
TEST_CASE("fuzz: mutated descriptions and URDFs, shard 2 of 4", "[fuzz]") { run_shard(1); }
TEST_CASE("fuzz: mutated descriptions and URDFs, shard 3 of 4", "[fuzz]") { run_shard(2); }
TEST_CASE("fuzz: mutated descriptions and URDFs, shard 4 of 4", "[fuzz]") { run_shard(3); }

// The visual servo's plots (sim/output.cpp, write_plots): a short run of the Fig. 4 scenario
// renders every PNG of the paper's Figs. 4 and 5 through gnuplot, the image-plane plot starts
// at the servo's first update (not at the warm-up's zeros), and a velocity run writes none of
// the servo's plots. Skipped with a warning when gnuplot is not on PATH.
#include "sim/output.hpp"
#include "sim/scenario.hpp"
#include "sim/simulation.hpp"

#include "sim/helpers.hpp"

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

namespace fs = std::filesystem;
using namespace ars::sim;

namespace {

bool have_gnuplot() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

fs::path fresh(const std::string& name) {
  const fs::path d = fs::path(ARS_BINARY_DIR) / "test-plots" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Runs `s` and writes its log.csv and plots into `dir`, as `ars sim --out dir` does.
PlotResult run_and_plot(const Scenario& s, const fs::path& dir) {
  Simulation sim(s);
  sim.run();
  REQUIRE_FALSE(sim.outcome().diverged);
  write_file_atomically((dir / "log.csv").string(), csv_text(sim));
  return write_plots(sim, dir.string());
}

// The lines of gnuplot datablock `name` in `script`, without its header line.
std::vector<std::string> datablock(const std::string& script, const std::string& name) {
  std::vector<std::string> rows;
  const size_t at = script.find("$" + name + " << EOD\n");
  if (at == std::string::npos) return rows;
  std::istringstream in(script.substr(at));
  std::string line;
  std::getline(in, line);  // $name << EOD
  std::getline(in, line);  // the header
  while (std::getline(in, line) && line != "EOD") rows.push_back(line);
  return rows;
}

const char* const kGeneral[] = {"velocity.png", "joint_rates.png", "thrust.png", "attitude.png"};
const char* const kServo[] = {"visual_error.png", "error_3d.png", "weights.png",
                              "image.png",        "paths_3d.png", "joints.png"};

}  // namespace

TEST_CASE("a visual-servo run plots the paper's Figs. 4 and 5 in its own terms", "[plots]") {
  if (!have_gnuplot()) {
    WARN("gnuplot is not on PATH: the plots are not tested");
    return;
  }
  // Fig. 4, 3 s of it, with 1 s of warm-up so that the servo's columns start at 0.
  Scenario s = load_scenario(ARS_SOURCE_DIR "/scenarios/fig4_visual_servo_ideal.yaml");
  s.duration = 3;
  s.visual_servo.warmup = 1;
  const fs::path dir = fresh("visual_servo");
  const PlotResult r = run_and_plot(s, dir);
  INFO(r.message << "\n" << slurp(dir / ".gnuplot.log"));
  REQUIRE(r.written);

  // Every PNG exists and is a real picture: the PNG signature and more than 5 kB (gnuplot
  // leaves a 0 B file at a plot it could not draw; a blank 1400 x 1000 pngcairo canvas is
  // about 6 kB, and these plots are 30 kB and more).
  const std::string png_magic = "\x89PNG\r\n\x1a\n";
  std::vector<std::string> expected(std::begin(kGeneral), std::end(kGeneral));
  expected.insert(expected.end(), std::begin(kServo), std::end(kServo));
  for (const std::string& f : expected) {
    INFO(f);
    CHECK_THAT(r.message, Catch::Contains(f));
    REQUIRE(fs::exists(dir / f));
    CHECK(fs::file_size(dir / f) > 5000);
    CHECK(slurp(dir / f).substr(0, 8) == png_magic);
  }
  CHECK_FALSE(fs::exists(dir / "grasp.png"));  // no payload event
  for (const auto& e : fs::directory_iterator(dir))
    CHECK(e.path().filename().string().find(".tmp") == std::string::npos);

  // The image plane: the start marks are the first servo frame, not the warm-up's zeros
  // (which would sit on the principal point), and the traces skip the rows before it.
  const std::string script = slurp(dir / "plots.gp");
  const CameraIntrinsics& K = s.visual_servo.camera;
  const std::string principal = fmt::format("{:.9g},{:.9g}", K.cx, K.cy);
  const std::vector<std::string> start = datablock(script, "image_start");
  CHECK(start.size() == 8);  // 4 points, s_o and s_r
  for (const std::string& row : start) CHECK(row != principal);
  CHECK_THAT(script, Catch::Contains(fmt::format("?{}*$", K.fx)));  // u = fx s_x + cx, if used
  CHECK_THAT(script, Catch::Contains(":1/0)"));
  // The warm-up is marked, and the target's points are drawn in the 3D plot.
  CHECK_THAT(script, Catch::Contains("set arrow from 1,graph 0 to 1,graph 1"));
  CHECK(datablock(script, "target").size() == 4);
}

TEST_CASE("a velocity run writes none of the visual servo's plots", "[plots]") {
  if (!have_gnuplot()) {
    WARN("gnuplot is not on PATH: the plots are not tested");
    return;
  }
  const fs::path dir = fresh("velocity");
  const PlotResult r = run_and_plot(ars::sim::testing::moving(0.5), dir);
  INFO(r.message);
  REQUIRE(r.written);
  for (const char* f : kGeneral) CHECK(fs::exists(dir / f));
  for (const char* f : kServo) {
    INFO(f);
    CHECK_FALSE(fs::exists(dir / f));
    CHECK_THAT(r.message, !Catch::Contains(f));
  }
}

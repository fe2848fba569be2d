// Running a command line in a test: its exit status and what it printed, captured through files
// in a scratch folder of the build tree; and the inputs such tests write (short copies of the
// shipped scenarios, fresh folders).
#pragma once

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace ars::test {

struct CommandResult {
  int status;  ///< the exit status (-1 when killed by a signal)
  std::string out, err;
};

/// The whole file (empty when it cannot be read).
inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Runs `cmd` through the shell with stdout and stderr captured in dir/stdout and dir/stderr.
inline CommandResult run_command(const std::string& cmd, const std::filesystem::path& dir) {
  const std::string full =
      cmd + " >" + (dir / "stdout").string() + " 2>" + (dir / "stderr").string();
  const int raw = std::system(full.c_str());
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, slurp(dir / "stdout"), slurp(dir / "stderr")};
}

/// Writes `to` as a copy of the shipped scenario scenarios/`name`.yaml with its top-level
/// `duration:` set to `duration` (e.g. "1.5"), for tests that need a short run of a real scenario;
/// each of `edits` (from, to) then replaces the first `from` (which must be there), e.g. to move
/// an event or a transient into the shorter run (both must lie within it).
inline void write_short_scenario(
    const std::filesystem::path& to, const std::string& name, const std::string& duration,
    const std::vector<std::pair<std::string, std::string>>& edits = {}) {
  std::string text = slurp(std::string(ARS_SOURCE_DIR "/scenarios/") + name + ".yaml");
  const std::size_t key = text.find("\nduration: ");
  if (key == std::string::npos) throw std::runtime_error(name + ".yaml: no top-level duration");
  const std::size_t at = key + 1;
  text.replace(at, text.find('\n', at) - at, "duration: " + duration);
  for (const auto& [from, by] : edits) {
    const std::size_t where = text.find(from);
    if (where == std::string::npos) throw std::runtime_error(name + ".yaml: no '" + from + "'");
    text.replace(where, from.size(), by);
  }
  std::ofstream(to) << text;
}

/// A tuning job of a few seconds in `dir`: a 1.5 s copy of the Fig. 3 scenario (short.yaml, its
/// grasp moved from 9 s to 1 s and its transient to 0.5 s, both within the run), two training
/// seeds, one held out, k1 and K_r[7] varied, (38) on 16 samples; `keys` appends the job's other
/// top-level keys (ipopt, gradient, ...). Returns job.yaml's path.
inline std::filesystem::path write_short_fig3_job(const std::filesystem::path& dir,
                                                  const std::string& keys) {
  write_short_scenario(dir / "short.yaml", "fig3_velocity_robust", "1.5",
                       {{"{time: 9,", "{time: 1,"}, {"transient: 2", "transient: 0.5"}});
  const std::filesystem::path job = dir / "job.yaml";
  std::ofstream(job) << "name: short\n"
                        "scenarios: [short.yaml]\n"
                        "training: {seeds: [11, 13]}\n"
                        "held_out: {seeds: [101]}\n"
                        "cost: {transient: 0.5}\n"
                        "vary:\n  k1: [1, 10]\n  K_r[7]: [100, 1200]\n"
                        "stability: {margin: 0.1, samples: 16}\n"
                     << keys;
  return job;
}

/// Every file of a folder (not below it) by name with its bytes; a subfolder as "<folder>". Empty
/// when the folder does not exist. For checking that a failed run left a folder as it was.
inline std::map<std::string, std::string> folder_snapshot(const std::filesystem::path& dir) {
  std::map<std::string, std::string> out;
  if (!std::filesystem::exists(dir)) return out;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    out[e.path().filename().string()] = e.is_regular_file() ? slurp(e.path()) : "<folder>";
  return out;
}

/// An empty folder `root`/`name`, made anew.
inline std::filesystem::path fresh_folder(const std::filesystem::path& root,
                                          const std::string& name) {
  const std::filesystem::path d = root / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace ars::test

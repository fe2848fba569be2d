// Running a command line in a test: its exit status and what it printed, captured through files
// in a scratch folder of the build tree; and the inputs such tests write (short copies of the
// shipped scenarios, fresh folders).
#pragma once

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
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

/// An empty folder `root`/`name`, made anew.
inline std::filesystem::path fresh_folder(const std::filesystem::path& root,
                                          const std::string& name) {
  const std::filesystem::path d = root / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace ars::test

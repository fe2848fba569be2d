#include "sim/data_dir.hpp"

#include <link.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <system_error>

namespace ars::sim {

namespace {

struct Search {
  std::uintptr_t address;
  std::string file;  // the object containing `address`; empty for the main program
  bool found = false;
};

int visit(dl_phdr_info* info, size_t, void* data) {
  auto* s = static_cast<Search*>(data);
  for (int i = 0; i < info->dlpi_phnum; ++i) {
    const ElfW(Phdr)& ph = info->dlpi_phdr[i];
    if (ph.p_type != PT_LOAD) continue;
    const std::uintptr_t begin = info->dlpi_addr + ph.p_vaddr;
    if (s->address >= begin && s->address < begin + ph.p_memsz) {
      s->file = info->dlpi_name ? info->dlpi_name : "";
      s->found = true;
      return 1;
    }
  }
  return 0;
}

// The executable or shared object this code was linked into.
std::filesystem::path this_binary() {
  Search s{reinterpret_cast<std::uintptr_t>(&data_dir), {}};
  dl_iterate_phdr(visit, &s);
  std::error_code ec;
  const std::filesystem::path file = s.found && !s.file.empty() ? s.file : "/proc/self/exe";
  std::filesystem::path resolved = std::filesystem::canonical(file, ec);
  return ec ? file : resolved;
}

std::filesystem::path find_data_dir() {
  const std::filesystem::path binary = this_binary();
  std::error_code ec;
  for (std::filesystem::path dir = binary.parent_path(); !dir.empty(); dir = dir.parent_path()) {
    const std::filesystem::path candidate = dir / "share" / "ars";
    if (std::filesystem::is_directory(candidate / "scenarios", ec)) return candidate;
    if (dir == dir.root_path()) break;
  }
  throw std::runtime_error("no share/ars/scenarios in a folder above " + binary.string() +
                           " (the data installed with ars)");
}

}  // namespace

const std::filesystem::path& data_dir() {
  static const std::filesystem::path dir = find_data_dir();
  return dir;
}

}  // namespace ars::sim

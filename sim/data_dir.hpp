// Where the data the commands read (scenarios, jobs, the reference model's manifest) lies,
// found from the location of the binary itself: no build- or install-time path is compiled in,
// so an installed prefix can be moved and still works.
#pragma once

#include <filesystem>

namespace ars::sim {

/// The folder with scenarios/, jobs/, models/ and generated/reference/: the first
/// `share/ars` found going up from the directory of the executable or shared object that
/// contains this function (PREFIX/bin/ars -> PREFIX/share/ars; in the build tree
/// build/bin/ars -> build/share/ars, whose entries link to the source tree; the Python module
/// PREFIX/lib/python3/dist-packages/ars/_ars*.so -> PREFIX/share/ars). Throws
/// std::runtime_error naming the binary when there is none.
const std::filesystem::path& data_dir();

}  // namespace ars::sim

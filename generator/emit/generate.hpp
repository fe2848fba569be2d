// The emitter's front door: a Model in, the files of its kernels out.
//
//   NAME.h     C ABI: extern "C" entry points on flat double arrays (theta, xi, xi_dot, then
//              caller-owned outputs; column-major), sizes as macros, the kernel table
//   NAME.c     the kernels: flat straight-line code, no allocation, no globals, thread-safe;
//              the model's ars_kernels table
//   NAME.hpp   a thin C++ layer with Eigen fixed-size types and compile-time ABI guards
//   NAME.json  the manifest: sizes, coordinates, convention, parameter layout and defaults,
//              every entry point with its arguments' shapes
//   NAME_float.h, NAME_float.c   optionally, the same kernels in single precision (suffix _f)
//              and their ars_kernels_f table
// and, independent of any model, the ABI header ars_kernels.h (the table's type). Every one
// of them is driven by the kernel descriptor table (emit/kernels.hpp).
//
// Output is a pure function of the Model and the labels: byte-identical run to run.
#pragma once

#include "description/model.hpp"
#include "emit/c_emitter.hpp"

#include <string>
#include <vector>

namespace ars::gen {

// ARS_KERNELS_ABI_VERSION. 2: camera_pose and joint_limits appended. 3: the table type in
// ars_kernels.h; nq, nv, the base kind, the parameter layout and the table's size in it;
// kernels a model does not provide are NULL. 4: num_base_params in the header; inverse
// dynamics, the dynamics' derivatives, step, step_derivatives, the regressor, the base
// regressor and the base parameters appended; the input dt; then joint_efforts appended
// (the table's size). Bump it when a field changes meaning,
// type or position; a kernel appended to the descriptor table changes the table's size, which
// loaders check as well.
inline constexpr int kKernelAbiVersion = 4;

// The generator's revision: the first 12 hex digits of a SHA-256 over the sources of ars-gen
// (generator/ and io/, paths and contents; cmake/ArsSourceHash.cmake). Any change to the
// generator changes it, so a model's banner and manifest say which generator wrote them.
const char* generator_revision();
// "0.2.0 (generator 1a2b3c4d5e6f)": the release and the revision, as banners print it.
std::string generator_version();

// The default GenerateOptions::max_function_ops.
inline constexpr int kMaxFunctionOps = 20000;

struct GenerateOptions {
  // How the banner names the description and the output folder in its "regenerate with"
  // line (escaped for comments): ars-gen passes them in one canonical form (relative to the
  // current folder, lexically normal), so that the banner is the same on every machine and
  // for every spelling of the same paths.
  std::string source_label;
  std::string out_label;
  // Also NAME_float.h and NAME_float.c: every kernel in single precision, suffix _f.
  bool single_precision = false;
  // Generate a model whose mass matrix is not positive definite at the sampled
  // configurations (sym::mass_matrix_problem) with a warning instead of an error.
  bool allow_singular = false;
  // A kernel of more operations is emitted as static functions of at most this many each
  // (emit::SplitOptions), so that the C compiler's time and memory stay bounded for large
  // arms; 0: never split.
  int max_function_ops = kMaxFunctionOps;
  // The split kernels' parts in this many translation units: NAME.c and NAME_parts1.c ...
  // NAME_parts<N-1>.c (the parts shared out in order, about equal operations each), so that a
  // build compiles them in parallel and each compiler process holds a share of the code;
  // 1: every part in NAME.c. At most kMaxTranslationUnits. The float kernels stay in
  // NAME_float.c.
  int translation_units = 1;
};

// The largest GenerateOptions::translation_units.
inline constexpr int kMaxTranslationUnits = 64;

// The options that change the output, as ars-gen's flags (" --float --max-function-ops 500";
// "" for the defaults): the banners' "regenerate with" line.
std::string generate_flags(const GenerateOptions& options);

struct KernelReport {
  std::string symbol;
  emit::OpCount ops;
  double seconds = 0.0;      // derivation and emission of this kernel
  int functions = 1;         // C functions it is emitted as (more than 1: split)
  int max_function_ops = 0;  // operations in the largest of them
};

struct GeneratedFile {
  std::string name;  // file name, no folder
  std::string contents;
};

struct Generated {
  std::vector<GeneratedFile> files;
  // Every file name a generation of this model may write (NAME.h ... NAME_float.c): those not
  // in `files` are stale in an output folder and removed by write_atomically.
  std::vector<std::string> owned;
  std::vector<std::string> warnings;  // e.g. the mass-matrix problem under allow_singular
  std::vector<KernelReport> kernels;
  double seconds = 0.0;     // the whole generation
  int num_base_params = 0;  // the identifiable parameters found (NAME.json's base_parameters)
};

Generated generate(const Model& model, const GenerateOptions& options);

// ars_kernels.h, the model-independent ABI header; out_label names the folder in its
// "regenerate with" line.
GeneratedFile generate_abi_header(const std::string& out_label);

// One file of an output set: where it goes and what it holds.
struct OutputFile {
  std::string path;
  std::string contents;
};

// Replaces `files` and removes `remove` as one set: nothing is touched until every target is
// known to be a regular file or absent; the new contents are written (and flushed) beside
// their targets, the previous files moved aside, the new ones renamed into place, and only
// then the previous ones deleted. Any failure restores the previous files, removes what this
// call wrote and the folders it created, and throws with the system's reason (errno).
void replace_files(const std::vector<OutputFile>& files, const std::vector<std::string>& remove);

// The generated files into dir (created if missing) plus `extra` (e.g. the MJCF export), as
// one set with replace_files, removing the files of this model a previous generation wrote
// that this one does not (generated.owned): old NAME_float.* after a run without --float.
void write_atomically(const Generated& generated, const std::string& dir,
                      const std::vector<OutputFile>& extra = {});

}  // namespace ars::gen

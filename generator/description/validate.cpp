#include "description/validate.hpp"

#include "description/error.hpp"

#include <Eigen/Eigenvalues>
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <set>

namespace ars::gen {
namespace {

// Tolerances of the checks. Loaders build rotations from rpy and normalise axes in double
// precision, which leaves errors near 1e-16; 1e-9 accepts those and rejects real mistakes.
constexpr double kRotationTolerance = 1e-9;  // max |R^T R - I|
constexpr double kAxisTolerance = 1e-9;      // | |axis| - 1 |
constexpr double kSymmetryTolerance = 1e-9;  // max |I - I^T|, relative to max |I|
// Principal moments read from files with 4-8 significant digits: a flat plate, for which
// I1 + I2 = I3 holds exactly, must not fail by its rounding.
constexpr double kTriangleTolerance = 1e-6;  // relative to the largest principal moment

bool all_finite(const Eigen::MatrixXd& m) { return m.allFinite(); }

std::string vec_str(const Eigen::Vector3d& v) {
  return fmt::format("[{:.6g}, {:.6g}, {:.6g}]", v.x(), v.y(), v.z());
}

// Model names that NAME.hpp, NAME.h or the include path cannot carry (model_name_problem).
// C (C23) and C++ (C++20) keywords and alternative tokens.
const std::set<std::string>& keywords() {
  static const std::set<std::string> k = {"alignas",
                                          "alignof",
                                          "and",
                                          "and_eq",
                                          "asm",
                                          "auto",
                                          "bitand",
                                          "bitor",
                                          "bool",
                                          "break",
                                          "case",
                                          "catch",
                                          "char",
                                          "char8_t",
                                          "char16_t",
                                          "char32_t",
                                          "class",
                                          "compl",
                                          "concept",
                                          "const",
                                          "consteval",
                                          "constexpr",
                                          "constinit",
                                          "const_cast",
                                          "continue",
                                          "co_await",
                                          "co_return",
                                          "co_yield",
                                          "decltype",
                                          "default",
                                          "delete",
                                          "do",
                                          "double",
                                          "dynamic_cast",
                                          "else",
                                          "enum",
                                          "explicit",
                                          "export",
                                          "extern",
                                          "false",
                                          "float",
                                          "for",
                                          "friend",
                                          "goto",
                                          "if",
                                          "inline",
                                          "int",
                                          "long",
                                          "mutable",
                                          "namespace",
                                          "new",
                                          "noexcept",
                                          "not",
                                          "not_eq",
                                          "nullptr",
                                          "operator",
                                          "or",
                                          "or_eq",
                                          "private",
                                          "protected",
                                          "public",
                                          "register",
                                          "reinterpret_cast",
                                          "requires",
                                          "restrict",
                                          "return",
                                          "short",
                                          "signed",
                                          "sizeof",
                                          "static",
                                          "static_assert",
                                          "static_cast",
                                          "struct",
                                          "switch",
                                          "template",
                                          "this",
                                          "thread_local",
                                          "throw",
                                          "true",
                                          "try",
                                          "typedef",
                                          "typeid",
                                          "typename",
                                          "typeof",
                                          "typeof_unqual",
                                          "union",
                                          "unsigned",
                                          "using",
                                          "virtual",
                                          "void",
                                          "volatile",
                                          "wchar_t",
                                          "while",
                                          "xor",
                                          "xor_eq"};
  return k;
}
// Macros and names the standard headers (and GCC in its GNU modes) define, which would be
// expanded in `namespace ars::models::NAME`, and the namespaces NAME.hpp names unqualified.
const std::set<std::string>& taken_names() {
  static const std::set<std::string> k = {
      "errno",        "assert",    "offsetof",  "NULL",      "EOF",        "BUFSIZ",
      "FILENAME_MAX", "stdin",     "stdout",    "stderr",    "RAND_MAX",   "INFINITY",
      "NAN",          "HUGE_VAL",  "HUGE_VALF", "HUGE_VALL", "NDEBUG",     "isnan",
      "isinf",        "isfinite",  "isnormal",  "signbit",   "fpclassify", "math_errhandling",
      "complex",      "imaginary", "I",         "noreturn",  "setjmp",     "va_arg",
      "va_start",     "va_end",    "va_copy",   "linux",     "unix",       "i386",
      "Eigen",        "std",       "ars",       "models"};
  return k;
}
// Prefixes of the upper-case names the C standard and POSIX reserve to the headers' macros
// (<errno.h>'s E..., <math.h>'s M_... and FP_..., <float.h>, <limits.h>, <stdint.h>, ...).
constexpr const char* kMacroPrefixes[] = {
    "M_",       "FP_",   "FE_",    "FLT_",   "DBL_",    "LDBL_",   "LC_",    "SIG",
    "PRI",      "SCN",   "INT",    "UINT",   "CHAR_",   "SCHAR_",  "UCHAR_", "SHRT_",
    "USHRT_",   "LONG_", "ULONG_", "LLONG_", "ULLONG_", "WCHAR_",  "WINT_",  "SIZE_",
    "PTRDIFF_", "MB_",   "EXIT_",  "SEEK_",  "TIME_",   "ATOMIC_", "CLOCKS_"};
// Header names (without .h) that NAME.h, on a public include path, would shadow: C, POSIX,
// common system libraries and the project's own.
const std::set<std::string>& header_names() {
  static const std::set<std::string> k = {
      // C
      "assert", "complex", "ctype", "errno", "fenv", "float", "inttypes", "iso646", "limits",
      "locale", "math", "setjmp", "signal", "stdalign", "stdarg", "stdatomic", "stdbit", "stdbool",
      "stdckdint", "stddef", "stdint", "stdio", "stdlib", "stdnoreturn", "string", "tgmath",
      "threads", "time", "uchar", "wchar", "wctype",
      // POSIX and glibc
      "aio", "alloca", "byteswap", "cpio", "dirent", "dlfcn", "elf", "endian", "err", "error",
      "execinfo", "fcntl", "features", "fmtmsg", "fnmatch", "ftw", "getopt", "glob", "grp", "iconv",
      "langinfo", "libgen", "link", "malloc", "memory", "monetary", "mqueue", "ndbm", "netdb",
      "nl_types", "poll", "pthread", "pwd", "regex", "sched", "search", "semaphore", "spawn",
      "strings", "stropts", "syslog", "tar", "termios", "trace", "ulimit", "unistd", "utime",
      "utmpx", "wordexp",
      // libraries ars builds with or beside
      "mujoco", "mpi", "omp", "python", "tinyxml2", "zlib", "cblas", "lapacke",
      // the project's
      "ars_kernels"};
  return k;
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool is_c_identifier(const std::string& s) {
  if (s.empty()) return false;
  auto alpha = [](char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; };
  if (!alpha(s[0])) return false;
  for (char c : s)
    if (!alpha(c) && !(c >= '0' && c <= '9')) return false;
  return true;
}

// "expected ..., found ..." for a pose that is not a proper rigid transform, or "".
std::string pose_problem(const Pose& X) {
  if (!all_finite(X.R) || !all_finite(X.p))
    return fmt::format("expected finite numbers in the pose, found p = {}", vec_str(X.p));
  if (const std::string p = length_problem(X.p); !p.empty()) return p;
  const double orth = (X.R.transpose() * X.R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  const double det = X.R.determinant();
  if (orth > kRotationTolerance || det <= 0)
    return fmt::format(
        "expected a rotation (orthonormal, det +1), found max|R^T R - I| = {:.3g}, "
        "det {:.6g}",
        orth, det);
  return "";
}

}  // namespace

size_t utf8_sequence_length(const std::string& s, size_t i) {
  const auto byte = [&](size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = byte(i);
  size_t n = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xe ? 3 : (c >> 3) == 0x1e ? 4 : 0;
  if (n == 0 || i + n > s.size()) return 0;
  for (size_t k = 1; k < n; ++k)
    if ((byte(i + k) >> 6) != 0x2) return 0;
  if (n == 2 && c < 0xc2) return 0;  // overlong
  if (n == 3) {
    const unsigned cp = ((c & 0xfu) << 12) | ((byte(i + 1) & 0x3fu) << 6) | (byte(i + 2) & 0x3fu);
    if (cp < 0x800 || (cp >= 0xd800 && cp <= 0xdfff)) return 0;
  }
  if (n == 4) {
    const unsigned cp = ((c & 0x7u) << 18) | ((byte(i + 1) & 0x3fu) << 12) |
                        ((byte(i + 2) & 0x3fu) << 6) | (byte(i + 3) & 0x3fu);
    if (cp < 0x10000 || cp > 0x10ffff) return 0;
  }
  return n;
}

namespace {

[[noreturn]] void fail(const Model& model, const std::string& key, const std::string& what) {
  throw DescriptionError(fmt::format("{}: {}: {}", model.source, key, what));
}

}  // namespace

std::string printable(const std::string& name) {
  std::string out;
  for (size_t i = 0; i < name.size();) {
    const size_t n = utf8_sequence_length(name, i);
    const unsigned char c = static_cast<unsigned char>(name[i]);
    if (n == 0 || c < 0x20 || c == 0x7f) {
      out += fmt::format("\\x{:02x}", c);
      ++i;
    } else {
      out.append(name, i, n);
      i += n;
    }
  }
  return out;
}

std::string label_problem(const std::string& name) {
  for (size_t i = 0; i < name.size();) {
    const size_t n = utf8_sequence_length(name, i);
    const unsigned char c = static_cast<unsigned char>(name[i]);
    if (n == 0)
      return fmt::format("expected a name in UTF-8, found '{}' (an invalid byte 0x{:02x})",
                         printable(name), c);
    if (c < 0x20 || c == 0x7f)
      return fmt::format(
          "expected a name without control characters (newline, tab, ...), "
          "found '{}'",
          printable(name));
    i += n;
  }
  return "";
}

std::string length_problem(const Eigen::Vector3d& p) {
  if (!p.allFinite() || p.cwiseAbs().maxCoeff() > kMaxLength)
    return fmt::format("expected a position within +-{:g} m in each coordinate, found {}",
                       kMaxLength, vec_str(p));
  return "";
}

std::string model_name_problem(const std::string& name) {
  if (!is_c_identifier(name))
    return fmt::format("expected a C identifier ([A-Za-z_][A-Za-z0-9_]*), found '{}'",
                       printable(name));
  if (name.size() > kMaxNameLength)
    return fmt::format(
        "expected a name of at most {} characters (it names files and C "
        "symbols), found {} characters",
        kMaxNameLength, name.size());
  const auto reject = [&](const std::string& why) {
    return fmt::format(
        "expected a name usable as the C++ namespace ars::models::NAME and the "
        "header NAME.h, found '{}', {}; choose another name",
        name, why);
  };
  if (keywords().count(name)) return reject("a C or C++ keyword");
  if (name.front() == '_' || name.back() == '_' || name.find("__") != std::string::npos)
    return reject(
        "an identifier reserved to the implementation (symbols ars_NAME_... must not "
        "start or end with '_' or hold '__')");
  if (taken_names().count(name))
    return reject("a name the standard headers or NAME.hpp already use");
  const bool upper_case = std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
  });
  if (upper_case) {
    if (name.size() > 1 && name[0] == 'E' &&
        ((name[1] >= 'A' && name[1] <= 'Z') || (name[1] >= '0' && name[1] <= '9')))
      return reject("a name reserved to <errno.h>'s macros (E and a capital or a digit)");
    for (const char* prefix : kMacroPrefixes)
      if (name.starts_with(prefix))
        return reject(
            fmt::format("a name reserved to the standard headers' macros ({}...)", prefix));
  }
  if (header_names().count(lower(name)))
    return reject(
        fmt::format("whose {}.h would shadow the header <{}.h> for every target "
                    "that links the model",
                    name, lower(name)));
  return "";
}

std::string inertia_problem(const Inertia& inertia) {
  const double m = inertia.mass;
  const Eigen::Matrix3d& I = inertia.I_com;

  // Finite numbers, mass >= 0.
  if (!std::isfinite(m)) return fmt::format("expected a finite mass, found {}", m);
  if (m < 0) return fmt::format("expected a mass >= 0, found {:.6g}", m);
  if (!all_finite(inertia.com))
    return fmt::format("expected a finite centre of mass, found {}", vec_str(inertia.com));
  if (!all_finite(I)) return "expected a finite inertia, found a non-finite entry";

  // Symmetry: I_com is a symmetric tensor.
  const double scale = I.cwiseAbs().maxCoeff();
  const double asym = (I - I.transpose()).cwiseAbs().maxCoeff();
  if (asym > kSymmetryTolerance * scale)
    return fmt::format(
        "expected a symmetric inertia, found ixy {:.6g} / iyx {:.6g}, ixz {:.6g} / "
        "izx {:.6g}, iyz {:.6g} / izy {:.6g}",
        I(0, 1), I(1, 0), I(0, 2), I(2, 0), I(1, 2), I(2, 1));

  // A massless body is a dummy frame: no inertia either.
  if (m == 0) {
    if (scale != 0)
      return fmt::format(
          "expected zero inertia for a body of mass 0 (a massless dummy), found "
          "ixx {:.6g}, iyy {:.6g}, izz {:.6g}, ixy {:.6g}, ixz {:.6g}, iyz {:.6g}",
          I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2));
    return "";
  }

  // Principal moments: positive, and each at most the sum of the other two.
  const Eigen::Vector3d lambda =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I, Eigen::EigenvaluesOnly).eigenvalues();
  if (lambda[0] <= 0)
    return fmt::format(
        "expected a positive definite inertia, found eigenvalues {:.4g}, {:.4g}, "
        "{:.4g}",
        lambda[0], lambda[1], lambda[2]);
  if (lambda[0] + lambda[1] < lambda[2] * (1 - kTriangleTolerance))
    return fmt::format(
        "expected principal moments with I1 + I2 >= I3 (triangle inequality), "
        "found {:.4g} + {:.4g} < {:.4g}",
        lambda[0], lambda[1], lambda[2]);
  return "";
}

void validate(const Model& model) {
  // Model-wide scalars.
  if (const std::string p = model_name_problem(model.name); !p.empty()) fail(model, "name", p);
  if (!std::isfinite(model.gravity) || model.gravity < 0)
    fail(model, "gravity", fmt::format("expected a finite number >= 0, found {}", model.gravity));

  // The multirotor body: it carries everything, so it must have a mass.
  const std::string base_key = fmt::format("body '{}'", model.base.name);
  if (const std::string p = inertia_problem(model.base.inertia); !p.empty())
    fail(model, base_key, p);
  if (const std::string p = length_problem(model.base.inertia.com); !p.empty())
    fail(model, base_key + ": com", p);
  if (model.base.inertia.mass <= 0)
    fail(model, base_key,
         fmt::format("expected a mass > 0 for the multirotor body, found {:.6g}",
                     model.base.inertia.mass));

  // The chain: one body per joint.
  if (model.joints.empty()) fail(model, "arm", "expected at least one joint, found none");
  if (model.links.size() != model.joints.size())
    fail(model, "arm",
         fmt::format("expected one link per joint, found {} joints and {} links",
                     model.joints.size(), model.links.size()));

  // Joints: names, frames, axes, limits.
  std::set<std::string> joint_names;
  for (const Joint& joint : model.joints) {
    const std::string key = fmt::format("joint '{}'", printable(joint.name));
    if (joint.name.empty()) fail(model, "joint", "expected a name, found an empty string");
    if (const std::string p = label_problem(joint.name); !p.empty()) fail(model, "joint", p);
    if (!joint_names.insert(joint.name).second)
      fail(model, key, "expected a unique joint name, found it twice");
    if (const std::string p = pose_problem(joint.X_parent_joint); !p.empty())
      fail(model, key + ": origin", p);
    if (!all_finite(joint.axis) || joint.axis.norm() == 0)
      fail(model, key + ": axis",
           fmt::format("expected a nonzero finite axis, found {}", vec_str(joint.axis)));
    if (std::abs(joint.axis.norm() - 1) > kAxisTolerance)
      fail(model, key + ": axis",
           fmt::format("expected a unit axis, found {} (norm {:.17g})", vec_str(joint.axis),
                       joint.axis.norm()));
    if (std::isnan(joint.lower) || std::isnan(joint.upper))
      fail(model, key + ": limit", "expected numbers, found NaN");
    if (joint.type == JointType::kRevolute &&
        (!std::isfinite(joint.lower) || !std::isfinite(joint.upper)))
      fail(model, key + ": limit",
           fmt::format("expected finite limits for a revolute joint, found [{}, {}]", joint.lower,
                       joint.upper));
    if (joint.lower > joint.upper)
      fail(model, key + ": limit",
           fmt::format("expected lower <= upper, found lower {:.6g} > "
                       "upper {:.6g}",
                       joint.lower, joint.upper));
    if (!std::isfinite(joint.velocity) || joint.velocity < 0 || !std::isfinite(joint.effort) ||
        joint.effort < 0)
      fail(model, key + ": limit",
           fmt::format("expected finite velocity and effort >= 0, found velocity {}, effort {}",
                       joint.velocity, joint.effort));
  }

  // Links: unique names (the parameter names are built from them), physical inertias.
  std::set<std::string> body_names = {model.base.name};
  for (const Body& link : model.links) {
    const std::string key = fmt::format("link '{}'", printable(link.name));
    if (link.name.empty()) fail(model, "link", "expected a name, found an empty string");
    if (const std::string p = label_problem(link.name); !p.empty()) fail(model, "link", p);
    if (!body_names.insert(link.name).second)
      fail(model, key, "expected a body name used once (including the base), found it twice");
    if (const std::string p = inertia_problem(link.inertia); !p.empty()) fail(model, key, p);
    if (const std::string p = length_problem(link.inertia.com); !p.empty())
      fail(model, key + ": com", p);
  }

  // The frames of the visual servo and the payload.
  if (const std::string p = pose_problem(model.X_base_camera); !p.empty()) fail(model, "camera", p);
  if (const std::string p = pose_problem(model.X_tip_ee); !p.empty())
    fail(model, "end_effector", p);
  if (model.part_points_ee.empty())
    fail(model, "part_points", "expected at least one point, found none");
  for (size_t i = 0; i < model.part_points_ee.size(); ++i)
    if (!all_finite(model.part_points_ee[i]))
      fail(model, fmt::format("part_points[{}]", i),
           fmt::format("expected finite numbers, found {}", vec_str(model.part_points_ee[i])));
    else if (const std::string p = length_problem(model.part_points_ee[i]); !p.empty())
      fail(model, fmt::format("part_points[{}]", i), p);
  if (!std::isfinite(model.payload_mass) || model.payload_mass < 0)
    fail(model, "payload.mass",
         fmt::format("expected a finite mass >= 0, found {}", model.payload_mass));
  if (!all_finite(model.payload_point_ee))
    fail(model, "payload.xyz",
         fmt::format("expected finite numbers, found {}", vec_str(model.payload_point_ee)));
  if (const std::string p = length_problem(model.payload_point_ee); !p.empty())
    fail(model, "payload.xyz", p);
}

}  // namespace ars::gen

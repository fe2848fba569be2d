// ars._ars, the native part of the Python module `ars`:
//   Kernel     one entry point of a generated model's shared library, called on numpy arrays;
//              its symbol, argument shapes and doc come from the model's manifest (the Python
//              layer, ars/__init__.py, reads it and makes one Kernel per entry point)
//   generate   the generator (what ars-gen does), in process
//   simulate   one closed-loop run of a scenario: the log and summary.json's text
//   campaign   a visual-servo scenario over seeds, in parallel
//   data_dir   the installed data (scenarios, jobs, the reference model)
// Kernel calls, generation and simulations release the GIL.
#include "description/error.hpp"
#include "description/loader.hpp"
#include "emit/generate.hpp"
#include "sim/data_dir.hpp"
#include "sim/experiments.hpp"
#include "sim/metrics.hpp"
#include "sim/scenario.hpp"
#include "sim/simulation.hpp"

#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#define PY_ARRAY_UNIQUE_SYMBOL ars_numpy_api
#include <dlfcn.h>
#include <numpy/arrayobject.h>
#include <fmt/format.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace py = pybind11;

namespace {

// A shared library of generated kernels, open while a Kernel uses it.
class Library {
 public:
  explicit Library(const std::string& path) : path_(path) {
    handle_ = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle_) {
      const char* why = dlerror();
      throw py::value_error(fmt::format("{}: expected a shared library of generated kernels ({})",
                                        path, why ? why : "dlopen failed"));
    }
  }
  ~Library() { dlclose(handle_); }
  Library(const Library&) = delete;
  Library& operator=(const Library&) = delete;

  void* symbol(const std::string& name) const {
    void* s = dlsym(handle_, name.c_str());
    if (!s)
      throw py::value_error(fmt::format(
          "{}: expected the symbol {} (listed in the manifest), found none", path_, name));
    return s;
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  void* handle_ = nullptr;
};

// One array argument: name and shape (a vector when cols == 1).
struct Arg {
  std::string name;
  py::ssize_t rows = 1, cols = 1;
  std::string shape() const {
    return cols == 1 ? fmt::format("({},)", rows) : fmt::format("({}, {})", rows, cols);
  }
};

constexpr int kMaxArgs = 12;

// Calls `fn` with `n` pointer arguments. Every entry point takes only pointers to its scalar
// (inputs, then outputs) and returns void or int.
int invoke(void* fn, bool returns_int, void* const* a, int n) {
  using P = void*;
  // The generic cases: cast to a function of n pointers.
  switch (n) {
    case 0:
      if (returns_int) return reinterpret_cast<int (*)()>(fn)();
      reinterpret_cast<void (*)()>(fn)();
      return 0;
#define ARS_CASE(N, ...)                                                              \
  case N:                                                                             \
    if (returns_int) return reinterpret_cast<int (*)(__VA_ARGS__)>(fn)(ARS_ARGS_##N); \
    reinterpret_cast<void (*)(__VA_ARGS__)>(fn)(ARS_ARGS_##N);                        \
    return 0;
#define ARS_ARGS_1 a[0]
#define ARS_ARGS_2 ARS_ARGS_1, a[1]
#define ARS_ARGS_3 ARS_ARGS_2, a[2]
#define ARS_ARGS_4 ARS_ARGS_3, a[3]
#define ARS_ARGS_5 ARS_ARGS_4, a[4]
#define ARS_ARGS_6 ARS_ARGS_5, a[5]
#define ARS_ARGS_7 ARS_ARGS_6, a[6]
#define ARS_ARGS_8 ARS_ARGS_7, a[7]
#define ARS_ARGS_9 ARS_ARGS_8, a[8]
#define ARS_ARGS_10 ARS_ARGS_9, a[9]
#define ARS_ARGS_11 ARS_ARGS_10, a[10]
#define ARS_ARGS_12 ARS_ARGS_11, a[11]
      ARS_CASE(1, P)
      ARS_CASE(2, P, P)
      ARS_CASE(3, P, P, P)
      ARS_CASE(4, P, P, P, P)
      ARS_CASE(5, P, P, P, P, P)
      ARS_CASE(6, P, P, P, P, P, P)
      ARS_CASE(7, P, P, P, P, P, P, P)
      ARS_CASE(8, P, P, P, P, P, P, P, P)
      ARS_CASE(9, P, P, P, P, P, P, P, P, P)
      ARS_CASE(10, P, P, P, P, P, P, P, P, P, P)
      ARS_CASE(11, P, P, P, P, P, P, P, P, P, P, P)
      ARS_CASE(12, P, P, P, P, P, P, P, P, P, P, P, P)
#undef ARS_CASE
    default:
      break;
  }
  throw std::logic_error("invoke: too many arguments");
}

// One entry point of a model. Its calls go through a builtin function (METH_FASTCALL) made
// by function(), straight on the CPython and numpy C APIs: pybind11's dispatcher and
// py::array cost several times the kernel itself.
class Kernel : public std::enable_shared_from_this<Kernel> {
 public:
  Kernel(std::shared_ptr<Library> library, std::string symbol, std::string scalar,
         std::string returns, std::vector<Arg> inputs, std::vector<Arg> outputs, std::string doc)
      : library_(std::move(library)),
        symbol_(std::move(symbol)),
        inputs_(std::move(inputs)),
        outputs_(std::move(outputs)),
        doc_(std::move(doc)) {
    if (scalar == "double")
      single_ = false;
    else if (scalar == "float")
      single_ = true;
    else
      throw py::value_error(
          fmt::format("{}: scalar: expected double or float, found '{}'", symbol_, scalar));
    if (returns == "int")
      returns_int_ = true;
    else if (returns != "void")
      throw py::value_error(
          fmt::format("{}: returns: expected void or int, found '{}'", symbol_, returns));
    if (inputs_.size() + outputs_.size() > kMaxArgs)
      throw py::value_error(fmt::format("{}: expected at most {} arguments, found {}", symbol_,
                                        kMaxArgs, inputs_.size() + outputs_.size()));
    for (const auto* list : {&inputs_, &outputs_})
      for (const Arg& a : *list)
        if (a.rows < 1 || a.cols < 1)
          throw py::value_error(fmt::format("{}: {}: expected a positive shape, found {}x{}",
                                            symbol_, a.name, a.rows, a.cols));
    fn_ = library_->symbol(symbol_);
    type_ = single_ ? NPY_FLOAT : NPY_DOUBLE;
    docstring_ = signature() + "\n\n" + doc_;
    name_ = symbol_;
    method_ = {name_.c_str(),
               reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)()>(&Kernel::trampoline)),
               METH_FASTCALL, docstring_.c_str()};
  }

  // The callable: a builtin function owning a reference to this Kernel.
  py::object function() {
    auto* owner = new std::shared_ptr<Kernel>(shared_from_this());
    PyObject* capsule = PyCapsule_New(this, nullptr, [](PyObject* c) {
      delete static_cast<std::shared_ptr<Kernel>*>(PyCapsule_GetContext(c));
    });
    if (!capsule) {
      delete owner;
      throw py::error_already_set();
    }
    PyCapsule_SetContext(capsule, owner);
    PyObject* f = PyCFunction_NewEx(&method_, capsule, nullptr);
    Py_DECREF(capsule);
    if (!f) throw py::error_already_set();
    return py::reinterpret_steal<py::object>(f);
  }

  // For benchmarks/python_call_overhead.py: the mean time of one call of the C function
  // itself, `calls` times in a loop on the checked inputs, without Python in between.
  double native_seconds(long calls, const py::args& args) const {
    if (args.size() != inputs_.size())
      throw py::value_error(fmt::format("{}: expected {} arguments ({}), found {}", symbol_,
                                        inputs_.size(), input_names(), args.size()));
    void* pointers[kMaxArgs];
    PyArrayObject* keep[kMaxArgs] = {};
    for (size_t i = 0; i < inputs_.size(); ++i) {
      keep[i] = checked(args[i].ptr(), inputs_[i]);
      if (!keep[i]) {
        for (size_t j = 0; j < i; ++j) Py_DECREF(keep[j]);
        throw py::error_already_set();
      }
      pointers[i] = PyArray_DATA(keep[i]);
    }
    std::vector<std::vector<double>> outputs;  // double storage is large enough for floats
    for (const Arg& a : outputs_) {
      outputs.emplace_back(a.rows * a.cols);
      pointers[inputs_.size() + outputs.size() - 1] = outputs.back().data();
    }
    const int n = static_cast<int>(inputs_.size() + outputs_.size());
    double seconds = 0;
    {
      py::gil_scoped_release release;
      const auto start = std::chrono::steady_clock::now();
      for (long c = 0; c < calls; ++c) {
        invoke(fn_, returns_int_, pointers, n);
        asm volatile("" ::: "memory");  // every call's stores happen
      }
      seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
    for (size_t i = 0; i < inputs_.size(); ++i) Py_DECREF(keep[i]);
    return seconds / static_cast<double>(calls);
  }

  const std::string& symbol() const { return symbol_; }
  const std::string& doc() const { return doc_; }
  const std::string& docstring() const { return docstring_; }
  const std::vector<Arg>& inputs() const { return inputs_; }
  const std::vector<Arg>& outputs() const { return outputs_; }
  bool single_precision() const { return single_; }

  std::string signature() const {
    std::string s = symbol_ + "(";
    for (size_t i = 0; i < inputs_.size(); ++i)
      s += fmt::format("{}{}: {}", i ? ", " : "", inputs_[i].name, inputs_[i].shape());
    s += ") -> ";
    if (outputs_.size() != 1) s += "(";
    for (size_t o = 0; o < outputs_.size(); ++o)
      s += fmt::format("{}{}: {}", o ? ", " : "", outputs_[o].name, outputs_[o].shape());
    if (outputs_.size() != 1) s += ")";
    return s;
  }

 private:
  // The builtin function's body: checks the inputs against the manifest's shapes, allocates
  // the outputs, calls the kernel without the GIL. One output is returned as an array,
  // several as a tuple; bad input is a ValueError naming the argument.
  static PyObject* trampoline(PyObject* capsule, PyObject* const* args, Py_ssize_t nargs) {
    const auto* k = static_cast<const Kernel*>(PyCapsule_GetPointer(capsule, nullptr));
    if (!k) return nullptr;
    try {
      return k->call(args, nargs);
    } catch (const std::exception& e) {
      PyErr_SetString(PyExc_RuntimeError, e.what());
      return nullptr;
    }
  }

  PyObject* call(PyObject* const* args, Py_ssize_t nargs) const {
    const auto ni = static_cast<Py_ssize_t>(inputs_.size());
    const auto no = static_cast<Py_ssize_t>(outputs_.size());
    if (nargs != ni) {
      PyErr_SetString(PyExc_ValueError, fmt::format("{}: expected {} arguments ({}), found {}",
                                                    symbol_, ni, input_names(), nargs)
                                            .c_str());
      return nullptr;
    }
    PyArrayObject* arrays[kMaxArgs];
    void* pointers[kMaxArgs];
    Py_ssize_t made = 0;
    auto release = [&] {
      for (Py_ssize_t i = 0; i < made; ++i) Py_DECREF(arrays[i]);
    };
    for (; made < ni; ++made) {
      arrays[made] = checked(args[made], inputs_[made]);
      if (!arrays[made]) {
        release();
        return nullptr;
      }
      pointers[made] = PyArray_DATA(arrays[made]);
    }
    for (Py_ssize_t o = 0; o < no; ++o, ++made) {
      const Arg& a = outputs_[o];
      npy_intp dims[2] = {a.rows, a.cols};
      arrays[made] =
          reinterpret_cast<PyArrayObject*>(PyArray_EMPTY(a.cols == 1 ? 1 : 2, dims, type_, 1));
      if (!arrays[made]) {
        release();
        return nullptr;
      }
      pointers[made] = PyArray_DATA(arrays[made]);
    }
    int status = 0;
    Py_BEGIN_ALLOW_THREADS status = invoke(fn_, returns_int_, pointers, static_cast<int>(ni + no));
    Py_END_ALLOW_THREADS if (status != 0) {
      release();
      PyErr_SetString(PyExc_RuntimeError,
                      fmt::format("{} returned {}: {}", symbol_, status, doc_).c_str());
      return nullptr;
    }
    for (Py_ssize_t i = 0; i < ni; ++i) Py_DECREF(arrays[i]);
    if (no == 1) return reinterpret_cast<PyObject*>(arrays[ni]);
    PyObject* result = PyTuple_New(no);
    if (!result) {
      for (Py_ssize_t o = 0; o < no; ++o) Py_DECREF(arrays[ni + o]);
      return nullptr;
    }
    for (Py_ssize_t o = 0; o < no; ++o)
      PyTuple_SET_ITEM(result, o, reinterpret_cast<PyObject*>(arrays[ni + o]));
    return result;
  }

  std::string input_names() const {
    std::string s;
    for (const Arg& a : inputs_) s += (s.empty() ? "" : ", ") + a.name;
    return s;
  }

  const char* scalar_name() const { return single_ ? "float32" : "float64"; }

  PyArrayObject* fail(const Arg& a, const std::string& what) const {
    PyErr_SetString(PyExc_ValueError, fmt::format("{}: {}: {}", symbol_, a.name, what).c_str());
    return nullptr;
  }

  // A new reference to the argument as an aligned, column-major array of the kernel's
  // scalar and the manifest's shape (the argument itself when it is one), or nullptr with a
  // ValueError naming the argument. Arrays of another dtype are refused rather than cast;
  // other objects (lists) are converted.
  PyArrayObject* checked(PyObject* object, const Arg& a) const {
    PyArrayObject* array = nullptr;
    if (PyArray_Check(object)) {
      array = reinterpret_cast<PyArrayObject*>(object);
      if (PyArray_TYPE(array) != type_) {
        PyObject* name = PyObject_Str(reinterpret_cast<PyObject*>(PyArray_DESCR(array)));
        const std::string found = name ? PyUnicode_AsUTF8(name) : "?";
        Py_XDECREF(name);
        PyErr_Clear();
        return fail(a, fmt::format("expected a {} array of shape {}, found dtype {}", scalar_name(),
                                   a.shape(), found));
      }
      Py_INCREF(array);
    } else {
      PyObject* any = PyArray_FromAny(object, nullptr, 0, 0, 0, nullptr);
      const char kind = any ? PyArray_DESCR(reinterpret_cast<PyArrayObject*>(any))->kind : 0;
      if (!any || (kind != 'f' && kind != 'i' && kind != 'u')) {
        Py_XDECREF(any);
        PyErr_Clear();
        return fail(a, fmt::format("expected a {} array of shape {}, found {}", scalar_name(),
                                   a.shape(), Py_TYPE(object)->tp_name));
      }
      array = reinterpret_cast<PyArrayObject*>(PyArray_FromArray(
          reinterpret_cast<PyArrayObject*>(any), PyArray_DescrFromType(type_), 0));
      Py_DECREF(any);
      if (!array) return nullptr;
    }
    const int nd = PyArray_NDIM(array);
    const npy_intp* dims = PyArray_DIMS(array);
    const bool vector_shape = nd == 1 && dims[0] == a.rows && a.cols == 1;
    const bool matrix_shape = nd == 2 && dims[0] == a.rows && dims[1] == a.cols;
    if (!vector_shape && !matrix_shape) {
      std::string found = "(";
      for (int d = 0; d < nd; ++d) found += fmt::format("{}{}", d ? ", " : "", dims[d]);
      found += nd == 1 ? ",)" : ")";
      Py_DECREF(array);
      return fail(a, fmt::format("expected shape {}, found {}", a.shape(), found));
    }
    // Column-major, aligned, native byte order, as the kernels read it (a copy only when not).
    if (!PyArray_IS_F_CONTIGUOUS(array) || !PyArray_ISALIGNED(array) ||
        !PyArray_ISNOTSWAPPED(array)) {
      PyObject* copy =
          PyArray_FromArray(array, PyArray_DescrFromType(type_),
                            NPY_ARRAY_F_CONTIGUOUS | NPY_ARRAY_ALIGNED | NPY_ARRAY_FORCECAST);
      Py_DECREF(array);
      if (!copy) return nullptr;
      array = reinterpret_cast<PyArrayObject*>(copy);
    }
    const npy_intp n = a.rows * a.cols;
    const npy_intp bad = single_
                             ? first_non_finite(static_cast<const float*>(PyArray_DATA(array)), n)
                             : first_non_finite(static_cast<const double*>(PyArray_DATA(array)), n);
    if (bad >= 0) {
      const double value = single_ ? static_cast<const float*>(PyArray_DATA(array))[bad]
                                   : static_cast<const double*>(PyArray_DATA(array))[bad];
      Py_DECREF(array);
      return fail(a, fmt::format("expected finite values, found {} at index {}", value, bad));
    }
    return array;
  }

  template <class T>
  static npy_intp first_non_finite(const T* x, npy_intp n) {
    for (npy_intp i = 0; i < n; ++i)
      if (!std::isfinite(x[i])) return i;
    return -1;
  }

  std::shared_ptr<Library> library_;
  std::string symbol_;
  std::vector<Arg> inputs_, outputs_;
  std::string doc_, docstring_, name_;
  bool single_ = false, returns_int_ = false;
  void* fn_ = nullptr;
  int type_ = NPY_DOUBLE;
  PyMethodDef method_{};
};

// The generator: writes the kernels of `description` and the ABI header ars_kernels.h into
// `out_dir` (atomically); returns the files written.
std::vector<std::string> generate(const std::string& description, const std::string& out_dir,
                                  bool single_precision) {
  py::gil_scoped_release release;
  const ars::gen::Model model = ars::gen::load_description(description);
  ars::gen::Generated generated =
      ars::gen::generate(model, {description, out_dir, single_precision});
  // The model's header includes the ABI header: written beside it, the folder compiles alone.
  generated.files.push_back(ars::gen::generate_abi_header(out_dir));
  ars::gen::write_atomically(generated, out_dir);
  std::vector<std::string> files;
  for (const ars::gen::GeneratedFile& f : generated.files) files.push_back(f.name);
  return files;
}

ars::sim::Scenario scenario_of(const std::string& path, std::optional<std::uint64_t> seed,
                               const std::optional<std::string>& gains, bool integral) {
  ars::sim::Scenario scenario = ars::sim::load_scenario(path);
  if (seed) scenario.seed = *seed;
  if (gains) {
    scenario.gains = ars::sim::load_gains(*gains);
    scenario.gains_preset = *gains;
    const ars_kernels* k = ars::sim::find_model(scenario.model);
    if (std::string msg = scenario.gains.check(k ? k->num_joints : 0); k && !msg.empty())
      throw ars::sim::ScenarioError(fmt::format("{}: {}", *gains, msg));
  }
  scenario.integral = scenario.integral && integral;
  return scenario;
}

// One run: (column names, the log as a rows x columns array, summary.json's text, diverged,
// message).
py::tuple simulate(const std::string& path, std::optional<std::uint64_t> seed,
                   const std::optional<std::string>& gains, bool integral) {
  const ars::sim::Scenario scenario = scenario_of(path, seed, gains, integral);
  std::unique_ptr<ars::sim::Simulation> sim;
  ars::sim::Outcome outcome;
  ars::sim::Summary summary;
  double wall = 0;
  {
    py::gil_scoped_release release;
    sim = std::make_unique<ars::sim::Simulation>(scenario);
    const auto start = std::chrono::steady_clock::now();
    outcome = sim->run();
    wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    summary = ars::sim::compute_summary(*sim);
  }
  const ars::sim::Log& log = sim->log();
  const auto rows = static_cast<py::ssize_t>(log.rows());
  const auto cols = static_cast<py::ssize_t>(log.columns().size());
  std::vector<std::string> headers;  // as in log.csv: name [unit]
  for (const ars::sim::LogColumn& c : log.columns()) headers.push_back(c.header());
  py::array_t<double> values({rows, cols});
  std::copy(log.data(), log.data() + rows * cols, values.mutable_data());
  return py::make_tuple(headers, values, ars::sim::summary_json(*sim, summary, wall),
                        outcome.diverged, outcome.message);
}

// A campaign written to `out_dir` (summary.json, runs.csv, campaign.png).
void campaign(const std::string& path, int seeds, int jobs, const std::string& out_dir) {
  const ars::sim::Scenario scenario = ars::sim::load_scenario(path);
  py::gil_scoped_release release;
  ars::sim::run_campaign(scenario, seeds, jobs, out_dir);
}

}  // namespace

PYBIND11_MODULE(_ars, m) {
  if (_import_array() < 0) throw py::error_already_set();
  m.doc() =
      "The native part of ars: generated kernels on numpy arrays, the generator, the simulator.";

  py::class_<Library, std::shared_ptr<Library>>(m, "Library")
      .def(py::init<const std::string&>(), py::arg("path"))
      .def_property_readonly("path", &Library::path);

  py::class_<Kernel, std::shared_ptr<Kernel>>(m, "Kernel")
      .def(py::init(
               [](std::shared_ptr<Library> library, std::string symbol, std::string scalar,
                  std::string returns, const std::vector<std::tuple<std::string, int, int>>& inputs,
                  const std::vector<std::tuple<std::string, int, int>>& outputs, std::string doc) {
                 auto args = [](const std::vector<std::tuple<std::string, int, int>>& list) {
                   std::vector<Arg> out;
                   for (const auto& [name, rows, cols] : list) out.push_back({name, rows, cols});
                   return out;
                 };
                 return std::make_shared<Kernel>(std::move(library), std::move(symbol),
                                                 std::move(scalar), std::move(returns),
                                                 args(inputs), args(outputs), std::move(doc));
               }),
           py::arg("library"), py::arg("symbol"), py::arg("scalar"), py::arg("returns"),
           py::arg("inputs"), py::arg("outputs"), py::arg("doc"))
      .def("function", &Kernel::function)
      .def("_native_seconds", &Kernel::native_seconds, py::arg("calls"))
      .def_property_readonly("symbol", &Kernel::symbol)
      .def_property_readonly("doc", &Kernel::doc)
      .def_property_readonly("__doc__", &Kernel::docstring)
      .def_property_readonly("inputs",
                             [](const Kernel& k) {
                               py::list l;
                               for (const Arg& a : k.inputs())
                                 l.append(py::make_tuple(a.name, a.rows, a.cols));
                               return l;
                             })
      .def_property_readonly("outputs",
                             [](const Kernel& k) {
                               py::list l;
                               for (const Arg& a : k.outputs())
                                 l.append(py::make_tuple(a.name, a.rows, a.cols));
                               return l;
                             })
      .def_property_readonly("single_precision", &Kernel::single_precision)
      .def("__repr__", [](const Kernel& k) { return "<ars kernel " + k.signature() + ">"; });

  m.def("generate", &generate, py::arg("description"), py::arg("out_dir"),
        py::arg("single_precision") = false);
  m.def("simulate", &simulate, py::arg("scenario"), py::arg("seed") = py::none(),
        py::arg("gains") = py::none(), py::arg("integral") = true);
  m.def("campaign", &campaign, py::arg("scenario"), py::arg("seeds"), py::arg("jobs"),
        py::arg("out_dir"));
  m.def("data_dir", [] { return ars::sim::data_dir().string(); });
  m.attr("version") = ARS_VERSION;

  // The project's errors of bad input are ValueErrors in Python.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ars::sim::ScenarioError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const ars::gen::DescriptionError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
}

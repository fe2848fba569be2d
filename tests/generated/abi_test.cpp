// The C ABI of every generated model: its ars_kernels table against its manifest (NAME.json)
// and its exported symbols, kernel by kernel without naming one (ARS_KERNELS_FOREACH visits
// the table's fields), every kernel called with the shapes its manifest gives, the parameter
// layout, and the description's constants (joint limits).
#include "model_kernels.hpp"
#include "support/random_states.hpp"

#include <catch2/catch.hpp>
#include <dlfcn.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <string>
#include <type_traits>
#include <utility>

namespace ars::test {

namespace {

nlohmann::json read_manifest(const KernelApi& api) {
  std::ifstream is(api.manifest);
  REQUIRE(is.good());
  return nlohmann::json::parse(is);
}

// The manifest's double-precision entry points by kernel name.
std::map<std::string, nlohmann::json> double_entries(const nlohmann::json& manifest) {
  std::map<std::string, nlohmann::json> entries;
  for (const nlohmann::json& e : manifest.at("entry_points"))
    if (e.at("scalar") == "double") entries[e.at("kernel").get<std::string>()] = e;
  return entries;
}

// Calls f with args[0..], each converted to f's parameter type (const double* or double*).
template <class R, class... A, size_t... I>
R call_with(R (*f)(A...), const std::vector<double*>& args, std::index_sequence<I...>) {
  return f(static_cast<A>(args[I])...);
}
template <class R, class... A>
constexpr size_t arity(R (*)(A...)) {
  return sizeof...(A);
}
template <class R, class... A>
constexpr bool returns_void(R (*)(A...)) {
  return std::is_void_v<R>;
}
template <class R, class... A>
int call(R (*f)(A...), const std::vector<double*>& args) {
  REQUIRE(args.size() == sizeof...(A));
  if constexpr (std::is_void_v<R>) {
    call_with(f, args, std::index_sequence_for<A...>{});
    return 0;
  } else {
    return call_with(f, args, std::index_sequence_for<A...>{});
  }
}

constexpr double kSentinel = -1.2345678901234567e300;  // no kernel writes this
constexpr int kGuard = 16;                             // entries past each output's end

}  // namespace

TEST_CASE("generated: the kernel table is the manifest's entry points, ABI 4", "[generated][abi]") {
  STATIC_REQUIRE(ARS_KERNELS_ABI_VERSION == 4);
  for (const KernelApi& api : generated_models()) {
    DYNAMIC_SECTION(api.name) {
      const ars_kernels* t = api.kernels();
      REQUIRE(t != nullptr);
      const nlohmann::json manifest = read_manifest(api);
      CHECK(t->abi_version == 4);
      CHECK(manifest.at("kernel_abi_version") == 4);
      CHECK(t->table_size == static_cast<int>(sizeof(ars_kernels)));
      CHECK(std::string(t->name) == api.name);
      CHECK(manifest.at("name") == api.name);
      CHECK(t->base_kind == ARS_BASE_EULER_ZYX);
      CHECK(manifest.at("base") == "euler_zyx");
      CHECK(t->dof == 6 + t->num_joints);
      CHECK(t->nq == t->dof);  // the Euler base: nq = nv
      CHECK(t->nv == t->dof);
      CHECK(manifest.at("nq") == t->nq);
      CHECK(manifest.at("nv") == t->nv);
      CHECK(manifest.at("num_joints") == t->num_joints);
      CHECK(manifest.at("num_params") == t->num_params);
      CHECK(manifest.at("num_points") == t->num_points);
      for (int i = 0; i < t->num_joints; ++i)
        CHECK(manifest.at("coordinates").at(6 + i) == t->joint_names[i]);

      // Every field is the model's exported entry point of that name, listed in the manifest
      // with as many arguments as the field's type takes, or NULL and not listed: the table is
      // initialised by name, the manifest from the same descriptors, and this checks both
      // against the symbols the linker sees.
      const std::map<std::string, nlohmann::json> entries = double_entries(manifest);
      size_t provided = 0;
      auto visit = [&](const char* field, auto fn) {
        INFO("field " << field);
        const auto it = entries.find(field);
        if (fn == nullptr) {
          CHECK(it == entries.end());
          return;
        }
        ++provided;
        REQUIRE(it != entries.end());
        const std::string symbol = it->second.at("symbol");
        CHECK(symbol == std::string("ars_") + api.name + "_" + field);
        CHECK(reinterpret_cast<void*>(fn) == ::dlsym(RTLD_DEFAULT, symbol.c_str()));
        CHECK(it->second.at("args").size() == arity(fn));
        CHECK(it->second.at("returns") == (returns_void(fn) ? "void" : "int"));
      };
#define ARS_VISIT(field) visit(#field, t->field);
      ARS_KERNELS_FOREACH(ARS_VISIT)
#undef ARS_VISIT
      CHECK(provided == entries.size());
      CHECK(provided > 0);
    }
  }
}

TEST_CASE("generated: every kernel writes exactly the outputs its manifest's shapes say",
          "[generated][abi]") {
  // Called through the table with arrays sized from the manifest: every output entry is
  // written (none keeps the sentinel), nothing past the end; a shape too small or too large in the
  // manifest (or a kernel writing the wrong array) fails.
  for (const KernelApi& api : generated_models()) {
    DYNAMIC_SECTION(api.name) {
      const ars_kernels* t = api.kernels();
      const nlohmann::json manifest = read_manifest(api);
      const std::map<std::string, nlohmann::json> entries = double_entries(manifest);
      std::vector<double> theta;
      for (const nlohmann::json& p : manifest.at("parameters")) theta.push_back(p.at("default"));
      REQUIRE(static_cast<int>(theta.size()) == t->num_params);
      Rng rng(3);
      size_t called = 0;
      auto visit = [&](const char* field, auto fn) {
        if (fn == nullptr) return;
        INFO("kernel " << field);
        const nlohmann::json& e = entries.at(field);
        std::vector<std::vector<double>> arrays;
        std::vector<double*> args;
        std::vector<std::pair<size_t, size_t>> outputs;  // array, entries
        for (const nlohmann::json& a : e.at("args")) {
          const size_t size = a.at("shape").at(0).get<size_t>() * a.at("shape").at(1).get<size_t>();
          if (a.at("direction") == "in") {
            if (a.at("name") == "theta") {
              REQUIRE(size == theta.size());
              arrays.push_back(theta);
            } else {
              const Eigen::VectorXd v = rng.uniform(static_cast<int>(size), -0.5, 0.5);
              arrays.emplace_back(v.data(), v.data() + v.size());
            }
          } else {
            outputs.emplace_back(arrays.size(), size);
            arrays.emplace_back(size + kGuard, kSentinel);
          }
        }
        for (std::vector<double>& a : arrays) args.push_back(a.data());
        CHECK(call(fn, args) == 0);
        for (const auto& [index, size] : outputs) {
          const std::vector<double>& out = arrays[index];
          for (size_t i = 0; i < size; ++i) CHECK(out[i] != kSentinel);
          for (size_t i = size; i < out.size(); ++i) CHECK(out[i] == kSentinel);
        }
        ++called;
      };
#define ARS_VISIT(field) visit(#field, t->field);
      ARS_KERNELS_FOREACH(ARS_VISIT)
#undef ARS_VISIT
      CHECK(called == entries.size());
    }
  }
}

TEST_CASE("generated: the table's parameter layout is the manifest's", "[generated][abi]") {
  for (const KernelApi& api : generated_models()) {
    DYNAMIC_SECTION(api.name) {
      const ars_kernels* t = api.kernels();
      const nlohmann::json manifest = read_manifest(api);
      const ars_parameter_layout& p = t->params;
      const nlohmann::json& l = manifest.at("parameter_layout");
      CHECK(p.num_bodies == t->num_joints + 1);
      CHECK(l.at("num_bodies") == p.num_bodies);
      CHECK(l.at("body_first") == p.body_first);
      CHECK(l.at("body_stride") == p.body_stride);
      CHECK(l.at("payload_mass") == p.payload_mass);
      CHECK(l.at("gravity") == p.gravity);
      REQUIRE(l.at("body_fields").size() == ARS_BODY_NUM_FIELDS);
      // The names at the layout's indices: body b's fields, the payload, gravity.
      const nlohmann::json& params = manifest.at("parameters");
      REQUIRE(static_cast<int>(params.size()) == t->num_params);
      std::vector<std::string> names;
      for (const nlohmann::json& q : params) names.push_back(q.at("name"));
      for (int b = 0; b < p.num_bodies; ++b) {
        CHECK(names[static_cast<size_t>(ars_body_parameter(&p, b, ARS_BODY_M))].ends_with(".m"));
        CHECK(
            names[static_cast<size_t>(ars_body_parameter(&p, b, ARS_BODY_MCX))].ends_with(".mcx"));
        CHECK(
            names[static_cast<size_t>(ars_body_parameter(&p, b, ARS_BODY_IXX))].ends_with(".Ixx"));
        CHECK(
            names[static_cast<size_t>(ars_body_parameter(&p, b, ARS_BODY_IZZ))].ends_with(".Izz"));
      }
      CHECK(names[static_cast<size_t>(p.payload_mass)] == "payload.m");
      CHECK(names[static_cast<size_t>(p.gravity)] == "gravity");
      // The kernel's defaults are the manifest's, exactly.
      const Kernels k(api);
      const std::vector<double> theta = k.default_parameters();
      for (size_t i = 0; i < theta.size(); ++i)
        CHECK(theta[i] == params[i].at("default").get<double>());
    }
  }
}

TEST_CASE("generated: joint limits are the description's", "[generated][abi]") {
  // Printed to round-trip, the limits parse back to the very doubles of the description: exact.
  for (const KernelApi& api : generated_models()) {
    DYNAMIC_SECTION(api.name) {
      const Kernels k(api);
      const std::vector<gen::Joint>& joints = k.model().joints;
      const Kernels::JointLimits limits = k.joint_limits();
      REQUIRE(limits.lower.size() == static_cast<Eigen::Index>(joints.size()));
      for (size_t i = 0; i < joints.size(); ++i) {
        const Eigen::Index j = static_cast<Eigen::Index>(i);
        INFO("joint " << joints[i].name);
        CHECK(limits.lower[j] == joints[i].lower);
        CHECK(limits.upper[j] == joints[i].upper);
        CHECK(limits.velocity[j] == joints[i].velocity);
        CHECK(limits.lower[j] < limits.upper[j]);  // a real range, not an unset pair
        CHECK(std::string(k.table().joint_names[i]) == joints[i].name);
      }
    }
  }
}

}  // namespace ars::test

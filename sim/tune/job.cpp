#include "sim/tune/job.hpp"

#include "io/yaml.hpp"
#include "sim/data_dir.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <filesystem>
#include <set>

namespace ars::tune {

std::string GainVariable::name() const {
  switch (kind) {
    case Kind::k1:
      return "k1";
    case Kind::alpha1:
      return "alpha1";
    case Kind::k2:
      return "k2";
    case Kind::alpha2:
      return "alpha2";
    case Kind::K_r:
      return group() ? fmt::format("K_r[{}:{}]", index, last) : fmt::format("K_r[{}]", index);
    case Kind::alpha_r:
      return group() ? fmt::format("alpha_r[{}:{}]", index, last)
                     : fmt::format("alpha_r[{}]", index);
    case Kind::servo:
      return servo_parameters()[static_cast<size_t>(index)].name;
  }
  return "?";
}

double GainVariable::get(const GainSet& g) const {
  switch (kind) {
    case Kind::k1:
      return g.outer.k1;
    case Kind::alpha1:
      return g.outer.alpha1;
    case Kind::k2:
      return g.outer.k2;
    case Kind::alpha2:
      return g.outer.alpha2;
    case Kind::K_r:
      return group() ? g.inner.K_r(index) / ref.at(0) : g.inner.K_r(index);
    case Kind::alpha_r:
      return group() ? g.inner.alpha_r(index) / ref.at(0) : g.inner.alpha_r(index);
    case Kind::servo:
      return servo_parameters()[static_cast<size_t>(index)].get(g.visual);
  }
  return 0;
}

void GainVariable::set(GainSet& g, double value) const {
  switch (kind) {
    case Kind::k1:
      g.outer.k1 = value;
      break;
    case Kind::alpha1:
      g.outer.alpha1 = value;
      break;
    case Kind::k2:
      g.outer.k2 = value;
      break;
    case Kind::alpha2:
      g.outer.alpha2 = value;
      break;
    case Kind::K_r:
    case Kind::alpha_r:
      for (int j = index; j <= (group() ? last : index); ++j)
        (kind == Kind::K_r ? g.inner.K_r(j) : g.inner.alpha_r(j)) =
            group() ? value * ref.at(static_cast<size_t>(j - index)) : value;
      break;
    case Kind::servo:
      servo_parameters()[static_cast<size_t>(index)].ref(g.visual) = value;
      break;
  }
}

std::optional<GainVariable> GainVariable::parse(const std::string& name) {
  GainVariable v;
  if (name == "k1")
    v.kind = Kind::k1;
  else if (name == "alpha1")
    v.kind = Kind::alpha1;
  else if (name == "k2")
    v.kind = Kind::k2;
  else if (name == "alpha2")
    v.kind = Kind::alpha2;
  else {
    const std::vector<ServoParameter>& servo = servo_parameters();
    for (size_t i = 0; i < servo.size(); ++i)
      if (name == servo[i].name) {
        v.kind = Kind::servo;
        v.index = static_cast<int>(i);
        return v;
      }
    const size_t open = name.find('[');
    if (open == std::string::npos || name.back() != ']') return std::nullopt;
    const std::string base = name.substr(0, open);
    if (base == "K_r")
      v.kind = Kind::K_r;
    else if (base == "alpha_r")
      v.kind = Kind::alpha_r;
    else
      return std::nullopt;
    const std::string inside = name.substr(open + 1, name.size() - open - 2);
    const size_t colon = inside.find(':');
    auto number = [](const std::string& digits) {
      int i = -1;
      const auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), i);
      return ec != std::errc() || ptr != digits.data() + digits.size() || digits.empty() ? -1 : i;
    };
    v.index = number(inside.substr(0, colon));
    if (v.index < 0) return std::nullopt;
    if (colon != std::string::npos) {
      v.last = number(inside.substr(colon + 1));
      if (v.last <= v.index) return std::nullopt;
    }
  }
  return v;
}

namespace {

// A scale variable's reference: the entries it covers, as `g` has them.
void set_reference(GainVariable& v, const GainSet& g) {
  v.ref.clear();
  const Eigen::VectorXd& e = v.kind == GainVariable::Kind::K_r ? g.inner.K_r : g.inner.alpha_r;
  for (int j = v.index; j <= v.last; ++j)
    v.ref.push_back(j < e.size() ? e(j) : std::nan(""));  // a short list fails the gains' check
}

// One node of a job file: the shared strict reader (io/yaml.hpp) with the job's own accessors.
struct Node : io::NodeOf<Node> {
  using NodeOf::NodeOf;
  double in_range(double fallback, double lower, double upper, const char* what) const {
    const double v = number(fallback);
    if (!(v >= lower && v <= upper)) fail(fmt::format("expected {}, found {}", what, v));
    return v;
  }
  long integer(long fallback, long lower, long upper) const {
    if (!present()) return fallback;
    const double v = number();
    if (v != std::floor(v) || v < static_cast<double>(lower) || v > static_cast<double>(upper))
      fail(fmt::format("expected an integer in [{}, {}], found {}", lower, upper, yaml().Scalar()));
    return static_cast<long>(v);
  }
  std::vector<std::uint64_t> seeds() const {
    std::vector<std::uint64_t> out;
    for (const Node& s : items())
      out.push_back(static_cast<std::uint64_t>(s.integer(0, 0, 1L << 53)));
    if (out.empty()) expected("a non-empty list of integer seeds");
    return out;
  }
};

std::string resolve(const std::string& job_file, const std::string& path) {
  namespace fs = std::filesystem;
  if (path.empty() || fs::path(path).is_absolute()) return path;
  return (fs::path(job_file).parent_path() / path).lexically_normal().string();
}

Job read_job(const Node& top) {
  const std::string& file = top.file();
  Job job;
  job.file = file;
  top.require_keys({"name", "description", "scenarios", "training", "held_out", "cost", "specs",
                    "vary", "initial", "stability", "inner_stability", "validation", "ipopt",
                    "gradient"});
  job.name = top.required("name", "a string").string("");
  job.description = top.get("description").string("");

  // Scenarios, loaded through the simulator's own strict reader.
  {
    const Node s = top.required("scenarios", "a list of scenario files");
    for (const Node& item : s.items()) {
      const std::string path = resolve(file, item.string(""));
      if (path.empty()) item.expected("a scenario file path");
      job.scenario_files.push_back(path);
      job.scenarios.push_back(sim::load_scenario(path));
    }
    if (job.scenarios.empty()) s.expected("at least one scenario file");
  }
  const sim::Scenario& first = job.scenarios.front();
  for (const sim::Scenario& sc : job.scenarios)
    if (sc.model != first.model)
      top.get("scenarios")
          .fail(fmt::format("expected scenarios of one model, found '{}' and '{}'", first.model,
                            sc.model));
  job.start = GainSet::of(first);
  const int n = static_cast<int>(first.q0.size());

  {
    const Node t = top.required("training", "the training seeds");
    t.require_keys({"seeds", "duration"});
    const Node seeds = t.required("seeds", "a list of seeds or {first: seed, count: N}");
    if (seeds.yaml().IsMap()) {
      // N consecutive draws: each seed draws a model error and a noise realisation.
      seeds.require_keys({"first", "count"});
      const long seed0 = seeds.required("first", "a seed").integer(0, 0, 1L << 53);
      const long count = seeds.required("count", "a number of seeds").integer(0, 1, 100000);
      for (long i = 0; i < count; ++i)
        job.training_seeds.push_back(static_cast<std::uint64_t>(seed0 + i));
    } else {
      job.training_seeds = seeds.seeds();
    }
    job.training_duration = t.get("duration").in_range(0, 0, 1e6, "a duration >= 0 s");
    // It shortens the training runs; it cannot lengthen one.
    for (const sim::Scenario& sc : job.scenarios)
      if (job.training_duration > sc.duration)
        t.get("duration")
            .fail(fmt::format("expected a duration <= {} s (the duration of scenario "
                              "'{}': training runs are shortened, never lengthened), "
                              "found {}",
                              sc.duration, sc.name, job.training_duration));
  }
  {
    const Node h = top.required("held_out", "the held-out seeds");
    h.require_keys({"seeds"});
    job.held_out_seeds = h.required("seeds", "a list of seeds").seeds();
    const Node seeds = h.get("seeds");
    for (std::uint64_t s : job.held_out_seeds)
      for (std::uint64_t t : job.training_seeds)
        if (s == t)
          seeds.fail(
              fmt::format("expected seeds the training never sees, found {} in "
                          "training.seeds too",
                          s));
  }
  if (const Node c = top.get("cost"); c.present()) {
    c.require_keys(
        {"transient", "aggregate", "cvar_tail", "weights", "normalise", "effort", "visual"});
    if (const Node v = c.get("visual"); v.present()) {
      // The cost of the visual-servo scenarios' runs (sim/tune/visual_cost.hpp).
      for (size_t k = 0; k < job.scenarios.size(); ++k)
        if (!job.scenarios[k].visual_servo.enabled)
          v.fail(
              fmt::format("expected visual-servo scenarios only (a camera and a target), "
                          "found scenario '{}' ({}) without visual_servo",
                          job.scenarios[k].name, job.scenario_files[k]));
      v.require_keys({"rms_weight", "time_weight", "levels", "softness"});
      VisualCostOptions& o = job.cost.visual;
      o.rms_weight = v.get("rms_weight").in_range(o.rms_weight, 0, 1e12, "a weight >= 0");
      o.time_weight = v.get("time_weight").in_range(o.time_weight, 0, 1e12, "a weight >= 0");
      o.softness = v.get("softness").in_range(o.softness, 1e-6, 10, "a width in [1e-6, 10]");
      if (const Node l = v.get("levels"); l.present()) {
        o.levels.clear();
        for (const Node& x : l.items())
          o.levels.push_back(x.in_range(0, 1e-9, 1e3, "a distance in m, > 0"));
        if (o.levels.empty()) l.expected("a non-empty list of distances in m");
      }
    }
    if (c.get("transient").present())
      job.cost_transient = c.get("transient").in_range(-1, 0, 1e6, "a time >= 0 s");
    if (const Node a = c.get("aggregate"); a.present()) {
      const std::string name = a.string("");
      if (name == "mean")
        job.cost.aggregate = CostOptions::Aggregate::mean;
      else if (name == "worst")
        job.cost.aggregate = CostOptions::Aggregate::worst;
      else if (name == "cvar")
        job.cost.aggregate = CostOptions::Aggregate::cvar;
      else
        a.fail(fmt::format("expected mean, worst or cvar, found '{}'", name));
    }
    job.cost.cvar_tail = c.get("cvar_tail").in_range(0.25, 1e-6, 1, "a tail fraction in (0, 1]");
    if (const Node w = c.get("weights"); w.present()) {
      for (const Node& x : w.items())
        job.cost.weights.push_back(x.in_range(1, 0, 1e12, "a weight >= 0"));
      if (job.cost.weights.size() != job.scenarios.size())
        w.fail(fmt::format("expected one weight per scenario ({}), found {}", job.scenarios.size(),
                           job.cost.weights.size()));
      double sum = 0;
      for (double x : job.cost.weights) sum += x;
      if (!(sum > 0)) w.fail("expected weights with a positive sum, found all 0");
    }
    job.cost.normalise = c.get("normalise").boolean(false);
    job.cost.effort = c.get("effort").in_range(0, 0, 1e12, "a weight >= 0 (s^2)");
  }
  if (const Node sp = top.get("specs"); sp.present()) {
    // Time-domain specifications (sim/tune/specs.hpp): constraints on every training run.
    for (const Node& item : sp.items()) {
      item.require_keys({"kind", "channel", "tolerance", "within", "limit", "margin", "sharpness"});
      Spec spec;
      const Node k = item.required("kind", "a specification kind");
      const std::string kind = k.string("");
      using K = Spec::Kind;
      bool known = false;
      for (K x : {K::recovery, K::overshoot, K::joint_position, K::joint_velocity, K::rotor_thrust})
        if (kind == Spec::kind_name(x)) spec.kind = x, known = true;
      if (!known)
        k.fail(
            fmt::format("expected recovery, overshoot, joint_position, joint_velocity or "
                        "rotor_thrust, found '{}'",
                        kind));
      const bool channelled = spec.kind == K::recovery || spec.kind == K::overshoot;
      // Each key belongs to some kinds only: another kind's key is an error, not ignored.
      auto only = [&](const char* key, bool allowed) {
        if (item.get(key).present() && !allowed)
          item.get(key).fail(fmt::format(
              "expected no {} for a {} specification, found {}", key, kind,
              item.get(key).yaml().IsScalar() ? item.get(key).yaml().Scalar() : "a value"));
      };
      only("channel", channelled);
      only("tolerance", spec.kind == K::recovery);
      only("within", spec.kind == K::recovery);
      only("limit", spec.kind == K::overshoot);
      only("margin", !channelled);
      if (channelled) {
        const Node ch = item.required("channel", "a channel (v_x, v_y, v_z, omega_z, qdot_J)");
        spec.channel = ch.string("");
        bool ok = spec.channel == "v_x" || spec.channel == "v_y" || spec.channel == "v_z" ||
                  spec.channel == "omega_z";
        for (int j = 1; j <= n; ++j) ok = ok || spec.channel == fmt::format("qdot_{}", j);
        if (!ok)
          ch.fail(fmt::format("expected v_x, v_y, v_z, omega_z or qdot_1..qdot_{}, found '{}'", n,
                              spec.channel));
        for (const sim::Scenario& sc : job.scenarios) {
          const sim::References& r = sc.references;
          const double a = spec.channel == "v_x"   ? r.v_W[0].amplitude
                           : spec.channel == "v_y" ? r.v_W[1].amplitude
                           : spec.channel == "v_z" ? r.v_W[2].amplitude
                           : spec.channel == "omega_z"
                               ? r.omega_z.amplitude
                               : r.q_dot[std::stoi(spec.channel.substr(5)) - 1].amplitude;
          if (!(a > 0))
            ch.fail(
                fmt::format("expected a channel with a reference amplitude > 0 (the bound "
                            "is a fraction of it), found amplitude 0 in scenario '{}'",
                            sc.name));
        }
      }
      if (spec.kind == K::recovery) {
        if (item.get("tolerance").present())
          spec.tolerance =
              item.get("tolerance").in_range(0, 1e-6, 10, "a fraction of the amplitude > 0");
        if (item.get("within").present())
          spec.within = item.get("within").in_range(0, 0, 1e6, "a time >= 0 s");
        for (const sim::Scenario& sc : job.scenarios) {
          const double d = job.training_duration > 0 ? std::min(sc.duration, job.training_duration)
                                                     : sc.duration;
          if (std::string m = spec_check(spec, sc, d); !m.empty())
            item.fail("expected a recovery window inside the training runs, found " + m);
        }
      }
      if (spec.kind == K::overshoot)
        spec.limit = item.required("limit", "a fraction of the amplitude")
                         .in_range(0, 1e-6, 1e3, "a fraction of the amplitude > 0");
      if (spec.kind == K::joint_position)
        spec.margin = item.get("margin").in_range(0, 0, 1, "a margin in [0, 1] rad");
      if (spec.kind == K::joint_velocity || spec.kind == K::rotor_thrust)
        spec.margin = item.get("margin").in_range(
            0, 0, spec.kind == K::rotor_thrust ? 0.49 : 0.99,
            spec.kind == K::rotor_thrust ? "a fraction in [0, 0.49]" : "a fraction in [0, 0.99]");
      spec.sharpness =
          item.get("sharpness").in_range(spec.sharpness, 1, 1e6, "a KS sharpness in [1, 1e6]");
      for (const Spec& other : job.cost.specs)
        if (other.name() == spec.name())
          item.fail(fmt::format("expected each specification once, found '{}' twice", spec.name()));
      job.cost.specs.push_back(spec);
    }
  }
  {
    const Node v = top.required("vary", "a map of gain: [lower, upper]");
    if (!v.yaml().IsMap() || v.yaml().size() == 0)
      v.expected("a non-empty map of gain: [lower, upper]");
    std::set<std::string> seen;
    std::vector<Node> nodes;
    for (const auto& [name, entry] : v.entries()) {
      const Node item = entry;
      std::optional<GainVariable> var = GainVariable::parse(name);
      if (!var) {
        std::string servo;
        for (const ServoParameter& p : servo_parameters()) servo += fmt::format(", {}", p.name);
        item.fail(fmt::format(
            "expected one of k1, alpha1, k2, alpha2, K_r[i], alpha_r[i], K_r[i:j], alpha_r[i:j] "
            "(scales){} (the visual servo's), "
            "found '{}'",
            servo, name));
      }
      if (var->kind == GainVariable::Kind::servo)
        for (size_t k = 0; k < job.scenarios.size(); ++k)
          if (!job.scenarios[k].visual_servo.enabled)
            item.fail(
                fmt::format("expected a gain of every scenario, found the visual servo's "
                            "'{}', and scenario '{}' ({}) has no visual_servo",
                            name, job.scenarios[k].name, job.scenario_files[k]));
      if ((var->kind == GainVariable::Kind::K_r || var->kind == GainVariable::Kind::alpha_r) &&
          std::max(var->index, var->last) >= 3 + n)
        item.fail(fmt::format("expected an index in [0, {}] (3 + {} joints), found {}", 2 + n, n,
                              std::max(var->index, var->last)));
      if (!seen.insert(var->name()).second) item.fail("expected each gain once, found it twice");
      for (const GainVariable& other : job.variables)
        for (int j = var->index; j <= std::max(var->index, var->last); ++j)
          if (other.covers(var->kind, j) &&
              (var->kind == GainVariable::Kind::K_r || var->kind == GainVariable::Kind::alpha_r))
            item.fail(fmt::format("expected each gain once, found entry {} in both {} and {}", j,
                                  other.name(), var->name()));
      const std::vector<Node> b = item.items();
      if (b.size() != 2) item.expected("[lower, upper]");
      var->lower = b[0].number();
      var->upper = b[1].number();
      if (!(var->lower > 0) || !(var->upper > var->lower))
        item.fail(
            fmt::format("expected bounds 0 < lower < upper (the tuner works on log(gain); a "
                        "gain held fixed is set in the scenario's gains, not in vary), "
                        "found [{}, {}]",
                        var->lower, var->upper));
      if (var->group()) set_reference(*var, job.start);  // the scenario's, unless `initial:`
      job.variables.push_back(*var);
      nodes.push_back(item);
    }
    // Every servo option the bounds allow is one the servo accepts (VisualServoOptions::check):
    // each at its lower and its upper bound with the others at the start, and lambda_min at its
    // upper bound against lambda_max at its lower one (lambda_min <= lambda_max).
    GainSet corner = job.start;
    for (size_t i = 0; i < job.variables.size(); ++i) {
      const GainVariable& var = job.variables[i];
      if (var.kind != GainVariable::Kind::servo) continue;
      const std::string name = var.name();
      var.set(corner, name == "lambda_max"   ? var.lower
                      : name == "lambda_min" ? var.upper
                                             : var.get(job.start));
      for (double b : {var.lower, var.upper}) {
        GainSet g = job.start;
        var.set(g, b);
        if (std::string m = g.visual.check(); !m.empty())
          nodes[i].fail(fmt::format("expected bounds the visual servo accepts, found {} at {}: {}",
                                    name, b, m));
      }
    }
    if (job.start.servo)
      if (std::string m = corner.visual.check(); !m.empty())
        v.fail(
            fmt::format("expected bounds the visual servo accepts together, found "
                        "lambda_min's upper bound above lambda_max's lower bound: {}",
                        m));
  }
  if (const Node s = top.get("stability"); s.present()) {
    s.require_keys({"margin", "samples", "seed", "attitudes", "payload_masses"});
    job.margin = s.get("margin").in_range(job.margin, 0, 0.99, "a margin in [0, 0.99]");
    job.workspace_samples =
        static_cast<int>(s.get("samples").integer(job.workspace_samples, 0, 10000000));
    job.workspace_seed = static_cast<std::uint64_t>(s.get("seed").integer(1, 0, 1L << 53));
    if (const Node a = s.get("attitudes"); a.present()) {
      job.attitudes.clear();
      for (const Node& item : a.items()) {
        const std::vector<Node> xs = item.items();
        if (xs.size() != 3) item.expected("[roll, pitch, yaw] in rad");
        job.attitudes.emplace_back(xs[0].number(), xs[1].number(), xs[2].number());
        if (std::abs(job.attitudes.back()(1)) >= 1.5) item.fail("expected |pitch| < 1.5 rad");
      }
      if (job.attitudes.empty()) a.expected("at least one attitude");
    }
    if (const Node p = s.get("payload_masses"); p.present()) {
      for (const Node& item : p.items()) {
        job.payload_masses.push_back(item.number());
        if (!(job.payload_masses.back() >= 0)) item.fail("expected a mass >= 0 kg");
      }
    }
  }
  if (const Node s = top.get("inner_stability"); s.present()) {
    s.require_keys({"enabled", "margin", "cases", "rounds", "probes", "reserve"});
    job.inner_rounds = static_cast<int>(s.get("rounds").integer(job.inner_rounds, 1, 100));
    job.inner_enabled = s.get("enabled").boolean(job.inner_enabled);
    job.inner_margin =
        s.get("margin").in_range(job.inner_margin, 0, 10, "a gain margin in [0, 10]");
    job.inner_cases = static_cast<int>(s.get("cases").integer(job.inner_cases, 1, 1000));
    job.inner_probes = static_cast<int>(s.get("probes").integer(job.inner_probes, 0, 1000));
    job.inner_reserve = s.get("reserve").in_range(job.inner_reserve, 0, 1e6, "a time in s, >= 0");
  }
  if (const Node v = top.get("validation"); v.present()) {
    v.require_keys({"seeds", "conditions", "max_rotor_saturation"});
    job.validation.max_rotor_saturation =
        v.get("max_rotor_saturation").in_range(0, 0, 1e6, "a time in s, >= 0");
    const Node s = v.required("seeds", "{first: seed, count: N}");
    s.require_keys({"first", "count"});
    const long seed0 = s.required("first", "a seed").integer(0, 0, 1L << 53);
    const long count = s.required("count", "a number of seeds").integer(0, 1, 1000000);
    for (long i = 0; i < count; ++i)
      job.validation.seeds.push_back(static_cast<std::uint64_t>(seed0 + i));
    for (std::uint64_t x : job.validation.seeds) {
      const bool training = std::find(job.training_seeds.begin(), job.training_seeds.end(), x) !=
                            job.training_seeds.end();
      const bool held = std::find(job.held_out_seeds.begin(), job.held_out_seeds.end(), x) !=
                        job.held_out_seeds.end();
      if (training || held)
        s.fail(fmt::format("expected fresh seeds, found {} in {}", x,
                           training ? "training.seeds" : "held_out.seeds"));
    }
    job.validation.conditions.push_back({"nominal", {}, {}, {}});
    if (const Node cs = v.get("conditions"); cs.present())
      for (const Node& c : cs.items()) {
        c.require_keys({"name", "payload_mass", "model_error", "noise"});
        ValidationCondition vc;
        vc.name = c.required("name", "a string").string("");
        if (c.get("payload_mass").present())
          vc.payload_mass = c.get("payload_mass").in_range(0, 0, 100, "a mass in [0, 100] kg");
        if (c.get("model_error").present())
          vc.model_error = c.get("model_error").in_range(0, 0, 0.95, "a fraction in [0, 0.95]");
        if (const Node z = c.get("noise"); z.present()) {
          z.require_keys({"attitude", "angular_velocity", "velocity", "joint_angle", "joint_rate"});
          sim::SensorNoise noise;
          noise.attitude = z.get("attitude").in_range(0, 0, 1, "rad in [0, 1]");
          noise.angular_velocity = z.get("angular_velocity").in_range(0, 0, 10, "rad/s in [0, 10]");
          noise.velocity = z.get("velocity").in_range(0, 0, 10, "m/s in [0, 10]");
          noise.joint_angle = z.get("joint_angle").in_range(0, 0, 1, "rad in [0, 1]");
          noise.joint_rate = z.get("joint_rate").in_range(0, 0, 10, "rad/s in [0, 10]");
          vc.noise = noise;
        }
        job.validation.conditions.push_back(vc);
      }
  }
  if (const Node i = top.get("ipopt"); i.present()) {
    i.require_keys({"max_iter", "tol", "acceptable_tol", "acceptable_iter",
                    "acceptable_obj_change_tol", "print_level", "limited_memory_max_history",
                    "max_wall_time", "plateau_iter", "plateau_tol", "mu_init", "bound_push"});
    IpoptOptions& o = job.ipopt;
    o.max_iter = static_cast<int>(i.get("max_iter").integer(o.max_iter, 0, 100000));
    o.tol = i.get("tol").in_range(o.tol, 1e-12, 1, "a tolerance in [1e-12, 1]");
    o.acceptable_tol = i.get("acceptable_tol")
                           .in_range(o.acceptable_tol, 1e-12, 1e3, "a tolerance in [1e-12, 1e3]");
    o.acceptable_iter =
        static_cast<int>(i.get("acceptable_iter").integer(o.acceptable_iter, 0, 1000));
    o.acceptable_obj_change_tol =
        i.get("acceptable_obj_change_tol")
            .in_range(o.acceptable_obj_change_tol, 0, 1e20, "a tolerance >= 0");
    o.print_level = static_cast<int>(i.get("print_level").integer(o.print_level, 0, 12));
    o.limited_memory_max_history = static_cast<int>(
        i.get("limited_memory_max_history").integer(o.limited_memory_max_history, 1, 100));
    o.plateau_iter = static_cast<int>(i.get("plateau_iter").integer(o.plateau_iter, 0, 1000));
    o.plateau_tol =
        i.get("plateau_tol").in_range(o.plateau_tol, 0, 1, "a relative change in [0, 1]");
    o.max_wall_time =
        i.get("max_wall_time").in_range(o.max_wall_time, 1, 1e6, "a time in [1, 1e6] s");
    o.mu_init = i.get("mu_init").in_range(o.mu_init, 1e-12, 1e3, "a barrier parameter > 0");
    o.bound_push =
        i.get("bound_push").in_range(o.bound_push, 1e-12, 0.5, "a fraction in [1e-12, 0.5]");
  }
  if (const Node g = top.get("gradient"); g.present()) {
    g.require_keys({"scheme", "step", "threads", "check"});
    const std::string scheme = g.get("scheme").string("central");
    if (scheme != "central" && scheme != "forward") g.get("scheme").expected("central or forward");
    job.gradient.central = scheme == "central";
    job.gradient.step =
        g.get("step").in_range(job.gradient.step, 1e-8, 0.1, "a step in [1e-8, 0.1] (log gain)");
    job.gradient.threads = static_cast<int>(g.get("threads").integer(job.gradient.threads, 1, 256));
    job.gradient.check = g.get("check").boolean(job.gradient.check);
  }
  // Every varied gain's starting value exists (inner diagonals sized for the model).
  if (std::string m = job.start.check(n); !m.empty())
    top.get("scenarios").fail("expected usable starting gains, found " + m);
  if (const Node i = top.get("initial"); i.present()) {
    job.initial_file = resolve(file, i.string(""));
    if (job.initial_file.empty()) i.expected("a gains file (a map like gains.yaml)");
    const GainSet loaded = sim::load_gains(job.initial_file);
    if (std::string m = loaded.check(n); !m.empty())
      i.fail(fmt::format("expected gains for {} joints in {}, found {}", n, job.initial_file, m));
    GainSet g = job.start;
    for (GainVariable& v : job.variables) {
      if (v.kind == GainVariable::Kind::servo) continue;  // a gains file has no servo options
      if (v.group()) set_reference(v, loaded);            // a scale of the warm start's entries
      const double x = v.get(loaded);
      if (!(x >= v.lower && x <= v.upper))
        i.fail(fmt::format("expected {} within its bounds [{:g}, {:g}] in {}, found {:g}", v.name(),
                           v.lower, v.upper, job.initial_file, x));
      v.set(g, x);
    }
    job.initial = g;
  }
  return job;
}

}  // namespace

Job parse_job(const std::string& text, const std::string& file) {
  return read_job(io::parse(text, file, io::raise_as<JobError>));
}

Job load_job(const std::string& path) {
  return read_job(io::load(path, "job file", io::raise_as<JobError>));
}

}  // namespace ars::tune

#include "sim/campaign/spec.hpp"

#include "io/yaml.hpp"
#include "sim/campaign/run.hpp"
#include "sim/rng.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>

namespace ars::campaign {

std::string Condition::text() const {
  return fmt::format("{} {} {}", metric, below ? "<" : ">", bound);
}

std::string Criterion::text() const {
  std::string t = "not diverged";
  for (const Condition& c : conditions) t += " and " + c.text();
  return t;
}

sim::Scenario Campaign::scenario_of(std::size_t run) const {
  sim::Scenario s = points[point_of(run)];
  s.seed = seed_of(run);
  return s;
}

namespace {

// A node of a campaign file: the shared strict reader (io/yaml.hpp) with the campaign's own
// accessors. A key given with no value (`sweep:`) counts as absent, as before the one reader.
struct Node : io::NodeOf<Node> {
  using NodeOf::NodeOf;
  Node() : NodeOf(io::Node(YAML::Node(YAML::NodeType::Undefined), "", 0, nullptr)) {}
  bool present() const { return io::Node::present() && !yaml().IsNull(); }
  Node required(const std::string& name, const std::string& what) const {
    Node n = NodeOf::required(name, what);  // throws when the key is absent
    if (!n.present()) n.fail(fmt::format("expected {} (required), found none", what));
    return n;
  }
  std::string string(const std::string& fallback) const {
    return present() ? io::Node::string() : fallback;
  }
  bool boolean(bool fallback) const { return present() ? io::Node::boolean() : fallback; }
  std::uint64_t integer(double lower, double upper) const {
    const double v = number();
    if (v != std::floor(v) || v < lower || v > upper)
      expected(fmt::format("an integer in [{}, {}]", lower, upper));
    return static_cast<std::uint64_t>(v);
  }
};

std::string read_text(const std::string& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw CampaignError(
        io::located(path, 0, "", fmt::format("expected a readable {}, found none", what)));
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// FNV-1a, 64 bits.
void hash(std::uint64_t& h, const std::string& s) {
  for (unsigned char c : s) h = (h ^ c) * 0x100000001b3ull;
  h = (h ^ 0xff) * 0x100000001b3ull;  // a separator
}

std::string flow(const YAML::Node& n) {
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}

// One step of a sweep key's path: a map key or a list index.
struct Step {
  std::string key;
  long index = -1;
};

std::optional<std::vector<Step>> parse_path(const std::string& key) {
  std::vector<Step> steps;
  size_t i = 0;
  while (i < key.size()) {
    size_t j = i;
    while (j < key.size() && key[j] != '.' && key[j] != '[') ++j;
    if (j == i) return std::nullopt;
    steps.push_back({key.substr(i, j - i)});
    while (j < key.size() && key[j] == '[') {
      const size_t close = key.find(']', j);
      if (close == std::string::npos || close == j + 1) return std::nullopt;
      long idx = 0;
      const auto [ptr, ec] = std::from_chars(key.data() + j + 1, key.data() + close, idx);
      if (ec != std::errc() || ptr != key.data() + close || idx < 0) return std::nullopt;
      steps.push_back({"", idx});
      j = close + 1;
    }
    if (j < key.size()) {
      if (key[j] != '.' || j + 1 == key.size()) return std::nullopt;
      ++j;
    }
    i = j;
  }
  if (steps.empty()) return std::nullopt;
  return steps;
}

// Sets the value at `steps` in `root`, creating missing maps (the scenario's reader then
// judges the key); empty when done, else why not.
std::string set_path(YAML::Node root, const std::vector<Step>& steps, const YAML::Node& value) {
  YAML::Node cur = root;
  for (size_t k = 0; k < steps.size(); ++k) {
    Step s = steps[k];
    // events.0.payload_mass: a number after a dot indexes a list, like events[0].
    if (s.index < 0 && cur.IsSequence() && !s.key.empty() &&
        s.key.find_first_not_of("0123456789") == std::string::npos)
      s.index = std::stol(s.key);
    const bool last = k + 1 == steps.size();
    if (s.index >= 0) {
      if (!cur.IsSequence() || static_cast<size_t>(s.index) >= cur.size())
        return fmt::format("expected a list with an element [{}] in the scenario, found {}",
                           s.index, io::describe(cur));
      if (last) {
        cur[static_cast<size_t>(s.index)] = YAML::Clone(value);
        return {};
      }
      YAML::Node next = cur[static_cast<size_t>(s.index)];
      cur.reset(next);
    } else {
      if (!cur.IsMap() && !cur.IsNull())
        return fmt::format("expected a map holding '{}' in the scenario, found {}", s.key,
                           io::describe(cur));
      if (last) {
        cur[s.key] = YAML::Clone(value);
        return {};
      }
      if (!cur[s.key] || cur[s.key].IsNull()) cur[s.key] = YAML::Node(YAML::NodeType::Map);
      YAML::Node next = cur[s.key];
      cur.reset(next);
    }
  }
  return {};
}

// A scenario error's message without its "file:line: " prefix (the line is of the swept
// text, not of the file).
std::string without_location(const std::string& message, const std::string& file) {
  if (message.rfind(file + ":", 0) != 0) return message;
  size_t i = file.size() + 1;
  while (i < message.size() && std::isdigit(static_cast<unsigned char>(message[i]))) ++i;
  if (message.compare(i, 2, ": ") == 0) return message.substr(i + 2);
  if (i == file.size() + 1 && message.compare(file.size(), 2, ": ") == 0)
    return message.substr(file.size() + 2);
  return message;
}

// The sweep keys that are not scenario keys: a gains file in place of the scenario's gains,
// and a factor on every noise standard deviation (sensors and image).
constexpr const char* kGainsFile = "gains_file";
constexpr const char* kNoiseScale = "noise_scale";

struct Axis {
  std::string key;
  std::vector<Step> steps;
  std::vector<YAML::Node> values;  // grid, or random choice
  bool uniform = false;
  double lo = 0, hi = 0;
  Node where;
};

void check_criterion_metrics(const Campaign& c, const std::vector<Node>& where) {
  const std::set<std::string> known(c.metrics.begin(), c.metrics.end());
  for (size_t i = 0; i < c.criterion.conditions.size(); ++i) {
    const Condition& cond = c.criterion.conditions[i];
    if (known.count(cond.metric)) continue;
    std::string list;
    for (const std::string& m : c.metrics) list += (list.empty() ? "" : ", ") + m;
    where[i].get("metric").expected(fmt::format("a metric of this scenario's runs ({})", list));
  }
}

}  // namespace

bool is_campaign_file(const std::string& path) {
  try {
    const YAML::Node root = YAML::LoadFile(path);
    return root.IsMap() && root["scenario"];
  } catch (const std::exception&) {
    return false;  // the scenario reader says what is wrong with it
  }
}

namespace {

Campaign read_campaign(const Node& top) {
  const std::string file = top.file();
  Campaign c;
  c.file = file;
  top.require_keys({"name", "scenario", "seeds", "sweep", "criterion", "plots"});
  const std::filesystem::path base = std::filesystem::path(file).parent_path();
  auto relative = [&](const std::string& p) {
    std::filesystem::path path = p;
    if (path.is_relative()) path = base / path;
    return path.lexically_normal().string();
  };
  const Node scenario_node = top.required("scenario", "the scenario file (relative to this file)");
  c.scenario_file = relative(scenario_node.string(""));
  c.plots = top.get("plots").boolean(true);

  // Seeds: a list, or a range {first, last}.
  const Node seeds = top.required("seeds", "a list of seeds or {first: A, last: B}");
  constexpr double kMaxSeed = 9.007199254740992e15;
  if (seeds.yaml().IsSequence()) {
    for (const Node& s : seeds.items()) c.seeds.push_back(s.integer(0, kMaxSeed));
  } else if (seeds.yaml().IsMap()) {
    seeds.require_keys({"first", "last"});
    const std::uint64_t first = seeds.required("first", "the first seed").integer(0, kMaxSeed);
    const Node last_node = seeds.required("last", "the last seed");
    const std::uint64_t last = last_node.integer(0, kMaxSeed);
    if (last < first) last_node.expected(fmt::format("a last seed >= first = {}", first));
    if (last - first >= 10000000) last_node.expected("at most 10^7 seeds");
    for (std::uint64_t s = first; s <= last; ++s) c.seeds.push_back(s);
  } else {
    seeds.expected("a list of seeds or {first: A, last: B}");
  }
  if (c.seeds.empty()) seeds.expected("at least one seed");
  {
    std::set<std::uint64_t> seen;
    for (std::uint64_t s : c.seeds)
      if (!seen.insert(s).second) seeds.expected(fmt::format("each seed once, found {} twice", s));
  }

  // The scenario, as YAML, to be swept.
  const std::string scenario_text = [&] {
    try {
      return read_text(c.scenario_file, "scenario file");
    } catch (const CampaignError&) {
      scenario_node.expected(fmt::format("a readable scenario file ({})", c.scenario_file));
    }
  }();
  YAML::Node scenario_root;
  try {
    c.points.push_back(sim::parse_scenario(scenario_text, c.scenario_file));
    scenario_root = YAML::Load(scenario_text);
  } catch (const YAML::Exception& e) {
    scenario_node.fail(fmt::format("expected a scenario file, found a YAML error in {}: {}",
                                   c.scenario_file, e.msg));
  } catch (const sim::ScenarioError& e) {
    throw CampaignError(e.what());  // names the scenario file and its line
  }
  c.name = top.get("name").string(c.points.front().name);

  // The sweep.
  std::vector<Axis> axes;
  std::size_t draws = 0;
  std::uint64_t draw_seed = 1;
  if (const Node sw = top.get("sweep"); sw.present()) {
    sw.require_keys({"mode", "draws", "seed", "axes"});
    c.sweep_mode = sw.get("mode").string("grid");
    if (c.sweep_mode != "grid" && c.sweep_mode != "random")
      sw.get("mode").expected("grid or random");
    const bool random = c.sweep_mode == "random";
    if (random) {
      draws = sw.required("draws", "the number of random draws").integer(1, 1e6);
      draw_seed = sw.get("seed").present() ? sw.get("seed").integer(0, kMaxSeed) : 1;
    } else {
      for (const char* k : {"draws", "seed"})
        if (sw.get(k).present())
          sw.get(k).fail("expected no " + std::string(k) + " with mode grid");
    }
    const std::vector<Node> items = sw.required("axes", "a list of axes").items();
    if (items.empty()) sw.get("axes").expected("at least one axis");
    std::set<std::string> keys;
    for (const Node& a : items) {
      a.require_keys({"key", "values", "uniform"});
      Axis axis;
      axis.where = a;
      axis.key = a.required("key", "a scenario key, e.g. model_error.fraction").string("");
      if (!keys.insert(axis.key).second)
        a.get("key").expected(fmt::format("each key once, found '{}' twice", axis.key));
      if (axis.key != kGainsFile && axis.key != kNoiseScale) {
        auto steps = parse_path(axis.key);
        if (!steps)
          a.get("key").expected("a key path like noise.velocity or events[0].payload_mass");
        axis.steps = *steps;
      }
      if (a.get("values").present() == a.get("uniform").present())
        a.expected("exactly one of values: [...] or uniform: [low, high]");
      if (a.get("uniform").present()) {
        if (!random) a.get("uniform").fail("expected values: [...] with mode grid, found uniform");
        const std::vector<Node> lh = a.get("uniform").items();
        if (lh.size() != 2) a.get("uniform").expected("[low, high]");
        axis.uniform = true;
        axis.lo = lh[0].number(), axis.hi = lh[1].number();
        if (!(axis.hi >= axis.lo)) a.get("uniform").expected("low <= high");
      } else {
        for (const Node& v : a.get("values").items()) axis.values.push_back(v.yaml());
        if (axis.values.empty()) a.get("values").expected("at least one value");
      }
      c.axes.push_back(axis.key);
      axes.push_back(std::move(axis));
    }
  }

  // Every sweep point's scenario, checked by the scenario's reader.
  std::uint64_t h = 0xcbf29ce484222325ull;
  if (!axes.empty()) {
    std::vector<std::vector<YAML::Node>> point_nodes;
    if (c.sweep_mode == "grid") {
      std::size_t total = 1;
      for (const Axis& a : axes) {
        total *= a.values.size();
        if (total > 1000000) a.where.get("values").expected("a grid of at most 10^6 points");
      }
      for (std::size_t p = 0; p < total; ++p) {
        std::vector<YAML::Node> values;
        std::size_t rest = p;
        for (size_t k = axes.size(); k-- > 0;) {  // the last axis varies fastest
          values.insert(values.begin(), axes[k].values[rest % axes[k].values.size()]);
          rest /= axes[k].values.size();
        }
        point_nodes.push_back(values);
      }
    } else {
      for (std::size_t p = 0; p < draws; ++p) {
        sim::Rng rng(sim::Rng::derive(draw_seed, p));
        std::vector<YAML::Node> values;
        for (const Axis& a : axes) {
          const double u = rng.uniform();
          if (a.uniform) {
            values.push_back(YAML::Node(fmt::format("{}", a.lo + (a.hi - a.lo) * u)));
          } else {
            const auto i = std::min(a.values.size() - 1, static_cast<size_t>(u * a.values.size()));
            values.push_back(a.values[i]);
          }
        }
        point_nodes.push_back(values);
      }
    }
    c.points.clear();
    for (const std::vector<YAML::Node>& values : point_nodes) {
      YAML::Node tree = YAML::Clone(scenario_root);
      std::vector<std::string> texts;
      for (size_t k = 0; k < axes.size(); ++k) {
        texts.push_back(flow(values[k]));
        if (axes[k].steps.empty()) continue;
        if (std::string why = set_path(tree, axes[k].steps, values[k]); !why.empty())
          axes[k].where.get("key").fail(fmt::format("'{}': {}", axes[k].key, why));
      }
      YAML::Emitter e;
      e << tree;
      const std::string swept = e.c_str();
      sim::Scenario s;
      try {
        s = sim::parse_scenario(swept, c.scenario_file);
      } catch (const sim::ScenarioError& err) {
        std::string at;
        for (size_t k = 0; k < axes.size(); ++k)
          at += fmt::format("{}{} = {}", k ? ", " : "", axes[k].key, texts[k]);
        throw CampaignError(
            fmt::format("{}:{}: sweep: expected values the scenario {} accepts, "
                        "found {}: {}",
                        file, axes.front().where.line(), c.scenario_file, at,
                        without_location(err.what(), c.scenario_file)));
      }
      hash(h, swept);
      for (size_t k = 0; k < axes.size(); ++k) {
        if (axes[k].key == kGainsFile) {
          if (!values[k].IsScalar()) axes[k].where.get("values").expected("gains file paths");
          const std::string path = relative(values[k].Scalar());
          try {
            s.gains = sim::load_gains(path);
          } catch (const sim::ScenarioError& err) {
            throw CampaignError(err.what());
          }
          s.gains_preset = path;
          hash(h, read_text(path, "gains file"));
        } else if (axes[k].key == kNoiseScale) {
          const std::optional<double> factor =
              values[k].IsScalar() ? io::parse_number(values[k].Scalar()) : std::nullopt;
          const double f = factor.value_or(-1);
          if (!(f >= 0))
            axes[k].where.fail(
                fmt::format("{}: expected a factor >= 0, found {}", kNoiseScale, texts[k]));
          s.noise.attitude *= f, s.noise.angular_velocity *= f, s.noise.velocity *= f;
          s.noise.joint_angle *= f, s.noise.joint_rate *= f;
          s.visual_servo.noise.image *= f, s.visual_servo.noise.depth *= f;
          hash(h, texts[k]);
        }
      }
      if (std::string why = s.check(static_cast<int>(s.q0.size())); !why.empty())
        throw CampaignError(fmt::format("{}: sweep: {}", file, why));
      c.points.push_back(std::move(s));
      c.point_values.push_back(std::move(texts));
    }
  } else {
    hash(h, scenario_text);
    c.point_values.emplace_back();
  }

  // The criterion: conditions on the runs' metrics.
  c.metrics = metric_names(c.points.front());
  const Node crit = top.required("criterion",
                                 "a list of {metric: NAME, below: X} or {metric: "
                                 "NAME, above: X}");
  std::vector<Node> where = crit.items();
  for (const Node& item : where) {
    item.require_keys({"metric", "below", "above"});
    Condition cond;
    cond.metric = item.required("metric", "a metric name").string("");
    if (item.get("below").present() == item.get("above").present())
      item.expected("exactly one of below: X or above: X");
    cond.below = item.get("below").present();
    cond.bound = item.get(cond.below ? "below" : "above").number();
    c.criterion.conditions.push_back(cond);
  }
  check_criterion_metrics(c, where);

  for (std::uint64_t s : c.seeds) hash(h, std::to_string(s));
  hash(h, c.criterion.text());
  for (const std::string& m : c.metrics) hash(h, m);
  c.fingerprint = h;
  return c;
}

}  // namespace

Campaign parse_campaign(const std::string& text, const std::string& file) {
  return read_campaign(io::parse(text, file, io::raise_as<CampaignError>));
}

Campaign load_campaign(const std::string& path) {
  return read_campaign(io::load(path, "campaign file", io::raise_as<CampaignError>));
}

Campaign seeds_campaign(const sim::Scenario& scenario, int seeds) {
  if (seeds < 1) throw CampaignError(fmt::format("--seeds: expected >= 1, found {}", seeds));
  Campaign c;
  c.name = scenario.name;
  c.scenario_file = scenario.file;
  for (int s = 1; s <= seeds; ++s) c.seeds.push_back(static_cast<std::uint64_t>(s));
  c.points.push_back(scenario);
  c.point_values.emplace_back();
  c.metrics = metric_names(scenario);
  if (scenario.visual_servo.enabled)
    c.criterion.conditions.push_back({"rms3d_final_m", true, scenario.visual_servo.tolerance});
  else
    c.criterion.conditions.push_back({"worst_rms_fraction", true, scenario.metrics.tolerance});
  std::uint64_t h = 0xcbf29ce484222325ull;
  hash(h, scenario.file);
  if (!scenario.file.empty()) {
    std::ifstream in(scenario.file, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    hash(h, text.str());
  }
  hash(h, std::to_string(scenario.visual_servo.options.position_anchor));
  hash(h, std::to_string(scenario.integral));
  if (scenario.physical.enforce) hash(h, "physical_limits.enforce");
  for (std::uint64_t s : c.seeds) hash(h, std::to_string(s));
  hash(h, c.criterion.text());
  c.fingerprint = h;
  return c;
}

}  // namespace ars::campaign

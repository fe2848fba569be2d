#include "sim/campaign/campaign.hpp"

#include "io/json.hpp"
#include "sim/campaign/engine.hpp"
#include "sim/metrics.hpp"
#include "sim/output.hpp"

#include <fmt/format.h>

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

namespace ars::campaign {

double Result::value(std::size_t run, const std::string& metric) const {
  for (size_t i = 0; i < metrics.size(); ++i)
    if (metrics[i] == metric && run < runs.size()) return runs[run].values[i];
  return std::nan("");
}

std::pair<double, double> wilson_interval(std::size_t k, std::size_t n) {
  if (n == 0) return {0, 1};
  const double z = 1.959963984540054, nn = static_cast<double>(n);
  const double p = static_cast<double>(k) / nn;
  const double denom = 1 + z * z / nn;
  const double centre = (p + z * z / (2 * nn)) / denom;
  const double half = z * std::sqrt(p * (1 - p) / nn + z * z / (4 * nn * nn)) / denom;
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

double quantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return std::nan("");
  const double h = (static_cast<double>(sorted.size()) - 1) * q;
  const auto lo = static_cast<size_t>(std::floor(h));
  const size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

namespace {

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

// A sweep value in JSON: a number when it is one, else its YAML text as a string.
io::Json json_value(const std::string& text) {
  double v = 0;
  const auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec == std::errc() && p == text.data() + text.size() && std::isfinite(v)) return v;
  return text;
}

constexpr double kQuantiles[] = {0.05, 0.25, 0.5, 0.75, 0.95};
constexpr const char* kQuantileNames[] = {"q05", "q25", "q50", "q75", "q95"};

// The statistics of a group of runs (one sweep point, or all of them), added to `j`.
void group_json(const Campaign& c, const Result& r, const std::vector<size_t>& runs, io::Json& j) {
  size_t passed = 0, diverged = 0;
  for (size_t i : runs) passed += r.runs[i].passed, diverged += r.runs[i].diverged;
  const auto [lo, hi] = wilson_interval(passed, runs.size());
  j["runs"] = runs.size();
  j["passed"] = passed;
  j["diverged"] = diverged;
  j["success_rate"] = runs.empty() ? 0.0 : double(passed) / static_cast<double>(runs.size());
  j["interval_95"] = {lo, hi};
  io::Json metrics = io::Json::object();
  for (size_t m = 0; m < c.metrics.size(); ++m) {
    std::vector<double> v;
    for (size_t i : runs)
      if (std::isfinite(r.runs[i].values[m])) v.push_back(r.runs[i].values[m]);
    std::sort(v.begin(), v.end());
    double mean = 0;
    for (double x : v) mean += x / static_cast<double>(v.size());
    io::Json stats;  // non-finite numbers (no finite value) are written as null
    stats["finite"] = v.size();
    stats["mean"] = v.empty() ? std::nan("") : mean;
    stats["min"] = v.empty() ? std::nan("") : v.front();
    for (size_t q = 0; q < std::size(kQuantiles); ++q)
      stats[kQuantileNames[q]] = quantile(v, kQuantiles[q]);
    stats["max"] = v.empty() ? std::nan("") : v.back();
    metrics[c.metrics[m]] = stats;
  }
  j["metrics"] = metrics;
}

std::string journal_header(const Campaign& c) {
  return fmt::format("# ars campaign journal v1, fingerprint {:016x}, runs {}, metrics {}\n",
                     c.fingerprint, c.runs(), c.metrics.size());
}

// Appends one line and makes it durable before the next run is taken as done.
void append_durably(int fd, const std::string& line, const std::string& path) {
  size_t at = 0;
  while (at < line.size()) {
    const ssize_t n = ::write(fd, line.data() + at, line.size() - at);
    if (n < 0) throw CampaignError(fmt::format("{}: cannot append to the journal", path));
    at += static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0) throw CampaignError(fmt::format("{}: cannot fsync the journal", path));
}

// The journal's runs: a header that must be this campaign's, then "index<TAB>record" lines; a
// last line without its newline (the process died while writing it) is dropped and cut off.
std::map<size_t, RunRecord> read_journal(const Campaign& c, const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw CampaignError(
        fmt::format("{}: --resume: expected the journal of an interrupted "
                    "campaign, found none",
                    path));
  std::ostringstream s;
  s << in.rdbuf();
  const std::string text = s.str();
  const std::string header = journal_header(c);
  if (text.rfind(header, 0) != 0)
    throw CampaignError(
        fmt::format("{}:1: --resume: expected the journal of this campaign ({}), found '{}'", path,
                    header.substr(2, header.size() - 3),
                    text.substr(0, std::min(text.find('\n'), size_t(120)))));
  std::map<size_t, RunRecord> runs;
  size_t at = header.size(), line = 1, complete_end = at;
  while (at < text.size()) {
    const size_t nl = text.find('\n', at);
    if (nl == std::string::npos) break;  // torn last line
    ++line;
    const std::string l = text.substr(at, nl - at);
    const size_t tab = l.find('\t');
    size_t index = 0;
    const auto [p, ec] =
        std::from_chars(l.data(), l.data() + (tab == std::string::npos ? 0 : tab), index);
    if (tab == std::string::npos || ec != std::errc() || p != l.data() + tab || index >= c.runs())
      throw CampaignError(
          fmt::format("{}:{}: expected a run index below {} and a record, found "
                      "'{}'",
                      path, line, c.runs(), l.substr(0, 80)));
    try {
      runs.emplace(index, from_text(l.substr(tab + 1), c.metrics.size()));
    } catch (const CampaignError& e) {
      throw CampaignError(fmt::format("{}:{}: {}", path, line, e.what()));
    }
    at = complete_end = nl + 1;
  }
  if (complete_end < text.size()) std::filesystem::resize_file(path, complete_end);
  return runs;
}

std::string file_safe(const std::string& key) {
  std::string out;
  for (char ch : key) out += std::isalnum(static_cast<unsigned char>(ch)) ? ch : '_';
  return out;
}

// Runs a gnuplot script in `dir`, its PNG moved into place only when it was written.
bool gnuplot(const std::string& dir, const std::string& png, const std::string& script) {
  const std::string gp = "." + png + ".gp", tmp = "." + png + ".tmp";
  sim::write_file_atomically(dir + "/" + gp,
                             "set terminal pngcairo noenhanced size 1000,600 font ',11'\n"
                             "set output '" +
                                 tmp + "'\n" + script + "unset output\n");
  const std::string cmd = fmt::format("cd '{}' && gnuplot {} > /dev/null 2>&1", dir, gp);
  const bool ok = std::system(cmd.c_str()) == 0;
  std::error_code ec;
  std::filesystem::remove(dir + "/" + gp, ec);
  if (ok)
    std::filesystem::rename(dir + "/" + tmp, dir + "/" + png, ec);
  else
    std::filesystem::remove(dir + "/" + tmp, ec);
  return ok && !ec;
}

std::string write_plots(const Campaign& c, const Result& r, const std::string& dir) {
  if (c.criterion.conditions.empty()) return "no plots (no criterion metric)";
  std::vector<std::string> written;
  auto index_of = [&](const std::string& m) {
    return static_cast<size_t>(std::find(c.metrics.begin(), c.metrics.end(), m) -
                               c.metrics.begin());
  };
  // Per run: the first criterion metric against its bound.
  {
    const Condition& cond = c.criterion.conditions.front();
    const size_t m = index_of(cond.metric);
    std::string data = "$d << EOD\n";
    bool positive = cond.bound > 0;
    for (size_t i = 0; i < r.runs.size(); ++i) {
      const double v = r.runs[i].values[m];
      if (std::isfinite(v))
        data += fmt::format("{} {:.9g}\n", i + 1, v), positive = positive && v > 0;
    }
    data += "EOD\n";
    const std::string script =
        data + (positive ? "set logscale y\n" : "") +
        fmt::format(
            "set grid\nset key top left\nset xlabel 'run'\nset ylabel '{}'\n"
            "set xrange [0:{}]\nset title '{}: {} of {} runs pass ({})'\n"
            "plot $d using 1:2 with impulses lw 3 title '{}', {} dt 2 lc rgb 'red' lw 2 "
            "title 'bound'\n",
            cond.metric, r.runs.size() + 1, c.name, r.passed, r.runs.size(), c.criterion.text(),
            cond.metric, cond.bound);
    if (gnuplot(dir, "campaign.png", script)) written.push_back("campaign.png");
  }
  // The distribution (empirical CDF) of each criterion metric.
  for (const Condition& cond : c.criterion.conditions) {
    const size_t m = index_of(cond.metric);
    std::vector<double> v;
    for (const RunRecord& run : r.runs)
      if (std::isfinite(run.values[m])) v.push_back(run.values[m]);
    if (v.empty()) continue;
    std::sort(v.begin(), v.end());
    std::string data = "$d << EOD\n";
    for (size_t i = 0; i < v.size(); ++i)
      data += fmt::format("{:.9g} {:.9g}\n", v[i], double(i + 1) / r.runs.size());
    data += "EOD\n";
    const std::string png = "distribution_" + file_safe(cond.metric) + ".png";
    const std::string script =
        data + fmt::format(
                   "set grid\nset key bottom right\nset xlabel '{}'\nset ylabel 'share of "
                   "runs at or below'\nset yrange [0:1.05]\nset arrow from {},0 to {},1.05 "
                   "nohead dt 2 lc rgb 'red' lw 2\nset title '{}: distribution of {} over "
                   "{} runs ({} finite)'\nplot $d using 1:2 with steps lw 2 title '{}'\n",
                   cond.metric, cond.bound, cond.bound, c.name, cond.metric, r.runs.size(),
                   v.size(), cond.metric);
    if (gnuplot(dir, png, script)) written.push_back(png);
  }
  // The success rate (95% Wilson interval) against each swept axis.
  for (size_t a = 0; a < c.axes.size(); ++a) {
    std::map<std::string, std::pair<size_t, size_t>> by_value;  // text -> (passed, runs)
    std::vector<std::string> order;
    for (size_t i = 0; i < r.runs.size(); ++i) {
      const std::string& v = c.point_values[c.point_of(i)][a];
      if (!by_value.count(v)) order.push_back(v);
      by_value[v].first += r.runs[i].passed, by_value[v].second += 1;
    }
    bool numeric = true;
    for (const std::string& v : order) {
      double x = 0;
      const auto [p, ec] = std::from_chars(v.data(), v.data() + v.size(), x);
      numeric = numeric && ec == std::errc() && p == v.data() + v.size();
    }
    std::string data = "$d << EOD\n";
    for (size_t k = 0; k < order.size(); ++k) {
      const auto [passed, runs] = by_value[order[k]];
      const auto [lo, hi] = wilson_interval(passed, runs);
      data +=
          fmt::format("{} {:.9g} {:.9g} {:.9g} \"{}\"\n", numeric ? order[k] : std::to_string(k),
                      double(passed) / runs, lo, hi, order[k]);
    }
    data += "EOD\n";
    const std::string png = "success_" + file_safe(c.axes[a]) + ".png";
    const std::string script =
        data + fmt::format(
                   "set grid\nset key off\nset xlabel '{}'\nset ylabel 'success rate "
                   "(95% Wilson interval)'\nset yrange [-0.05:1.05]\nset offsets graph "
                   "0.05, graph 0.05, 0, 0\nset title '{}: {}'\nplot $d using 1:2:3:4{} "
                   "with yerrorbars pt 7 ps 1.5 lw 2\n",
                   c.axes[a], c.name, c.criterion.text(), numeric ? "" : ":xticlabels(5)");
    if (gnuplot(dir, png, script)) written.push_back(png);
  }
  if (written.empty()) return "no plots (gnuplot failed or is missing)";
  std::string msg = "plots:";
  for (const std::string& w : written) msg += " " + w;
  return msg;
}

}  // namespace

std::string runs_csv(const Campaign& c, const Result& r) {
  std::string csv = "run,point,seed";
  for (const std::string& a : c.axes) csv += "," + csv_field(a);
  csv += ",status,passed";
  for (const std::string& m : c.metrics) csv += "," + m;
  csv += ",message\n";
  for (size_t i = 0; i < r.runs.size(); ++i) {
    const RunRecord& run = r.runs[i];
    csv += fmt::format("{},{},{}", i, c.point_of(i), run.seed);
    for (const std::string& v : c.point_values[c.point_of(i)]) csv += "," + csv_field(v);
    csv += fmt::format(",{},{}", run.diverged ? "diverged" : "ok", run.passed ? 1 : 0);
    for (double v : run.values) csv += fmt::format(",{:.9g}", v);
    csv += "," + csv_field(run.message) + "\n";
  }
  return csv;
}

std::string summary_json(const Campaign& c, const Result& r) {
  io::Json j;
  j["campaign"] = c.name;
  j["file"] = c.file;
  j["scenario"] = c.scenario_file;
  j["seeds"] = c.seeds;
  j["sweep"] = {{"mode", c.sweep_mode}, {"axes", c.axes}, {"points", c.points.size()}};
  j["criterion"] = c.criterion.text();
  j["interval"] = "95% Wilson score interval of the success rate (z = 1.959964)";
  j["quantiles"] =
      "over each metric's finite values (finite: how many runs had one), linear between order "
      "statistics (Hyndman-Fan type 7)";
  std::vector<size_t> all(r.runs.size());
  for (size_t i = 0; i < all.size(); ++i) all[i] = i;
  io::Json& whole = j["all"];
  whole = io::Json::object();
  group_json(c, r, all, whole);
  io::Json points = io::Json::array();
  for (size_t p = 0; p < c.points.size(); ++p) {
    std::vector<size_t> runs;
    for (size_t s = 0; s < c.seeds.size(); ++s) runs.push_back(p * c.seeds.size() + s);
    io::Json point;
    point["point"] = p;
    io::Json values = io::Json::object();
    for (size_t a = 0; a < c.axes.size(); ++a) values[c.axes[a]] = json_value(c.point_values[p][a]);
    point["values"] = values;
    group_json(c, r, runs, point);
    points.push_back(point);
  }
  j["points"] = points;
  return io::to_text(j);
}

Result run(const Campaign& c, const Options& options) {
  const auto start = std::chrono::steady_clock::now();
  Result out;
  out.name = c.name;
  out.metrics = c.metrics;
  out.threads = options.threads > 0
                    ? options.threads
                    : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  out.ranks = ranks();
  const std::string dir = options.out, journal = dir + "/journal.tsv";
  const size_t total = c.runs();
  std::vector<std::optional<RunRecord>> got(total);
  std::vector<size_t> todo;
  int fd = -1;
  // Rank 0 opens the journal; a failure there stops every rank before any run.
  std::string error;
  if (rank() == 0) {
    try {
      if (options.resume) {
        for (auto& [index, record] : read_journal(c, journal)) got[index] = std::move(record);
      } else {
        std::filesystem::create_directories(dir);
        // A fresh campaign: the outputs of an earlier one in this folder are not its own.
        for (const auto& e : std::filesystem::directory_iterator(dir)) {
          const std::string f = e.path().filename().string();
          if (f == "runs.csv" || f == "summary.json" || f == "campaign.png" ||
              (f.size() > 4 && f.compare(f.size() - 4, 4, ".png") == 0 &&
               (f.rfind("distribution_", 0) == 0 || f.rfind("success_", 0) == 0)))
            std::filesystem::remove(e.path());
        }
        sim::write_file_atomically(journal, journal_header(c));
      }
      fd = ::open(journal.c_str(), O_WRONLY | O_APPEND);
      if (fd < 0) throw CampaignError(fmt::format("{}: cannot open the journal", journal));
    } catch (const std::exception& e) {
      error = e.what();
    }
    for (size_t i = 0; i < total; ++i)
      if (!got[i])
        todo.push_back(i);
      else
        ++out.resumed;
  }
  error = broadcast_from_root(error);
  if (!error.empty()) {
    if (fd >= 0) ::close(fd);
    throw CampaignError(error);
  }
  using clock = std::chrono::steady_clock;
  auto since = [](clock::time_point t) {
    return std::chrono::duration<double>(clock::now() - t).count();
  };
  out.setup_seconds = since(start);
  std::mutex timing;
  size_t done = out.resumed;
  if (rank() == 0 && options.resume && options.missing) options.missing(todo);
  if (rank() == 0 && options.progress && done > 0) options.progress(done, total);
  try {
    distribute(
        todo, out.threads,
        [&](size_t i) {
          const auto t = clock::now();
          std::string record = to_text(run_one(c, i));
          const double s = since(t);
          const std::lock_guard<std::mutex> lock(timing);
          out.simulation_seconds += s;
          ++out.local_runs;
          return record;
        },
        [&](size_t i, const std::string& record) {
          const auto t = clock::now();
          append_durably(fd, fmt::format("{}\t{}\n", i, record), journal);
          out.journal_seconds += since(t);
          got[i] = from_text(record, c.metrics.size());
          ++done;
          if (options.progress) options.progress(done, total);
        });
  } catch (...) {
    if (fd >= 0) ::close(fd);
    throw;
  }
  if (fd >= 0) ::close(fd);
  if (rank() != 0) return out;
  const auto outputs_start = clock::now();

  for (size_t i = 0; i < total; ++i)
    if (!got[i]) out.missing.push_back(i);
  out.complete = out.missing.empty();
  if (!out.complete) {  // no statistics from a part of the runs
    out.wall_seconds = since(start);
    return out;
  }
  for (size_t i = 0; i < total; ++i) {
    out.passed += got[i]->passed;
    out.runs.push_back(std::move(*got[i]));
  }
  out.share = total ? static_cast<double>(out.passed) / static_cast<double>(total) : 0;
  // The journal in run order, so that the folder is the same however the runs were spread.
  std::string sorted = journal_header(c);
  for (size_t i = 0; i < total; ++i) sorted += fmt::format("{}\t{}\n", i, to_text(out.runs[i]));
  sim::write_file_atomically(journal, sorted);
  sim::write_file_atomically(dir + "/runs.csv", runs_csv(c, out));
  sim::write_file_atomically(dir + "/summary.json", summary_json(c, out));
  out.plot_message = c.plots ? write_plots(c, out, dir) : "plots off (plots: false)";
  out.output_seconds = since(outputs_start);
  out.wall_seconds = since(start);
  return out;
}

}  // namespace ars::campaign

#include "sim/identify/identify.hpp"

#include "io/json.hpp"
#include "sim/log_schema.hpp"
#include "sim/output.hpp"

#include <Eigen/Dense>
#include <Eigen/SVD>
#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <system_error>

namespace ars::identify {

namespace {

const char* const kAxes[3] = {"x", "y", "z"};
const char* const kEuler[3] = {"roll", "pitch", "yaw"};

// The 2nd-order Butterworth low-pass at `cutoff` (bilinear, pre-warped), run forwards and
// backwards over x (reflected at both ends by three time constants, the state started at the
// first value), so that the result has no phase lag.
std::vector<double> filtfilt(const std::vector<double>& x, double cutoff, double rate) {
  const double K = std::tan(M_PI * cutoff / rate), norm = 1 / (1 + std::sqrt(2.0) * K + K * K);
  const double b0 = K * K * norm, b1 = 2 * b0, b2 = b0;
  const double a1 = 2 * (K * K - 1) * norm, a2 = (1 - std::sqrt(2.0) * K + K * K) * norm;
  const std::size_t n = x.size();
  const std::size_t pad = std::min<std::size_t>(n - 1, static_cast<std::size_t>(3 * rate / cutoff));
  std::vector<double> y(n + 2 * pad);
  for (std::size_t i = 0; i < pad; ++i) y[i] = 2 * x[0] - x[pad - i];
  for (std::size_t i = 0; i < n; ++i) y[pad + i] = x[i];
  for (std::size_t i = 0; i < pad; ++i) y[pad + n + i] = 2 * x[n - 1] - x[n - 2 - i];
  auto pass = [&](std::vector<double>& s) {
    // Direct form II transposed, started in the steady state of the first value.
    double z1 = s[0] * (1 - b0), z2 = s[0] * (b2 - a2);
    for (double& v : s) {
      const double in = v, out = b0 * in + z1;
      z1 = b1 * in - a1 * out + z2;
      z2 = b2 * in - a2 * out;
      v = out;
    }
  };
  pass(y);
  std::reverse(y.begin(), y.end());
  pass(y);
  std::reverse(y.begin(), y.end());
  return {y.begin() + static_cast<std::ptrdiff_t>(pad),
          y.begin() + static_cast<std::ptrdiff_t>(pad + n)};
}

std::string join(const std::vector<std::string>& v, std::size_t max) {
  std::string s;
  for (std::size_t i = 0; i < v.size() && i < max; ++i) s += (i ? ", " : "") + v[i];
  if (v.size() > max) s += fmt::format(" and {} more", v.size() - max);
  return s;
}

}  // namespace

const std::vector<double>* LogTable::find(const std::string& name) const {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return &columns[i];
  return nullptr;
}

std::vector<std::string> needed_columns(int num_joints, bool measured) {
  std::vector<std::string> c = {"t"};
  const std::string m = measured ? "_meas" : "";
  for (const char* a : kEuler) c.push_back(a + m);
  for (const char* a : kAxes) c.push_back(fmt::format("omega{}_{}_B", m, a));
  for (const char* a : kAxes) c.push_back(fmt::format("v{}_{}_W", m, a));
  for (int j = 1; j <= num_joints; ++j) c.push_back(fmt::format("q{}_{}", m, j));
  for (int j = 1; j <= num_joints; ++j) c.push_back(fmt::format("qdot{}_{}", m, j));
  for (const char* a : kAxes) c.push_back(fmt::format("F_{}_W", a));
  for (const char* a : kEuler) c.push_back(fmt::format("Gamma_{}", a));
  for (int j = 1; j <= num_joints; ++j) c.push_back(fmt::format("tau_{}", j));
  return c;
}

LogTable read_log_csv(const std::string& path, const std::vector<std::string>& names) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw IdentifyError(
        fmt::format("{}: expected a log.csv of ars sim, found {}", path,
                    std::filesystem::exists(path, ec) ? "no regular file" : "none"));
  std::ifstream in(path);
  if (!in)
    throw IdentifyError(
        fmt::format("{}: expected a readable log, found a file it cannot open", path));
  std::string line;
  std::size_t line_no = 0;
  std::vector<std::string> header;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    std::size_t start = 0;
    while (start <= line.size()) {
      std::size_t end = line.find(',', start);
      if (end == std::string::npos) end = line.size();
      std::string field = line.substr(start, end - start);
      if (const std::size_t b = field.find(" ["); b != std::string::npos) field.resize(b);
      header.push_back(field);
      start = end + 1;
    }
    break;
  }
  if (header.empty())
    throw IdentifyError(
        fmt::format("{}: expected a header line of column names, found none", path));
  LogTable t;
  t.file = path;
  std::vector<int> where(header.size(), -1);
  std::vector<std::string> missing;
  for (const std::string& n : names) {
    const auto it = std::find(header.begin(), header.end(), n);
    if (it == header.end()) {
      missing.push_back(n);
      continue;
    }
    where[static_cast<std::size_t>(it - header.begin())] = static_cast<int>(t.names.size());
    t.names.push_back(n);
  }
  if (!missing.empty())
    throw IdentifyError(fmt::format(
        "{}: expected the columns identification needs, found none named {} (a log of an older "
        "ars sim?)",
        path, join(missing, 6)));
  t.columns.resize(t.names.size());
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    const char* p = line.data();
    const char* end = p + line.size();
    std::size_t field = 0;
    while (true) {
      const char* comma = std::find(p, end, ',');
      if (field < where.size() && where[field] >= 0) {
        double v = 0;
        const auto r = std::from_chars(p, comma, v);
        if (r.ec != std::errc() || r.ptr != comma)
          throw IdentifyError(fmt::format("{}:{}: column '{}': expected a number, found '{}'", path,
                                          line_no, header[field], std::string(p, comma)));
        t.columns[static_cast<std::size_t>(where[field])].push_back(v);
      }
      ++field;
      if (comma == end) break;
      p = comma + 1;
    }
    if (field != header.size())
      throw IdentifyError(
          fmt::format("{}:{}: expected {} fields, found {}", path, line_no, header.size(), field));
  }
  return t;
}

LogTable table_of(const sim::Log& log, const std::vector<std::string>& names,
                  const std::string& file) {
  LogTable t;
  t.file = file;
  std::vector<std::string> missing;
  for (const std::string& n : names) {
    if (!log.has(n)) {
      missing.push_back(n);
      continue;
    }
    const std::size_t c = log.column(n);
    t.names.push_back(n);
    t.columns.emplace_back(log.rows());
    for (std::size_t r = 0; r < log.rows(); ++r) t.columns.back()[r] = log.at(r, c);
  }
  if (!missing.empty())
    throw IdentifyError(
        fmt::format("{}: expected the columns identification needs, found none named {}", file,
                    join(missing, 6)));
  return t;
}

Eigen::VectorXd Estimate::normalized_error() const {
  if (!has_truth) return {};
  return (theta_b - truth).cwiseQuotient(sigma);
}

int Estimate::outside_3sigma(const Eigen::VectorXd& reference) const {
  int k = 0;
  for (Eigen::Index i = 0; i < theta_b.size(); ++i)
    if (std::abs(theta_b(i) - reference(i)) > 3 * sigma(i)) ++k;
  return k;
}

double Estimate::chi2(const Eigen::VectorXd& reference) const {
  const Eigen::VectorXd d = theta_b - reference;
  return d.dot(covariance.ldlt().solve(d));
}

Estimate identify(const LogTable& log, const ars_kernels* k, const Options& o,
                  const Eigen::VectorXd& truth_theta) {
  const std::string& file = log.file;
  if (!k->base_regressor || !k->base_parameters || k->base_kind != ARS_BASE_EULER_ZYX ||
      !k->euler_rate_matrix)
    throw IdentifyError(fmt::format(
        "--model: expected an Euler-angle model with base_regressor and base_parameters, found "
        "'{}' without them",
        k->name));
  const int n = k->num_joints, nv = k->nv, p = k->num_base_params;
  const std::vector<std::string> names = needed_columns(n, o.measured);
  std::vector<const std::vector<double>*> col;
  for (const std::string& c : names) {
    col.push_back(log.find(c));
    if (!col.back())
      throw IdentifyError(fmt::format("{}: expected a column '{}', found none", file, c));
  }
  const std::vector<double>& t = *col[0];
  if (!(o.cutoff > 0))
    throw IdentifyError(fmt::format("--cutoff: expected a positive frequency, found {}", o.cutoff));
  // The window, on a uniform time grid.
  std::size_t first = t.size(), last = 0;
  for (std::size_t r = 0; r < t.size(); ++r)
    if (t[r] >= o.from - 1e-9 && t[r] <= o.to + 1e-9) first = std::min(first, r), last = r;
  if (first >= t.size() || last < first + 10)
    throw IdentifyError(
        fmt::format("{}: expected at least 10 rows in the window [{}, {}] s, found {}", file,
                    o.from, o.to, first >= t.size() ? 0 : last - first + 1));
  const std::size_t N = last - first + 1;
  const double dt = (t[last] - t[first]) / static_cast<double>(N - 1);
  for (std::size_t r = first + 1; r <= last; ++r)
    if (!(std::abs(t[r] - t[r - 1] - dt) <= 1e-3 * dt))
      throw IdentifyError(fmt::format(
          "{}: column 't': expected a uniform time step of {:.6g} s, found {:.6g} s at t = {} s",
          file, dt, t[r] - t[r - 1], t[r]));
  const double rate = 1 / dt;
  if (o.cutoff >= 0.4 * rate)
    throw IdentifyError(fmt::format(
        "--cutoff: expected below 0.4 x the log's rate {:.6g} Hz, found {}", rate, o.cutoff));
  const int decimate =
      o.decimate > 0 ? o.decimate : std::max(1, static_cast<int>(std::lround(rate / o.cutoff)));
  const std::size_t edge = static_cast<std::size_t>(std::ceil(o.edge * rate)) + 1;

  // Every signal over the window, filtered.
  std::vector<std::vector<double>> f(names.size());
  for (std::size_t c = 1; c < names.size(); ++c) {
    const std::vector<double>& x = *col[c];
    std::vector<double> w(x.begin() + static_cast<std::ptrdiff_t>(first),
                          x.begin() + static_cast<std::ptrdiff_t>(last + 1));
    for (double v : w)
      if (!std::isfinite(v))
        throw IdentifyError(
            fmt::format("{}: column '{}': expected finite numbers, found {}", file, names[c], v));
    f[c] = filtfilt(w, o.cutoff, rate);
  }
  // Column offsets in `names`: phi 1, omega 4, v 7, q 10, qdot 10 + n, F 10 + 2n, Gamma 13 + 2n,
  // tau 16 + 2n.
  const std::size_t c_phi = 1, c_omega = 4, c_v = 7, c_q = 10, c_qdot = 10 + n, c_F = 10 + 2 * n,
                    c_Gamma = 13 + 2 * n, c_tau = 16 + 2 * n;
  Eigen::VectorXd theta(k->num_params);
  if (truth_theta.size() == k->num_params)
    theta = truth_theta;
  else
    k->default_parameters(theta.data());
  // xi and xi_dot per window sample (the position zero: the dynamics do not depend on it).
  Eigen::MatrixXd XI(nv, N), XD(nv, N);
  Eigen::VectorXd xi(nv);
  Eigen::Matrix3d R, T;
  for (std::size_t s = 0; s < N; ++s) {
    xi.setZero();
    for (int a = 0; a < 3; ++a) xi(3 + a) = f[c_phi + a][s];
    for (int j = 0; j < n; ++j) xi(6 + j) = f[c_q + j][s];
    k->body_rotation(xi.data(), R.data());
    k->euler_rate_matrix(xi.data(), T.data());
    Eigen::Vector3d omega_B, v;
    for (int a = 0; a < 3; ++a) omega_B(a) = f[c_omega + a][s], v(a) = f[c_v + a][s];
    XI.col(static_cast<Eigen::Index>(s)) = xi;
    XD.col(static_cast<Eigen::Index>(s)).head<3>() = v;
    XD.col(static_cast<Eigen::Index>(s)).segment<3>(3) = T.lu().solve(R * omega_B);
    for (int j = 0; j < n; ++j) XD(6 + j, static_cast<Eigen::Index>(s)) = f[c_qdot + j][s];
  }
  // The kept samples: inside the edges, every `decimate`-th.
  std::vector<std::size_t> kept;
  for (std::size_t s = edge; s + edge < N; s += static_cast<std::size_t>(decimate))
    kept.push_back(s);
  const int rows = static_cast<int>(kept.size()) * nv;
  if (rows < 2 * p)
    throw IdentifyError(fmt::format(
        "{}: too few samples: expected at least {} equations for {} base parameters, found {} "
        "({} samples of {} rows in [{:.3f}, {:.3f}] s after {} s edges, every {} steps)",
        file, 2 * p, p, rows, kept.size(), nv, t[first], t[last], o.edge, decimate));
  Eigen::MatrixXd A(rows, p);
  Eigen::VectorXd b(rows);
  Eigen::MatrixXd Yb(nv, p);
  Eigen::VectorXd xdd(nv);
  for (std::size_t i = 0; i < kept.size(); ++i) {
    const auto s = static_cast<Eigen::Index>(kept[i]);
    xdd = (XD.col(s + 1) - XD.col(s - 1)) / (2 * dt);
    const Eigen::VectorXd x = XI.col(s), xd = XD.col(s);
    k->base_regressor(theta.data(), x.data(), xd.data(), xdd.data(), Yb.data());
    const auto r0 = static_cast<Eigen::Index>(i) * nv;
    A.middleRows(r0, nv) = Yb;
    for (int a = 0; a < 3; ++a) b(r0 + a) = f[c_F + a][kept[i]];
    for (int a = 0; a < 3; ++a) b(r0 + 3 + a) = f[c_Gamma + a][kept[i]];
    for (int j = 0; j < n; ++j) b(r0 + 6 + j) = f[c_tau + j][kept[i]];
  }
  // The columns' reference sizes: their RMS over random states (angles and joints within 1 rad,
  // unit rates and accelerations), so that the rank test compares excitation, not units.
  Eigen::VectorXd scale = Eigen::VectorXd::Zero(p);
  {
    std::mt19937_64 rng(20261216);
    std::uniform_real_distribution<double> U(-1, 1);
    std::normal_distribution<double> G(0, 1);
    Eigen::VectorXd x(nv), xd(nv);
    for (int r = 0; r < 200; ++r) {
      for (int i = 0; i < nv; ++i) x(i) = i < 3 ? 0 : U(rng), xd(i) = G(rng), xdd(i) = G(rng);
      x(4) *= 0.5;  // pitch within 0.5 rad of the Euler singularity's opposite
      k->base_regressor(theta.data(), x.data(), xd.data(), xdd.data(), Yb.data());
      scale += Yb.colwise().squaredNorm().transpose();
    }
    scale = (scale / (200.0 * nv)).cwiseSqrt();
    for (int j = 0; j < p; ++j)
      if (!(scale(j) > 0)) scale(j) = 1;
  }
  const Eigen::MatrixXd As = A * scale.cwiseInverse().asDiagonal();

  Estimate e;
  e.names = static_cast<int>(o.names.size()) == p ? o.names : base_parameter_names("", p);
  e.rate = rate;
  e.decimate = decimate;
  e.samples = static_cast<int>(kept.size());
  e.equations = rows;
  e.t_first = t[first + kept.front()];
  e.t_last = t[first + kept.back()];
  // Weighted least squares. The rows of one sample share its state's noise, so their residuals
  // are correlated: the weight of a sample's nv rows is Sigma^-1, Sigma the residuals' nv x nv
  // covariance (generalised least squares, whitened by the Cholesky factor of Sigma). Ordinary
  // least squares first, then twice re-weighted.
  Eigen::MatrixXd Linv = Eigen::MatrixXd::Identity(nv, nv);
  Eigen::VectorXd theta_s(p);
  Eigen::BDCSVD<Eigen::MatrixXd> svd;
  const int blocks = static_cast<int>(kept.size());
  auto whiten = [&](const Eigen::MatrixXd& M) {
    Eigen::MatrixXd W(M.rows(), M.cols());
    for (int i = 0; i < blocks; ++i)
      W.middleRows(i * nv, nv).noalias() = Linv * M.middleRows(i * nv, nv);
    return W;
  };
  for (int pass = 0; pass < 4; ++pass) {
    const Eigen::MatrixXd Aw = whiten(As);
    const Eigen::MatrixXd bw = whiten(b);
    svd.compute(Aw, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const Eigen::VectorXd& S = svd.singularValues();
    if (!(S(p - 1) > kRankTolerance * S(0))) {
      // The direction the stack cannot see, by its largest components.
      const Eigen::VectorXd v = svd.matrixV().col(p - 1);
      std::vector<int> idx(static_cast<std::size_t>(p));
      for (int j = 0; j < p; ++j) idx[static_cast<std::size_t>(j)] = j;
      std::sort(idx.begin(), idx.end(),
                [&](int x, int y) { return std::abs(v(x)) > std::abs(v(y)); });
      std::vector<std::string> worst;
      const std::vector<std::string> pn =
          static_cast<int>(o.names.size()) == p ? o.names : base_parameter_names("", p);
      for (int j = 0; j < 3 && j < p; ++j)
        worst.push_back(
            fmt::format("'{}'", pn[static_cast<std::size_t>(idx[static_cast<std::size_t>(j)])]));
      throw IdentifyError(fmt::format(
          "{}: too little excitation: the regressor stack is rank-deficient (smallest relative "
          "singular value {:.3g}, expected above {:.0e}); least excited: {} (a run "
          "that moves every joint and the base, e.g. scenarios/identification_excitation.yaml)",
          file, S(p - 1) / S(0), kRankTolerance, join(worst, 3)));
    }
    if (pass == 3) {
      // The covariance at the final weights: (A^T W A)^-1 = D^-1 V S^-2 V^T D^-1.
      theta_s = svd.solve(bw);
      const Eigen::MatrixXd VS = svd.matrixV() * S.cwiseInverse().asDiagonal();
      const Eigen::VectorXd d = scale.cwiseInverse();
      e.covariance = d.asDiagonal() * (VS * VS.transpose()) * d.asDiagonal();
      e.theta_b = theta_s.cwiseProduct(d);
      e.sigma = e.covariance.diagonal().cwiseSqrt();
      e.singular_values = S;
      break;
    }
    theta_s = svd.solve(bw);
    const Eigen::VectorXd res = b - As * theta_s;
    Eigen::MatrixXd Sigma = Eigen::MatrixXd::Zero(nv, nv);
    Eigen::VectorXd bb = Eigen::VectorXd::Zero(nv);
    for (int i = 0; i < blocks; ++i) {
      Sigma.noalias() += res.segment(i * nv, nv) * res.segment(i * nv, nv).transpose();
      bb += b.segment(i * nv, nv).cwiseAbs2();
    }
    Sigma /= static_cast<double>(rows - p) / nv;
    // A row with no residual at all (an exact channel) keeps a tiny variance: Sigma stays
    // positive definite.
    for (int c = 0; c < nv; ++c) Sigma(c, c) += 1e-20 * (1 + bb(c) / blocks);
    e.channel_sigma = Sigma.diagonal().cwiseSqrt();
    Eigen::LLT<Eigen::MatrixXd> llt(Sigma);
    Linv = llt.matrixL().solve(Eigen::MatrixXd::Identity(nv, nv));
  }
  // The truth: the plant's theta with its payload over the window.
  if (const std::vector<double>* pay = log.find("payload_true")) {
    const double p0 = (*pay)[first + kept.front()];
    bool constant = true;
    for (std::size_t r = first; r <= last; ++r)
      if ((*pay)[r] != p0) {
        constant = false;
        throw IdentifyError(fmt::format(
            "{}: column 'payload_true': the plant's payload changes from {} to {} kg at t = {} s "
            "inside the window [{}, {}] s: identify one side of it (--from, --to)",
            file, p0, (*pay)[r], t[r], t[first], t[last]));
      }
    if (constant) {
      Eigen::VectorXd th = theta;
      th(k->params.payload_mass) = p0;
      e.truth.resize(p);
      k->base_parameters(th.data(), e.truth.data());
      e.has_truth = true;
      e.payload = p0;
    }
  }
  return e;
}

std::vector<std::string> base_parameter_names(const std::string& manifest_path, int count) {
  std::vector<std::string> names;
  std::error_code ec;
  if (!manifest_path.empty() && std::filesystem::is_regular_file(manifest_path, ec)) {
    try {
      const io::Json m = io::read_json(manifest_path, "model manifest");
      for (const auto& b : m.at("base_parameters"))
        names.push_back(b.at("name").get<std::string>());
    } catch (const std::exception&) {
      names.clear();
    }
  }
  if (static_cast<int>(names.size()) != count) {
    names.clear();
    for (int i = 0; i < count; ++i) names.push_back(fmt::format("theta_b[{}]", i));
  }
  return names;
}

std::string write_outputs(const Estimate& e, const std::string& dir, const std::string& log_file,
                          const std::string& model_name, const Options& o, bool plot) {
  std::filesystem::create_directories(dir);
  io::Json j;
  j["log"] = log_file;
  j["model"] = model_name;
  j["states"] = o.measured ? "measured (the sensors' columns)" : "true (the plant's columns)";
  j["filter"] = {{"kind", "2nd-order Butterworth low-pass, forwards and backwards (zero phase)"},
                 {"cutoff_hz", o.cutoff}};
  j["window_s"] = {e.t_first, e.t_last};
  j["rate_hz"] = e.rate;
  j["decimate"] = e.decimate;
  j["samples"] = e.samples;
  j["equations"] = e.equations;
  j["condition"] = e.singular_values(0) / e.singular_values(e.singular_values.size() - 1);
  j["residual_sigma_per_row"] =
      std::vector<double>(e.channel_sigma.data(), e.channel_sigma.data() + e.channel_sigma.size());
  if (e.has_truth) {
    j["payload_true_kg"] = e.payload;
    j["outside_3sigma"] = e.outside_3sigma(e.truth);
    j["chi2"] = e.chi2(e.truth);
    j["chi2_dof"] = e.theta_b.size();
  }
  io::Json params = io::Json::array();
  std::string csv = "index,name,estimate,sigma,true,error_in_sigmas\n";
  for (Eigen::Index i = 0; i < e.theta_b.size(); ++i) {
    io::Json q;
    q["index"] = i;
    q["name"] = e.names[static_cast<std::size_t>(i)];
    q["estimate"] = e.theta_b(i);
    q["sigma"] = e.sigma(i);
    q["lower_3sigma"] = e.theta_b(i) - 3 * e.sigma(i);
    q["upper_3sigma"] = e.theta_b(i) + 3 * e.sigma(i);
    if (e.has_truth) {
      q["true"] = e.truth(i);
      q["error_in_sigmas"] = (e.theta_b(i) - e.truth(i)) / e.sigma(i);
    }
    params.push_back(q);
    csv += fmt::format(
        "{},\"{}\",{:.9g},{:.9g},{},{}\n", i, e.names[static_cast<std::size_t>(i)], e.theta_b(i),
        e.sigma(i), e.has_truth ? fmt::format("{:.9g}", e.truth(i)) : "",
        e.has_truth ? fmt::format("{:.4g}", (e.theta_b(i) - e.truth(i)) / e.sigma(i)) : "");
  }
  j["parameters"] = params;
  sim::write_file_atomically(dir + "/identification.json", io::to_text(j));
  sim::write_file_atomically(dir + "/parameters.csv", csv);

  // The plot: each estimate's error in sigmas against the +-3 sigma band (with the truth), or
  // the relative 3-sigma half-width (without it).
  if (!plot) return "";
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0)
    return "plot skipped: gnuplot not found on PATH";
  std::string gp =
      "set datafile separator ','\nset terminal pngcairo noenhanced size 1400,900 font ',11'\n"
      "set output '.identify.png.tmp'\nset grid\nset xlabel 'base parameter (index in "
      "parameters.csv)'\nset key top right\n";
  gp += fmt::format("set xrange [-1:{}]\n", e.theta_b.size());
  if (e.has_truth) {
    gp += fmt::format(
        "set title 'ars identify: (estimate - true) / sigma per base parameter; {} of {} outside "
        "3 sigma'\nset ylabel 'error [sigma]'\n"
        "plot 'parameters.csv' every ::1 using 1:6 with points pt 7 ps 1.3 title 'estimate - "
        "true', 3 with lines dt 2 lc rgb 'red' title '+-3 sigma', -3 with lines dt 2 lc rgb 'red' "
        "notitle\n",
        e.outside_3sigma(e.truth), e.theta_b.size());
  } else {
    gp +=
        "set title 'ars identify: estimates with their 3-sigma bounds'\nset ylabel 'theta_b'\n"
        "plot 'parameters.csv' every ::1 using 1:3:($4*3) with yerrorbars pt 7 title 'estimate +- "
        "3 sigma'\n";
  }
  gp += "unset output\n";
  sim::write_file_atomically(dir + "/identify.gp", gp);
  const std::string cmd = fmt::format("cd '{}' && gnuplot identify.gp > .gnuplot.log 2>&1", dir);
  const bool ok = std::system(cmd.c_str()) == 0;
  std::error_code ec;
  if (ok && std::filesystem::file_size(dir + "/.identify.png.tmp", ec) > 0 && !ec) {
    std::filesystem::rename(dir + "/.identify.png.tmp", dir + "/identify.png", ec);
    std::filesystem::remove(dir + "/.gnuplot.log", ec);
    return "";
  }
  std::filesystem::remove(dir + "/.identify.png.tmp", ec);
  return fmt::format("identify.png not written (gnuplot failed; see {}/.gnuplot.log)", dir);
}

}  // namespace ars::identify

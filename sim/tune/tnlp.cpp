#include "sim/tune/tnlp.hpp"

#include <IpDenseVector.hpp>
#include <IpIpoptApplication.hpp>
#include <IpIpoptCalculatedQuantities.hpp>
#include <IpIpoptData.hpp>
#include <IpTNLP.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace ars::tune {

GainSet gains_at(const std::vector<GainVariable>& variables, const GainSet& base, const double* x) {
  GainSet g = base;
  for (size_t i = 0; i < variables.size(); ++i) variables[i].set(g, std::exp(x[i]));
  return g;
}

namespace {

// Position of k1, alpha1, k2 in the variables (-1 when fixed).
std::array<int, 3> outer_positions(const std::vector<GainVariable>& vars) {
  std::array<int, 3> pos = {-1, -1, -1};
  for (size_t i = 0; i < vars.size(); ++i) {
    if (vars[i].kind == GainVariable::Kind::k1) pos[0] = static_cast<int>(i);
    if (vars[i].kind == GainVariable::Kind::alpha1) pos[1] = static_cast<int>(i);
    if (vars[i].kind == GainVariable::Kind::k2) pos[2] = static_cast<int>(i);
  }
  return pos;
}

// Positions of the varied K_r / alpha_r entries.
std::vector<int> inner_positions(const std::vector<GainVariable>& vars) {
  std::vector<int> pos;
  for (size_t i = 0; i < vars.size(); ++i)
    if (vars[i].kind == GainVariable::Kind::K_r || vars[i].kind == GainVariable::Kind::alpha_r)
      pos.push_back(static_cast<int>(i));
  return pos;
}

// The starting gains clipped into the bounds.
GainSet clipped_start(const TuningProblem& p) {
  GainSet g = p.start;
  for (const GainVariable& v : p.variables) v.set(g, std::clamp(v.get(g), v.lower, v.upper));
  return g;
}

const char* status_text(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded:
      return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level:
      return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected:
      return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small:
      return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates:
      return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop:
      return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found:
      return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded:
      return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed:
      return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation:
      return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded:
      return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom:
      return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition:
      return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option:
      return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected:
      return "Invalid_Number_Detected";
    default:
      return "Ipopt_Internal_Error";
  }
}

// The Ipopt view of a TuningProblem.
class TuningTnlp : public Ipopt::TNLP {
 public:
  TuningTnlp(const TuningProblem& p, TuningResult& result, std::FILE* progress, double f0)
      : p_(p),
        forms_(active_forms(p.variables)),
        outer_(outer_positions(p.variables)),
        inner_vars_(inner_positions(p.variables)),
        inner_rows_(inner_constrained(p)
                        ? static_cast<int>(p.inner.cases.size()) * p.inner.rows_per_case()
                        : 0),
        spec_rows_(p.evaluate ? static_cast<int>(p.spec_names.size()) : 0),
        result_(result),
        progress_(progress),
        f0_(f0),
        start_(std::chrono::steady_clock::now()) {
    base_ = clipped_start(p);
  }

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g,
                    Ipopt::Index& nnz_h_lag, IndexStyleEnum& index_style) override {
    n = static_cast<Ipopt::Index>(p_.variables.size());
    m = static_cast<Ipopt::Index>(forms_.size() + inner_rows_ + spec_rows_);
    nnz_jac_g = 0;
    for (int f : forms_) nnz_jac_g += static_cast<Ipopt::Index>(jac_columns(f).size());
    nnz_jac_g += static_cast<Ipopt::Index>(inner_rows_ * inner_vars_.size());
    nnz_jac_g += static_cast<Ipopt::Index>(spec_rows_) * n;  // dense: by finite differences
    nnz_h_lag = 0;                                           // limited-memory Hessian
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index m,
                       Ipopt::Number* g_l, Ipopt::Number* g_u) override {
    for (Ipopt::Index i = 0; i < n; ++i) {
      x_l[i] = std::log(p_.variables[i].lower);
      x_u[i] = std::log(p_.variables[i].upper);
    }
    // Each form <= 1 - margin, with a 1e-7 guard so that Ipopt's constraint tolerance never
    // leaves the final point on the wrong side of the margin.
    const Ipopt::Index nf = static_cast<Ipopt::Index>(forms_.size());
    for (Ipopt::Index j = 0; j < nf; ++j) {
      g_l[j] = forms_[j] == 2 ? 0.0 : -2e19;
      g_u[j] = 1 - p_.constraints.margin - 1e-7;
    }
    // The inner loop's cases: rho (with the gain margin in M) <= 1, the same guard.
    for (Ipopt::Index j = nf; j < m; ++j) g_l[j] = -2e19, g_u[j] = 1 - 1e-7;
    // The specifications: KS envelope <= 1 (the same guard).
    return true;
  }

  bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool, Ipopt::Number*,
                          Ipopt::Number*, Ipopt::Index, bool, Ipopt::Number*) override {
    if (init_x)
      for (Ipopt::Index i = 0; i < n; ++i) x[i] = std::log(p_.variables[i].get(base_));
    return true;
  }

  bool eval_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number& obj_value) override {
    const double f = cost_at(n, x);  // counts the trial point (eval_g may have come first)
    if (!std::isfinite(f)) return false;
    obj_value = f;
    return true;
  }

  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number* grad_f) override {
    if (!stencil(n, x)) return false;
    std::copy(grad_.begin(), grad_.end(), grad_f);
    return true;
  }

  // The finite-difference derivatives of J and of every specification at x (cached: Ipopt asks
  // twice at the starting point, and eval_jac_g at the gradient's point).
  bool stencil(Ipopt::Index n, const Ipopt::Number* x) {
    if (grad_x_.size() == static_cast<size_t>(n) && std::equal(x, x + n, grad_x_.begin()))
      return grad_ok_;
    if (out_of_time("at a gradient")) return false;
    // The whole stencil in one batch: the simulations share the threads.
    const double h = p_.gradient.step;
    const bool central = p_.gradient.central;
    std::vector<GainSet> batch;
    std::vector<double> xs(x, x + n);
    const bool have_f = cached(n, x);
    if (!have_f) batch.push_back(gains_at(p_.variables, base_, x));
    for (Ipopt::Index i = 0; i < n; ++i) {
      xs[i] = x[i] + h;
      batch.push_back(gains_at(p_.variables, base_, xs.data()));
      if (central) {
        xs[i] = x[i] - h;
        batch.push_back(gains_at(p_.variables, base_, xs.data()));
      }
      xs[i] = x[i];
    }
    const std::vector<std::vector<double>> c = evaluate(batch);
    for (size_t j = have_f ? 0 : 1; j < c.size(); ++j)
      ++result_.stencil_points, result_.stencil_diverged += !finite(c[j]);
    size_t k = 0;
    if (!have_f) remember(n, x, c[k++]);
    const std::vector<double> f = cache_v_;
    const std::vector<double> none(f.size(), std::nan(""));
    std::vector<std::vector<double>> plus(n), minus(n, none);
    for (Ipopt::Index i = 0; i < n; ++i) {
      plus[i] = c[k++];
      if (central) minus[i] = c[k++];
    }
    // Forward differences: where x + h e_i failed (its run diverged), try x - h e_i.
    if (!central) {
      std::vector<GainSet> retry;
      std::vector<Ipopt::Index> which;
      for (Ipopt::Index i = 0; i < n; ++i)
        if (!finite(plus[i])) {
          xs[i] = x[i] - h;
          retry.push_back(gains_at(p_.variables, base_, xs.data()));
          xs[i] = x[i];
          which.push_back(i);
        }
      if (!retry.empty()) {
        const std::vector<std::vector<double>> r = evaluate(retry);
        for (size_t j = 0; j < which.size(); ++j)
          minus[which[j]] = r[j], ++result_.stencil_points,
          result_.stencil_diverged += !finite(r[j]);
      }
    }
    grad_x_.assign(x, x + n);
    grad_.assign(n, 0);
    spec_jac_.assign(static_cast<size_t>(spec_rows_) * n, 0);
    grad_ok_ = false;
    for (Ipopt::Index i = 0; i < n; ++i) {
      for (size_t o = 0; o < f.size(); ++o) {
        double d = 0;
        if (central && finite(plus[i]) && finite(minus[i]))
          d = (plus[i][o] - minus[i][o]) / (2 * h);
        else if (finite(plus[i]) && finite(f))
          d = (plus[i][o] - f[o]) / h;
        else if (finite(minus[i]) && finite(f))
          d = (f[o] - minus[i][o]) / h;
        else
          return false;
        if (o == 0)
          grad_[i] = d;
        else
          spec_jac_[(o - 1) * n + i] = d;
      }
    }
    grad_ok_ = true;
    return true;
  }

  bool eval_g(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Index m,
              Ipopt::Number* g) override {
    const GainSet gains = gains_at(p_.variables, base_, x);
    const auto v = p_.constraints.values(gains.outer);
    (void)n;
    const Ipopt::Index nf = static_cast<Ipopt::Index>(forms_.size());
    for (Ipopt::Index j = 0; j < nf; ++j) g[j] = v[forms_[j]];
    Ipopt::Index j = nf;
    if (inner_rows_ > 0) {
      for (size_t c = 0; c < p_.inner.cases.size(); ++c)
        for (const SpectralRadius& row : p_.inner.rows(c, gains.inner, false)) g[j++] = row.rho;
    }
    if (spec_rows_ > 0) {
      // The specifications come from the same simulations as J (cached per point).
      if (!std::isfinite(cost_at(n, x)) || !finite(cache_v_)) return false;
      for (int s = 0; s < spec_rows_; ++s) g[j++] = cache_v_[static_cast<size_t>(1 + s)];
    }
    (void)m;
    return true;
  }

  bool eval_jac_g(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Index m, Ipopt::Index,
                  Ipopt::Index* iRow, Ipopt::Index* jCol, Ipopt::Number* values) override {
    Ipopt::Index k = 0;
    const Ipopt::Index nf = static_cast<Ipopt::Index>(forms_.size());
    if (!values) {
      for (Ipopt::Index j = 0; j < nf; ++j)
        for (int col : jac_columns(forms_[j])) iRow[k] = j, jCol[k] = col, ++k;
      for (Ipopt::Index j = nf; j < nf + inner_rows_; ++j)
        for (int col : inner_vars_) iRow[k] = j, jCol[k] = col, ++k;
      for (Ipopt::Index j = nf + inner_rows_; j < m; ++j)
        for (Ipopt::Index col = 0; col < n; ++col) iRow[k] = j, jCol[k] = col, ++k;
      return true;
    }
    // Chain rule through gain = exp(x): d/dx = gain d/dgain.
    const GainSet g = gains_at(p_.variables, base_, x);
    const auto J = p_.constraints.jacobian(g.outer);
    const std::array<double, 3> outer = {g.outer.k1, g.outer.alpha1, g.outer.k2};
    for (Ipopt::Index j = 0; j < nf; ++j)
      for (int o = 0; o < 3; ++o)
        if (outer_[o] >= 0 && (forms_[j] != 0 || o == 1)) values[k++] = J[forms_[j]][o] * outer[o];
    // d rho / d x = gain d rho / d gain, the exact eigenvalue derivative.
    if (inner_rows_ > 0)
      for (size_t c = 0; c < p_.inner.cases.size(); ++c)
        for (const SpectralRadius& row : p_.inner.rows(c, g.inner, true))
          for (int col : inner_vars_)
            values[k++] = inner_log_derivative(p_.variables[static_cast<size_t>(col)], row, g);
    // The specifications: the finite differences of the gradient's stencil at x.
    if (spec_rows_ > 0) {
      if (!stencil(n, x)) return false;
      for (double d : spec_jac_) values[k++] = d;
    }
    return true;
  }

  bool eval_h(Ipopt::Index, const Ipopt::Number*, bool, Ipopt::Number, Ipopt::Index,
              const Ipopt::Number*, bool, Ipopt::Index, Ipopt::Index*, Ipopt::Index*,
              Ipopt::Number*) override {
    return false;  // limited-memory Hessian approximation
  }

  bool intermediate_callback(Ipopt::AlgorithmMode mode, Ipopt::Index iter, Ipopt::Number obj_value,
                             Ipopt::Number inf_pr, Ipopt::Number inf_du, Ipopt::Number mu,
                             Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Number alpha_pr,
                             Ipopt::Index, const Ipopt::IpoptData* ip_data,
                             Ipopt::IpoptCalculatedQuantities*) override {
    // The iterate itself (Ipopt 3.11 has no get_curr_iterate: read its dense x when it has the
    // TNLP's size; otherwise the last point whose cost was evaluated).
    const size_t n = p_.variables.size();
    std::vector<double> x = cache_x_;
    if (ip_data && IsValid(ip_data->curr())) {
      const auto* dense = dynamic_cast<const Ipopt::DenseVector*>(GetRawPtr(ip_data->curr()->x()));
      if (dense && static_cast<size_t>(dense->Dim()) == n) {
        const double* values = dense->ExpandedValues();
        x.assign(values, values + n);
      }
    }
    IterationRecord r;
    r.iteration = static_cast<int>(iter);
    // obj_value is the unscaled objective (restoration mode reports another one; then the cost
    // last evaluated stands in).
    r.cost = mode == Ipopt::RegularMode ? obj_value : cache_f_;
    r.inf_pr = inf_pr, r.inf_du = inf_du, r.mu = mu, r.alpha_pr = alpha_pr;
    r.gains = x.size() == n ? gains_at(p_.variables, base_, x.data()) : base_;
    r.slacks = p_.constraints.slacks(r.gains.outer);
    r.inner_rho = inner_rows_ > 0 ? p_.inner.worst(r.gains.inner) : 0;
    if (spec_rows_ > 0 && cache_v_.size() > 1) r.specs.assign(cache_v_.begin() + 1, cache_v_.end());
    r.wall = seconds();
    r.cost_evaluations = evaluations_;
    result_.history.push_back(r);
    if (progress_) {
      std::fflush(stdout);  // Ipopt's own line for this iteration first
      std::string gains;
      for (const GainVariable& v : p_.variables)
        gains += fmt::format(" {}={:.4g}", v.name(), v.get(r.gains));
      const double min_slack = *std::min_element(r.slacks.begin(), r.slacks.end());
      std::string inner =
          inner_rows_ > 0 ? fmt::format(", inner-loop rho {:.5f} (<= 1)", r.inner_rho) : "";
      if (!r.specs.empty())
        inner += fmt::format(", worst spec {:.4f} (<= 1)",
                             *std::max_element(r.specs.begin(), r.specs.end()));
      fmt::print(progress_,
                 "ars-tune iter {:3d}: cost {:.5e} ({:+.1f}% vs start), min slack of "
                 "(38) {:.3f} (margin {:.3g}){}, {} evaluations, {:.1f} s{}:{}\n",
                 r.iteration, r.cost, 100 * (r.cost / f0_ - 1), min_slack, p_.constraints.margin,
                 inner, r.cost_evaluations, r.wall,
                 mode == Ipopt::RestorationPhaseMode ? " (restoration)" : "", gains);
      std::fflush(progress_);
    }
    if (!result_.wall_stop.empty()) return false;  // said when the deadline refused a point
    if (mode == Ipopt::RestorationPhaseMode && spec_rows_ == 0) {
      // Every iterate is feasible for the bound constraints; a restoration phase means the line
      // search failed, i.e. the step reached the finite differences' noise floor.
      if (progress_)
        fmt::print(
            progress_,
            "ars-tune: stopping: Ipopt entered its restoration phase (the line "
            "search failed at the finite differences' noise floor); keeping the best point\n");
      return false;
    }
    best_history_.push_back(best_cost_);
    const size_t window = static_cast<size_t>(p_.ipopt.plateau_iter);
    if (window > 0 && best_history_.size() > window) {
      const double before = best_history_[best_history_.size() - 1 - window];
      if (std::isfinite(best_cost_) && before - best_cost_ <= p_.ipopt.plateau_tol * best_cost_) {
        if (progress_)
          fmt::print(progress_,
                     "ars-tune: stopping: the best cost holding (38) improved by {:.3g}% "
                     "over the last {} iterations (plateau_tol {:.3g}%)\n",
                     100 * (before - best_cost_) / best_cost_, window, 100 * p_.ipopt.plateau_tol);
        return false;
      }
    }
    if (r.wall > p_.ipopt.max_wall_time) {
      result_.wall_stop = "between iterations";
      if (progress_)
        fmt::print(progress_,
                   "ars-tune: stopping at {:.0f} s, past ipopt.max_wall_time = {:.0f} s\n", r.wall,
                   p_.ipopt.max_wall_time);
      return false;
    }
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn status, Ipopt::Index n, const Ipopt::Number* x,
                         const Ipopt::Number* z_L, const Ipopt::Number* z_U, Ipopt::Index m,
                         const Ipopt::Number* g, const Ipopt::Number* lambda,
                         Ipopt::Number obj_value, const Ipopt::IpoptData* ip_data,
                         Ipopt::IpoptCalculatedQuantities* ip_cq) override {
    // Multipliers and KKT error of the final point, for the report (in Ipopt's scaling: the
    // objective is scaled by 1 / J(start)).
    result_.final_x.assign(x, x + n);
    if (z_L) result_.z_lower.assign(z_L, z_L + n);
    if (z_U) result_.z_upper.assign(z_U, z_U + n);
    if (g) result_.g.assign(g, g + m);
    if (lambda) result_.lambda.assign(lambda, lambda + m);
    std::vector<Ipopt::Number> xl(static_cast<size_t>(n)), xu(static_cast<size_t>(n)),
        gl(static_cast<size_t>(m)), gu(static_cast<size_t>(m));
    get_bounds_info(n, xl.data(), xu.data(), m, gl.data(), gu.data());
    result_.g_upper.assign(gu.begin(), gu.end());
    result_.constraint_names = constraint_names();
    // A solve that stops on an evaluation error at its starting point has no multipliers yet:
    // Ipopt's error computation would read null vectors (it crashed so). Its KKT error stays NaN.
    result_.kkt_error = result_.kkt_error_unscaled = std::nan("");
    if (ip_cq && ip_data && IsValid(ip_data->curr()) &&
        !(status == Ipopt::INVALID_NUMBER_DETECTED && ip_data->iter_count() == 0)) {
      result_.kkt_error = ip_cq->curr_nlp_error();
      result_.kkt_error_unscaled = ip_cq->unscaled_curr_nlp_error();
    }
    result_.gains = gains_at(p_.variables, base_, x);
    // Past max_wall_time Ipopt's obj_value may be of a point the tuner refused (none of its
    // costs): NaN then, and solve() falls back to the best point evaluated or the start.
    result_.cost = cached(n, x) ? cache_f_ : result_.wall_stop.empty() ? obj_value : std::nan("");
    final_x_.assign(x, x + n);
  }

  const std::vector<double>& final_x() const { return final_x_; }
  /// One name per constraint row.
  std::vector<std::string> constraint_names() const {
    std::vector<std::string> names;
    for (int f : forms_) names.push_back(StabilityConstraints::name(f));
    if (inner_rows_ > 0)
      for (size_t c = 0; c < p_.inner.cases.size(); ++c)
        for (int j = 0; j < p_.inner.rows_per_case(); ++j)
          names.push_back(fmt::format("inner case {} |lambda_{}| <= 1", c + 1, j + 1));
    for (int j = 0; j < spec_rows_; ++j)
      names.push_back("spec " + p_.spec_names[static_cast<size_t>(j)] + " <= 1");
    return names;
  }
  long evaluations() const { return evaluations_; }
  double seconds() const {
    if (p_.clock) return p_.clock();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::vector<int> jac_columns(int form) const {
    // 38a depends on alpha1; 38b and the condensed form on k1, alpha1, k2.
    std::vector<int> cols;
    for (int o = 0; o < 3; ++o) {
      const bool depends = form == 0 ? o == 1 : true;
      if (depends && outer_[o] >= 0) cols.push_back(outer_[o]);
    }
    return cols;
  }
  std::vector<std::vector<double>> evaluate(const std::vector<GainSet>& batch) {
    evaluations_ += static_cast<long>(batch.size());
    if (p_.evaluate) return p_.evaluate(batch);
    std::vector<std::vector<double>> out;
    for (double c : p_.cost(batch)) out.push_back({c});
    return out;
  }
  static bool finite(const std::vector<double>& v) {
    for (double d : v)
      if (!std::isfinite(d)) return false;
    return !v.empty();
  }
  bool cached(Ipopt::Index n, const Ipopt::Number* x) const {
    return have_cache_ && std::equal(x, x + n, cache_x_.begin(), cache_x_.end());
  }
  void remember(Ipopt::Index n, const Ipopt::Number* x, const std::vector<double>& v) {
    cache_x_.assign(x, x + n), cache_v_ = v, cache_f_ = v.front(), have_cache_ = true;
    // The best point evaluated so far that holds every constraint.
    const GainSet g = gains_at(p_.variables, base_, x);
    if (finite(v) && cache_f_ < best_cost_ &&
        feasible(p_, g, std::vector<double>(v.begin() + 1, v.end())))
      best_cost_ = cache_f_, best_gains_ = g, best_specs_.assign(v.begin() + 1, v.end());
  }
  // Ipopt checks max_wall_time only between iterations (intermediate_callback), so a failing
  // line search could run past it for many trial points. Past the deadline every point not yet
  // evaluated is refused: an evaluation error, which makes Ipopt cut its step back without a
  // simulation until its line search gives up (Invalid_Number_Detected), or the next
  // intermediate_callback stops it. The result is the best evaluated point that holds every
  // constraint.
  bool out_of_time(const char* where) {
    const double now = seconds();
    if (!(now > p_.ipopt.max_wall_time)) return false;
    if (result_.wall_stop.empty()) {
      result_.wall_stop = result_.history.empty() ? "before the first iteration" : where;
      if (progress_)
        fmt::print(progress_,
                   "ars-tune: stopping at {:.0f} s, past ipopt.max_wall_time = {:.0f} s, {} (every "
                   "further point is refused; the result is the best feasible point evaluated)\n",
                   now, p_.ipopt.max_wall_time, result_.wall_stop);
    }
    return true;
  }
  double cost_at(Ipopt::Index n, const Ipopt::Number* x) {
    if (!cached(n, x)) {
      if (out_of_time("inside a line search")) return std::nan("");
      // A point Ipopt asked for through eval_f or eval_g: a trial point (or the start).
      remember(n, x, evaluate({gains_at(p_.variables, base_, x)})[0]);
      ++result_.trial_points, result_.trial_diverged += !std::isfinite(cache_f_);
    }
    return cache_f_;
  }

 public:
  /// The best evaluated point that holds (38) with the margin (cost +inf when none).
  double best_cost() const { return best_cost_; }
  const GainSet& best_gains() const { return best_gains_; }
  const std::vector<double>& best_specs() const { return best_specs_; }
  bool has_specs() const { return spec_rows_ > 0; }
  /// A point evaluated outside Ipopt's iterations (kept when it holds (38) with the margin).
  void offer_best(const GainSet& g, double cost) {
    if (std::isfinite(cost) && cost < best_cost_ && feasible(p_, g))
      best_cost_ = cost, best_gains_ = g;
  }

 private:
  const TuningProblem& p_;
  std::vector<int> forms_;
  std::array<int, 3> outer_;
  std::vector<int> inner_vars_;
  int inner_rows_ = 0;
  int spec_rows_ = 0;
  TuningResult& result_;
  std::FILE* progress_;
  double f0_;
  std::chrono::steady_clock::time_point start_;
  GainSet base_;
  std::vector<double> cache_x_, final_x_;
  double cache_f_ = std::nan("");
  double best_cost_ = std::numeric_limits<double>::infinity();
  std::vector<double> best_history_;
  std::vector<double> grad_x_, grad_, spec_jac_, cache_v_, best_specs_;
  bool grad_ok_ = false;
  GainSet best_gains_;
  bool have_cache_ = false;
  long evaluations_ = 0;
};

}  // namespace

double inner_log_derivative(const GainVariable& v, const SpectralRadius& row, const GainSet& g) {
  // d/dlog(gain) = gain d/dgain; a scale s of entries j moves each by K_j (dK_j / dlog s = K_j).
  double d = 0;
  for (int j = v.index; j <= (v.group() ? v.last : v.index); ++j)
    d += v.kind == GainVariable::Kind::K_r ? row.d_K(j) * g.inner.K_r(j)
                                           : row.d_alpha(j) * g.inner.alpha_r(j);
  return d;
}

bool inner_constrained(const TuningProblem& p) {
  return !p.inner.cases.empty() && !inner_positions(p.variables).empty();
}

bool feasible(const TuningProblem& p, const runtime::Gains& g) {
  return p.constraints.hold(g.outer) && (!inner_constrained(p) || p.inner.hold(g.inner));
}

bool feasible(const TuningProblem& p, const runtime::Gains& g, const std::vector<double>& specs) {
  for (double s : specs)
    if (!(s <= 1)) return false;
  return feasible(p, g);
}

std::vector<int> active_forms(const std::vector<GainVariable>& variables) {
  const std::array<int, 3> pos = outer_positions(variables);
  std::vector<int> forms;
  if (pos[1] >= 0) forms.push_back(0);
  if (pos[0] >= 0 || pos[1] >= 0 || pos[2] >= 0) forms.push_back(1), forms.push_back(2);
  return forms;
}

std::string infeasibility(const TuningProblem& p) {
  // Every form increases with k1, alpha1, k2 (> 0): the smallest gains the bounds allow are the
  // most favourable point; if a form fails there it fails everywhere.
  GainSet best = p.start;
  for (const GainVariable& v : p.variables) v.set(best, v.lower);
  const StabilityConstraints& c = p.constraints;
  const auto values = c.values(best.outer);
  const double combo = gain_combination(best.outer);
  const std::string at = fmt::format("k1 = {:.6g}, alpha1 = {:.6g}, k2 = {:.6g}", best.outer.k1,
                                     best.outer.alpha1, best.outer.k2);
  for (int i = 0; i < StabilityConstraints::kCount; ++i) {
    if (values[i] <= 1 - c.margin) continue;
    const std::string what =
        i == 0   ? fmt::format("alpha1 = {:.6g} > its limit (1 - margin) / beta = {:.6g}",
                               best.outer.alpha1, c.limit_a())
        : i == 1 ? fmt::format("k1(k1+k2)+alpha1 = {:.6g} > its limit (1 - margin) / beta = {:.6g}",
                               combo, c.limit_b())
                 : fmt::format("k1(k1+k2)+alpha1 = {:.6g} > its limit (1 - margin) 2 k g = {:.6g}",
                               combo, c.limit_condensed());
    return fmt::format(
        "stability form {} cannot be met with margin {:.3g}: at the smallest gains "
        "the bounds allow ({}) the form's value is {:.6g} > 1 - margin = {:.6g}, "
        "i.e. {} (beta = (1/u)|B12 A^+| = {:.6g} s^2, k = {:.6g} 1/m); lower the "
        "bounds of vary.k1/k2/alpha1 or the margin",
        StabilityConstraints::name(i), c.margin, at, values[i], 1 - c.margin, what, c.beta, c.k);
  }
  return {};
}

TuningResult solve(const TuningProblem& p, std::FILE* progress) {
  if (p.variables.empty()) throw std::invalid_argument("solve: expected at least one gain to vary");
  if (std::string m = infeasibility(p); !m.empty()) throw InfeasibleError(m);
  const auto start = std::chrono::steady_clock::now();

  // The starting cost scales the objective to 1 for Ipopt.
  TuningResult result;
  const GainSet g0 = clipped_start(p);
  if (p.evaluate) {
    const std::vector<double> v = p.evaluate({g0})[0];
    result.start_cost = v.front();
    result.start_specs.assign(v.begin() + 1, v.end());
  } else {
    result.start_cost = p.cost({g0})[0];
  }
  if (!std::isfinite(result.start_cost) || result.start_cost <= 0)
    throw std::runtime_error(
        fmt::format("solve: the starting gains give no usable cost ({}): a "
                    "training run diverged or tracks perfectly",
                    result.start_cost));

  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  Ipopt::SmartPtr<Ipopt::OptionsList> o = app->Options();
  o->SetStringValue("hessian_approximation", "limited-memory");
  o->SetIntegerValue("limited_memory_max_history", p.ipopt.limited_memory_max_history);
  o->SetIntegerValue("max_iter", p.ipopt.max_iter);
  o->SetNumericValue("tol", p.ipopt.tol);
  o->SetNumericValue("acceptable_tol", p.ipopt.acceptable_tol);
  o->SetIntegerValue("acceptable_iter", p.ipopt.acceptable_iter);
  o->SetNumericValue("acceptable_obj_change_tol", p.ipopt.acceptable_obj_change_tol);
  o->SetNumericValue("constr_viol_tol", 1e-8);
  o->SetNumericValue("obj_scaling_factor", 1 / result.start_cost);
  o->SetStringValue("mu_strategy", "adaptive");
  o->SetNumericValue("mu_init", p.ipopt.mu_init);
  o->SetNumericValue("bound_push", p.ipopt.bound_push);
  o->SetNumericValue("bound_frac", p.ipopt.bound_push);
  o->SetIntegerValue("print_level", p.ipopt.print_level);
  o->SetStringValue("sb", "yes");  // no Ipopt banner
  if (app->Initialize() != Ipopt::Solve_Succeeded)
    throw std::runtime_error("solve: Ipopt failed to initialise");

  Ipopt::SmartPtr<TuningTnlp> tnlp = new TuningTnlp(p, result, progress, result.start_cost);
  const Ipopt::ApplicationReturnStatus status =
      app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(tnlp)));
  result.status = status_text(status);
  result.converged =
      status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level;
  result.iterations = result.history.empty() ? 0 : result.history.back().iteration;
  result.cost_evaluations = tnlp->evaluations() + 1;
  if (tnlp->final_x().empty()) result.gains = g0, result.cost = result.start_cost;
  // Stopped by max_wall_time: Ipopt's final objective value may be none the tuner computed (it
  // refused the points), so the result is the best evaluated point that holds the constraints.
  if (!result.wall_stop.empty() && !tnlp->has_specs() && std::isfinite(tnlp->best_cost()))
    result.gains = tnlp->best_gains(), result.cost = tnlp->best_cost();
  // Ipopt's last iterate may break the margin slightly (an interior-point method is feasible
  // only at convergence). Then the point where the segment from the best feasible point to it
  // crosses the margin (bisection in log(gain) on the analytic constraints) is evaluated too.
  // (When Ipopt is stopped between iterations it may not report a final point: the last
  // iterate seen by intermediate_callback stands in.)
  const GainSet last = !tnlp->final_x().empty()  ? result.gains
                       : !result.history.empty() ? result.history.back().gains
                                                 : g0;
  if (!tnlp->has_specs() && !feasible(p, last) && std::isfinite(tnlp->best_cost())) {
    const GainSet a = tnlp->best_gains();
    auto blend = [&](double t) {
      GainSet g = a;
      for (const GainVariable& v : p.variables)
        v.set(g, std::exp((1 - t) * std::log(v.get(a)) + t * std::log(v.get(last))));
      return g;
    };
    double lo = 0, hi = 1;
    for (int i = 0; i < 60; ++i) {
      const double mid = 0.5 * (lo + hi);
      (feasible(p, blend(mid)) ? lo : hi) = mid;
    }
    if (lo > 0) {
      const GainSet g = blend(lo);
      const double c = p.cost({g})[0];
      ++result.cost_evaluations;
      if (progress)
        fmt::print(progress,
                   "ars-tune: the last iterate breaks a constraint ((38) with its margin, or "
                   "the inner loop's rho <= 1); on the boundary between it and the best feasible "
                   "point (t = {:.4f}) the cost is {:.6e} (best "
                   "feasible so far {:.6e})\n",
                   lo, c, tnlp->best_cost());
      tnlp->offer_best(g, c);
    }
  }
  if (tnlp->has_specs()) {
    // With specifications: Ipopt's final point when it converged there and holds every
    // constraint, else the best evaluated point that does; when none did, the final point, and
    // the specification it breaks most is named.
    const std::vector<double> at_final =
        !tnlp->final_x().empty() ? p.evaluate({result.gains})[0] : std::vector<double>{};
    const std::vector<double> final_specs =
        at_final.empty() ? std::vector<double>{}
                         : std::vector<double>(at_final.begin() + 1, at_final.end());
    if (!at_final.empty()) result.cost = at_final.front();
    const bool final_ok = !at_final.empty() && std::isfinite(at_final.front()) &&
                          feasible(p, result.gains, final_specs);
    if (final_ok && (result.converged || !(tnlp->best_cost() < result.cost))) {
      result.specs = final_specs;
    } else if (std::isfinite(tnlp->best_cost())) {
      result.gains = tnlp->best_gains(), result.cost = tnlp->best_cost();
      result.specs = tnlp->best_specs();
    } else {
      if (at_final.empty()) result.gains = g0, result.cost = result.start_cost;
      result.specs = at_final.empty() ? result.start_specs : final_specs;
      size_t worst = 0;
      for (size_t i = 1; i < result.specs.size(); ++i)
        if (!(result.specs[i] <= result.specs[worst])) worst = i;
      const double v = result.specs.empty() ? std::nan("") : result.specs[worst];
      const bool spec_breaks = !(v <= 1);
      result.unmet =
          spec_breaks
              ? fmt::format(
                    "specification '{}' cannot be met: no point Ipopt evaluated holds it (at the "
                    "result its KS envelope is {:.4g} > 1; at the start {:.4g}); Ipopt {}",
                    p.spec_names[worst], v,
                    worst < result.start_specs.size() ? result.start_specs[worst] : std::nan(""),
                    result.status)
              : fmt::format(
                    "no point Ipopt evaluated holds every constraint ((38) with its margin, the "
                    "inner loop's rho <= 1 and the specifications); Ipopt {}",
                    result.status);
    }
  } else if (tnlp->best_cost() < result.cost || !std::isfinite(result.cost) ||
             !feasible(p, result.gains)) {
    // The result is the best evaluated point that holds (38) with the margin (the final
    // iterate unless Ipopt stopped after a worse trial point).
    if (std::isfinite(tnlp->best_cost()))
      result.gains = tnlp->best_gains(), result.cost = tnlp->best_cost();
    else if (!std::isfinite(result.cost))  // nothing Ipopt evaluated holds: the start
      result.gains = g0, result.cost = result.start_cost;
  }
  // Never a point that breaks the margin when the start holds it.
  if (!tnlp->has_specs() && !feasible(p, result.gains) && feasible(p, g0))
    result.gains = g0, result.cost = result.start_cost;
  result.slacks = p.constraints.slacks(result.gains.outer);
  result.inner_rho = inner_constrained(p) ? p.inner.worst(result.gains.inner) : 0;
  result.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (status == Ipopt::Infeasible_Problem_Detected && result.unmet.empty() &&
      !(tnlp->has_specs() && feasible(p, result.gains, result.specs))) {
    if (inner_constrained(p) && result.inner_rho > 1)
      throw InfeasibleError(fmt::format(
          "Ipopt: {}: the inner loop's sampled stability rho <= 1 (gain margin {:.3g}) cannot be "
          "met within the bounds of K_r and alpha_r (rho {:.6g} at the last iterate)",
          result.status, p.inner.margin, result.inner_rho));
    int worst = 0;
    for (int i = 1; i < StabilityConstraints::kCount; ++i)
      if (result.slacks[i] < result.slacks[worst]) worst = i;
    throw InfeasibleError(
        fmt::format("Ipopt: {}: stability form {} cannot be met with margin "
                    "{:.3g} (slack {:.4g} at the last iterate)",
                    result.status, StabilityConstraints::name(worst), p.constraints.margin,
                    result.slacks[worst]));
  }
  return result;
}

}  // namespace ars::tune

// The Ipopt problem through the TNLP with analytic objectives: an interior optimum is found, an
// optimum on the stability bound ends on the bound (feasible side), and a job whose bounds
// contradict (38) fails with a message naming the form.
#include "sim/tune/tnlp.hpp"

#include "sim/tune/job.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <memory>
#include <utility>
#include <vector>

using namespace ars::tune;
using Catch::Matchers::Contains;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

// A job file's text around `vary` and `margin`, on the shipped Fig. 3 scenario (not simulated:
// the objectives below are analytic).
std::string job_text(const std::string& vary, double margin) {
  return "name: t\n"
         "scenarios: [" ARS_SOURCE_DIR
         "/scenarios/fig3_velocity_robust.yaml]\n"
         "training: {seeds: [1]}\n"
         "held_out: {seeds: [2]}\n"
         "vary: " +
         vary + "\n" + "stability: {margin: " + std::to_string(margin) +
         "}\n"
         "ipopt: {print_level: 0, max_iter: 200, tol: 1e-8, acceptable_tol: 1e-8}\n"
         "gradient: {scheme: central, step: 1e-5, threads: 1}\n";
}

TuningProblem problem_of(const Job& job, double beta, double k, BatchCost cost) {
  TuningProblem p;
  p.variables = job.variables;
  p.start = job.start;
  p.constraints = {beta, k, 9.81, job.margin};
  p.cost = std::move(cost);
  p.gradient = job.gradient;
  p.ipopt = job.ipopt;
  return p;
}

// Applies f to each candidate.
template <class F>
BatchCost each(F f) {
  return [f](const std::vector<ars::tune::GainSet>& c) {
    std::vector<double> out;
    for (const auto& g : c) out.push_back(f(g));
    return out;
  };
}

}  // namespace

TEST_CASE("Ipopt finds a known interior optimum through the TNLP", "[tnlp]") {
  // J = 1 + (k1 - 4)^2 + (k2 - 12)^2 / 4 + (alpha2 - 2)^2, minimum 1 at (4, 12, 2); the bound
  // (beta = 1e-4: k1(k1+k2)+alpha1 <= 9000) is far from it. Central differences of a quadratic
  // are exact up to round-off, so Ipopt reaches tol 1e-8: 1e-5 relative on the gains is loose.
  const Job job =
      parse_job(job_text("{k1: [0.5, 20], k2: [1, 100], alpha2: [0.1, 50]}", 0.1), "t.yaml");
  const TuningProblem p = problem_of(job, 1e-4, 100, each([](const ars::runtime::Gains& g) {
                                       return 1 + std::pow(g.outer.k1 - 4, 2) +
                                              std::pow(g.outer.k2 - 12, 2) / 4 +
                                              std::pow(g.outer.alpha2 - 2, 2);
                                     }));
  const TuningResult r = solve(p, nullptr);
  CHECK(r.converged);
  CHECK_THAT(r.gains.outer.k1, WithinRel(4.0, 1e-5));
  CHECK_THAT(r.gains.outer.k2, WithinRel(12.0, 1e-5));
  CHECK_THAT(r.gains.outer.alpha2, WithinRel(2.0, 1e-5));
  CHECK_THAT(r.cost, WithinAbs(1.0, 1e-9));
  CHECK(r.gains.outer.alpha1 == 5);  // not varied: the scenario's (the paper's) value
  // Start cost at the paper's gains (3, 10, 5): 1 + 1 + 1 + 9 = 12.
  CHECK_THAT(r.start_cost, WithinRel(12.0, 1e-12));
  CHECK_FALSE(r.history.empty());
}

TEST_CASE("a job whose optimum sits on the bound (38) ends on the bound", "[tnlp]") {
  // J = 1 / k1 improves monotonically with k1, whose box allows up to 30; (38b) with
  // beta = 1/500 and margin 0.1 caps k1 (k1 + 10) + 5 <= 450, i.e.
  // k1 <= (-10 + sqrt(100 + 4 * 445)) / 2 = 16.680..., below the box's 30.
  const Job job = parse_job(job_text("{k1: [0.5, 30]}", 0.1), "t.yaml");
  const TuningProblem p = problem_of(
      job, 1.0 / 500, 100, each([](const ars::runtime::Gains& g) { return 1 / g.outer.k1; }));
  const TuningResult r = solve(p, nullptr);
  CHECK(r.converged);
  const double k1_max = (-10 + std::sqrt(100 + 4 * 445.0)) / 2;
  // On the bound to Ipopt's tolerance (the guard of 1e-7 keeps it on the feasible side).
  CHECK_THAT(r.gains.outer.k1, WithinRel(k1_max, 1e-6));
  CHECK(r.gains.outer.k1 <= k1_max);
  CHECK_THAT(r.slacks[1], WithinAbs(0.1, 1e-6));
  CHECK(r.slacks[1] >= 0.1);
  CHECK(p.constraints.hold(r.gains.outer));
}

TEST_CASE("bounds that contradict (38) end with a report naming the form", "[tnlp]") {
  // k1 >= 20: k1 (k1 + 10) + 5 >= 605 > (1 - 0.1) * 500 = 450, whatever the optimiser does.
  const Job job = parse_job(job_text("{k1: [20, 30], k2: [5, 20]}", 0.1), "t.yaml");
  const TuningProblem p = problem_of(
      job, 1.0 / 500, 100, each([](const ars::runtime::Gains& g) { return 1 / g.outer.k1; }));
  const std::string m = infeasibility(p);
  CHECK_THAT(m, Contains("stability form 38b: [k1(k1+k2)+alpha1] (1/u)|B12 A^+| < 1 cannot be met "
                         "with margin 0.1"));
  CHECK_THAT(m, Contains("k1 = 20, alpha1 = 5, k2 = 5"));
  CHECK_THAT(m, Contains("k1(k1+k2)+alpha1 = 505 > its limit (1 - margin) / beta = 450"));
  CHECK_THROWS_AS(solve(p, nullptr), InfeasibleError);
  // The condensed form alone (beta small, k small): named as such.
  const TuningProblem q = problem_of(job, 1e-5, 10, p.cost);
  CHECK_THAT(infeasibility(q), Contains("stability form condensed: 0 < k1(k1+k2)+alpha1 < 2 k g"));
}

TEST_CASE("a diverging trial point is an evaluation error, not a result", "[tnlp]") {
  // J = 1 / k1 but every k1 > 8 "diverges" (NaN): Ipopt cuts its steps back and ends below 8,
  // close to it.
  const Job job = parse_job(job_text("{k1: [0.5, 30]}", 0.1), "t.yaml");
  TuningProblem p = problem_of(job, 1e-5, 1e5, each([](const ars::runtime::Gains& g) {
                                 return g.outer.k1 > 8 ? std::nan("") : 1 / g.outer.k1;
                               }));
  p.ipopt.max_iter = 60;
  const TuningResult r = solve(p, nullptr);
  CHECK(r.gains.outer.k1 <= 8);
  CHECK(r.gains.outer.k1 > 6);
  CHECK(std::isfinite(r.cost));
  // The report's counts: some trial points diverged, and none counts as a result.
  CHECK(r.trial_diverged >= 1);
  CHECK(r.trial_diverged < r.trial_points);
  CHECK(r.stencil_points > 0);
}

TEST_CASE("an optimum on the inner loop's sampled stability ends on rho = 1", "[tnlp][inner]") {
  // J = sum_j 1 / K_r[j] over two joints improves with stiffer joint loops, whose box allows up
  // to 5000; one inner-loop case with M = 1.6 I (the model 1.6 times too heavy) and gain margin
  // 0.25 caps them: per channel rho = 1 where dt 2 K = 2 + dt^2 2 alpha / 2 (Jury, scalar
  // m = 1.6 x 1.25 = 2), i.e. K = (2 + dt^2 alpha) / (2 dt) with the paper's alpha = 2500.
  const Job job =
      parse_job(job_text("{\"K_r[3]\": [100, 5000], \"K_r[4]\": [100, 5000]}", 0.1), "t.yaml");
  TuningProblem p = problem_of(job, 1e-4, 100, each([](const ars::runtime::Gains& g) {
                                 return 1 / g.inner.K_r(3) + 1 / g.inner.K_r(4);
                               }));
  InnerCase c;
  c.M = 1.6 * Eigen::MatrixXd::Identity(8, 8);
  p.inner.cases = {c};
  p.inner.dt = 1e-3;
  p.inner.margin = 0.25;
  REQUIRE(inner_constrained(p));
  const TuningResult r = solve(p, nullptr);
  CHECK(r.converged);
  const double K_max = (2 + 1e-6 * 2500) / (2 * 1e-3);
  CHECK_THAT(r.gains.inner.K_r(3), WithinRel(K_max, 1e-5));
  CHECK_THAT(r.gains.inner.K_r(4), WithinRel(K_max, 1e-5));
  CHECK(r.inner_rho <= 1);
  CHECK_THAT(r.inner_rho, WithinAbs(1, 1e-6));
  CHECK(feasible(p, r.gains));
  // What the report shows: Ipopt's KKT error at the end, and the active rows with positive
  // multipliers (the two joints' fast poles at -1; cost decreasing in K_r pushes on them).
  CHECK(r.kkt_error <= 1e-8);
  REQUIRE(r.lambda.size() == r.constraint_names.size());
  int active = 0;
  for (size_t j = 0; j < r.lambda.size(); ++j)
    if (r.g_upper[j] - r.g[j] < 1e-6) {
      ++active;
      CHECK(r.lambda[j] > 0);
      CHECK_THAT(r.constraint_names[j], Contains("inner case 1"));
    }
  CHECK(active == 2);
  // Neither variable sits at its bound (100 and 5000 are far from 1001.25).
  for (size_t i = 0; i < r.final_x.size(); ++i) {
    CHECK(r.final_x[i] > std::log(100.0) + 0.1);
    CHECK(r.final_x[i] < std::log(5000.0) - 0.1);
  }
}

TEST_CASE("max_wall_time inside a line search ends at once with the best feasible point",
          "[tnlp][wall]") {
  // J = 1 / k1, every k1 > 8 "diverges" (NaN), as in the test above. The clock is injected: it
  // stands still until one chosen evaluation, which "takes" 1e6 s, far past max_wall_time =
  // 100 s. No candidate may be evaluated after that, and the result is the best point evaluated
  // before it (the largest k1 below 8 among the trial points: J decreases). A diverged trial
  // point is always followed by a shorter step of the same line search, so a deadline that
  // falls there falls inside a line search.
  const Job job = parse_job(job_text("{k1: [0.5, 30]}", 0.1), "t.yaml");
  struct Evaluation {
    double k1, cost, clock;
    size_t batch;
  };
  auto run = [&](bool jump_on_diverged_trial) {
    auto now = std::make_shared<double>(0);
    auto seen = std::make_shared<std::vector<Evaluation>>();
    auto moved = std::make_shared<bool>(false);  // a finite trial point beyond the start
    TuningProblem p = problem_of(job, 1e-5, 1e5, [=](const std::vector<GainSet>& batch) {
      std::vector<double> out;
      for (const GainSet& g : batch) {
        const double c = g.outer.k1 > 8 ? std::nan("") : 1 / g.outer.k1;
        seen->push_back({g.outer.k1, c, *now, batch.size()});
        out.push_back(c);
      }
      // The first diverged trial point (a batch of one) once the solve has moved from the
      // start, or the first gradient stencil (a batch of more).
      const bool trial = batch.size() == 1;
      if (jump_on_diverged_trial ? trial && *moved && std::isnan(out[0]) : !trial) *now = 1e6;
      if (trial && std::isfinite(out[0]) && batch[0].outer.k1 > 3.001) *moved = true;
      return out;
    });
    p.ipopt.max_iter = 60;
    p.ipopt.max_wall_time = 100;
    p.clock = [now] { return *now; };
    const TuningResult r = solve(p, nullptr);
    return std::make_pair(r, *seen);
  };

  SECTION("the deadline passes at a diverged trial point: the line search is cut off") {
    const auto [r, seen] = run(true);
    CHECK(r.wall_stop == "inside a line search");
    // Ipopt 3.11's end when every shorter step is an evaluation error too.
    CHECK(r.status == "Invalid_Number_Detected");
    CHECK_FALSE(r.converged);
    // Nothing evaluated after the deadline: the trial points Ipopt asked for after it were
    // refused (no further diverged trial is counted).
    for (const Evaluation& e : seen) CHECK(e.clock == 0);
    CHECK(r.trial_diverged >= 1);
    // The best feasible point evaluated: the largest finite k1 among the single evaluations.
    double best = 0;
    for (const Evaluation& e : seen)
      if (e.batch == 1 && std::isfinite(e.cost)) best = std::max(best, e.k1);
    REQUIRE(best > 3);  // it moved from the start (k1 = 3) before the deadline
    CHECK(r.gains.outer.k1 == best);
    CHECK(r.cost == 1 / best);
    CHECK(*std::min_element(r.slacks.begin(), r.slacks.end()) >= 0.1);  // (38) with the margin
  }
  SECTION("the deadline passes at a gradient: Ipopt stops between iterations") {
    const auto [r, seen] = run(false);
    CHECK(r.wall_stop == "between iterations");
    CHECK(r.status == "User_Requested_Stop");
    for (const Evaluation& e : seen) CHECK(e.clock == 0);
    // Stopped at iteration 0: the result is the start.
    CHECK(r.iterations == 0);
    CHECK_THAT(r.gains.outer.k1, WithinRel(3.0, 1e-12));
  }
  SECTION("without the jump the job is not stopped by the clock") {
    // The same problem with max_wall_time never reached: no wall stop, and k1 ends near 8.
    const Job j = parse_job(job_text("{k1: [0.5, 30]}", 0.1), "t.yaml");
    TuningProblem p = problem_of(j, 1e-5, 1e5, [](const std::vector<GainSet>& batch) {
      std::vector<double> out;
      for (const GainSet& g : batch) out.push_back(g.outer.k1 > 8 ? std::nan("") : 1 / g.outer.k1);
      return out;
    });
    p.ipopt.max_iter = 60;
    p.ipopt.max_wall_time = 100;
    p.clock = [] { return 0.0; };
    const TuningResult r = solve(p, nullptr);
    CHECK(r.wall_stop.empty());
    CHECK(r.gains.outer.k1 > 6);
  }
}

TEST_CASE("an evaluation error at Ipopt's first point ends the solve with the start, no KKT error",
          "[tnlp][wall]") {
  // Ipopt stops with Invalid_Number_Detected before its first iteration, and finalize_solution
  // has no multipliers to compute a KKT error from (reading Ipopt's error then crashed). The
  // result is the start, its cost the one solve() evaluated, the KKT error NaN (not reported).
  const Job job = parse_job(job_text("{k1: [0.5, 30], k2: [1, 100]}", 0.1), "t.yaml");
  auto check = [](const TuningResult& r) {
    CHECK(r.status == "Invalid_Number_Detected");
    CHECK_FALSE(r.converged);
    CHECK(r.iterations == 0);
    CHECK(std::isnan(r.kkt_error));
    CHECK(std::isnan(r.kkt_error_unscaled));
    CHECK_THAT(r.gains.outer.k1, WithinRel(3.0, 1e-12));  // the scenario's start
    CHECK_THAT(r.gains.outer.k2, WithinRel(10.0, 1e-12));
    CHECK_THAT(r.cost, WithinRel(1.0 / 3, 1e-12));
  };
  SECTION("every run of the start's gradient diverges") {
    // Only the start itself (k1 = 3, k2 = 10) has a cost: every point of the central stencil
    // diverges, so the gradient at Ipopt's first point is an evaluation error.
    TuningProblem p =
        problem_of(job, 1e-5, 1e5, each([](const ars::runtime::Gains& g) {
                     return g.outer.k1 == 3 && g.outer.k2 == 10 ? 1 / g.outer.k1 : std::nan("");
                   }));
    const TuningResult r = solve(p, nullptr);
    check(r);
    CHECK(r.trial_diverged == 0);
    CHECK(r.stencil_diverged == 4);  // k1 +- h, k2 +- h
  }
  SECTION("max_wall_time passes before Ipopt's first point (a round with no time left)") {
    auto now = std::make_shared<double>(0);
    TuningProblem p = problem_of(job, 1e-5, 1e5, [now](const std::vector<GainSet>& batch) {
      *now = 1e6;  // the starting cost "takes" past the deadline
      std::vector<double> out;
      for (const GainSet& g : batch) out.push_back(1 / g.outer.k1);
      return out;
    });
    p.ipopt.max_wall_time = 100;
    p.clock = [now] { return *now; };
    const TuningResult r = solve(p, nullptr);
    check(r);
    CHECK(r.wall_stop == "before the first iteration");
  }
}

TEST_CASE("a scale of several K_r entries has the summed exact derivative of rho",
          "[tnlp][inner]") {
  // One case with a coupled M (joints 3-7 mixed), the derivative of each of the r largest moduli
  // in log(scale) against central differences of the moduli themselves.
  const Job job =
      parse_job(job_text("{\"K_r[3:7]\": [0.2, 5], \"alpha_r[3:7]\": [0.1, 10]}", 0.1), "t.yaml");
  REQUIRE(job.variables.size() == 2);
  InnerStability in;
  InnerCase c;
  Eigen::MatrixXd A = Eigen::MatrixXd::Identity(8, 8);
  for (int i = 3; i < 8; ++i)
    for (int j = 3; j < 8; ++j) A(i, j) += 0.15 * std::sin(1.0 + i + 2.0 * j);
  c.M = 1.2 * A * A.transpose();
  in.cases = {c};
  in.dt = 1e-3;
  in.margin = 0.1;
  GainSet g = job.start;
  for (int i = 3; i < 8; ++i) g.inner.K_r(i) = 500 + 100 * i, g.inner.alpha_r(i) = 3000 + 500 * i;
  for (const GainVariable& v : job.variables) {
    const std::vector<SpectralRadius> rows = in.rows(0, g.inner, true);
    const double h = 1e-6;
    GainSet p = g, m = g;
    // Around g's own entries: the reference is g's, scaled by exp(+-h).
    GainVariable at = v;
    at.ref.clear();
    for (int i = at.index; i <= at.last; ++i)
      at.ref.push_back(at.kind == GainVariable::Kind::K_r ? g.inner.K_r(i) : g.inner.alpha_r(i));
    at.set(p, std::exp(h));
    at.set(m, std::exp(-h));
    const std::vector<SpectralRadius> rp = in.rows(0, p.inner, false),
                                      rm = in.rows(0, m.inner, false);
    REQUIRE(rows.size() == rp.size());
    for (size_t k = 0; k < rows.size(); ++k) {
      const double fd = (rp[k].rho - rm[k].rho) / (2 * h);
      INFO(v.name() << " row " << k << ": exact " << inner_log_derivative(at, rows[k], g)
                    << ", central " << fd);
      CHECK_THAT(inner_log_derivative(at, rows[k], g), WithinAbs(fd, 1e-6 * std::abs(fd) + 1e-9));
    }
  }
}

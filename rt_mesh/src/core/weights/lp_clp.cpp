// The paper's linear program (§III.C, "The RT Linear Programming Problem") and
// the robust-margin variant, solved with CLP (dual simplex, primal values
// pass, or barrier on the dual LP; see below). This is the only translation
// unit that includes CLP.
#include <coin/ClpSimplex.hpp>
#include <coin/ClpSolve.hpp>
#include <coin/CoinPackedMatrix.hpp>

#include <algorithm>
#include <cstdio>
#include <functional>
#include <iterator>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>

#include "rows.h"
#include "rt_mesh/core/weights.h"

namespace rtm {
namespace {

const double kInf = COIN_DBL_MAX;
/// lp-margin: the unscaled weights must reach CLP's optimum up to this
/// relative tolerance to count as optimal (CLP judges the scaled model).
const double kMarginTolerance = 1e-3;

struct Lp {
  std::vector<int> row_index, col_index;
  std::vector<double> element, col_lower, col_upper, objective, row_lower, row_upper;
  int columns = 0;
  bool primal = false;  ///< primal simplex instead of dual

  void add(int row, int col, double value) {
    if (value == 0) return;
    row_index.push_back(row), col_index.push_back(col), element.push_back(value);
  }
};

enum class Outcome { optimal, infeasible, failed };

/// Largest violation of the unscaled rows and column bounds by `x`.
double violation(const Lp& lp, const std::vector<double>& x) {
  std::vector<double> activity(lp.row_lower.size(), 0.0);
  for (std::size_t e = 0; e < lp.element.size(); ++e) activity[lp.row_index[e]] += lp.element[e] * x[lp.col_index[e]];
  double worst = 0;
  for (std::size_t r = 0; r < activity.size(); ++r) worst = std::max(worst, lp.row_lower[r] - activity[r]);
  for (int c = 0; c < lp.columns; ++c) {
    worst = std::max(worst, lp.col_lower[c] - x[c]);
    if (lp.col_upper[c] < kInf) worst = std::max(worst, x[c] - lp.col_upper[c]);
  }
  return worst;
}

Outcome solve(const Lp& lp, std::vector<double>& solution, std::string& why,
              std::vector<double>* row_duals = nullptr, double allowed_violation = 0) {
  CoinPackedMatrix matrix(false, lp.row_index.data(), lp.col_index.data(), lp.element.data(),
                          static_cast<CoinBigIndex>(lp.element.size()));
  // The triplet constructor sizes the matrix by the largest index seen; make
  // sure columns without entries still exist.
  matrix.setDimensions(static_cast<int>(lp.row_lower.size()), lp.columns);
  // CLP judges feasibility on the scaled model. Rows of crowded triangles
  // have coefficients up to ~1e7, and an "optimal" answer of the scaled
  // model violated such rows by more than the margin (100k-vertex Tutte
  // disk). So the unscaled answer is checked, and on violation the solve is
  // repeated with tighter tolerances and without scaling.
  struct Attempt {
    int scaling;
    double tolerance;
  };
  const Attempt attempts[] = {{1, 1e-7}, {1, 1e-10}, {0, 1e-10}};
  double worst = 0;
  for (const Attempt& at : attempts) {
    ClpSimplex model;
    model.setLogLevel(0);
    model.loadProblem(matrix, lp.col_lower.data(), lp.col_upper.data(), lp.objective.data(),
                      lp.row_lower.data(), lp.row_upper.data());
    // Geometric scaling: with CLP's default scaling the optimum can carry
    // small unscaled infeasibilities on these rows (measured, docs/DESIGN.md).
    model.scaling(at.scaling);
    model.setPrimalTolerance(at.tolerance);
    ClpSolve options;
    // The margin LP is highly degenerate (at the optimum most rows are
    // tight); CLP's dual simplex returned an "optimal" point violating rows
    // by orders of magnitude on hand_lowres, its primal simplex did not.
    options.setSolveType(lp.primal ? ClpSolve::usePrimal : ClpSolve::useDual);
    options.setPresolveType(ClpSolve::presolveOn);
    model.initialSolve(options);
    if (model.isProvenPrimalInfeasible()) return Outcome::infeasible;
    if (!model.isProvenOptimal()) {
      why = "CLP stopped with status " + std::to_string(model.status()) + " (secondary " +
            std::to_string(model.secondaryStatus()) + ")";
      return Outcome::failed;
    }
    const double* x = model.primalColumnSolution();
    solution.assign(x, x + lp.columns);
    worst = violation(lp, solution);
    if (worst <= allowed_violation) {
      if (row_duals) {
        const double* y = model.dualRowSolution();
        row_duals->assign(y, y + lp.row_lower.size());
      }
      return Outcome::optimal;
    }
  }
  char buf[160];
  std::snprintf(buf, sizeof buf, "CLP's optimum violates the unscaled rows or bounds by %.3g after %zu attempts",
                worst, std::size(attempts));
  why = buf;
  return Outcome::failed;
}

/// The paper LP (min sum x, x >= 0, rows >= row_lower) solved through its
/// dual, max b.y s.t. A^T y <= 1, y >= 0 (one row per vertex, one column per
/// edge row), by CLP's barrier with crossover; x is minus the dual's row
/// duals. Why the dual: CLP's barrier factors A D A^T over the rows, which for
/// the primal (~3n edge rows) filled to 1.5e7 entries on mountain (25.6k
/// vertices, one chart) and did not finish a single iteration in 2 minutes;
/// on the dual the factor has 2.6e6 entries and the whole solve (90 barrier
/// iterations, crossover) took 21-30 s of CPU, where the dual simplex, primal
/// simplex (also from a feasible start, values pass) and both simplex methods
/// on this dual stalled past 60 s. Only an answer that meets the unscaled
/// rows up to `allowed_violation` counts (x clamped to >= 0); anything else
/// returns false and the caller falls back to the simplex.
bool solve_paper_by_dual_barrier(const Lp& lp, std::vector<double>& solution, double allowed_violation) {
  const int m = static_cast<int>(lp.row_lower.size());
  for (int c = 0; c < lp.columns; ++c)
    if (lp.col_lower[c] != 0 || lp.col_upper[c] < kInf) return false;
  CoinPackedMatrix transposed(false, lp.col_index.data(), lp.row_index.data(), lp.element.data(),
                              static_cast<CoinBigIndex>(lp.element.size()));
  transposed.setDimensions(lp.columns, m);
  std::vector<double> y_lower(m, 0.0), y_upper(m, kInf), y_objective(m), r_lower(lp.columns, -kInf);
  for (int r = 0; r < m; ++r) y_objective[r] = -lp.row_lower[r];
  ClpSimplex model;
  model.setLogLevel(0);
  model.loadProblem(transposed, y_lower.data(), y_upper.data(), y_objective.data(), r_lower.data(),
                    lp.objective.data());
  model.scaling(1);
  ClpSolve options;
  options.setSolveType(ClpSolve::useBarrier);
  options.setPresolveType(ClpSolve::presolveOn);
  model.initialSolve(options);
  if (!model.isProvenOptimal()) return false;
  const double* dual = model.dualRowSolution();
  solution.resize(lp.columns);
  for (int c = 0; c < lp.columns; ++c) {
    solution[c] = std::max(0.0, -dual[c]);
    if (!std::isfinite(solution[c])) return false;
  }
  return violation(lp, solution) <= allowed_violation;
}

/// The paper LP: CLP's dual simplex (presolve; milliseconds on bake-sized
/// charts, 2-4 s on 100k-vertex Tutte disks of Delaunay meshes), or first the
/// barrier on the dual (above) where the simplex is known to stall: large
/// charts on which many rows are violated at w = 0, i.e. far from Delaunay
/// (mountain as one chart: 12.6 % of its rows; the random Tutte disks of
/// regular_bench: 1.1 %, where the barrier took 30 s at 100k against the
/// simplex's 3 s; the hex disks 0.03 %).
Outcome solve_paper(const Lp& lp, std::vector<double>& solution, std::string& why, double allowed_violation) {
  constexpr int kBarrierMinColumns = 5000;
  constexpr double kBarrierMinViolatedFraction = 0.05;
  if (lp.columns >= kBarrierMinColumns) {
    std::size_t violated = 0;
    for (double b : lp.row_lower) violated += b > 0;  // row at w = 0 below its margin
    if (double(violated) >= kBarrierMinViolatedFraction * double(lp.row_lower.size()) &&
        solve_paper_by_dual_barrier(lp, solution, allowed_violation))
      return Outcome::optimal;
  }
  return solve(lp, solution, why, nullptr, allowed_violation);
}

/// Smallest row value of unit weights `w`.
double min_row(const std::vector<detail::Row>& rows, const std::vector<double>& w) {
  double m = std::numeric_limits<double>::infinity();
  for (const detail::Row& r : rows) m = std::min(m, r.value(w));
  return m;
}

/// Rows are homogeneous in the heights h = |q|^2 - w and blind to constants,
/// so w(l) = |q|^2 + l (w - |q|^2) - c has every row l times larger. Takes the
/// largest l >= 0 for which a constant c keeps w(l) in [0, bound] (the range
/// of w(l) is convex in l and at most 2 < bound at l = 0 on unit points),
/// replaces w by it and returns its smallest row (computed, not predicted).
double stretch(const std::vector<Vec2>& q, const std::vector<detail::Row>& rows, double bound,
               std::vector<double>& w) {
  const std::size_t n = w.size();
  auto range = [&](double l, double* low) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (std::size_t i = 0; i < n; ++i) {
      const double a = q[i].x * q[i].x + q[i].y * q[i].y, f = a + l * (w[i] - a);
      lo = std::min(lo, f), hi = std::max(hi, f);
    }
    if (low) *low = lo;
    return hi - lo;
  };
  double l0 = 0, l1 = 1;
  while (range(l1, nullptr) <= bound && l1 < 0x1p60) l0 = l1, l1 *= 2;
  for (int it = 0; it < 100 && l1 - l0 > 1e-12 * l1; ++it) {
    const double mid = 0.5 * (l0 + l1);
    (range(mid, nullptr) <= bound ? l0 : l1) = mid;
  }
  std::vector<double> s(n);
  double low = 0;
  range(l0, &low);
  for (std::size_t i = 0; i < n; ++i) {
    const double a = q[i].x * q[i].x + q[i].y * q[i].y;
    s[i] = std::clamp(a + l0 * (w[i] - a) - low, 0.0, bound);
  }
  w = std::move(s);
  return min_row(rows, w);
}

/// The primal simplex's values pass from a feasible point `start` (all
/// columns; the last one is t), stopped after `max_seconds` (0: no limit; CLP
/// checks it only now and then). Each point CLP returns is scored by
/// `reached` (the unscaled smallest row of its clamped weights); when that
/// falls short of CLP's own t by more than kMarginTolerance (scaled optimal,
/// unscaled infeasible: seen on 10k disks), CLP cleans up from its final basis
/// and the better of the two points is kept. optimal: `solution` holds it and
/// `proven` says CLP proved the LP optimal (false after the time limit).
Outcome solve_from(const Lp& lp, const std::vector<double>& start, double max_seconds,
                   const std::function<double(const std::vector<double>&)>& reached,
                   std::vector<double>& solution, bool& proven) {
  CoinPackedMatrix matrix(false, lp.row_index.data(), lp.col_index.data(), lp.element.data(),
                          static_cast<CoinBigIndex>(lp.element.size()));
  matrix.setDimensions(static_cast<int>(lp.row_lower.size()), lp.columns);
  ClpSimplex model;
  model.setLogLevel(0);
  model.loadProblem(matrix, lp.col_lower.data(), lp.col_upper.data(), lp.objective.data(), lp.row_lower.data(),
                    lp.row_upper.data());
  model.scaling(1);
  if (max_seconds > 0) model.setMaximumSeconds(max_seconds);
  std::copy(start.begin(), start.end(), model.primalColumnSolution());
  model.primal(1);
  if (model.isProvenPrimalInfeasible() || model.isProvenDualInfeasible()) return Outcome::failed;
  auto take = [&] {
    const double* x = model.primalColumnSolution();
    std::vector<double> v(x, x + lp.columns);
    for (double e : v)
      if (!std::isfinite(e)) return std::vector<double>{};
    return v;
  };
  solution = take();
  proven = model.isProvenOptimal();
  if (solution.empty()) return Outcome::failed;
  const double t = solution.back();
  double best = reached(solution);
  if (proven && best < t * (1 - kMarginTolerance) && model.secondaryStatus() == 2) {
    model.cleanup(11);
    std::vector<double> v = take();
    if (!v.empty() && model.isProvenOptimal()) {
      const double r = reached(v);
      if (r > best) best = r, solution = std::move(v);
    }
  }
  return Outcome::optimal;
}

}  // namespace

Result<WeightResult> lp_weights(const Triangulation2& t, const TriangulationInfo& info,
                                const WeightOptions& options) {
  // One CLP solve at a time: CLP does not document separate models as safe
  // to solve concurrently, and the bake weights charts in parallel.
  static std::mutex clp_mutex;
  const std::lock_guard<std::mutex> lock(clp_mutex);
  const detail::UnitFrame frame = detail::unit_frame(t.points);
  const std::vector<Vec2> q = detail::to_unit(t.points, frame);
  const std::vector<detail::Row> rows = detail::convexity_rows(q, info);
  const int n = static_cast<int>(t.points.size());
  const int m = static_cast<int>(rows.size());
  const double s2 = frame.scale * frame.scale;

  // Each row: sum_m (-c_m) w_m (+ extra column) >= margin - sum_m c_m |q_m|^2.
  auto fill_rows = [&](Lp& lp, double margin) {
    lp.row_lower.resize(m), lp.row_upper.assign(m, kInf);
    for (int r = 0; r < m; ++r) {
      for (int k = 0; k < 4; ++k) lp.add(r, static_cast<int>(rows[r].v[k]), -rows[r].c[k]);
      lp.row_lower[r] = margin - rows[r].lifted_constant;
    }
  };

  WeightResult result;
  std::vector<double> x;
  std::string why;
  if (m == 0) {  // a single triangle: any weights work
    result.regular = true;
    result.weights.assign(n, 0.0);
    result.method = options.objective == LpObjective::paper ? "lp-paper" : "lp-margin";
    return result;
  }

  if (options.objective == LpObjective::paper) {
    if (!(options.eps > 0)) return make_error("eps: must be > 0");
    Lp lp;
    lp.columns = n;
    lp.col_lower.assign(n, 0.0), lp.col_upper.assign(n, kInf), lp.objective.assign(n, 1.0);
    fill_rows(lp, options.eps);
    const Outcome o = solve_paper(lp, x, why, 0.5 * options.eps);
    if (o == Outcome::failed) return make_error("LP (paper objective): " + why);
    if (o == Outcome::optimal) {
      result.regular = true;
      result.method = "lp-paper";
      result.weights.resize(n);
      for (int i = 0; i < n; ++i) result.weights[i] = x[i] * s2;
      return result;
    }
  } else {
    if (!(options.weight_bound > 0)) return make_error("weight_bound: must be > 0");
    // Maximize the smallest row value t: min -t, rows - t >= -const, with
    // 0 <= w <= bound. This LP is massively degenerate (at the optimum almost
    // every row is tight): CLP's primal simplex from scratch took 1.3 s at 1k
    // vertices and did not finish in 12 minutes at 10k; a bisection on t with
    // warm-started dual feasibility LPs was no faster (thousands of pivots per
    // step). What works is a feasible start close to the optimum, handed to
    // the primal simplex's values pass: the lifting weights (uniform or the
    // given stresses; every row equal to its stress) or, where the lifting
    // does not apply, the paper LP's weights, stretched (see stretch()) until
    // the weight bound binds. On uniform Tutte disks that start is within
    // 0.05-1 % of the optimum.
    const double bound = options.weight_bound;
    std::vector<double> seed;
    std::vector<double> stress = options.edge_stress;
    if (stress.empty()) stress.assign(info.interior_edges.size(), 1.0);
    if (stress.size() == info.interior_edges.size()) {
      auto lifted = lift_weights(t, info, stress);
      if (lifted) {
        seed = std::move(*lifted);
        for (double& v : seed) v /= s2;
        if (!(min_row(rows, seed) > 0)) seed.clear();
      }
    }
    bool paper_infeasible = false;
    if (seed.empty()) {
      Lp paper;
      paper.columns = n;
      paper.col_lower.assign(n, 0.0), paper.col_upper.assign(n, kInf), paper.objective.assign(n, 1.0);
      fill_rows(paper, 1e-3);
      const Outcome o = solve_paper(paper, x, why, 0.5e-3);
      if (o == Outcome::failed) return make_error("LP (margin objective, start): " + why);
      if (o == Outcome::optimal) seed = x;
      paper_infeasible = o == Outcome::infeasible;
    }
    double t0 = 0;
    if (!seed.empty() && 2 < bound) t0 = stretch(q, rows, bound, seed);
    Lp lp;
    lp.columns = n + 1;
    lp.primal = true;
    lp.col_lower.assign(n, 0.0), lp.col_upper.assign(n, bound), lp.objective.assign(n, 0.0);
    lp.col_lower.push_back(-kInf), lp.col_upper.push_back(kInf), lp.objective.push_back(-1.0);
    fill_rows(lp, 0.0);
    for (int r = 0; r < m; ++r) lp.add(r, n, -1.0);
    if (t0 > 0) {
      seed.push_back(t0);
      bool proven = false;
      auto reached_by = [&](const std::vector<double>& p) {
        std::vector<double> v(p.begin(), p.begin() + n);
        for (double& e : v) e = std::clamp(e, 0.0, bound);
        return min_row(rows, v);
      };
      const Outcome o = solve_from(lp, seed, options.margin_max_seconds, reached_by, x, proven);
      std::vector<double> w(seed.begin(), seed.end() - 1);
      double reached = t0;
      if (o == Outcome::optimal) {
        std::vector<double> v(x.begin(), x.begin() + n);
        for (double& e : v) e = std::clamp(e, 0.0, bound);
        // The unscaled rows decide; never return less than the start.
        const double r = std::max(min_row(rows, v), stretch(q, rows, bound, v));
        if (r > reached) reached = r, w = std::move(v);
      }
      result.regular = true;
      result.method = "lp-margin";
      result.margin_optimal = proven && reached >= x[n] * (1 - kMarginTolerance);
      result.margin_lp_value = o == Outcome::optimal ? x[n] : t0;
      result.weights.resize(n);
      for (int i = 0; i < n; ++i) result.weights[i] = w[i] * s2;
      return result;
    }
    if (!paper_infeasible) {  // (infeasible: not regular, phase 1 below)
      const Outcome o = solve(lp, x, why, nullptr, 1e-9);
      if (o != Outcome::optimal) return make_error("LP (margin objective): " + (why.empty() ? "infeasible" : why));
      if (x[n] > 0) {
        result.regular = true;
        result.method = "lp-margin";
        result.margin_optimal = true;
        result.margin_lp_value = x[n];
        result.weights.resize(n);
        for (int i = 0; i < n; ++i) result.weights[i] = x[i] * s2;
        return result;
      }
    }
  }

  // Not regular. Phase 1 with one slack per row names the edges that cannot
  // all be made locally convex together: minimize the total slack. The rows
  // with a positive dual value at its optimum carry the Farkas certificate of
  // infeasibility (e.g. the whole twisted cycle of the "mother of all
  // examples"), those with positive slack are the ones left violated.
  const double margin = options.objective == LpObjective::paper ? options.eps : 1e-3;
  Lp lp;
  lp.columns = n + m;
  lp.col_lower.assign(n + m, 0.0), lp.col_upper.assign(n + m, kInf);
  lp.objective.assign(n, 0.0), lp.objective.resize(n + m, 1.0);
  fill_rows(lp, margin);
  for (int r = 0; r < m; ++r) lp.add(r, n + r, 1.0);
  std::vector<double> duals;
  const Outcome o = solve(lp, x, why, &duals, 1e-6 * margin);
  if (o != Outcome::optimal) return make_error("phase-1 LP: " + (why.empty() ? "infeasible" : why));
  result.regular = false;
  result.method = options.objective == LpObjective::paper ? "lp-paper" : "lp-margin";
  const std::size_t n_edges = info.interior_edges.size();
  for (int r = 0; r < m; ++r) {
    const double slack = x[n + r];
    if (slack <= 1e-9 * margin && std::abs(duals[r]) <= 1e-9) continue;
    FailedEdge f{};
    if (static_cast<std::size_t>(r) < n_edges) {
      const InteriorEdge& e = info.interior_edges[r];
      f = {std::min(e.j, e.k), std::max(e.j, e.k), slack};
    } else {  // a collinear hull vertex that cannot stay a vertex: name its hull segment
      const CollinearBoundaryVertex& b = info.collinear_boundary[r - n_edges];
      f = {std::min(b.prev, b.v), std::max(b.prev, b.v), slack};
    }
    result.failed_edges.push_back(f);
  }
  if (result.failed_edges.empty())
    return make_error("the LP reported infeasible but phase 1 found no failing edge (numerical trouble)");
  std::sort(result.failed_edges.begin(), result.failed_edges.end(),
            [](const FailedEdge& a, const FailedEdge& b) { return a.slack > b.slack; });
  return result;
}

}  // namespace rtm

// The paper's linear program (§III.C, "The RT Linear Programming Problem") and
// the robust-margin variant, solved with CLP's dual simplex. This is the only
// translation unit that includes CLP.
#include <coin/ClpSimplex.hpp>
#include <coin/ClpSolve.hpp>
#include <coin/CoinPackedMatrix.hpp>

#include <algorithm>
#include <cstdio>
#include <iterator>
#include <cmath>
#include <limits>

#include "rows.h"
#include "rt_mesh/weights.h"

namespace rtm {
namespace {

const double kInf = COIN_DBL_MAX;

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
    // small unscaled infeasibilities on these rows (measured, DESIGN.md).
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

}  // namespace

Result<WeightResult> lp_weights(const Triangulation2& t, const TriangulationInfo& info,
                                const WeightOptions& options) {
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
    const Outcome o = solve(lp, x, why, nullptr, 0.5 * options.eps);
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
    // Maximize the smallest row value t: min -t, rows - t >= -const.
    Lp lp;
    lp.columns = n + 1;
    lp.primal = true;
    lp.col_lower.assign(n, 0.0), lp.col_upper.assign(n, options.weight_bound), lp.objective.assign(n, 0.0);
    lp.col_lower.push_back(-kInf), lp.col_upper.push_back(kInf), lp.objective.push_back(-1.0);
    fill_rows(lp, 0.0);
    for (int r = 0; r < m; ++r) lp.add(r, n, -1.0);
    const Outcome o = solve(lp, x, why, nullptr, 1e-9);
    if (o != Outcome::optimal) return make_error("LP (margin objective): " + (why.empty() ? "infeasible" : why));
    if (x[n] > 0) {
      result.regular = true;
      result.method = "lp-margin";
      result.weights.resize(n);
      for (int i = 0; i < n; ++i) result.weights[i] = x[i] * s2;
      return result;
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

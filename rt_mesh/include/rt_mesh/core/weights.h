// rt_mesh/weights.h — weights that make a given triangulation regular.
//
// Paper §III.C: a triangulation T of the convex hull of P is regular iff every
// interior edge is locally convex in the lift p -> |p|^2 - w(p). That condition
// is linear in w, so T is regular iff a linear program is feasible (eq. 5).
// Three ways to get weights:
//  * lp_weights(), objective `paper`: minimize sum(w), w >= 0, every edge row
//    >= eps (the paper's LP, solved with CLP's dual simplex, or on large
//    charts far from Delaunay by CLP's barrier on the LP's dual).
//  * lp_weights(), objective `margin`: maximize the smallest row value with
//    0 <= w <= bound (robust weights); CLP's primal simplex started (values
//    pass) from the lifting or paper-LP weights stretched to the bound.
//  * lift_weights(): closed form (beyond the paper). If every interior vertex
//    is in equilibrium under symmetric positive edge stresses (a Tutte
//    embedding), the Maxwell–Cremona correspondence gives a convex lift by a
//    walk over the triangles; linear time.
// Rows are scale-free: each edge condition is the lifted determinant divided
// by the two adjacent triangles' (doubled) areas, i.e. the edge's stress, so
// `eps` means the same on every edge. All of it runs on coordinates scaled to
// unit size; weights are scaled back (power distances are translation
// invariant, and scale by s^2).
//
// Weights are never returned unless CGAL's regular triangulation of the
// weighted points reproduces T exactly; regularize() does that check.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "rt_mesh/core/result.h"
#include "rt_mesh/core/triangulation.h"

namespace rtm {

enum class WeightMethod { lp, lift, automatic };
enum class LpObjective { paper, margin };

struct WeightOptions {
  WeightMethod method = WeightMethod::automatic;
  LpObjective objective = LpObjective::paper;
  /// Row margin for the paper objective, in stress units of the unit-scaled
  /// triangulation. Any eps > 0 is feasible for a regular T (weights scale).
  double eps = 1e-3;
  /// Upper bound on the unit-scaled weights (lower bound 0) for the margin
  /// objective. Any regular T is feasible with a positive margin once the
  /// bound exceeds the spread of |q|^2 over the unit box (2): w = |q|^2 -
  /// lambda*h + c for a small lambda. Hence the default 4.
  double weight_bound = 4.0;
  /// Margin objective: stop CLP after this many seconds (0: no limit; CLP
  /// checks it only now and then). The weights are then the best feasible
  /// point reached, never worse than the start, and margin_optimal is false.
  double margin_max_seconds = 0;
  /// Per interior edge stress (same order as TriangulationInfo::interior_edges)
  /// for the lifting; empty means uniform stress 1 (a uniform Tutte embedding).
  std::vector<double> edge_stress;
};

struct FailedEdge {
  std::uint32_t a, b;   ///< the interior edge's endpoints (a < b)
  double slack;         ///< how far the row is from its margin in phase 1
};

struct WeightResult {
  bool regular = false;
  std::vector<double> weights;           ///< when regular: one per point
  std::vector<FailedEdge> failed_edges;  ///< when not regular
  std::string method;                    ///< "lp-paper", "lp-margin", "lift"
  double min_margin = 0;                 ///< smallest edge row (stress units, unit scale)
  /// lp-margin: CLP proved its max-min LP optimal and the unscaled weights
  /// reach its value up to 1e-3 relative; false when the time limit stopped it.
  bool margin_optimal = false;
  double margin_lp_value = 0;            ///< lp-margin: CLP's optimum (or the start's margin)
};

/// The normalized local-convexity value of every interior edge (and each
/// collinear boundary vertex, after the interior edges) for weights `w`,
/// computed on the unit-scaled points: > 0 means locally regular. Same order as
/// info.interior_edges followed by info.collinear_boundary.
std::vector<double> edge_margins(const Triangulation2& t, const TriangulationInfo& info,
                                 std::span<const double> w);  // O(n)

/// The paper's LP (or the margin LP). On infeasibility the result is
/// `regular = false` with the edges that a phase-1 LP (one slack per row) could
/// not satisfy. Weights are not yet verified here; use regularize(). Cost:
/// milliseconds to a second on bake-sized charts (~1k vertices); 2-5 s on a
/// 100k-vertex Tutte disk; the margin objective is much slower (~17 s at 10k).
Result<WeightResult> lp_weights(const Triangulation2& t, const TriangulationInfo& info,
                                const WeightOptions& options);

/// Maxwell–Cremona lifting. Fails (an Error, not a verdict) when the
/// embedding is not in equilibrium under the given stresses, or a stress is not
/// positive. The returned weights have their least-squares affine part removed
/// (it does not change the triangulation; it keeps float32 storage accurate).
/// O(n): 8 ms at 100k vertices.
Result<std::vector<double>> lift_weights(const Triangulation2& t, const TriangulationInfo& info,
                                         std::span<const double> edge_stress);

/// Smallest correction of `edge_stress` (least squares) that puts the points
/// of `t` in exact equilibrium; used when points were rounded (e.g. to
/// float32) after the embedding was solved. Fails when a corrected stress is
/// not positive. One sparse Cholesky solve of the normal equations (Eigen).
Result<std::vector<double>> rebalance_stress(const Triangulation2& t, const TriangulationInfo& info,
                                             std::span<const double> edge_stress);

/// Validates t, computes weights with the chosen method, and verifies them
/// with CGAL: the result is either regular with weights that reproduce t
/// exactly, or not regular with failed edges. `automatic` tries the lifting
/// (uniform or given stresses) first and falls back to the paper LP. Cost:
/// analyze_triangulation + the method + one regular triangulation.
Result<WeightResult> regularize(const Triangulation2& t, const WeightOptions& options = {});

/// Weights for float32 storage (docs/DESIGN.md "Verification is mandatory"): the
/// points are rounded to float32 first, the weights are computed for the
/// rounded points (lifting with the stresses rebalanced for the rounded
/// points, or the LP), rounded in turn, and the regular triangulation of the
/// stored float values is rebuilt with exact predicates and compared with T.
struct Float32Weights {
  std::vector<float> uv;       ///< 2 per point, as stored
  std::vector<float> weights;  ///< 1 per point, as stored
  std::string method;          ///< "lift" or "lp-paper"/"lp-margin"
  bool exact = false;          ///< the stored values reproduce T exactly
  std::size_t mismatched_triangles = 0;
  std::size_t hidden_vertices = 0;
  /// Smallest edge margin relative to the magnitude of the terms of its
  /// lifted determinant, divided by float32's unit roundoff 2^-24: above 1,
  /// no half-ulp change of the stored values can flip that edge.
  double min_margin_over_float_resolution = 0;
};

/// `method` must be lift or lp (automatic: lift, then LP if the lift does not
/// verify). `edge_stress` as for lift_weights (uniform when empty). Errors:
/// rounding made T invalid (a degenerate triangle), or no method produced
/// weights (then `exact` would be false: the caller decides to split/fail).
/// Cost: as regularize(), plus up to three re-roundings of the lift.
Result<Float32Weights> float32_weights(const Triangulation2& t, const WeightOptions& options);

/// Per interior edge: lifted determinant / sum of the magnitudes of its terms,
/// computed in double from the given values (order of info.interior_edges). O(n).
std::vector<double> relative_margins(const Triangulation2& t, const TriangulationInfo& info,
                                     std::span<const double> weights);

/// Removes the least-squares affine part a + b.x + c.y from the weights (the
/// regular triangulation is unchanged by it). O(n).
void subtract_affine_fit(std::span<const Vec2> points, std::span<double> weights);

}  // namespace rtm

// rt_mesh/core/predicates.h — exact geometric predicates for regular
// triangulations, written here (permissive; docs/DESIGN.md "Exact
// predicates"): each one evaluates its determinant in double behind a
// semi-static error bound and, only when the bound cannot decide, again in
// exact expansion arithmetic (Shewchuk 1997, §2; src/core/expansion.h).
// The sign is exact for inputs of magnitude in [2^-140, 2^120] or zero —
// every finite float32 (the values an asset stores) and every chart uv.
// O(1) each; no allocation; safe from any thread.
//
// CGAL's exact kernel is the tests' oracle for every predicate here
// (tests/rt_mesh/core/predicates_test.cpp), never a dependency.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "rt_mesh/core/math.h"

namespace rtm {

/// Exact sign of the orientation of (a, b, c): +1 counter-clockwise, -1
/// clockwise, 0 collinear.
int orientation(Vec2 a, Vec2 b, Vec2 c);

/// Exact power test (paper §III.A): the sign of the power of (q, wq) with
/// respect to the orthocircle of the counter-clockwise weighted triangle
/// (p0,w0),(p1,w1),(p2,w2). +1: q lies outside (it does not conflict; the
/// edge opposite q is locally regular), -1: q is inside (conflict), 0:
/// degenerate (q on the orthocircle). In the lift p -> (p, |p|^2 - w), -1 means
/// lifted q lies below the plane of the lifted triangle.
int power_test(Vec2 p0, double w0, Vec2 p1, double w1, Vec2 p2, double w2, Vec2 q, double wq);

/// The same with the symbolic perturbation that makes every regular
/// triangulation unique (never 0): where the exact test is degenerate, the
/// four points are ordered lexicographically by (x, y) and the decision is
/// that of the first non-vanishing term of the perturbed determinant, as in
/// CGAL's Regular_triangulation_2 (Devillers and Teillaud, "Perturbations for
/// Delaunay and weighted Delaunay 3D triangulations", 2011). Precondition:
/// (p0, p1, p2) counter-clockwise and the four positions distinct.
int power_test_perturbed(Vec2 p0, double w0, Vec2 p1, double w1, Vec2 p2, double w2, Vec2 q, double wq);

/// Power test for three collinear points (q on the line through p0 and p1,
/// p0 != p1): +1 when lifted q lies above the lifted segment p0 p1 (q does not
/// conflict: it is hidden where it lies between them), -1 below, 0 on it.
/// CGAL's power_side_of_oriented_power_circle_2 for three points, negated.
int power_test_collinear(Vec2 p0, double w0, Vec2 p1, double w1, Vec2 q, double wq);

/// Lexicographic order (x, then y): the perturbation's order.
inline bool lex_less(Vec2 a, Vec2 b) { return a.x < b.x || (a.x == b.x && a.y < b.y); }

/// Power distance pow(s, x) = |p - x|^2 - w of a weighted point s = (p, w)
/// (inexact, double).
double power_distance(Vec2 p, double w, Vec2 x);

/// Counters of how often the exact fallback ran (tests and benchmarks read
/// them; relaxed atomics, so any thread).
struct PredicateCounters {
  unsigned long long orientation_exact = 0;
  unsigned long long power_exact = 0;
};
PredicateCounters predicate_counters();

}  // namespace rtm

namespace rtm {

/// Strict containment in a convex polygon whose vertices lie on (or next to)
/// the unit circle in counter-clockwise order — a chart's kept boundary
/// vertices. Decided by exact orientations; when the polygon holds the
/// origin, a query tests only the edges around its angle (O(log n)) after a
/// conservative quick accept inside the inscribed circle, otherwise every
/// edge (O(n)). Reusable: assign() keeps the storage.
class CirclePolygon {
 public:
  CirclePolygon() = default;
  explicit CirclePolygon(std::span<const Vec2> ccw) { assign(ccw); }
  /// O(n).
  void assign(std::span<const Vec2> ccw);
  std::size_t size() const { return p_.size(); }
  /// q strictly inside (false for fewer than 3 vertices).
  bool contains(Vec2 q) const;

 private:
  std::vector<Vec2> p_;
  std::vector<double> angle_;  // increasing, from p_[0]
  double a0_ = 0, inscribed_ = 0;
  bool origin_inside_ = false;
};

}  // namespace rtm

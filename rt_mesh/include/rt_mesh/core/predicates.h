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

#include <cmath>
#include <cstddef>
#include <span>
#include <vector>

#include "rt_mesh/core/math.h"

namespace rtm {

namespace predicates_detail {
// The filters' error bounds (predicates.cpp derives them) and the exact
// evaluations, out of line: only reached when the filter cannot decide.
inline constexpr double kEps = 1.1102230246251565e-16;  // 2^-53
inline constexpr double kOrientBound = 8 * kEps;
inline constexpr double kPowerBound = 64 * kEps;
inline constexpr double kTiny = 1e-250;
int orientation_exact(Vec2 a, Vec2 b, Vec2 c);
int power_test_exact(Vec2 p0, double w0, Vec2 p1, double w1, Vec2 p2, double w2, Vec2 q, double wq);
}  // namespace predicates_detail

/// Exact sign of the orientation of (a, b, c): +1 counter-clockwise, -1
/// clockwise, 0 collinear. The filter is inline (fused multiply-adds, where
/// a compiler uses them, only make it more accurate).
inline int orientation(Vec2 a, Vec2 b, Vec2 c) {
  using namespace predicates_detail;
  const double l = (a.x - c.x) * (b.y - c.y), r = (a.y - c.y) * (b.x - c.x);
  const double det = l - r;
  const double perm = std::abs(l) + std::abs(r);
  if (perm > kTiny) {
    const double bound = kOrientBound * perm;
    if (det > bound) return 1;
    if (-det > bound) return -1;
  }
  return orientation_exact(a, b, c);
}

/// Exact power test (paper §III.A): the sign of the power of (q, wq) with
/// respect to the orthocircle of the counter-clockwise weighted triangle
/// (p0,w0),(p1,w1),(p2,w2). +1: q lies outside (it does not conflict; the
/// edge opposite q is locally regular), -1: q is inside (conflict), 0:
/// degenerate (q on the orthocircle). In the lift p -> (p, |p|^2 - w), -1 means
/// lifted q lies below the plane of the lifted triangle.
inline int power_test(Vec2 p0, double w0, Vec2 p1, double w1, Vec2 p2, double w2, Vec2 q, double wq) {
  using namespace predicates_detail;
  const double x0 = p0.x - q.x, y0 = p0.y - q.y, x1 = p1.x - q.x, y1 = p1.y - q.y, x2 = p2.x - q.x, y2 = p2.y - q.y;
  const double s0 = x0 * x0 + y0 * y0, s1 = x1 * x1 + y1 * y1, s2 = x2 * x2 + y2 * y2;
  const double z0 = s0 - (w0 - wq), z1 = s1 - (w1 - wq), z2 = s2 - (w2 - wq);
  const double a12 = x1 * y2, b12 = x2 * y1, a02 = x0 * y2, b02 = x2 * y0, a01 = x0 * y1, b01 = x1 * y0;
  const double det = z0 * (a12 - b12) - z1 * (a02 - b02) + z2 * (a01 - b01);
  const double aw = std::abs(wq);
  const double perm = (s0 + std::abs(w0) + aw) * (std::abs(a12) + std::abs(b12)) +
                      (s1 + std::abs(w1) + aw) * (std::abs(a02) + std::abs(b02)) +
                      (s2 + std::abs(w2) + aw) * (std::abs(a01) + std::abs(b01));
  if (perm > kTiny && perm < 1e300) {
    const double bound = kPowerBound * perm;
    if (det > bound) return -1;  // q inside the orthocircle: conflict
    if (-det > bound) return 1;
  }
  return power_test_exact(p0, w0, p1, w1, p2, w2, q, wq);
}

/// Power test for three collinear points (q on the line through p0 and p1,
/// p0 != p1): +1 when lifted q lies above the lifted segment p0 p1 (q does not
/// conflict: it is hidden where it lies between them), -1 below, 0 on it.
/// CGAL's power_side_of_oriented_power_circle_2 for three points, negated.
int power_test_collinear(Vec2 p0, double w0, Vec2 p1, double w1, Vec2 q, double wq);

/// Lexicographic order (x, then y): the perturbation's order.
inline bool lex_less(Vec2 a, Vec2 b) { return a.x < b.x || (a.x == b.x && a.y < b.y); }

namespace predicates_detail {
int perturbed_tie(Vec2 p0, Vec2 p1, Vec2 p2, Vec2 q);
}  // namespace predicates_detail

/// The same with the symbolic perturbation that makes every regular
/// triangulation unique (never 0): where the exact test is degenerate, the
/// four points are ordered lexicographically by (x, y) and the decision is
/// that of the first non-vanishing term of the perturbed determinant, as in
/// CGAL's Regular_triangulation_2 (Devillers and Teillaud, "Perturbations for
/// Delaunay and weighted Delaunay 3D triangulations", 2011). Precondition:
/// (p0, p1, p2) counter-clockwise and the four positions distinct.
inline int power_test_perturbed(Vec2 p0, double w0, Vec2 p1, double w1, Vec2 p2, double w2, Vec2 q, double wq) {
  const int s = power_test(p0, w0, p1, w1, p2, w2, q, wq);
  return s != 0 ? s : predicates_detail::perturbed_tie(p0, p1, p2, q);
}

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

// rt_mesh/core/predicates.h — exact geometric predicates (CGAL's
// Exact_predicates_inexact_constructions_kernel, inside regular_cgal.cpp):
// the sign of a determinant is decided exactly for the given double inputs.
// O(1) each (a filtered fast path, exact arithmetic only near zero); safe
// from any thread.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "rt_mesh/core/math.h"

namespace rtm {

/// Exact sign of the orientation of (a, b, c): +1 counter-clockwise, -1
/// clockwise, 0 collinear.
int orientation(Vec2 a, Vec2 b, Vec2 c);

/// Exact power test (paper §III.A): sign of the power of (q, wq) with respect
/// to the orthocircle of the counter-clockwise weighted triangle
/// (p0,w0),(p1,w1),(p2,w2). +1: q lies outside (it does not conflict; the
/// edge opposite q is locally regular), -1: q is inside (conflict), 0:
/// degenerate (q on the orthocircle).
int power_test(Vec2 p0, double w0, Vec2 p1, double w1, Vec2 p2, double w2, Vec2 q, double wq);

/// Power distance pow(s, x) = |p - x|^2 - w of a weighted point s = (p, w)
/// (inexact, double).
double power_distance(Vec2 p, double w, Vec2 x);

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

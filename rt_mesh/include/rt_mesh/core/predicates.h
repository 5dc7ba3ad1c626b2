// rt_mesh/core/predicates.h — exact geometric predicates (CGAL's
// Exact_predicates_inexact_constructions_kernel, inside regular_cgal.cpp):
// the sign of a determinant is decided exactly for the given double inputs.
// O(1) each (a filtered fast path, exact arithmetic only near zero); safe
// from any thread.
#pragma once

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

// rt_mesh/regular.h — regular (weighted Delaunay) triangulations, paper §III.A.
//
// The reconstruction side of the method: given weighted points, build their
// regular triangulation with CGAL's Regular_triangulation_2 (exact predicates,
// range insertion with spatial sorting) and return its triangles in the
// caller's vertex ids. CGAL stays inside regular_cgal.cpp; no CGAL type leaks.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "rt_mesh/triangulation.h"

namespace rtm {

/// Power distance pow(s, x) = |p - x|^2 - w of a weighted point s = (p, w).
double power_distance(Vec2 p, double w, Vec2 x);

/// Exact power test: sign of the power of (q, wq) with respect to the
/// orthocircle of the counter-clockwise weighted triangle (p0,w0),(p1,w1),(p2,w2).
/// +1: q lies outside (it does not conflict; the edge opposite q is locally
/// regular), -1: q is inside (conflict), 0: degenerate (q on the orthocircle).
int power_test(Vec2 p0, double w0, Vec2 p1, double w1, Vec2 p2, double w2, Vec2 q, double wq);

struct RegularTriangulation {
  std::vector<Tri> triangles;   ///< finite faces, counter-clockwise, in caller ids
  std::size_t hidden = 0;       ///< points that did not become vertices
  std::size_t vertices = 0;     ///< points that did
};

/// Regular triangulation of the weighted points (points[i], weights[i]).
/// `ids` maps each input point to the id written into the triangles; empty
/// means the index itself. Requires points.size() == weights.size() (and ==
/// ids.size() when ids is not empty) and finite values. Runs in
/// O(n log n) expected time; safe to call from several threads at once.
RegularTriangulation regular_triangulation(std::span<const Vec2> points,
                                           std::span<const double> weights,
                                           std::span<const std::uint32_t> ids = {});

/// Same, for float32 data exactly as stored in an asset (converted to double
/// losslessly, so the exact predicates decide on the stored values).
RegularTriangulation regular_triangulation(std::span<const float> uv_xy,
                                           std::span<const float> weights,
                                           std::span<const std::uint32_t> ids = {});

struct TriangleComparison {
  std::size_t matched = 0;   ///< triangles present in both
  std::size_t missing = 0;   ///< in the reference, not rebuilt
  std::size_t extra = 0;     ///< rebuilt, not in the reference
  bool exact() const { return missing == 0 && extra == 0; }
};

/// Compares two triangle sets as oriented triangles up to rotation.
TriangleComparison compare_triangles(std::span<const Tri> reference, std::span<const Tri> rebuilt);

}  // namespace rtm

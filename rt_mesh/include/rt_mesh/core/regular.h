// rt_mesh/core/regular.h — regular (weighted Delaunay) triangulations, paper §III.A.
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

#include "rt_mesh/core/math.h"

namespace rtm {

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

}  // namespace rtm

// rt_mesh/core/triangulation.h — plain 2D triangulations and their invariants.
//
// A Triangulation2 is the input of the weight computation (paper §III.C): points
// in the plane and triangles over them that must triangulate the convex hull of
// the points, every point used. validate_triangulation() checks exactly that and
// names the first violation; analyze_triangulation() additionally returns the
// edge structure (interior edges with their two opposite vertices, the boundary
// loop) that the LP rows and the lifting walk are built from.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "rt_mesh/core/math.h"
#include "rt_mesh/core/result.h"

namespace rtm {

struct Triangulation2 {
  std::vector<Vec2> points;
  std::vector<Tri> triangles;
};

/// An interior edge (j,k) with its two adjacent triangles (i,j,k) and (l,k,j),
/// both counter-clockwise. `tri_left`/`tri_right` are indices into the
/// (oriented) triangle list.
struct InteriorEdge {
  std::uint32_t i, j, k, l;
  std::uint32_t tri_left, tri_right;
};

/// A vertex on the boundary that is collinear with its two boundary neighbours
/// (`prev`, `next`): it lies on a side of the hull and needs its own convexity
/// condition in the lift (a 1D one along that side).
struct CollinearBoundaryVertex {
  std::uint32_t prev, v, next;
};

struct TriangulationInfo {
  std::vector<Tri> triangles;                ///< input triangles, each made counter-clockwise
  std::vector<InteriorEdge> interior_edges;  ///< every edge shared by two triangles
  std::vector<std::uint32_t> boundary;       ///< the boundary loop, counter-clockwise
  std::vector<CollinearBoundaryVertex> collinear_boundary;
  std::vector<bool> on_boundary;             ///< per point
};

/// Checks that `t` is a triangulation of the convex hull of its points with
/// every point used: finite coordinates, indices in range, no degenerate
/// triangle (exact orientation test), edge- and vertex-manifold, a single
/// boundary loop in convex position, consistent orientation (no overlap), Euler
/// characteristic 1. Triangles may come in either orientation as long as all
/// agree. Returns the edge structure, or an error naming the first bad element.
/// O(n + F log F).
Result<TriangulationInfo> analyze_triangulation(const Triangulation2& t);

inline Status validate_triangulation(const Triangulation2& t) {
  auto r = analyze_triangulation(t);
  if (!r) return r.error();
  return {};
}

/// Canonical form of a triangle set for comparison: each triangle rotated so
/// its smallest id comes first (orientation kept), then the list sorted.
/// O(F log F).
std::vector<Tri> canonical_triangles(std::span<const Tri> triangles);

struct TriangleComparison {
  std::size_t matched = 0;   ///< triangles present in both
  std::size_t missing = 0;   ///< in the reference, not rebuilt
  std::size_t extra = 0;     ///< rebuilt, not in the reference
  bool exact() const { return missing == 0 && extra == 0; }
};

/// Compares two triangle sets as oriented triangles up to rotation.
/// O(F log F).
TriangleComparison compare_triangles(std::span<const Tri> reference, std::span<const Tri> rebuilt);

}  // namespace rtm

// rt_mesh/core/self_intersection.h — which faces of a triangle mesh cut
// through other faces: a fold or a crumple, measured without CGAL (the
// morph bake scores its candidates by it; the tests check it against CGAL's
// Polygon_mesh_processing::self_intersections).
#pragma once

#include <cstddef>
#include <span>

#include "rt_mesh/core/math.h"

namespace rtm {

/// Whether two triangles share a point (touching counts), in double
/// precision: Moller's interval test on the line where their planes meet,
/// coplanar pairs by 2D overlap in the plane. Degenerate (zero-area)
/// triangles never intersect. O(1).
bool triangles_intersect(const std::array<Vec3, 3>& a, const std::array<Vec3, 3>& b);

/// How many faces intersect another face anywhere but at the vertices and
/// edges they share: two faces with one shared vertex count when the edge
/// of one opposite it passes through the other; two faces with a shared
/// edge never count (they only overlap when exactly coplanar, folded onto
/// each other; CGAL counts those). Faces with an id out of range are skipped. Broad phase: a
/// uniform grid of cells about the faces' mean box size, each pair tested in
/// one cell. O(F + candidate pairs); safe from any thread.
std::size_t self_intersecting_faces(std::span<const Vec3> positions, std::span<const Tri> triangles);

}  // namespace rtm

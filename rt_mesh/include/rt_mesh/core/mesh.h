// rt_mesh/core/mesh.h — indexed triangle meshes and per-vertex measures on
// them that every part needs (used flags, normals).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "rt_mesh/core/math.h"

namespace rtm {

/// Positions (#V) and triangles (#F, vertex ids into positions).
struct Mesh {
  std::vector<Vec3> positions;
  std::vector<Tri> triangles;
};

/// The mesh without vertices that no triangle uses; the others keep their
/// order (first use), triangles are renumbered. Out-of-range ids are left as
/// they are (for the caller's validation to name). O(V + F).
Mesh drop_unused_vertices(const Mesh& mesh);

/// One flag per position: referenced by some triangle. O(V + F).
std::vector<std::uint8_t> used_vertices(const Mesh& mesh);

/// Unit area-weighted vertex normals: the sum of the (unnormalized) face
/// normals cross(b - a, c - a) of the triangles around each vertex, divided
/// by its length; (0, 0, 1) where that sum is zero or not finite (unused
/// vertices). Requires every triangle id < positions.size(). O(V + F).
std::vector<Vec3> vertex_normals(std::span<const Vec3> positions, std::span<const Tri> triangles);

}  // namespace rtm

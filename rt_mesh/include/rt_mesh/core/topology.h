// rt_mesh/core/topology.h — connectivity of triangle lists: the edge table
// (built once, read by every algorithm that needs adjacency), boundary loops,
// the manifold check and its repair.
//
// Conventions: side k of face f is the directed edge t[k] -> t[(k + 1) % 3];
// it has the side id 3f + k. A face lies to the left of its sides.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "rt_mesh/core/math.h"
#include "rt_mesh/core/mesh.h"
#include "rt_mesh/core/result.h"

namespace rtm {

/// The undirected edges of a triangle list with the face sides on each.
/// Built once in O(F log F) (a sort of the 3F sides; no hash map); lookups
/// O(log E). Triangles with a repeated id give a degenerate edge (a, a) like
/// any other. Immutable after construction; safe to read from any thread.
class EdgeTable {
 public:
  static constexpr std::uint32_t npos = UINT32_MAX;

  EdgeTable() = default;
  explicit EdgeTable(std::span<const Tri> triangles);

  std::size_t edge_count() const { return keys_.size(); }
  /// The edge {a, b} (either direction), or npos.
  std::uint32_t find(std::uint32_t a, std::uint32_t b) const;
  /// Its key, edge_key(a, b): the smaller id first.
  EdgeKey key(std::uint32_t edge) const { return keys_[edge]; }
  /// Side ids (3f + k) on the edge, in increasing order (so by face).
  std::span<const std::uint32_t> sides(std::uint32_t edge) const {
    return {sides_.data() + offsets_[edge], offsets_[edge + 1] - offsets_[edge]};
  }
  std::size_t face_count(std::uint32_t edge) const { return offsets_[edge + 1] - offsets_[edge]; }
  /// The edge of side k of face f.
  std::uint32_t side_edge(std::uint32_t face, int k) const { return side_edge_[3 * std::size_t(face) + std::size_t(k)]; }
  /// The first face (in face order) holding the directed side a -> b, or
  /// npos. `triangles` is the list the table was built from.
  std::uint32_t face_with_side(std::span<const Tri> triangles, std::uint32_t a, std::uint32_t b) const;
  /// The faces across the sides of face f that share their edge with exactly
  /// one other face (npos where the edge is a boundary or in 3+ faces).
  std::array<std::uint32_t, 3> face_neighbours(std::uint32_t face) const;

 private:
  std::vector<EdgeKey> keys_;             // sorted, unique
  std::vector<std::uint32_t> offsets_;    // edge -> range in sides_
  std::vector<std::uint32_t> sides_;      // side ids grouped by edge
  std::vector<std::uint32_t> side_edge_;  // side id -> edge
};

/// Chains directed edges a -> b into loops: from the smallest unused start,
/// follow an unused edge out of the current vertex (the smallest target
/// first) until none is left; a vertex with several outgoing edges (a
/// pinched vertex) is passed once per loop through it. A chain that cannot
/// continue ends there (an open chain). Deterministic. O(E log E).
std::vector<std::vector<std::uint32_t>> chain_edges(std::span<const std::pair<std::uint32_t, std::uint32_t>> directed);

/// The boundary loops of a consistently oriented triangle list: every edge
/// with one face, chained in the direction of its face (the faces lie to the
/// left) by chain_edges(). O(F log F).
std::vector<std::vector<std::uint32_t>> boundary_loops(std::span<const Tri> triangles, const EdgeTable& edges);

/// `count` vertices of a loop spaced evenly by position: loop[size * k / count].
std::vector<std::uint32_t> evenly_spaced(std::span<const std::uint32_t> loop, std::size_t count);

/// The one boundary loop of a disk-like mesh, counter-clockwise with respect
/// to the faces, starting at the smallest boundary vertex id. Errors: ids out
/// of range, edges not manifold or inconsistently oriented, no boundary, more
/// than one boundary loop.
Result<std::vector<std::uint32_t>> disk_boundary_loop(const Mesh& mesh);

/// V - E + F over the vertices the triangles use.
long long euler_characteristic(std::span<const Tri> triangles, const EdgeTable& edges);

/// Checks that the mesh is edge-manifold (no edge in more than two faces),
/// consistently oriented, has no degenerate (repeated-vertex) or duplicate
/// face, and every vertex is a single fan. Errors name the first bad element
/// in face order: "edge (12,40): shared by more than two faces (non-manifold)".
/// With `allow_pinched_vertices`, a vertex where several fans meet is
/// accepted (the bake gives each fan to a different chart and keeps the
/// vertex as a chart corner); edges must still be manifold. O(F log F).
Status check_manifold(const Mesh& mesh, bool allow_pinched_vertices = false);

/// Repairs what check_manifold() rejects where it can: drops duplicate and
/// repeated-vertex faces, orients every connected component consistently
/// (links that cannot be oriented are cut), and splits non-manifold edges and
/// vertices by giving each fan its own copy of the vertex. `source` maps each
/// output vertex to its input vertex. O(F log F).
struct Repaired {
  Mesh mesh;
  std::vector<std::uint32_t> source;
  std::vector<std::uint32_t> face_source;  ///< per output face: its input face
  std::size_t split_vertices = 0, dropped_faces = 0, flipped_faces = 0;
};
Result<Repaired> repair_manifold(const Mesh& mesh);

}  // namespace rtm

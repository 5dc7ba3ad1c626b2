// rt_mesh/lod.h — per-vertex level-of-detail keys (paper §V.B, DESIGN.md
// "LOD") and the crack-free kept set built from them.
//
// A key is a float in [0, 1] per mesh vertex (LodKeys, select.h): the vertex
// is kept at level L iff key >= 1 - L. Every key function here is rank-based:
// the vertices a mesh's triangles reference are sorted by importance and the
// i-th most important of n gets key (n - 1 - i) / n, rounded to a multiple of
// 2^-24 (exact in float, and so is 1 - key). So level L keeps about a fraction
// L of the vertices (plus the chart corners, always kept), and a target vertex
// count maps to a level exactly (level_for_vertex_count). Vertices that no
// triangle references get key 0.
//
// Importance measures:
//  - roi:       geodesic distance (Dijkstra over the mesh edges) to the
//               nearest of some 3D control points (each snapped to its nearest
//               vertex); nearer = more important (the paper's first variant).
//  - curvature: sqrt(k1^2 + k2^2) = sqrt(4H^2 - 2K) from the cotangent
//               Laplacian (mean curvature H) and the angle defect (Gaussian K),
//               both over the mixed Voronoi area (Meyer et al. 2003); larger =
//               more important (the paper's second variant).
//  - subdiv:    Loop subdivision with OpenSubdiv (lod_subdiv.cpp): the input is
//               a control cage, refined K times; positions and curvature are
//               those of the limit surface (LimitStencilTable with second
//               derivatives), so the LOD range reaches beyond the cage.
//  - view:      a runtime key from a camera position: the projected size of a
//               vertex's neighbourhood, (base importance) / distance.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "rt_mesh/bake.h"
#include "rt_mesh/mesh.h"
#include "rt_mesh/result.h"
#include "rt_mesh/select.h"

namespace rtm {

/// Rank keys from an importance per vertex (larger = kept longer). `used`
/// (one flag per vertex; empty = all) restricts the ranking; others get 0.
/// Ties are broken by vertex id (smaller id first). NaN counts as -inf.
LodKeys rank_keys(std::span<const double> importance, std::span<const std::uint8_t> used = {});

/// One flag per position: referenced by some triangle.
std::vector<std::uint8_t> used_vertices(const Mesh& mesh);

/// Geodesic distance over the mesh edges (Euclidean edge lengths) from the
/// vertices nearest to `points` (multi-source Dijkstra). Unreachable or
/// unreferenced vertices get +inf.
std::vector<double> geodesic_distance(const Mesh& mesh, std::span<const Vec3> points);

/// ROI keys: rank of -geodesic_distance (near the control points = kept first).
/// Empty `points`: error.
Result<LodKeys> roi_keys(const Mesh& mesh, std::span<const Vec3> points);

/// Discrete curvature magnitude sqrt(4H^2 - 2K) per vertex (0 for unreferenced
/// vertices). At a boundary vertex the cotangent Laplacian is not a curvature
/// normal, so there it is the geodesic turning of the boundary (pi - angle
/// sum) over the mixed area.
std::vector<double> curvature_magnitude(const Mesh& mesh);

/// Curvature keys: rank of curvature_magnitude().
LodKeys curvature_keys(const Mesh& mesh);

/// Loop subdivision of a triangle mesh (OpenSubdiv Far, its own translation
/// unit). `levels` uniform refinements (0 = none: the cage's vertices moved to
/// the limit surface); the result's positions lie on the limit surface and
/// `curvature` is sqrt(k1^2 + k2^2) of the limit surface at each vertex, from
/// the first and second fundamental forms. Unreferenced input vertices are
/// dropped (`mesh` references all of its vertices). Errors when OpenSubdiv is
/// not available or the cage is not manifold.
struct SubdivResult {
  Mesh mesh;
  std::vector<double> curvature;
  LodKeys keys;  ///< rank_keys(curvature)
  /// Largest distance between a vertex's limit position from the stencils
  /// and from PrimvarRefiner::Limit (a self-check; ~1e-6 of the size).
  double limit_check = 0;
};
Result<SubdivResult> loop_subdivide(const Mesh& cage, int levels);
/// Whether the library was built with OpenSubdiv.
bool subdiv_available();

/// A view-dependent key for the runtime: importance = base[v] / distance from
/// `camera` to positions[v] (base empty: 1 for every vertex, i.e. pure
/// distance), ranked over `used` (empty = all). A vertex's projected size
/// falls as 1/distance, so far vertices go first; with a base importance
/// (e.g. curvature_magnitude) flat far regions go before curved near ones.
LodKeys view_keys(const Vec3& camera, std::span<const Vec3> positions, std::span<const double> base = {},
                  std::span<const std::uint8_t> used = {});

/// The smallest level whose kept set kept_vertices() holds at least
/// `target` vertices that some chart holds (all of them if fewer): a binary
/// search over the distinct keys, O(n log n). For rank keys the result is
/// 1 - k for the key k of the last vertex needed (exact in float: keys are on
/// the 2^-24 grid). The count can exceed `target` by the vertices that enter
/// together (equal keys).
float level_for_vertex_count(const BakedMesh& baked, std::span<const float> keys, std::size_t target);

/// Same repair on a caller-made kept set (one flag per mesh vertex); returns
/// how many vertices were dropped.
std::size_t drop_outside_hull(const BakedMesh& baked, std::vector<std::uint8_t>& kept);

/// Makes a key set crack-free for the regular-triangulation rebuild, beyond
/// what corners and drop_outside_hull() give (both measured on the shared
/// meshes, lod_test):
///  1. A boundary loop of an open mesh (a hole) with fewer than three always
///     kept vertices gets three, evenly spaced, with key 1 — else it closes up.
///  2. At coarse levels a chart's regular triangulation can hold a diagonal
///     between two of its boundary vertices that also share another chart,
///     and that chart may build the same edge: an edge in four faces. For each
///     level of `levels` (empty: a default grid of 36 levels from 1 down to 0,
///     the test levels among them), highest first, every such diagonal is
///     removed by keeping an interior vertex of the chart near it (its key is
///     raised to 1 - L). Adding an interior vertex only removes edges of the
///     chart, never adds one between boundary vertices, so the levels already
///     done stay clean, and raised keys keep the kept sets nested.
/// Levels between the grid's are not checked (a chart's kept set changes at
/// every key value); the tests check the grid's levels and more.
struct ProtectReport {
  std::size_t loop_vertices = 0;  ///< step 1
  std::size_t raised = 0;         ///< step 2: keys raised
  std::size_t unresolved = 0;     ///< diagonals no interior vertex could remove
};
ProtectReport protect_keys(const BakedMesh& baked, LodKeys& keys, std::span<const float> levels = {});

/// Counts of a kept set: vertices kept that some chart holds.
std::size_t kept_count(const BakedMesh& baked, std::span<const std::uint8_t> kept);

}  // namespace rtm

// rt_mesh/runtime/keys.h — per-vertex level-of-detail keys (paper §V.B,
// docs/DESIGN.md "LOD") that need no bake: rank keys from any importance,
// discrete curvature, a view key, the protection that keeps a key set
// crack-free, and the key a renderer uses for a primitive.
//
// A key is a float in [0, 1] per mesh vertex (LodKeys, asset/baked.h): the
// vertex is kept at level L iff key >= 1 - L. Rank keys sort the vertices the
// triangles reference by importance; the i-th most important of n gets key
// (n - 1 - i) / n, rounded to a multiple of 2^-24 (exact in float, and so is
// 1 - key). So level L keeps about a fraction L of the vertices (plus the
// chart corners, always kept), and a target vertex count maps to a level
// exactly (level_for_vertex_count). Vertices no triangle references get 0.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "rt_mesh/asset/baked.h"
#include "rt_mesh/asset/scene.h"
#include "rt_mesh/core/mesh.h"

namespace rtm {

class Executor;  // runtime/executor.h

/// Rank keys from an importance per vertex (larger = kept longer). `used`
/// (one flag per vertex; empty = all) restricts the ranking; others get 0.
/// Ties are broken by vertex id (smaller id first). NaN counts as -inf.
/// O(V log V).
LodKeys rank_keys(std::span<const double> importance, std::span<const std::uint8_t> used = {});

/// Discrete curvature magnitude sqrt(k1^2 + k2^2) = sqrt(4H^2 - 2K) per
/// vertex, from the cotangent Laplacian (mean curvature H) and the angle
/// defect (Gaussian K) over the mixed Voronoi area (Meyer et al. 2003); 0 for
/// unreferenced vertices. At a boundary vertex the cotangent Laplacian is not
/// a curvature normal, so there it is the geodesic turning of the boundary
/// (pi - angle sum) over the mixed area. O(V + F log F).
std::vector<double> curvature_magnitude(const Mesh& mesh);

/// Curvature keys: rank of curvature_magnitude() (paper §V.B, second variant).
LodKeys curvature_keys(const Mesh& mesh);

/// A view-dependent key: importance = base[v] / distance from `camera` to
/// positions[v] (base empty: 1 for every vertex, i.e. pure distance), ranked
/// over `used` (empty = all). A vertex's projected size falls as 1/distance,
/// so far vertices go first; with a base importance (e.g.
/// curvature_magnitude) flat far regions go before curved near ones.
/// O(V log V).
LodKeys view_keys(const Vec3& camera, std::span<const Vec3> positions, std::span<const double> base = {},
                  std::span<const std::uint8_t> used = {});

/// The vertices every level keeps, whatever the keys (one flag per vertex of
/// a `vertex_count`-vertex primitive): the chart corners, and on each mesh
/// boundary loop (a hole: chart boundary edges whose reverse no chart has)
/// with fewer than three corners, three evenly spaced vertices — else the
/// hole closes up. Key orders computed at bake (bake/lod_error.h) never
/// remove them; protect_keys() raises their keys to 1. O(chart boundaries log).
std::vector<std::uint8_t> always_kept(const BakedMesh& baked, std::size_t vertex_count);

/// Makes a key set crack-free for the regular-triangulation rebuild, beyond
/// what corners and drop_outside_hull() give (both measured on the shared
/// meshes, lod_test):
///  1. The vertices always_kept() adds to the corners get key 1.
///  2. For each level of `levels` (empty: a default grid of 36 levels from 1
///     down to 0, the test levels among them), highest first, every diagonal
///     between two linked boundary vertices (src/runtime/diagonal_guard.h) is
///     removed by keeping an interior vertex of the chart near it (its key is
///     raised to 1 - L). Adding an interior vertex only removes edges of the
///     chart, never adds one between boundary vertices, so the levels already
///     done stay clean, and raised keys keep the kept sets nested.
/// ChartRebuilder runs the same guard at every rebuild, so levels between the
/// grid's are safe too; protecting the keys keeps kept sets nested in L.
/// Cost: one build per chart, then the changes from level to level.
struct ProtectReport {
  std::size_t loop_vertices = 0;  ///< step 1
  std::size_t raised = 0;         ///< step 2: keys raised
  std::size_t unresolved = 0;     ///< diagonals no interior vertex could remove
};
/// `mesh_triangles` (the welded mesh's faces, baked.face_chart order) saves
/// one full triangulation per chart; charts run in parallel on `executor`.
ProtectReport protect_keys(const BakedMesh& baked, LodKeys& keys, std::span<const float> levels = {},
                           std::span<const Tri> mesh_triangles = {}, Executor* executor = nullptr);

/// The LOD keys a renderer uses for a primitive: the asset's greedy removal
/// order (lod_greedy, bake/lod_error.h) when it holds one, else its
/// curvature keys (one per vertex), otherwise curvature_keys() of the
/// welded mesh made crack-free with protect_keys() — what `rtmesh bake`
/// stores. Empty for a morph asset (its connectivity follows t, not a level).
/// Any thread.
LodKeys primitive_keys(const AssetPrimitive& primitive);

}  // namespace rtm

// rt_mesh/runtime/kept.h — which vertices a level of detail keeps
// (docs/DESIGN.md "select"; paper §IV: "discarding vertices from the
// triangulation in the parametric domain").
//
// Inclusion is decided per vertex, never per chart: a vertex shared by two
// charts is kept by both or by neither, and chart corners are always kept, so
// two charts sharing a boundary curve keep the same vertices on it and, their
// domains being convex, produce the same boundary edges (no cracks).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "rt_mesh/asset/baked.h"
#include "rt_mesh/core/math.h"
#include "rt_mesh/runtime/selection.h"

namespace rtm {

/// Kept flag per mesh vertex for `level` (clamped to [0,1]): key >= 1 - level,
/// corners always. `keys` must hold one value per mesh vertex (vertices that
/// no chart holds are ignored). Then drop_outside_hull(). O(V + chart sizes).
std::vector<std::uint8_t> kept_vertices(const BakedMesh& baked, std::span<const float> keys, float level);

/// Screen-space LOD (Selection::pixel_error > 0): vertex v is kept iff
/// errors[v] (its removal error, BakedMesh::lod_error) projects to more than
/// pixel_error pixels at its distance d from the eye:
///   errors[v] * viewport_height / (2 d tan(fov_y / 2)) > pixel_error,
/// with corners always kept (and a vertex at the eye). Then
/// drop_outside_hull(). The kept set is not one of the greedy's states, so
/// the rebuild's guards apply (ChartRebuilder); it is crack-free by the same
/// per-vertex rule. `errors` and `positions` hold one entry per mesh vertex
/// (sizes must match). O(V + chart sizes).
std::vector<std::uint8_t> kept_for_view(const BakedMesh& baked, std::span<const float> errors,
                                        std::span<const Vec3> positions, const Selection& view);

/// In every chart, drops each kept interior vertex that does not lie strictly
/// inside the convex polygon of the chart's kept boundary vertices (exact
/// orientation on the stored float uv): it would become a hull vertex of the
/// chart and open a crack along the neighbouring chart. Interior vertices
/// belong to one chart only, so the drop is local, and kept sets stay nested
/// in the level. `kept` has one flag per mesh vertex. Returns how many were
/// dropped. O(chart sizes * log).
std::size_t drop_outside_hull(const BakedMesh& baked, std::vector<std::uint8_t>& kept);

/// kept_vertices() and kept_for_view() before drop_outside_hull(): what
/// the keys ask for (ChartRebuilder peels the interior vertices outside the
/// kept boundary itself, from its kernels' changes). O(V).
std::vector<std::uint8_t> wanted_vertices(const BakedMesh& baked, std::span<const float> keys, float level);
std::vector<std::uint8_t> wanted_for_view(const BakedMesh& baked, std::span<const float> errors,
                                          std::span<const Vec3> positions, const Selection& view);

/// The vertices ordered by LOD key, for stepping from one level to another
/// in time proportional to the vertices whose flag changes (the rebuild's
/// change list) instead of O(V). Same rule as wanted_vertices(): key >=
/// 1 - level (every vertex at level 1), corners always.
/// Immutable after construction: any thread.
class LevelIndex {
 public:
  /// O(V log V).
  LevelIndex(const BakedMesh& baked, std::span<const float> keys);
  /// Appends the vertices kept at `to` but not at `from` to `came`, and
  /// those kept at `from` but not at `to` to `went`. O(changes + log V).
  void changes(float from, float to, std::vector<std::uint32_t>& came, std::vector<std::uint32_t>& went) const;
  /// Non-corner vertices kept at `level`. O(log V).
  std::size_t kept_count(float level) const;
  /// Every vertex, coarse to fine: the corners, then by key, largest first
  /// (the reverse of the bake's removal order for its greedy keys).
  const std::vector<std::uint32_t>& order() const { return order_; }

 private:
  // Non-corner vertices by key, largest first (kept at a level: a prefix).
  std::vector<float> key_;
  std::vector<std::uint32_t> vertex_;
  std::vector<std::uint32_t> order_;
};

/// Vertices of a kept set that some chart holds. O(V + chart sizes).
std::size_t kept_count(const BakedMesh& baked, std::span<const std::uint8_t> kept);

/// The smallest level whose kept set kept_vertices() holds at least
/// `target` vertices that some chart holds (all of them if fewer): a binary
/// search over the distinct keys, O(V log V). For rank keys the result is
/// 1 - k for the key k of the last vertex needed (exact in float: keys are on
/// the 2^-24 grid). The count can exceed `target` by the vertices that enter
/// together (equal keys).
float level_for_vertex_count(const BakedMesh& baked, std::span<const float> keys, std::size_t target);

/// The same counting welded positions: vertices split at uv seams (`weld`:
/// attribute vertex -> its representative, SourcePrimitive::weld; empty =
/// every vertex its own) count once, as a simplifier that welds sees them.
/// A bisection on the level, O(V log(1/eps)).
float level_for_position_count(const BakedMesh& baked, std::span<const float> keys,
                               std::span<const std::uint32_t> weld, std::size_t target);

}  // namespace rtm

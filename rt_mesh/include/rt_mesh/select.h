// rt_mesh/select.h — choosing kept vertices and rebuilding connectivity
// (DESIGN.md "select" and "rebuild"; paper §IV: "discarding vertices from the
// triangulation in the parametric domain ... we rebuild the regular
// triangulation from the remaining vertices").
//
// Inclusion is decided per vertex, never per chart: a vertex shared by two
// charts is kept by both or by neither, and chart corners are always kept, so
// two charts sharing a boundary curve keep the same vertices on it and, their
// domains being convex, produce the same boundary edges (no cracks).
#pragma once

#include <cstdint>
#include <span>
#include <unordered_map>
#include <vector>

#include "rt_mesh/bake.h"

namespace rtm {

/// Per-vertex importance in [0, 1] for one primitive (index = mesh vertex
/// id): 1 = kept at every level. A vertex is kept at level L iff
/// key >= 1 - L, so L = 1 keeps every vertex and L = 0 only the corners.
using LodKeys = std::vector<float>;

/// Kept flag per mesh vertex for `level` (clamped to [0,1]). Corners are
/// always kept. `keys` must hold one value per mesh vertex (vertices that no
/// chart holds are ignored). Then, in every chart, each kept interior vertex
/// that does not lie strictly inside the convex polygon of the chart's kept
/// boundary vertices is dropped (exact orientation on the stored float uv):
/// it would become a hull vertex of the chart and open a crack along the
/// neighbouring chart. Interior vertices belong to one chart only, so the
/// drop is local, and the kept set stays nested in L.
std::vector<std::uint8_t> kept_vertices(const BakedMesh& baked, std::span<const float> keys, float level);

/// Step 2 of protect_keys() (lod.h) for one chart and one kept set, also run by
/// ChartRebuilder on every chart it rebuilds, so the guarantee holds at every
/// level and for caller-made kept sets, not only on protect_keys()'s grid.
/// Adds interior vertices (strictly inside the kept boundary polygon, nearest
/// to the diagonal's midpoint) to `keep` (chart-local flags) until the chart's
/// regular triangulation has no diagonal between two boundary vertices that
/// also share another chart and is not an edge of the chart's full
/// triangulation. Returns the added chart-local vertices; `unresolved` counts
/// diagonals no vertex removed; `triangles` receives the final triangulation.
/// One per thread (it caches per-chart data); the BakedMesh must outlive it.
class DiagonalGuard {
 public:
  explicit DiagonalGuard(const BakedMesh& baked);
  std::vector<std::uint32_t> repair(std::uint32_t chart, std::vector<std::uint8_t>& keep,
                                    std::size_t* unresolved = nullptr, std::vector<Tri>* triangles = nullptr);

 private:
  const BakedMesh& baked_;
  std::unordered_map<std::uint32_t, std::vector<std::uint32_t>> charts_of_;  // boundary vertex -> charts
  std::vector<std::vector<std::uint64_t>> full_edges_;
  std::vector<std::uint8_t> full_done_;
};

/// Rebuilds the charts of one primitive for a kept set and assembles the
/// global triangle list (mesh vertex ids). Keeps each chart's last kept set
/// and triangles, so a rebuild only recomputes charts whose kept set changed
/// (DESIGN.md "rebuilds only the charts whose kept-vertex set changed").
///
/// Threading: one ChartRebuilder per thread; rebuild() runs CGAL and holds no
/// lock. The BakedMesh must outlive it and not change.
class ChartRebuilder {
 public:
  explicit ChartRebuilder(const BakedMesh& baked);

  /// `kept`: one flag per mesh vertex. Returns the triangles of all charts,
  /// chart by chart, counter-clockwise in each chart's domain.
  const std::vector<Tri>& rebuild(std::span<const std::uint8_t> kept);

  /// Charts recomputed by the last rebuild() call.
  std::size_t last_rebuilt_charts() const { return last_rebuilt_; }
  /// Triangle count per chart after the last rebuild().
  const std::vector<std::vector<Tri>>& chart_triangles() const { return per_chart_; }

 private:
  const BakedMesh& baked_;
  DiagonalGuard guard_;
  std::vector<std::vector<std::uint8_t>> last_keep_;  // per chart, per chart vertex
  std::vector<std::vector<Tri>> per_chart_;
  std::vector<Tri> all_;
  std::size_t last_rebuilt_ = 0;
  bool first_ = true;
};

}  // namespace rtm

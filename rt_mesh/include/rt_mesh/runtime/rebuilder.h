// rt_mesh/runtime/rebuilder.h — rebuilding connectivity from the stored
// weighted uv points (docs/DESIGN.md "rebuild"; paper §IV: "we rebuild the
// regular triangulation from the remaining vertices"), for LOD and morph
// behind one interface.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "rt_mesh/asset/baked.h"
#include "rt_mesh/asset/scene.h"
#include "rt_mesh/core/regular.h"
#include "rt_mesh/runtime/selection.h"

namespace rtm {

class DiagonalGuard;  // src/runtime/diagonal_guard.h

/// The regular triangulation of a chart's stored values, in mesh vertex ids.
/// `keep` (per chart vertex, empty = all) selects a subset (LOD).
/// O(n log n) expected; any thread.
RegularTriangulation rebuild_chart(const BakedChart& chart, std::span<const std::uint8_t> keep = {});

/// Rebuilds the charts of one primitive for a kept set. Keeps each chart's
/// last kept set and triangles, so a rebuild only recomputes charts whose
/// kept set changed (docs/DESIGN.md "rebuilds only the charts whose
/// kept-vertex set changed"). Every chart it rebuilds also goes through the
/// linked-diagonal guard (docs/DESIGN.md "Crack-free boundaries"), so the
/// result is crack-free at every level and for caller-made kept sets.
///
/// Threading: one ChartRebuilder per thread; rebuild() runs CGAL and holds no
/// lock. The BakedMesh must outlive it and not change.
class ChartRebuilder {
 public:
  explicit ChartRebuilder(const BakedMesh& baked);
  ~ChartRebuilder();
  ChartRebuilder(const ChartRebuilder&) = delete;
  ChartRebuilder& operator=(const ChartRebuilder&) = delete;

  /// `kept`: one flag per mesh vertex. Returns the triangles of all charts,
  /// chart by chart, counter-clockwise in each chart's domain. Cost: one
  /// regular triangulation (O(n log n)) and the guard per changed chart.
  const std::vector<Tri>& rebuild(std::span<const std::uint8_t> kept);

  /// Charts recomputed by the last rebuild() call.
  std::size_t last_rebuilt_charts() const { return last_rebuilt_; }
  /// The triangles of every chart after the last rebuild().
  const std::vector<std::vector<Tri>>& chart_triangles() const { return per_chart_; }

 private:
  const BakedMesh& baked_;
  std::unique_ptr<DiagonalGuard> guard_;
  std::vector<std::vector<std::uint8_t>> last_keep_;  // per chart, per chart vertex
  std::vector<std::vector<Tri>> per_chart_;
  std::vector<Tri> all_;
  std::size_t last_rebuilt_ = 0;
  bool first_ = true;
};

/// Kept flag per attribute vertex for a selection: kept_for_view() when the
/// selection asks for a screen-space error and the asset stores lod_error,
/// else kept_vertices() on the level (corners always kept). Any thread.
std::vector<std::uint8_t> kept_for_selection(const AssetPrimitive& primitive, std::span<const float> keys,
                                             const Selection& selection);

/// One primitive's connectivity for any Selection: the LOD path (kept set,
/// ChartRebuilder, only changed charts) or, for a morph asset, the morph
/// evaluation at t (runtime/morph_eval.h). What an engine's rebuild worker
/// runs; the index list it writes is the one draw call of the primitive.
///
/// Threading: one per thread; rebuild() runs CGAL and holds no lock. The
/// primitive and the keys must outlive it and not change.
class PrimitiveRebuilder {
 public:
  PrimitiveRebuilder(const AssetPrimitive& primitive, std::span<const float> keys);
  ~PrimitiveRebuilder();
  PrimitiveRebuilder(const PrimitiveRebuilder&) = delete;
  PrimitiveRebuilder& operator=(const PrimitiveRebuilder&) = delete;

  /// Rebuilds for `selection`; returns the triangles of every chart. Cost:
  /// the kept set (O(V)) and the changed charts (LOD), or every chart (morph).
  const std::vector<std::vector<Tri>>& rebuild(const Selection& selection);
  /// Charts recomputed by the last rebuild() (a morph recomputes them all).
  std::size_t last_rebuilt_charts() const { return last_rebuilt_; }
  /// 3 * the triangles of the last rebuild().
  std::size_t index_count() const;
  /// Upper bound of index_count() over every selection (index_capacity()).
  std::size_t index_capacity() const { return capacity_; }
  /// Writes the last rebuild's index list (assemble_indices) into `out`,
  /// which holds at least index_count() entries; returns the count.
  std::size_t write_indices(std::span<std::uint32_t> out) const;

 private:
  const AssetPrimitive& primitive_;
  std::span<const float> keys_;
  std::vector<std::uint32_t> vertex_chart_;
  std::size_t capacity_ = 0;
  std::unique_ptr<ChartRebuilder> lod_;
  std::vector<std::vector<Tri>> morph_tris_;
  const std::vector<std::vector<Tri>>* current_ = nullptr;
  std::size_t last_rebuilt_ = 0;
};

/// The index list for a selection, rebuilt from scratch by a fresh
/// PrimitiveRebuilder: what an instance must show for it. Any thread (tests).
std::vector<std::uint32_t> reference_indices(const AssetPrimitive& primitive, std::span<const float> keys,
                                             const Selection& selection);

}  // namespace rtm

// rt_mesh/runtime/rebuilder.h — rebuilding connectivity from the stored
// weighted uv points (docs/DESIGN.md "rebuild"; paper §IV: "we rebuild the
// regular triangulation from the remaining vertices"), for LOD and morph
// behind one interface.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include "rt_mesh/asset/baked.h"
#include "rt_mesh/asset/scene.h"
#include "rt_mesh/core/regular.h"
#include "rt_mesh/runtime/selection.h"

namespace rtm {

class DiagonalGuard;  // src/runtime/diagonal_guard.h
class Executor;       // runtime/executor.h

/// The regular triangulation of a chart's stored values, in mesh vertex ids.
/// `keep` (per chart vertex, empty = all) selects a subset (LOD).
/// O(n log n) expected; any thread.
RegularTriangulation rebuild_chart(const BakedChart& chart, std::span<const std::uint8_t> keep = {});

/// Rebuilds the charts of one primitive for a kept set. Each chart keeps its
/// regular triangulation alive (DynamicRegular): a rebuild inserts and
/// removes only the vertices whose kept flag changed, and skips charts whose
/// kept set did not change (docs/DESIGN.md "rebuild"). Every chart it
/// rebuilds also goes through the linked-diagonal guard (docs/DESIGN.md
/// "Crack-free boundaries"), so the result is crack-free at every level and
/// for caller-made kept sets. The triangles of a chart are the same set as a
/// fresh rebuild_chart() of the guarded kept set gives (in generic position;
/// their order is the triangulation's); tests compare them as sets.
///
/// Charts are rebuilt in parallel on the executor given to rebuild() (null:
/// on the calling thread).
///
/// Threading: one ChartRebuilder is used by one caller at a time (its
/// parallel work stays inside rebuild()). The BakedMesh must outlive it and
/// not change.
class ChartRebuilder {
 public:
  /// `mesh_triangles`: the mesh's faces in the charts' ids, in the order of
  /// baked.face_chart (chart_id_triangles() for an asset primitive), from
  /// which the guard takes the charts' full edges in O(F); empty: one full
  /// triangulation per chart at construction.
  /// `weld` (per vertex, empty = identity): which vertex ids are one position
  /// (the sides of a uv seam), for the guard's links between charts.
  explicit ChartRebuilder(const BakedMesh& baked, std::span<const Tri> mesh_triangles = {},
                          std::span<const std::uint32_t> weld = {});
  ~ChartRebuilder();
  ChartRebuilder(const ChartRebuilder&) = delete;
  ChartRebuilder& operator=(const ChartRebuilder&) = delete;

  /// `kept`: one flag per mesh vertex. Updates every chart whose kept set
  /// changed (in parallel on `executor`). Cost: O(V) to compare kept sets,
  /// plus per changed chart O(changes log n) (or a fresh build when most of
  /// it changed) and its triangle list.
  void update(std::span<const std::uint8_t> kept, Executor* executor = nullptr);
  /// update(), then the triangles of all charts, chart by chart,
  /// counter-clockwise in each chart's domain.
  const std::vector<Tri>& rebuild(std::span<const std::uint8_t> kept, Executor* executor = nullptr);

  /// Charts recomputed by the last update().
  std::size_t last_rebuilt_charts() const { return last_rebuilt_; }
  /// Vertices inserted or removed by the last update(), guard vertices included.
  std::size_t last_changes() const { return last_changes_; }
  /// The triangles of every chart after the last update().
  const std::vector<std::vector<Tri>>& chart_triangles() const { return per_chart_; }
  /// Why a chart's last triangulation is not a valid disk (empty: it is):
  /// every chart rebuilt is checked (check_chart_triangles). A chart whose
  /// stored values were altered after the bake shows here.
  const std::string& chart_problem(std::size_t chart) const { return problem_[chart]; }
  /// The first chart with a problem after the last update(), or SIZE_MAX.
  std::size_t first_bad_chart() const { return first_bad_; }
  /// The charts the last update() rebuilt.
  const std::vector<std::size_t>& last_rebuilt_list() const { return todo_; }

 private:
  void update_chart(std::size_t c);
  const BakedMesh& baked_;
  std::unique_ptr<DiagonalGuard> guard_;
  std::vector<DynamicRegular> rt_;                    // per chart
  std::vector<std::vector<std::uint8_t>> target_;     // per chart: the kept set asked for last
  std::vector<std::vector<std::uint8_t>> next_;       // per chart: the kept set asked for now
  std::vector<std::uint8_t> changed_;
  std::vector<std::size_t> changes_;
  std::vector<std::vector<Tri>> per_chart_;
  std::vector<std::string> problem_;                  // per chart: check_chart_triangles() of the last rebuild
  std::vector<std::vector<Tri>> local_;               // per chart: scratch, the triangles in chart-local ids
  std::vector<std::uint32_t> identity_;               // 0, 1, 2, ... (chart-local ids)
  std::size_t first_bad_ = SIZE_MAX;
  std::vector<std::size_t> todo_;
  std::vector<Tri> all_;
  std::size_t last_rebuilt_ = 0, last_changes_ = 0;
  bool first_ = true;
};

/// Whether `tris` (chart-local ids) is a valid rebuild of `chart` for the
/// kept set `keep` (chart-local, the set as asked; interior vertices not in it
/// may appear, the guard adds them): every triangle counter-clockwise with
/// positive area in the stored uv, no directed edge twice, the open edges
/// exactly the chords between consecutive kept boundary vertices, Euler
/// characteristic 1. Empty when valid, else the first problem
/// ("boundary edge (3,9) is not a chord of the kept boundary"). O(T log T).
std::string check_chart_triangles(const BakedChart& chart, std::span<const std::uint8_t> keep,
                                  std::span<const Tri> tris);

/// The primitive's full-detail faces in the ids its charts use (the order of
/// baked.face_chart): each attribute vertex as itself where a chart lists it,
/// else its welded representative (glTF seam copies weld to the vertex the
/// bake used; an OBJ split by --repair keeps its copies, which weld again by
/// position on load). What ChartRebuilder's guard takes. O(V + F). Any thread.
std::vector<Tri> chart_id_triangles(const AssetPrimitive& primitive);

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
/// Threading: one caller at a time; rebuild() runs CGAL (on `executor`'s
/// threads too when given) and holds no lock. The primitive and the keys
/// must outlive it and not change.
class PrimitiveRebuilder {
 public:
  PrimitiveRebuilder(const AssetPrimitive& primitive, std::span<const float> keys);
  ~PrimitiveRebuilder();
  PrimitiveRebuilder(const PrimitiveRebuilder&) = delete;
  PrimitiveRebuilder& operator=(const PrimitiveRebuilder&) = delete;

  /// Rebuilds for `selection`; returns the triangles of every chart. Cost:
  /// the kept set (O(V)) and the changed charts (LOD, incremental), or every
  /// chart (morph); charts run in parallel on `executor` (null: this thread).
  const std::vector<std::vector<Tri>>& rebuild(const Selection& selection, Executor* executor = nullptr);
  /// Charts recomputed by the last rebuild() (a morph recomputes them all).
  std::size_t last_rebuilt_charts() const { return last_rebuilt_; }
  /// 3 * the triangles of the last rebuild().
  std::size_t index_count() const;
  /// Upper bound of index_count() over every selection (index_capacity()).
  std::size_t index_capacity() const { return capacity_; }
  /// Writes the last rebuild's index list (assemble_indices) into `out`,
  /// which holds at least index_count() entries; returns the count. Charts
  /// are written in parallel on `executor` (null: this thread).
  std::size_t write_indices(std::span<std::uint32_t> out, Executor* executor = nullptr) const;
  /// Untrusted connectivity (issue 17): when the charts disagree with the
  /// stored faces at construction (check_chart_faces), or a rebuilt chart fails
  /// check_chart_triangles() — the asset's uv or weights were altered after
  /// the bake — the primitive falls back for good to its stored full-detail
  /// triangles (the glTF indices, grouped by face_chart), and this says why
  /// ("chart 12: ..."); empty while it rebuilds normally. Morph charts are
  /// not checked (force_fallback still applies).
  const std::string& fallback() const { return fallback_; }
  /// Falls back now (e.g. the caller verified the charts at load and found
  /// them wrong).
  void force_fallback(const std::string& why);

 private:
  const AssetPrimitive& primitive_;
  std::span<const float> keys_;
  std::vector<std::uint32_t> vertex_chart_;
  std::size_t capacity_ = 0;
  std::vector<Tri> mesh_triangles_;  // chart_id_triangles(), for the guard
  std::unique_ptr<ChartRebuilder> lod_;
  std::vector<std::vector<Tri>> morph_tris_;
  const std::vector<std::vector<Tri>>* current_ = nullptr;
  std::size_t last_rebuilt_ = 0;
  void use_stored_triangles();
  std::string check_across_charts();
  std::string fallback_;
  // Across charts: each chart's directed edges between two chart-boundary
  // vertices (in position ids), and how many charts build each.
  std::vector<std::uint8_t> on_boundary_;
  std::vector<std::vector<std::uint64_t>> chords_;
  std::unordered_map<std::uint64_t, std::uint32_t> chord_count_;
  std::vector<std::vector<Tri>> stored_;
};

/// The index list for a selection, rebuilt from scratch by a fresh
/// PrimitiveRebuilder: what an instance must show for it. Any thread (tests).
std::vector<std::uint32_t> reference_indices(const AssetPrimitive& primitive, std::span<const float> keys,
                                             const Selection& selection);

}  // namespace rtm

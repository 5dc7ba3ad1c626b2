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
#include "rt_mesh/runtime/morph_eval.h"
#include "rt_mesh/runtime/indices.h"
#include "rt_mesh/runtime/selection.h"

namespace rtm {

class DiagonalGuard;  // src/runtime/diagonal_guard.h
class Executor;       // runtime/executor.h
class LevelIndex;     // runtime/kept.h

/// The regular triangulation of a chart's stored values, in mesh vertex ids.
/// `keep` (per chart vertex, empty = all) selects a subset (LOD).
/// O(n log n) expected; any thread.
RegularTriangulation rebuild_chart(const BakedChart& chart, std::span<const std::uint8_t> keep = {});

/// Rebuilds the charts of one primitive for a kept set, output-sensitively
/// (docs/DESIGN.md "rebuild"). Each chart keeps its regular triangulation
/// alive (DynamicRegular, seeded from the stored full-detail triangles and
/// verified once at construction). A change list (which vertices came and
/// went) touches only the charts that hold them; in each, the kernel
/// removes and inserts only those points, then
///  - peels: a kept interior point that became a hull vertex lies outside
///    the polygon of the kept boundary vertices (it would open a crack along
///    the neighbour chart), so it leaves until the boundary around it returns
///    (the same set as drop_outside_hull(), found from the kernel's changes);
///  - guards: the linked-diagonal guard (docs/DESIGN.md "Crack-free
///    boundaries") adds interior vertices until no diagonal between two
///    linked boundary vertices is left;
///  - checks: every kept boundary vertex is a hull vertex and the hull has
///    no other (so the hull is exactly the kept chords), and no directed edge
///    between chart-boundary vertices is built by two charts.
/// The triangles live in an IndexPool (one contiguous index list patched in
/// place from the kernels' face logs): a step costs in proportion to what
/// changed. Steps that remove most of something cost what is left instead:
/// a chart losing more points than half of those it keeps is built afresh
/// (coarse to fine), and a step removing most of the list writes a fresh
/// list. The triangles of a chart are the same set as a fresh
/// ChartRebuilder gives for the same kept set; tests compare them as sets.
///
/// Charts are updated in parallel on the executor given (null: the calling
/// thread); the pool is patched serially after them (O(changed triangles)).
///
/// Threading: one ChartRebuilder is used by one caller at a time (its
/// parallel work stays inside update()). The BakedMesh must outlive it and
/// not change.
class ChartRebuilder {
 public:
  /// `mesh_triangles`: the mesh's faces in the charts' ids, in the order of
  /// baked.face_chart (chart_id_triangles() for an asset primitive): each
  /// chart's kernel is seeded from its faces and the guard takes the charts'
  /// full edges from them; empty: each chart's own regular triangulation
  /// (computed once here) is its seed. A chart whose faces are not the
  /// regular triangulation of its stored values is reported by
  /// chart_problem() from the start.
  /// `weld` (per vertex, empty = identity): which vertex ids are one position
  /// (the sides of a uv seam), for the guard's links between charts.
  /// `vertex_chart` (per vertex, empty = none): the chart each vertex belongs
  /// to for the index list's provoking vertex (vertex_charts()).
  /// O(V + F * degree).
  /// `pool` (null: its own): where the index list lives; a caller that
  /// also writes other lists into it (PrimitiveRebuilder's fallback and
  /// morph) keeps one generation count for all of them.
  /// `insertion_order` (mesh vertex ids, coarse to fine: LevelIndex::order();
  /// empty: none): a chart whose first update asks for less than three
  /// quarters of it is built by inserting in this order instead of from its
  /// seed.
  explicit ChartRebuilder(const BakedMesh& baked, std::span<const Tri> mesh_triangles = {},
                          std::span<const std::uint32_t> weld = {}, std::span<const std::uint32_t> vertex_chart = {},
                          IndexPool* pool = nullptr, std::span<const std::uint32_t> insertion_order = {});
  ~ChartRebuilder();
  ChartRebuilder(const ChartRebuilder&) = delete;
  ChartRebuilder& operator=(const ChartRebuilder&) = delete;

  /// `kept`: one flag per mesh vertex (shorter: the rest not kept). Diffs
  /// against the current set (O(V) byte compare), then update_changes().
  void update(std::span<const std::uint8_t> kept, Executor* executor = nullptr);
  /// The vertices (mesh ids) whose kept flag turned on (`came`) and off
  /// (`went`); entries already in that state are ignored. O(changes) plus
  /// their retriangulation.
  void update_changes(std::span<const std::uint32_t> came, std::span<const std::uint32_t> went,
                      Executor* executor = nullptr);
  /// update(), then the triangles of all charts, chart by chart,
  /// counter-clockwise in each chart's domain. O(triangles): for tests and tools.
  const std::vector<Tri>& rebuild(std::span<const std::uint8_t> kept, Executor* executor = nullptr);

  /// The kept flag per mesh vertex now (as asked; peeled and guard vertices
  /// are not in it).
  const std::vector<std::uint8_t>& kept() const { return want_; }
  /// The index list: every chart's triangles, each rotated so its first
  /// vertex is one of its chart's (vertex_chart), in no particular order.
  const IndexPool& pool() const { return *pool_; }

  /// Charts recomputed by the last update().
  std::size_t last_rebuilt_charts() const { return last_rebuilt_; }
  /// Points inserted or removed by the last update(), peeled and guard vertices included.
  std::size_t last_changes() const { return last_changes_; }
  /// The triangles of every chart (mesh ids), from the kernels. O(triangles).
  const std::vector<std::vector<Tri>>& chart_triangles() const;
  /// Why a chart cannot be rebuilt from its stored values (empty: it can):
  /// its seed failed, a kept boundary vertex is not a hull vertex, or the
  /// hull has a vertex that is not a kept boundary vertex. Charts are built
  /// (and their seeds verified) at the first update().
  const std::string& chart_problem(std::size_t chart) const;
  /// The first chart with a problem after the last update(), or SIZE_MAX.
  std::size_t first_bad_chart() const { return first_bad_; }
  /// Two charts building one directed edge (they overlap), after the last
  /// update(); empty when none do.
  const std::string& overlap() const { return overlap_; }
  /// The charts the last update() rebuilt.
  const std::vector<std::size_t>& last_rebuilt_list() const { return todo_; }
  /// Chart c's kernel (its asked points: the kept ones minus the peeled,
  /// plus guard vertices): for tests that compare it with an oracle.
  const DynamicRegular& kernel(std::size_t chart) const;

 private:
  struct Chart;
  void update_chart(Chart& ch, std::size_t c);
  void build_chart(Chart& ch, std::size_t c);
  static void give_hints(Chart& ch);
  void place(std::size_t c, std::uint32_t face, std::vector<std::uint32_t>* free_positions = nullptr);
  void close_holes();
  void repack();
  void patch_pool();
  void count_chords(const Tri& t, unsigned mask, int delta, std::size_t c);
  const BakedMesh& baked_;
  std::unique_ptr<DiagonalGuard> guard_;
  std::vector<Chart> charts_;
  std::vector<std::uint32_t> where_off_, where_;  // mesh vertex -> (chart << 32 | local) entries, CSR
  std::vector<std::uint64_t> where_pair_;
  std::vector<std::uint8_t> want_;        // per mesh vertex: kept as asked
  std::vector<std::uint8_t> on_rim_;      // per mesh vertex: on some chart's boundary
  std::vector<std::uint32_t> vertex_chart_;
  IndexPool own_pool_;
  IndexPool* pool_ = nullptr;
  std::vector<std::uint64_t> owner_;      // pool position -> (chart << 32 | face)
  /// Counts per directed edge between rim vertices (open addressing, linear
  /// probing with backward-shift deletion: the pool's hot path).
  struct EdgeCounts {
    std::vector<std::uint64_t> key;
    std::vector<std::uint32_t> count;
    std::size_t size = 0;
    std::uint32_t add(std::uint64_t k);
    void sub(std::uint64_t k);
    void clear() { key.clear(), count.clear(), size = 0; }
  };
  EdgeCounts chord_count_;
  /// The id an edge end is counted under: its welded position (the sides of a
  /// uv seam are one), except at positions where the stored faces are not
  /// manifold (an input split by --repair: its sheets weld again by
  /// position), whose copies count apart.
  std::vector<std::uint32_t> chord_id_;
  std::string overlap_;
  std::vector<std::size_t> todo_;
  mutable std::vector<std::vector<Tri>> per_chart_;
  std::vector<Tri> all_;
  std::vector<std::uint32_t> came_, went_;
  std::vector<std::uint32_t> holes_;     // pool positions freed by the update and not taken again
  std::vector<std::uint64_t> waiting_;   // (chart << 32 | face): new faces with no freed place of their chart
  std::size_t first_bad_ = SIZE_MAX;
  std::size_t last_rebuilt_ = 0, last_changes_ = 0;
  bool all_built_ = false;
};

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

/// One primitive's connectivity for any Selection: the LOD path (a change
/// list from the last selection, ChartRebuilder, only the charts that hold
/// a changed vertex) or, for a morph asset, the morph evaluation at t
/// (runtime/morph_eval.h). What an engine's rebuild job runs. Its index list
/// is one IndexPool: the engine's index slots replay what changed since
/// they were last written (copy_changes), so a step's upload is
/// proportional to the change too.
///
/// Threading: one caller at a time; rebuild() runs on `executor`'s threads
/// too when given and holds no lock. The primitive and the keys must outlive
/// it and not change.
class PrimitiveRebuilder {
 public:
  /// Seeds every chart from the stored full-detail triangles (verified:
  /// a chart that is not the regular triangulation of its stored values makes
  /// the primitive fall back, see fallback()). O(V + F * degree).
  PrimitiveRebuilder(const AssetPrimitive& primitive, std::span<const float> keys);
  ~PrimitiveRebuilder();
  PrimitiveRebuilder(const PrimitiveRebuilder&) = delete;
  PrimitiveRebuilder& operator=(const PrimitiveRebuilder&) = delete;

  /// Rebuilds for `selection`. Cost: a level after a level is O(vertices
  /// whose flag changed) to select (LevelIndex) and to rebuild; a
  /// screen-space selection is O(V) to select, then the same; a morph t
  /// rebuilds every chart; charts run in parallel on `executor` (null: this
  /// thread).
  void rebuild(const Selection& selection, Executor* executor = nullptr);
  /// Charts recomputed by the last rebuild() (a morph recomputes them all).
  std::size_t last_rebuilt_charts() const { return last_rebuilt_; }
  /// Vertices whose kept flag changed in the last rebuild() (LOD; a morph: 0).
  std::size_t last_changed_vertices() const { return last_changed_; }
  /// 3 * the triangles of the last rebuild().
  std::size_t index_count() const { return 3 * pool_.size(); }
  /// Upper bound of index_count() over every selection (index_capacity()).
  std::size_t index_capacity() const { return capacity_; }
  /// Writes the whole index list into `out`, which holds at least
  /// index_count() entries; returns the count. O(triangles).
  std::size_t write_indices(std::span<std::uint32_t> out) const;
  /// Brings a copy of the list that holds generation `since` (0: never
  /// written) up to date: IndexPool::copy_changes. Returns the index count.
  std::size_t copy_changes(std::uint64_t since, std::span<std::uint32_t> out, std::vector<IndexRange>& ranges) const {
    return pool_.copy_changes(since, out, ranges);
  }
  /// Closes the list's generation; a copy made from now holds the returned one.
  std::uint64_t publish() { return pool_.publish(); }
  /// Every copy holds at least generation `oldest`.
  void trim(std::uint64_t oldest) { pool_.trim(oldest); }
  /// The triangles of every chart after the last rebuild (mesh ids; the
  /// fallback's stored triangles grouped by chart). O(triangles): tests and tools.
  const std::vector<std::vector<Tri>>& chart_triangles() const;
  /// Untrusted connectivity (issue 17, 24): when a chart's stored faces (its
  /// seed) are not the regular triangulation of its stored values or do not
  /// close on its stored boundary loop, or a rebuild finds a
  /// kept boundary vertex off its chart's hull, a hull vertex that is not a
  /// kept boundary vertex, or two charts building one edge — the asset's uv or
  /// weights were altered after the bake — the primitive falls back for good
  /// to its stored full-detail triangles (the glTF indices), and this says
  /// why ("chart 12: ..."); empty while it rebuilds normally. Morph charts
  /// are not checked (force_fallback still applies).
  const std::string& fallback() const { return fallback_; }
  /// Falls back now (e.g. the caller verified the charts at load and found
  /// them wrong).
  void force_fallback(const std::string& why);
  /// The LOD path's chart rebuilder (null for a morph asset).
  const ChartRebuilder* lod() const { return lod_.get(); }

 private:
  const AssetPrimitive& primitive_;
  std::span<const float> keys_;
  std::vector<std::uint32_t> vertex_chart_;
  std::size_t capacity_ = 0;
  IndexPool pool_;
  std::unique_ptr<ChartRebuilder> lod_;
  std::unique_ptr<LevelIndex> levels_;
  bool at_level_ = false;  // the kept set is a level's (levels_ can step it)
  float level_ = 1.0f;
  std::vector<std::uint32_t> came_, went_;
  std::vector<std::uint8_t> wanted_;
  mutable std::vector<std::vector<Tri>> tris_;
  std::size_t last_rebuilt_ = 0, last_changed_ = 0;
  void fill_pool(const std::vector<std::vector<Tri>>& per_chart);
  std::string fallback_;
  bool morph_ = false;
  std::unique_ptr<MorphEvaluator> morph_eval_;  // built at the first morph rebuild; keeps the charts from t to t
};

/// The index list for a selection, rebuilt from scratch by a fresh
/// PrimitiveRebuilder: what an instance must show for it. Any thread (tests).
std::vector<std::uint32_t> reference_indices(const AssetPrimitive& primitive, std::span<const float> keys,
                                             const Selection& selection);

}  // namespace rtm

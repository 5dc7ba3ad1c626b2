// Internal to the runtime part: the linked-diagonal guard that ChartRebuilder
// runs on every chart it rebuilds and protect_keys() runs over a grid of
// levels (docs/DESIGN.md "Crack-free boundaries").
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "rt_mesh/asset/baked.h"
#include "rt_mesh/core/math.h"
#include "rt_mesh/core/regular.h"

namespace rtm {

/// At coarse levels a chart's regular triangulation can hold a diagonal
/// between two of its boundary vertices that also share another chart, and
/// that chart may build the same edge: an edge in four faces. repair() adds
/// interior vertices (strictly inside the kept boundary polygon, nearest to
/// the diagonal's midpoint) to the chart's triangulation until it has no
/// such diagonal that is not an edge of the chart's full triangulation.
///
/// Immutable after construction: repair() is const and may run for
/// different charts on different threads at once.
/// Each chart's faces in its own local ids: a mesh face of chart c (by
/// baked.face_chart) uses each vertex as the chart's vertex of that id, else
/// the chart's vertex at that welded position (the sides of a uv seam). A
/// face with a vertex the chart does not hold becomes {UINT32_MAX x3} (a
/// caller that verifies refuses it). O(V + F).
std::vector<std::vector<Tri>> chart_local_triangles(const BakedMesh& baked, std::span<const Tri> mesh_triangles,
                                                    std::span<const std::uint32_t> weld);

class DiagonalGuard {
 public:
  /// `mesh_triangles`: the mesh's faces in the ids of `baked`, in the order
  /// of baked.face_chart (what bake_mesh() was given); the charts' full edges
  /// come from them in O(F). Empty: from each chart's full regular
  /// triangulation (one full rebuild at construction).
  /// `weld` (per vertex id, empty = identity): charts share a boundary vertex
  /// when they hold the same position — the two sides of a uv seam hold
  /// different attribute vertices there.
  explicit DiagonalGuard(const BakedMesh& baked, std::span<const Tri> mesh_triangles = {},
                         std::span<const std::uint32_t> weld = {});
  /// The same from each chart's full triangles in chart-local ids
  /// (chart_local_triangles()). O(V + F).
  DiagonalGuard(const BakedMesh& baked, const std::vector<std::vector<Tri>>& local_triangles,
                std::span<const std::uint32_t> weld);

  /// Chart c's triangulation `rt` (its hull the kept boundary: interior
  /// points outside it are not in it); inserts guard vertices (interior
  /// points rt does not hold, strictly inside the hull, nearest to the
  /// diagonal's midpoint) until no bad diagonal is left (at most 64 rounds).
  /// Appends the added chart-local vertices to `added`; `unresolved` counts
  /// diagonals no vertex removed. Cost: after an incremental change (since
  /// rt's log was cleared), the faces it created — every new edge is in
  /// one — else every face; plus a scan of the chart per bad diagonal
  /// (rare). `check_all`: every face even after an incremental change — what
  /// a caller whose last repair left diagonals unresolved must ask, since
  /// those old edges may be repairable now (a boundary vertex came back and
  /// a guard vertex is inside the hull again).
  void repair(std::uint32_t c, DynamicRegular& rt, std::vector<std::uint32_t>& added,
              std::size_t* unresolved = nullptr, bool check_all = false) const;

 private:
  struct Chart {
    std::vector<std::uint8_t> on_boundary;                 // per chart vertex
    std::vector<std::uint8_t> has_links;                   // per chart vertex: a boundary vertex shared with another chart
    std::vector<std::uint32_t> boundary;                   // loop order, chart-local
    std::vector<std::uint32_t> others_off, others;         // per boundary position (CSR): the other charts holding it, sorted
    std::vector<std::uint32_t> position;                   // chart-local -> boundary position (or UINT32_MAX)
    std::vector<EdgeKey> full_edges;                       // sorted, chart-local, both ends on the boundary
  };
  void init(const std::vector<std::vector<Tri>>& local_triangles, std::span<const std::uint32_t> weld);
  bool linked(const Chart& ch, std::uint32_t a, std::uint32_t b) const;
  const BakedMesh& baked_;
  std::vector<Chart> charts_;
};

}  // namespace rtm

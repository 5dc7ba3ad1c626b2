// rt_mesh/core/regular.h — regular (weighted Delaunay) triangulations, paper §III.A.
//
// The reconstruction side of the method: given weighted points, build their
// regular triangulation with CGAL's Regular_triangulation_2 (exact predicates,
// range insertion with spatial sorting) and return its triangles in the
// caller's vertex ids. CGAL stays inside regular_cgal.cpp; no CGAL type leaks.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "rt_mesh/core/math.h"

namespace rtm {

struct RegularTriangulation {
  std::vector<Tri> triangles;   ///< finite faces, counter-clockwise, in caller ids
  std::size_t hidden = 0;       ///< points that did not become vertices
  std::size_t vertices = 0;     ///< points that did
};

/// Regular triangulation of the weighted points (points[i], weights[i]).
/// `ids` maps each input point to the id written into the triangles; empty
/// means the index itself. Requires points.size() == weights.size() (and ==
/// ids.size() when ids is not empty) and finite values. Runs in
/// O(n log n) expected time; safe to call from several threads at once.
RegularTriangulation regular_triangulation(std::span<const Vec2> points,
                                           std::span<const double> weights,
                                           std::span<const std::uint32_t> ids = {});

/// Same, for float32 data exactly as stored in an asset (converted to double
/// losslessly, so the exact predicates decide on the stored values).
RegularTriangulation regular_triangulation(std::span<const float> uv_xy,
                                           std::span<const float> weights,
                                           std::span<const std::uint32_t> ids = {});

/// A chart's regular triangulation kept alive between rebuilds (incremental
/// LOD, docs/DESIGN.md "rebuild"): the chart's m weighted points are fixed at
/// construction (float32 as stored), and assign() makes the triangulation's
/// vertex set any subset by inserting and removing only the points whose flag
/// changed (CGAL insert with a hint after a spatial sort of the batch,
/// CGAL remove), or by a fresh range insertion when most of them changed. In
/// generic position (no four co-power-circular points, the case on every
/// test mesh) the triangles are exactly those of a fresh regular_triangulation
/// of the subset; their order is the triangulation's own. Points are
/// identified by their chart-local index 0 .. m-1.
///
/// Threading: one object is used by one thread at a time; distinct objects
/// are independent. CGAL stays in regular_cgal.cpp.
class DynamicRegular {
 public:
  DynamicRegular(std::span<const float> uv_xy, std::span<const float> weights);
  ~DynamicRegular();
  DynamicRegular(DynamicRegular&&) noexcept;
  DynamicRegular& operator=(DynamicRegular&&) noexcept;

  /// Makes the vertex set `keep` (one flag per point). Returns how many
  /// points were inserted or removed; O(changes log m) expected, or O(k log k)
  /// for a fresh build of k kept points when more than a quarter of them change.
  std::size_t assign(std::span<const std::uint8_t> keep);
  /// Adds one point (no-op if present).
  void insert(std::uint32_t point);
  /// Whether point i is a vertex now (a hidden point is not).
  bool has_vertex(std::uint32_t point) const;
  /// The points asked for (inserted and not removed), hidden ones included.
  std::size_t size() const;
  /// Points inserted but hidden (not vertices); 0 for a baked chart's subsets.
  std::size_t hidden() const;
  /// The finite triangles, counter-clockwise, each point mapped through `ids`
  /// (ids[i] for point i); none while fewer than three points span the plane.
  /// O(triangles).
  void triangles(std::span<const std::uint32_t> ids, std::vector<Tri>& out) const;
  /// The points adjacent to point i (finite neighbours); empty if i is not a vertex.
  void neighbours(std::uint32_t point, std::vector<std::uint32_t>& out) const;
  /// Whether points a and b are adjacent now.
  bool adjacent(std::uint32_t a, std::uint32_t b) const;
  /// What the last assign() may have given a new edge: false when it built
  /// the triangulation afresh (any edge may be new); else `touched()` lists
  /// every endpoint of a new edge — the points it inserted and the former
  /// neighbours of the points it removed (an insertion's new edges all end at
  /// the inserted point; a removal's lie in the removed point's link).
  bool last_assign_incremental() const;
  const std::vector<std::uint32_t>& touched() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rtm

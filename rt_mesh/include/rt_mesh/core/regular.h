// rt_mesh/core/regular.h — regular (weighted Delaunay) triangulations,
// paper §III.A, computed by the runtime's own kernel (written here,
// permissive; docs/DESIGN.md "The runtime kernel"). CGAL's
// Regular_triangulation_2 is the tests' oracle (rt_mesh/cgal/), never linked
// by this part.
//
// Every decision is an exact predicate on the stored values with the
// lexicographic symbolic perturbation (core/predicates.h), so the
// triangulation of a point set is unique — the same as CGAL's — whatever the
// order of insertions and removals.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "rt_mesh/core/math.h"
#include "rt_mesh/core/result.h"

namespace rtm {

struct RegularTriangulation {
  std::vector<Tri> triangles;   ///< finite faces, counter-clockwise, in caller ids
  std::size_t hidden = 0;       ///< points that did not become vertices
  std::size_t vertices = 0;     ///< points that did
};

/// Regular triangulation of the weighted points (points[i], weights[i]).
/// `ids` maps each input point to the id written into the triangles; empty
/// means the index itself. Requires points.size() == weights.size() (and ==
/// ids.size() when ids is not empty) and finite values. Insertion in Hilbert
/// order, O(n log n) expected; safe to call from several threads at once.
RegularTriangulation regular_triangulation(std::span<const Vec2> points, std::span<const double> weights,
                                           std::span<const std::uint32_t> ids = {});

/// Same, for float32 data exactly as stored in an asset (converted to double
/// losslessly, so the exact predicates decide on the stored values).
RegularTriangulation regular_triangulation(std::span<const float> uv_xy, std::span<const float> weights,
                                           std::span<const std::uint32_t> ids = {});

/// The regular triangulation of the vertices of a simple counter-clockwise
/// polygon restricted to it (the retriangulation of a removed vertex's star,
/// Devillers 2002: an ear whose power circle holds no other polygon vertex
/// is a triangle of it; with the perturbation one always exists). `polygon`
/// holds indices into points/weights. Appends the k - 2 triangles to `out`
/// (counter-clockwise) and returns true; false when no ear is found (the
/// polygon is not simple or not counter-clockwise). O(k^3) worst case, k the
/// polygon's size; no allocation once `out` and `scratch` have grown.
/// The runtime kernel's removals and the bake's removal order both use it.
bool regular_fill(std::span<const std::uint32_t> polygon, std::span<const Vec2> points,
                  std::span<const double> weights, std::vector<Tri>& out, std::vector<std::uint32_t>& scratch);

/// A chart's regular triangulation kept alive between rebuilds (incremental
/// LOD and morph, docs/DESIGN.md "The runtime kernel"). The chart's m
/// weighted points are fixed at construction; the triangulation holds any
/// subset of them ("asked" points; an asked point may be hidden by the
/// weights). Plain index arrays: faces with three vertices and three
/// neighbours, an infinite vertex closing the hull, a free list of faces.
///
///  - seed(): the stored full-detail triangles, verified once to be the
///    regular triangulation of all points (every triangle counter-clockwise,
///    a disk with a strictly convex boundary, every interior edge locally
///    regular): a full-detail build is O(m), with no point location.
///  - insert: located by a visibility walk from a hint (a full-detail
///    neighbour that is a vertex now), then the conflict region is replaced
///    by the star of the new point (Bowyer-Watson in the lift); vertices
///    inside the region become hidden.
///  - remove: the star is retriangulated by regular_fill() of its link; a hull
///    vertex's link is split at the new hull (a convex chain) into pockets.
///    Hidden points whose cover went away come back after removals.
///  - fresh builds insert in Hilbert order.
///
/// Output-sensitive: a change log lists the finite faces created and
/// destroyed since clear_log(), so a consumer patches its copy of the
/// triangles instead of re-extracting them.
///
/// Threading: one object is used by one thread at a time; distinct objects
/// are independent.
class DynamicRegular {
 public:
  static constexpr std::uint32_t kNone = UINT32_MAX;

  /// Float32 values as stored (uv pairs, one weight per point).
  DynamicRegular(std::span<const float> uv_xy, std::span<const float> weights);
  /// Double values (the bake, before rounding).
  DynamicRegular(std::span<const Vec2> points, std::span<const double> weights);
  ~DynamicRegular();
  DynamicRegular(DynamicRegular&&) noexcept;
  DynamicRegular& operator=(DynamicRegular&&) noexcept;

  /// Verifies that `triangles` (chart-local ids) is the regular triangulation
  /// of all points and makes it the triangulation (every point asked). Fails with the first violation ("triangle 12 is
  /// not counter-clockwise", "edge (3,9) is not locally regular"), leaving the
  /// object empty and unseeded. O(m + triangles * degree).
  Status seed(std::span<const Tri> triangles);
  bool seeded() const;

  /// Full-detail neighbours as insertion hints, from triangles (chart-local
  /// ids) that are not verified (a wrong hint only lengthens a walk). Ids out
  /// of range are skipped. O(m + triangles).
  void set_hints(std::span<const Tri> triangles);
  /// Makes the asked set exactly `points`, inserted afresh in that order
  /// (each located from a full-detail neighbour already in, else from the
  /// previous point): the coarse-to-fine order of the LOD keys makes each
  /// insertion local. Logged as a rebuild. O(k) expected for such an order.
  void build(std::span<const std::uint32_t> points);

  /// Makes the asked set `keep` (one flag per point). Returns how many points
  /// were inserted or removed. Removes and inserts only the points whose flag
  /// changed, or starts afresh (from the seed, or by insertion) when that is
  /// cheaper. O(m) to diff the flags plus the changes.
  std::size_t assign(std::span<const std::uint8_t> keep);
  /// The same from change lists: `removed` asked points leave, `added`
  /// points come (entries already in the wanted state are ignored).
  /// O(changes) plus their retriangulation.
  std::size_t apply(std::span<const std::uint32_t> removed, std::span<const std::uint32_t> added);
  /// New coordinates and weights for every point (the same count; the asked
  /// set stays). The faces are kept and repaired by edge flips (Lawson) when
  /// they remain a valid triangulation of the asked points at the new
  /// positions with none of them hidden; otherwise the triangulation is
  /// rebuilt afresh. Either way it is then exactly the regular triangulation
  /// at the new values. Returns whether the faces were kept (false also for
  /// a size mismatch, which changes nothing). Logged as a rebuild.
  /// O(n + flips) when kept.
  bool move(std::span<const Vec2> points, std::span<const double> weights);
  /// Adds one point (no-op if asked already).
  void insert(std::uint32_t point);
  /// Removes one point (no-op if not asked).
  void remove(std::uint32_t point);

  std::size_t points() const;
  /// Whether point i is a vertex now (a hidden point is not).
  bool has_vertex(std::uint32_t point) const;
  /// Whether point i is asked for (a vertex, or hidden).
  bool asked(std::uint32_t point) const;
  /// The asked points, hidden ones included.
  std::size_t size() const;
  /// Asked points that are hidden; 0 for a baked chart's subsets.
  std::size_t hidden() const;
  /// Finite triangles now (none while fewer than three asked points span the plane).
  std::size_t triangle_count() const;

  /// The finite triangles, counter-clockwise, each point mapped through `ids`
  /// (ids[i] for point i). O(faces).
  void triangles(std::span<const std::uint32_t> ids, std::vector<Tri>& out) const;
  /// The points adjacent to point i (finite neighbours); empty if i is not a vertex.
  void neighbours(std::uint32_t point, std::vector<std::uint32_t>& out) const;
  /// Whether points a and b are adjacent now.
  bool adjacent(std::uint32_t a, std::uint32_t b) const;
  /// The hull vertices, counter-clockwise, starting anywhere.
  void hull(std::vector<std::uint32_t>& out) const;
  /// How many there are (0 with no faces). O(1).
  std::size_t hull_size() const;
  /// The hull vertex after `point` counter-clockwise, or kNone when `point`
  /// is not a hull vertex. O(degree).
  std::uint32_t hull_next(std::uint32_t point) const;

  /// Faces by id (0 .. face_capacity()); a finite live face's vertices, or
  /// {kNone, kNone, kNone} for a dead or infinite one.
  std::size_t face_capacity() const;
  Tri face(std::uint32_t f) const;
  /// Whether the edge (face(f)[j], face(f)[j+1 mod 3]) of a live finite face
  /// is a hull edge (the face across it is infinite). O(1).
  bool hull_side(std::uint32_t f, int j) const;

  /// What changed since clear_log(): the finite faces created and destroyed
  /// (a face id can be in both, and reused); `rebuilt` when the whole
  /// triangulation was replaced (then the lists are not kept: every live
  /// face is new). `touched` lists every vertex of a created face and every
  /// removed point: the endpoints of every edge that is new or gone; `hull`
  /// the ends of every new hull edge (every vertex that may have joined the hull).
  struct Log {
    bool rebuilt = false;
    std::vector<std::uint32_t> created, destroyed, touched, hull;
  };
  const Log& log() const;
  void clear_log();

  /// What the last assign()/apply() may have given a new edge: false when it
  /// built the triangulation afresh (any edge may be new); else `touched()`
  /// lists every endpoint of a new edge.
  bool last_assign_incremental() const;
  const std::vector<std::uint32_t>& touched() const;

  /// Every invariant of the structure (faces and neighbours consistent,
  /// counter-clockwise, the hull convex, every edge locally regular, every
  /// asked point a vertex or hidden under a face it does not conflict with):
  /// O(faces * degree + hidden * faces). For tests (CGAL's is_valid() habit).
  Status validate() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rtm

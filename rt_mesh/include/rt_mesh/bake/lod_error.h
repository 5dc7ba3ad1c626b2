// rt_mesh/bake/lod_error.h — an error-driven removal order computed at bake
// time (beyond the paper; docs/DESIGN.md "LOD"): greedy vertex removal in the
// charts' regular triangulations themselves.
//
// Removing a vertex from a regular triangulation retriangulates its star by
// the regular triangulation of its link; a boundary vertex (on the unit
// circle of both of its charts) is removed from both at once and its chord
// becomes their shared boundary edge. Each removal is priced against the
// original surface, sampled at its vertices and edge midpoints: every sample
// of the affected region is measured to the new surface over it (the 3D
// triangle whose uv triangle holds its uv, or the 3D chord of a boundary
// run), and each new triangle's centroid and new edges' midpoints are
// measured to the original faces around its anchors (an upper bound of the
// new surface's distance to the original: a triangle bent across a crease,
// which no sample of the original sees, is priced too; src/bake/lod_faces.h).
// The greedy takes the removal with the least price first — the
// integrated error (root of the summed squared distances) plus twice the
// largest distance — and records its largest distance.
//
// The key is the order in which the triangulation loses vertices, so every
// level — every threshold on the key — is exactly a state the greedy
// measured: the runtime's rebuild of that kept set gives the triangles the
// greedy priced. A removal is not taken while it would leave a kept interior
// vertex outside its chart's kept boundary polygon, put a diagonal between
// two boundary vertices that share another chart (docs/DESIGN.md "Crack-free
// boundaries"), or leave a chart fewer than three boundary vertices, so the
// runtime guards have nothing to do at any level. What every level keeps
// (always_kept(): corners, three vertices of an uncornered hole) is never
// removed.
#pragma once

#include <cstddef>
#include <vector>

#include "rt_mesh/asset/baked.h"
#include "rt_mesh/core/mesh.h"
#include "rt_mesh/core/result.h"

namespace rtm {

class Executor;

struct RemovalOrder {
  /// Rank keys (runtime/keys.h): the k-th of n removed vertices gets about
  /// k/n; vertices never removed (corners, and the few every removal of which
  /// stays blocked) get 1, so every level keeps them; unused vertices 0.
  LodKeys keys;
  /// Per vertex: the geometric error (model units) at which it leaves — the
  /// largest distance of a sample to the surface after its removal, made
  /// monotone along the order (a running maximum). The largest float for
  /// vertices never removed, 0 for unused ones.
  std::vector<float> error;
  /// Per vertex: its own removal's largest distance (error before the
  /// running maximum); the largest float for vertices never removed, 0 for
  /// unused ones.
  std::vector<float> cost;
  std::size_t removed = 0;    ///< vertices the greedy removed
  std::size_t kept = 0;       ///< vertices it never removed (corners included)
  std::size_t evaluations = 0;  ///< removal plans priced
};

/// Vertex attributes the price counts beside positions (issue 26): per
/// attribute vertex `stride` floats, each times its weight. Each removed
/// sample's values are compared with the ones interpolated (in the chart's
/// uv) at its place in the new triangulation; the difference times the
/// longest side of the triangle it is interpolated over (the chord for a
/// boundary run) counts as a distance — a change of 1 / weight across a
/// triangle costs as much as moving the surface by the triangle's size, the
/// meaning of meshopt_simplifyWithAttributes' attribute_weights — and its
/// square is added to the sample's squared distance in the price. The recorded errors stay
/// geometric (screen-space LOD). Charts do not cross seams, so a chart
/// vertex has one attribute vertex: chart_vertices[c][i] is the one of
/// baked.charts[c].vertices[i].
struct RemovalAttributes {
  std::size_t stride = 0;  ///< 0: positions only
  std::vector<float> values;
  std::vector<std::vector<std::uint32_t>> chart_vertices;
};

/// The order for a baked mesh of `mesh` (the welded mesh bake_mesh() was
/// given; BakedMesh ids are its ids). Errors: a chart vertex out of range.
/// Cost: about 7 priced removals per vertex, each a small ear clipping
/// (exact power tests) and the re-placement of the region's samples, plus a
/// scan of the chart's kept vertices for a boundary vertex; 5-6 s per 100k
/// vertices (lod_bench) on one thread. The charts' own vertices are removed
/// chart by chart in parallel on `executor` (null: the calling thread),
/// chart-boundary vertices serially between rounds; the order is the same
/// for any number of threads. Any thread (no shared state).
/// `attributes` (null: positions only): see RemovalAttributes; errors when
/// they do not match the charts.
Result<RemovalOrder> removal_order(const Mesh& mesh, const BakedMesh& baked, Executor* executor = nullptr,
                                   const RemovalAttributes* attributes = nullptr);

}  // namespace rtm

// rt_mesh/asset/baked.h — the data model of a baked primitive: charts with
// their stored float32 uv and weights, the always-kept corners, and per-vertex
// LOD keys (docs/DESIGN.md "Asset format"). Plain data, written by the bake,
// read and written by the glTF I/O, read by the runtime.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "rt_mesh/core/math.h"
#include "rt_mesh/core/result.h"

namespace rtm {

/// Per-vertex importance in [0, 1] for one primitive (index = mesh vertex
/// id): a vertex is kept at level L iff key >= 1 - L, so L = 1 keeps every
/// vertex and L = 0 only the corners.
using LodKeys = std::vector<float>;

/// One chart as stored: vertex ids into the primitive's vertices, float32 uv
/// and weight per chart vertex, the boundary loop (counter-clockwise on the
/// unit circle, chart-local indices). Its regular triangulation is exactly the
/// chart's faces (the bake verified it from these values).
struct BakedChart {
  std::vector<std::uint32_t> vertices;
  std::vector<float> uv;  ///< 2 per vertex
  std::vector<float> weights;
  std::vector<std::uint32_t> boundary;
  std::string method;  ///< the weights method that verified ("lift", "lp-paper", ...)
};

struct BakedMesh {
  std::vector<BakedChart> charts;
  /// Vertices every selection keeps (docs/DESIGN.md "Crack-free
  /// boundaries"): chart corners (in three or more charts, or ends of a
  /// shared boundary curve) and three fixed vertices on every closed curve
  /// without a corner.
  std::vector<std::uint32_t> corners;
  std::vector<std::uint32_t> face_chart;  ///< per mesh face
  /// Per-vertex LOD keys (one per mesh vertex, in [0,1], empty = none):
  /// curvature, distance to the bake's regions of interest, and the
  /// limit-surface curvature of a Loop-subdivided cage.
  LodKeys lod_curvature, lod_roi, lod_subdiv;
  /// The error-driven removal order (bake/lod_error.h) as rank keys: every
  /// level is a state the bake's greedy measured.
  LodKeys lod_greedy;
  /// Per mesh vertex (empty = none): the geometric error, in model units, at
  /// which the greedy removed it — non-decreasing along lod_greedy's order;
  /// the largest float for vertices it never removes. Screen-space LOD keeps
  /// a vertex while this error, projected, exceeds the tolerance
  /// (runtime/kept.h kept_for_view).
  std::vector<float> lod_error;
};

/// Checks that `baked` fits a primitive of `vertex_count` vertices and
/// `triangle_count` triangles: sizes, id ranges, finite uv and weights, keys
/// in [0, 1], errors finite and >= 0; distinct chart vertices, boundary loops
/// of at least three distinct vertices counter-clockwise on the unit circle,
/// uv inside the disk, corners on a boundary. `where` starts every error.
/// O(size).
Status check_baked(const BakedMesh& baked, std::size_t vertex_count, std::size_t triangle_count,
                   const std::string& where);

}  // namespace rtm

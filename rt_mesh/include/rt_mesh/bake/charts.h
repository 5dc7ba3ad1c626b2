// rt_mesh/bake/charts.h — cutting a mesh into disk-like charts (paper §IV, §V.A.1).
//
// Charts are grown from seeds over the faces (multi-source Dijkstra on face
// centroids), so they are compact; every chart is then checked to be a
// topological disk (one boundary loop, Euler characteristic 1, at least three
// boundary vertices, every vertex a single fan) and split until it is;
// then adjacent small charts are merged while their union stays a disk.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "rt_mesh/core/mesh.h"
#include "rt_mesh/core/topology.h"
#include "rt_mesh/core/result.h"

namespace rtm {

struct ChartOptions {
  /// Number of charts to aim for; 0 means derive it from target_faces.
  std::uint32_t charts = 0;
  /// Target faces per chart when `charts` is 0.
  std::uint32_t target_faces = 1500;
  /// Seeds given as 3D points (nearest face to each); empty: farthest-point.
  std::vector<Vec3> seeds;
  /// Chart i is grown from seeds[i] and nothing else (the morph bake needs
  /// the same chart graph on two meshes): no extra seeds, no splitting. An
  /// error names the seed when two seeds hit the same face, a connected
  /// component has no seed, or a chart is not a disk.
  bool exact_seeds = false;
  /// Per face side (3f + k, the edge t[k] -> t[k+1]; empty = none): sides no
  /// chart may cross — uv seams and other attribute discontinuities. A chart
  /// never holds both faces of a cut edge; such edges are chart boundaries.
  std::vector<std::uint8_t> cut_sides;
  /// After splitting (not with `seeds` or `charts`): adjacent charts whose union is a
  /// disk of at most target_faces faces are merged, smallest first — fewer
  /// charts, fewer corners kept at every LOD level (issue 26).
  bool merge = true;
};

/// Result: one chart id per face, ids 0..count-1, each chart a topological disk.
struct Charting {
  std::vector<std::uint32_t> face_chart;
  std::uint32_t count = 0;
};

/// Requires an edge-manifold, consistently oriented mesh (check_manifold(mesh,
/// true), core/topology.h). O(F log F) per growing pass.
Result<Charting> grow_charts(const Mesh& mesh, const ChartOptions& options);

/// Splits chart `chart` in two (region growing from two far-apart seeds of
/// the chart), then splits further until every piece is a disk. New charts
/// get new ids at the end; returns them. Fails for a single-face chart.
/// O(F log F) (the face adjacency of the whole mesh, then the chart's faces).
Result<std::vector<std::uint32_t>> split_chart(const Mesh& mesh, Charting& charting, std::uint32_t chart);

/// The faces of a chart as a sub-mesh: local vertex ids, `global` maps back.
struct ChartMesh {
  Mesh mesh;                          ///< local positions and triangles
  std::vector<std::uint32_t> global;  ///< local vertex -> mesh vertex
  std::vector<std::uint32_t> faces;   ///< local triangle -> mesh face
};
ChartMesh extract_chart(const Mesh& mesh, const Charting& charting, std::uint32_t chart);  // O(F)
/// Same, for an explicit list of faces. O(faces).
ChartMesh extract_faces(const Mesh& mesh, std::span<const std::uint32_t> faces);

/// Empty when the chart is a topological disk with at least three boundary
/// vertices; else why not. O(F log F) of the chart.
std::string chart_disk_problem(const ChartMesh& chart);


}  // namespace rtm

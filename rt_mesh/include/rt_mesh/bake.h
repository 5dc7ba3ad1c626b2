// rt_mesh/bake.h — the offline bake of one mesh (paper §IV): charts ->
// parameterization per chart -> weights per chart -> verification.
//
// Every chart is stored as float32 uv and weights, and is verified from
// exactly those values (DESIGN.md "Verification is mandatory"): a chart whose
// stored values do not rebuild its triangles is re-solved by LP on the
// rounded uv, then split; the bake fails if a chart still does not verify.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "rt_mesh/charts.h"
#include "rt_mesh/mesh.h"
#include "rt_mesh/parameterize.h"
#include "rt_mesh/regular.h"
#include "rt_mesh/result.h"
#include "rt_mesh/weights.h"

namespace rtm {

struct BakeOptions {
  ChartOptions charts;
  EdgeWeighting parameterization = EdgeWeighting::uniform;
  WeightMethod weights = WeightMethod::automatic;  ///< lift, lp, or lift then LP
  LpObjective objective = LpObjective::paper;
  /// A chart whose smallest uv triangle area over the disk's area falls
  /// below this is split (DESIGN.md: float32 fails below about 1e-8).
  double crowding_limit = 1e-9;
  /// Called with the fraction of charts done, from the calling thread.
  std::function<void(double)> progress;
};

/// One chart as stored: vertex ids into the mesh, float32 uv and weight per
/// chart vertex, the boundary loop (counter-clockwise, chart-local indices).
struct BakedChart {
  std::vector<std::uint32_t> vertices;
  std::vector<float> uv;  ///< 2 per vertex
  std::vector<float> weights;
  std::vector<std::uint32_t> boundary;
  std::string method;                 ///< weights method that verified
  double margin_over_float = 0;       ///< smallest margin / float32 resolution
};

struct BakeTimings {
  double charts = 0, parameterization = 0, weights = 0, verification = 0;
};

struct BakedMesh {
  std::vector<BakedChart> charts;
  /// Vertices every selection keeps (DESIGN.md "Crack-free boundaries"):
  /// chart corners (in three or more charts, or ends of a shared boundary
  /// curve) and three fixed vertices on every closed curve without a corner.
  std::vector<std::uint32_t> corners;
  std::vector<std::uint32_t> face_chart;  ///< per mesh face
  BakeTimings timings;
  std::size_t splits = 0;  ///< charts split for crowding or failed verification
  /// Per-vertex LOD keys (lod.h; one per mesh vertex, in [0,1], empty = none):
  /// curvature (written by `rtmesh bake`, computed at load when absent), distance
  /// to the bake's regions of interest (`bake --roi`), and the limit-surface
  /// curvature of a Loop-subdivided cage (`bake --subdiv K`).
  std::vector<float> lod_curvature, lod_roi, lod_subdiv;
};

/// Bakes a mesh that passes check_manifold(mesh, true): edge-manifold and
/// consistently oriented; pinched vertices become chart corners. Errors name
/// the chart or face.
Result<BakedMesh> bake_mesh(const Mesh& mesh, const BakeOptions& options);

/// The regular triangulation of a chart's stored values, in mesh vertex ids.
/// `keep` (per chart vertex, empty = all) selects a subset (LOD).
RegularTriangulation rebuild_chart(const BakedChart& chart, std::span<const std::uint8_t> keep = {});

struct VerifyReport {
  std::size_t charts = 0, exact_charts = 0;
  std::size_t mismatched_triangles = 0;  ///< rebuilt but not in the mesh, or in the mesh but not rebuilt
  std::size_t hidden_vertices = 0;
  std::vector<std::uint32_t> bad_charts;
  bool exact() const { return exact_charts == charts && mismatched_triangles == 0 && hidden_vertices == 0; }
};

/// Rebuilds every chart from its stored values and checks that together they
/// give exactly `triangles` (compared in the ids of `weld`, which maps each
/// vertex to its topological representative; empty = identity), each mesh
/// triangle once.
VerifyReport verify_charts(std::span<const BakedChart> charts, std::span<const Tri> triangles,
                           std::span<const std::uint32_t> weld = {});

}  // namespace rtm

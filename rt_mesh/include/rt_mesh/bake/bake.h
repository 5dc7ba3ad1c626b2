// rt_mesh/bake/bake.h — the offline bake of one mesh (paper §IV): charts ->
// parameterization per chart -> weights per chart -> verification.
//
// Every chart is stored as float32 uv and weights, and is verified from
// exactly those values (docs/DESIGN.md "Verification is mandatory"): a chart
// whose stored values do not rebuild its triangles is re-solved by LP on the
// rounded uv, then split; the bake fails if a chart still does not verify.
#pragma once

#include <cstddef>
#include <functional>
#include <vector>

#include "rt_mesh/asset/baked.h"
#include "rt_mesh/bake/charts.h"
#include "rt_mesh/bake/parameterize.h"
#include "rt_mesh/core/mesh.h"
#include "rt_mesh/core/result.h"
#include "rt_mesh/core/weights.h"

namespace rtm {

class Executor;

/// A progress report: `stage` ("weld", "repair", "subdivision", "charts",
/// "lod keys", "key protection", "removal order"), and `done` of `total`
/// items where the stage counts them (total 0: it does not).
struct BakeProgress {
  const char* stage = "";
  std::size_t done = 0, total = 0;
};

struct BakeOptions {
  ChartOptions charts;
  EdgeWeighting parameterization = EdgeWeighting::uniform;
  WeightMethod weights = WeightMethod::automatic;  ///< lift, lp, or lift then LP
  LpObjective objective = LpObjective::paper;
  /// A chart whose smallest uv triangle area over the disk's area falls
  /// below this is split (docs/DESIGN.md: float32 fails below about 1e-8).
  double crowding_limit = 1e-9;
  /// Called as the bake goes (stage, and for "charts" the charts done of
  /// those known so far), from the calling thread.
  std::function<void(const BakeProgress&)> progress;
};

struct BakeTimings {
  double charts = 0, parameterization = 0, weights = 0, verification = 0;
};

/// What the bake measured (not part of the asset).
struct BakeReport {
  BakeTimings timings;
  std::size_t splits = 0;  ///< charts split for crowding or failed verification
  /// Per chart: smallest edge margin over float32 resolution (> 1: no
  /// half-ulp change of a stored value can flip an edge).
  std::vector<double> margin_over_float;
};

/// Bakes a mesh that passes check_manifold(mesh, true): edge-manifold and
/// consistently oriented; pinched vertices become chart corners. Errors name
/// the chart or face. The result has no LOD keys (bake_primitive() adds
/// them). O(F log F) charting plus one Tutte solve and one weights solve
/// (milliseconds to a second) per chart of about 1k vertices; charts in
/// parallel on `executor` (null: the calling thread), with the same charts
/// and result for any number of threads. The LP weights solve runs one chart
/// at a time (CLP; the closed-form lift in parallel).
Result<BakedMesh> bake_mesh(const Mesh& mesh, const BakeOptions& options, BakeReport* report = nullptr,
                            Executor* executor = nullptr);

}  // namespace rtm

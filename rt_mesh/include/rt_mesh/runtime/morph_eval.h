// rt_mesh/runtime/morph_eval.h — the connectivity of a morph at t (paper
// §V.A.4 "Creating Intermediary Meshes"; docs/DESIGN.md "Morphing").
//
// At t, every union vertex whose interpolated decision weight (w_min over its
// charts) reaches the threshold is inserted into its charts' regular
// triangulations at its interpolated uv (boundary vertices: their angle on
// the unit circle). Its weight at 0 < t < 1 comes from the blend of the two
// ends' liftings plus a strictly convex bowl (MorphEnds; docs/DESIGN.md
// "Weights over t"), so no inserted point is hidden; at t = 0 and 1 the
// stored weights make it exactly the source's, and the destination's,
// triangulation.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "rt_mesh/asset/morph.h"
#include "rt_mesh/core/math.h"

namespace rtm {

class Executor;  // runtime/executor.h

struct MorphFrameStats {
  std::size_t inserted = 0;  ///< chart vertices inserted (a boundary vertex counts in each chart)
  std::size_t hidden = 0;    ///< inserted but not a vertex of the regular triangulation
  std::size_t dropped = 0;   ///< interior vertices outside the chart's inserted boundary polygon
};

/// What 0 < t < 1 reads its weights from, per chart: the two ends' liftings
/// (the convex piecewise-linear functions whose lower hulls are the ends'
/// triangulations) with a point-location grid each. Built once per morph
/// (one regular triangulation per chart and end; charts in parallel on
/// `executor`) and shared by every t; morph_chart_triangles() without it
/// builds each chart's on the fly. Read-only after construction: safe to
/// share between threads. Only valid for the morph it was built from.
class MorphEnds {
 public:
  explicit MorphEnds(const MorphMesh& morph, Executor* executor = nullptr);
  ~MorphEnds();
  MorphEnds(MorphEnds&&) noexcept;
  struct Chart;
  const Chart& chart(std::size_t c) const { return *charts_[c]; }
  std::size_t charts() const { return charts_.size(); }

 private:
  std::vector<std::unique_ptr<Chart>> charts_;
};

/// The points one chart triangulates at t: interpolated uv and weight of
/// every inserted vertex, with its union id. Interior vertices that would
/// fall outside the convex polygon of the chart's inserted boundary vertices
/// are dropped (they would open a crack along the neighbouring chart).
/// O(chart size log).
void morph_chart_points(const MorphMesh& morph, std::size_t chart, double t, std::vector<Vec2>& uv,
                        std::vector<double>& weights, std::vector<std::uint32_t>& ids,
                        MorphFrameStats* stats = nullptr);

/// What t = 0 and t = 1 give for a morph whose bake refined an input
/// (MorphMesh::source_input_triangles / destination_input_triangles).
enum class MorphEndTriangles {
  inputs,   ///< the input's own triangles, exactly as given (the default)
  regular,  ///< the end's regular triangulations (the refined triangles; what the bake verifies)
};

/// Triangles (union ids) of every chart at t in [0, 1], counter-clockwise in
/// the chart's domain. A curve stretch that two charts both close with
/// boundary-only triangles has its inner vertices left out of both. Safe to
/// call from several threads at once. O(n log n); charts in parallel on
/// `executor` (null: this thread). At t <= 0 or >= 1 with an input the bake
/// refined, `end` inputs gives that input's triangles, each in the chart of
/// one of its vertices (stats: inserted = the vertices they use).
std::vector<std::vector<Tri>> morph_chart_triangles(const MorphMesh& morph, double t,
                                                    MorphFrameStats* stats = nullptr, Executor* executor = nullptr,
                                                    const MorphEnds* ends = nullptr,
                                                    MorphEndTriangles end = MorphEndTriangles::inputs);

/// What a MorphEvaluator did with its charts' kept triangulations.
struct MorphEvalCounts {
  std::size_t kept = 0;     ///< chart steps whose faces were moved to the new t and flipped
  std::size_t rebuilt = 0;  ///< chart steps built afresh (the first t, or faces that stopped being valid)
};

/// The morph evaluated at a sequence of t (an animation, a slider): each
/// chart keeps its regular triangulation from the last call, and at the next
/// t the points that fade out leave, every point moves to its value at t
/// (edge flips restore regularity while the faces stay valid, else the
/// chart is rebuilt; DynamicRegular::move) and the points that fade in are
/// inserted. The triangles are those of morph_chart_triangles() at every t
/// (as sets per chart; their order may differ); the gain is for steps
/// small enough that few edges flip. One call at a time per object (its
/// charts run in parallel on `executor`); one object per consumer. Holds a
/// reference to `morph`, which must outlive it.
class MorphEvaluator {
 public:
  explicit MorphEvaluator(const MorphMesh& morph, Executor* executor = nullptr);
  ~MorphEvaluator();
  MorphEvaluator(const MorphEvaluator&) = delete;
  MorphEvaluator& operator=(const MorphEvaluator&) = delete;
  /// Triangles (union ids) of every chart at t (clamped to [0, 1]).
  std::vector<std::vector<Tri>> chart_triangles(double t, MorphFrameStats* stats = nullptr,
                                                Executor* executor = nullptr,
                                                MorphEndTriangles end = MorphEndTriangles::inputs);
  const MorphEnds& ends() const { return ends_; }
  const MorphEvalCounts& counts() const { return counts_; }

 private:
  struct State;
  const MorphMesh& morph_;
  MorphEnds ends_;
  std::unique_ptr<State> state_;
  MorphEvalCounts counts_;
};

/// The same, concatenated: the whole mesh at t.
std::vector<Tri> morph_triangles(const MorphMesh& morph, double t, MorphFrameStats* stats = nullptr,
                                 const MorphEnds* ends = nullptr, MorphEndTriangles end = MorphEndTriangles::inputs);

}  // namespace rtm

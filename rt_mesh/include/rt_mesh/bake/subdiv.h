// rt_mesh/bake/subdiv.h — Loop subdivision with OpenSubdiv (its own
// translation unit, subdiv.cpp; docs/DESIGN.md "LOD"): a coarse input refined
// so the LOD range reaches below the input's resolution, with limit-surface
// curvature as its LOD key.
#pragma once

#include <vector>

#include "rt_mesh/asset/baked.h"
#include "rt_mesh/core/mesh.h"
#include "rt_mesh/core/result.h"

namespace rtm {

class Executor;

/// `levels` uniform refinements (0 = none: the cage's vertices moved to the
/// limit surface); the result's positions lie on the limit surface and
/// `curvature` is sqrt(k1^2 + k2^2) of the limit surface at each vertex, from
/// the first and second fundamental forms. Unreferenced input vertices are
/// dropped (`mesh` references all of its vertices). Errors when OpenSubdiv is
/// not available or the cage is not manifold. O(4^levels * F); the limit
/// evaluation per vertex in parallel on `executor` (null: the calling thread).
struct SubdivResult {
  Mesh mesh;
  std::vector<double> curvature;
  LodKeys keys;  ///< rank_keys(curvature)
  /// Largest distance between a vertex's limit position from the patches
  /// and from PrimvarRefiner::Limit (a self-check; ~1e-6 of the size).
  double limit_check = 0;
};
Result<SubdivResult> loop_subdivide(const Mesh& cage, int levels, Executor* executor = nullptr);
/// Whether the library was built with OpenSubdiv.
bool subdiv_available();

}  // namespace rtm

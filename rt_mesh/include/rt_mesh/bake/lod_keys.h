// rt_mesh/bake/lod_keys.h — LOD keys computed at bake time and stored in the
// asset (paper §V.B, first variant: distance to regions of interest). The
// keys that need no bake (curvature, view, rank, protection) are in
// runtime/keys.h; Loop-subdivision keys in bake/subdiv.h.
#pragma once

#include <span>
#include <vector>

#include "rt_mesh/asset/baked.h"
#include "rt_mesh/core/mesh.h"
#include "rt_mesh/core/result.h"

namespace rtm {

/// Geodesic distance over the mesh edges (Euclidean edge lengths) from the
/// vertices nearest to `points` (multi-source Dijkstra). Unreachable or
/// unreferenced vertices get +inf. O((V + E) log V + V * points).
std::vector<double> geodesic_distance(const Mesh& mesh, std::span<const Vec3> points);

/// ROI keys: rank of -geodesic_distance (near the control points = kept
/// first). Errors: no point, a point not finite.
Result<LodKeys> roi_keys(const Mesh& mesh, std::span<const Vec3> points);

}  // namespace rtm

// rt_mesh/bake/parameterize.h — maps of disk-like meshes onto the unit disk.
//
// Paper §IV: "we first create a parametrization to a 2D convex domain". The
// boundary loop goes onto the unit circle in cyclic order (by arc length), and
// every interior vertex is the weighted average of its neighbours (Tutte's
// embedding): with symmetric positive edge weights the map is a valid
// embedding and, by Maxwell–Cremona, the edge weights are an equilibrium
// stress, so lift_weights() gives the regular-triangulation weights directly.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "rt_mesh/core/mesh.h"
#include "rt_mesh/core/result.h"
#include "rt_mesh/core/triangulation.h"

namespace rtm {

enum class EdgeWeighting {
  uniform,         ///< every edge weight 1 (Tutte's barycentric map)
  cotan_clamped,   ///< cotangent weights clamped to a small positive floor
};

struct DiskMap {
  std::vector<Vec2> uv;                 ///< per vertex, inside the unit disk
  std::vector<std::uint32_t> boundary;  ///< boundary loop, counter-clockwise in uv
  /// Symmetric edge weights used by the solve, as (a < b, weight); sorted by (a,b).
  struct EdgeWeight {
    std::uint32_t a, b;
    double weight;
  };
  std::vector<EdgeWeight> edge_weights;
};

/// Tutte embedding of a mesh that is a topological disk (one boundary loop).
/// Triangles keep their ids; the orientation is chosen so the uv triangles
/// are counter-clockwise. Errors: not a disk, fewer than 3 boundary vertices.
/// One sparse Cholesky solve (Eigen SimplicialLDLT), about O(n^1.5).
Result<DiskMap> tutte_disk(const Mesh& mesh, EdgeWeighting weighting = EdgeWeighting::uniform);

/// Tutte embedding with the boundary loop placed by the caller (`loop_uv[i]`
/// for `loop[i]`; a strictly convex polygon, counter-clockwise, e.g. points
/// on the unit circle at increasing angles). The morph bake uses it to put
/// corresponding corners at the same angle on both meshes. Cost as
/// tutte_disk (one sparse Cholesky solve).
Result<DiskMap> tutte_disk_fixed(const Mesh& mesh, std::span<const std::uint32_t> loop,
                                 std::span<const Vec2> loop_uv, EdgeWeighting weighting = EdgeWeighting::uniform);

/// The stress of every interior edge of `info` (in its order) looked up in
/// the map's edge weights: the input lift_weights() needs. O(E log E).
std::vector<double> edge_stress(const DiskMap& map, const TriangulationInfo& info);

}  // namespace rtm

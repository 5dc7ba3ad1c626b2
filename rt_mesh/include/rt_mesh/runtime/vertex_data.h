// rt_mesh/runtime/vertex_data.h — the static per-vertex data a renderer
// uploads once for a primitive (its connectivity is what the rebuild
// changes): positions, the morph target, normals at both ends, a chart id.
#pragma once

#include <cstdint>
#include <vector>

#include "rt_mesh/asset/scene.h"
#include "rt_mesh/core/math.h"

namespace rtm {

struct VertexData {
  std::vector<Vec3> position;       ///< as stored (t = 0 of a morph)
  std::vector<Vec3> target;         ///< a morph asset's t = 1 positions; = position otherwise
  std::vector<Vec3> normal;         ///< unit, area-weighted over the welded mesh (smooth across uv seams)
  std::vector<Vec3> target_normal;  ///< the normals at t = 1; = normal otherwise
  std::vector<std::uint32_t> chart; ///< vertex_charts()
  /// TEXCOORD_0 (2 per vertex) and COLOR_0 (RGBA, 4 per vertex) as stored;
  /// empty when the primitive has none.
  std::vector<float> texcoord, color;
};

/// One entry per attribute vertex of the primitive. Normals are the asset's
/// own (NORMAL) where it has them, else area-weighted over the welded mesh.
/// O(V + F).
VertexData vertex_data(const AssetPrimitive& primitive);

}  // namespace rtm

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
  /// A glTF primitive without NORMAL: drawn with flat normals (glTF 2.0
  /// 3.7.2.1); `normal` is then the welded smooth normal, unused by the shader.
  bool flat_normals = false;
};

/// VertexData::flat_normals of the primitive: glTF input, no NORMAL, no morph. O(1).
bool draws_flat_normals(const AssetPrimitive& primitive);

/// One entry per attribute vertex of the primitive. Normals are the asset's
/// own (NORMAL) where it has them, else area-weighted over the welded mesh.
/// O(V + F).
VertexData vertex_data(const AssetPrimitive& primitive);

}  // namespace rtm

// Static per-vertex render data (runtime/vertex_data.h).
#include "rt_mesh/runtime/vertex_data.h"

#include <cmath>

#include "rt_mesh/core/mesh.h"
#include "rt_mesh/runtime/indices.h"

namespace rtm {

bool draws_flat_normals(const AssetPrimitive& primitive) {
  const SourcePrimitive& src = primitive.source;
  return !primitive.morph && src.gltf_mesh >= 0 && src.normals.size() != 3 * src.mesh.positions.size();
}

VertexData vertex_data(const AssetPrimitive& primitive) {
  const SourcePrimitive& src = primitive.source;
  const std::size_t n = src.mesh.positions.size();
  VertexData d;
  d.position = src.mesh.positions;
  d.chart = vertex_charts(primitive);
  if (src.texcoords.size() == 2 * n) d.texcoord = src.texcoords;
  if (src.colors.size() == 4 * n) d.color = src.colors;
  if (primitive.morph && primitive.morph->position0.size() == n) {
    // Morph asset: the destination end is the glTF morph target (docs/DESIGN.md
    // "Morphing": positions are interpolated on the GPU).
    const MorphMesh& m = *primitive.morph;
    d.target = m.position1;
    d.normal = morph_vertex_normals(m, false);
    d.target_normal = morph_vertex_normals(m, true);
    return d;
  }
  // Normals of the welded mesh, so they are smooth across uv seams; welded
  // duplicates take their representative's.
  const Mesh welded = welded_mesh(src);
  std::vector<Tri> tris;
  tris.reserve(welded.triangles.size());
  for (const Tri& t : welded.triangles)
    if (t[0] < n && t[1] < n && t[2] < n) tris.push_back(t);
  const std::vector<Vec3> normal = vertex_normals(welded.positions, tris);
  const auto& weld = src.weld;
  d.normal.resize(n);
  const bool own = src.normals.size() == 3 * n;
  for (std::size_t v = 0; v < n; ++v) {
    d.normal[v] = normal[weld.size() == n && weld[v] < n ? weld[v] : v];
    if (own) {
      const Vec3 a{src.normals[3 * v], src.normals[3 * v + 1], src.normals[3 * v + 2]};
      const double len = std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z);
      if (len > 1e-12) d.normal[v] = {a.x / len, a.y / len, a.z / len};
    }
  }
  d.flat_normals = draws_flat_normals(primitive);
  d.target = d.position;  // no morph target: t changes nothing
  d.target_normal = d.normal;
  return d;
}

}  // namespace rtm

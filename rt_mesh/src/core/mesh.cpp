// Mesh utilities (core/mesh.h).
#include "rt_mesh/core/mesh.h"

namespace rtm {

Mesh drop_unused_vertices(const Mesh& mesh) {
  Mesh out;
  std::vector<std::uint32_t> id(mesh.positions.size(), UINT32_MAX);
  out.triangles.reserve(mesh.triangles.size());
  for (Tri t : mesh.triangles) {
    for (auto& v : t) {
      if (v >= id.size()) continue;  // out of range: left for the caller's validation to name
      if (id[v] == UINT32_MAX) id[v] = std::uint32_t(out.positions.size()), out.positions.push_back(mesh.positions[v]);
      v = id[v];
    }
    out.triangles.push_back(t);
  }
  return out;
}

std::vector<std::uint8_t> used_vertices(const Mesh& mesh) {
  std::vector<std::uint8_t> used(mesh.positions.size(), 0);
  for (const Tri& t : mesh.triangles)
    for (auto v : t)
      if (v < used.size()) used[v] = 1;
  return used;
}

std::vector<Vec3> vertex_normals(std::span<const Vec3> positions, std::span<const Tri> triangles) {
  std::vector<Vec3> sum(positions.size(), Vec3{});
  for (const Tri& t : triangles) {
    const Vec3 &a = positions[t[0]], &b = positions[t[1]], &c = positions[t[2]];
    const Vec3 n = cross(b - a, c - a);  // 2 * area * unit normal: area weighting
    for (std::uint32_t v : t) sum[v] = sum[v] + n;
  }
  for (Vec3& n : sum) {
    const double len = norm(n);
    n = len > 0 && std::isfinite(len) ? Vec3{n.x / len, n.y / len, n.z / len} : Vec3{0, 0, 1};
  }
  return sum;
}

}  // namespace rtm

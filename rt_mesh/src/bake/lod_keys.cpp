// LOD keys computed at bake time (bake/lod_keys.h): distance to regions of
// interest (paper §V.B, first variant).
#include "rt_mesh/bake/lod_keys.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

#include "rt_mesh/runtime/keys.h"

namespace rtm {
namespace {


/// Undirected adjacency (CSR) of the mesh edges.
struct Adjacency {
  std::vector<std::uint32_t> offset, nbr;
};
Adjacency adjacency(const Mesh& mesh) {
  const std::size_t n = mesh.positions.size();
  std::vector<std::pair<std::uint32_t, std::uint32_t>> e;
  e.reserve(mesh.triangles.size() * 6);
  for (const Tri& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = t[k], b = t[(k + 1) % 3];
      if (a >= n || b >= n || a == b) continue;
      e.emplace_back(a, b), e.emplace_back(b, a);
    }
  std::sort(e.begin(), e.end());
  e.erase(std::unique(e.begin(), e.end()), e.end());
  Adjacency adj;
  adj.offset.assign(n + 1, 0);
  for (auto& [a, b] : e) ++adj.offset[a + 1];
  for (std::size_t i = 0; i < n; ++i) adj.offset[i + 1] += adj.offset[i];
  adj.nbr.resize(e.size());
  for (std::size_t i = 0; i < e.size(); ++i) adj.nbr[i] = e[i].second;
  return adj;
}


}  // namespace

std::vector<double> geodesic_distance(const Mesh& mesh, std::span<const Vec3> points) {
  const std::size_t n = mesh.positions.size();
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> dist(n, inf);
  const auto used = used_vertices(mesh);
  const Adjacency adj = adjacency(mesh);
  using Item = std::pair<double, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  for (const Vec3& p : points) {
    std::uint32_t best = std::numeric_limits<std::uint32_t>::max();
    double bd = inf;
    for (std::size_t v = 0; v < n; ++v) {
      if (!used[v]) continue;
      const Vec3 d = mesh.positions[v] - p;
      const double d2 = dot(d, d);
      if (d2 < bd) bd = d2, best = std::uint32_t(v);
    }
    if (best == std::numeric_limits<std::uint32_t>::max()) continue;
    dist[best] = 0;
    queue.emplace(0.0, best);
  }
  while (!queue.empty()) {
    auto [d, v] = queue.top();
    queue.pop();
    if (d > dist[v]) continue;
    for (std::uint32_t i = adj.offset[v]; i < adj.offset[v + 1]; ++i) {
      const std::uint32_t w = adj.nbr[i];
      const double nd = d + norm(mesh.positions[w] - mesh.positions[v]);
      if (nd < dist[w]) dist[w] = nd, queue.emplace(nd, w);
    }
  }
  return dist;
}

Result<LodKeys> roi_keys(const Mesh& mesh, std::span<const Vec3> points) {
  if (points.empty()) return make_error("roi keys: no control points");
  for (std::size_t i = 0; i < points.size(); ++i)
    if (!std::isfinite(points[i].x) || !std::isfinite(points[i].y) || !std::isfinite(points[i].z))
      return make_error("roi keys: control point " + std::to_string(i) + " not finite");
  std::vector<double> d = geodesic_distance(mesh, points);
  for (double& x : d) x = -x;  // -inf (unreachable) ranks last
  return rank_keys(d, used_vertices(mesh));
}

}  // namespace rtm

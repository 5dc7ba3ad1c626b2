// The curve tracer's mesh edits and the patch matching (morph/tracer.h).
#include "tracer.h"

#include <algorithm>

namespace rtm::morph_detail {

std::size_t split_edges(Mesh& mesh, std::vector<EdgeKey> keys) {
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  if (keys.empty()) return 0;
  std::unordered_map<EdgeKey, std::vector<std::uint32_t>> on;  // key -> the faces holding it
  for (const EdgeKey k : keys) on[k];
  for (std::uint32_t f = 0; f < mesh.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k)
      if (auto it = on.find(edge_key(mesh.triangles[f][k], mesh.triangles[f][(k + 1) % 3])); it != on.end())
        it->second.push_back(f);
  for (const EdgeKey key : keys) {
    const std::uint32_t m = std::uint32_t(mesh.positions.size());
    const Vec3 pa = mesh.positions[key_first(key)], pb = mesh.positions[key_second(key)];
    mesh.positions.push_back({(pa.x + pb.x) / 2, (pa.y + pb.y) / 2, (pa.z + pb.z) / 2});
    for (const std::uint32_t f : std::vector<std::uint32_t>(on[key])) {
      const Tri t = mesh.triangles[f];
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t u = t[k], v = t[(k + 1) % 3], w = t[(k + 2) % 3];
        if (edge_key(u, v) != key) continue;
        const auto g = std::uint32_t(mesh.triangles.size());
        mesh.triangles[f] = {u, m, w};
        mesh.triangles.push_back({m, v, w});
        // Edge (v, w) moved from f to g.
        if (auto it = on.find(edge_key(v, w)); it != on.end())
          std::replace(it->second.begin(), it->second.end(), f, g);
        break;
      }
    }
  }
  return keys.size();
}

std::size_t refine_ring(Mesh& mesh, std::uint32_t c, std::size_t min_valence,
                        const std::function<bool(EdgeKey)>& can_split) {
  std::size_t added = 0;
  for (int pass = 0; pass < 4; ++pass) {
    // The faces around c, (c, r_k, r_k+1); their far edges are c's ring.
    std::vector<EdgeKey> ring_edges;
    std::size_t around = 0;
    for (const Tri& t : mesh.triangles)
      if (const auto at = std::find(t.begin(), t.end(), c); at != t.end()) {
        const int k = int(at - t.begin());
        ++around;
        if (const EdgeKey e = edge_key(t[(k + 1) % 3], t[(k + 2) % 3]); can_split(e)) ring_edges.push_back(e);
      }
    if (around >= min_valence || ring_edges.empty()) break;
    // Each ring edge (a, b) at its midpoint: (c, a, b) and the face across,
    // (b, a, x), become two faces each.
    added += split_edges(mesh, std::move(ring_edges));
  }
  return added;
}

std::size_t refine_control_rings(Mesh& mesh, const std::vector<std::uint32_t>& control, std::size_t min_valence) {
  std::size_t added = 0;
  for (std::uint32_t c : control) added += refine_ring(mesh, c, min_valence, [](EdgeKey) { return true; });
  return added;
}

void Tracer::set_guide(const std::vector<Vec3>& points, double h, double weight) {
  guide_.clear();
  if (points.empty() || !(h > 0) || !(weight > 0)) return;
  guide_cap_ = float(1 + 16 * weight);
  const std::size_t n = mesh_.positions.size();
  // The vertices in a hash grid of cells 4 h wide: every vertex within 4 h
  // of a point lies in the 27 cells around the point's.
  const double cell = 4 * h;
  auto key = [&](long long x, long long y, long long z) {
    return std::uint64_t(x & 0x1fffff) | (std::uint64_t(y & 0x1fffff) << 21) | (std::uint64_t(z & 0x1fffff) << 42);
  };
  auto coord = [&](double v) { return (long long)std::floor(v / cell); };
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> grid;
  for (std::uint32_t v = 0; v < n; ++v) {
    const Vec3& p = mesh_.positions[v];
    grid[key(coord(p.x), coord(p.y), coord(p.z))].push_back(v);
  }
  std::vector<double> d2(n, 16 * h * h);
  for (const Vec3& q : points) {
    const long long cx = coord(q.x), cy = coord(q.y), cz = coord(q.z);
    for (long long dz = -1; dz <= 1; ++dz)
      for (long long dy = -1; dy <= 1; ++dy)
        for (long long dx = -1; dx <= 1; ++dx) {
          const auto it = grid.find(key(cx + dx, cy + dy, cz + dz));
          if (it == grid.end()) continue;
          for (std::uint32_t v : it->second) {
            const Vec3& p = mesh_.positions[v];
            const double e = (p.x - q.x) * (p.x - q.x) + (p.y - q.y) * (p.y - q.y) + (p.z - q.z) * (p.z - q.z);
            d2[v] = std::min(d2[v], e);
          }
        }
  }
  guide_.resize(n);
  for (std::size_t v = 0; v < n; ++v) guide_[v] = float(1 + weight * d2[v] / (h * h));
}

/// The faces between the curves on both meshes, matched by the curves around
/// them: `patches` triangles (three curves each) with the same ids.
Status cut_into_patches(const Tracer& ts, const Tracer& td, std::size_t patches, TracedLayout& out) {
  std::vector<std::vector<std::uint32_t>> rs, rd;
  ts.regions(out.source.face_chart, rs);
  td.regions(out.destination.face_chart, rd);
  if (rs.size() != patches || rd.size() != patches)
    return make_error("traced layout: the curves cut the meshes into " + str(rs.size()) + " and " + str(rd.size()) +
                      " regions, not " + str(patches));
  std::map<std::vector<std::uint32_t>, std::uint32_t> by_curves;
  for (std::uint32_t r = 0; r < rs.size(); ++r) {
    if (rs[r].size() != 3) return make_error("traced layout: source patch " + str(r) + " is bounded by " + str(rs[r].size()) + " curves");
    if (!by_curves.emplace(rs[r], r).second) return make_error("traced layout: two source patches have the same curves");
  }
  std::vector<std::uint32_t> d2s(rd.size(), kNone);
  for (std::uint32_t r = 0; r < rd.size(); ++r) {
    auto it = by_curves.find(rd[r]);
    if (it == by_curves.end()) return make_error("traced layout: destination patch " + str(r) + " has no source partner");
    d2s[r] = it->second;
  }
  for (std::uint32_t& f : out.destination.face_chart) f = d2s[f];
  out.source.count = out.destination.count = std::uint32_t(patches);
  out.chart_curves = rs;
  return {};
}

}  // namespace rtm::morph_detail

// The linked-diagonal guard (src/runtime/diagonal_guard.h).
#include "diagonal_guard.h"

#include <algorithm>
#include <limits>

#include "rt_mesh/core/predicates.h"
#include "rt_mesh/runtime/rebuilder.h"

namespace rtm {
DiagonalGuard::DiagonalGuard(const BakedMesh& baked)
    : baked_(baked), full_edges_(baked.charts.size()), full_done_(baked.charts.size(), 0) {
  for (std::uint32_t c = 0; c < baked.charts.size(); ++c)
    for (auto i : baked.charts[c].boundary) charts_of_[baked.charts[c].vertices[i]].push_back(c);
}

std::vector<std::uint32_t> DiagonalGuard::repair(std::uint32_t c, std::vector<std::uint8_t>& keep,
                                                 std::size_t* unresolved, std::vector<Tri>* triangles) {
  std::vector<std::uint32_t> added;
  const BakedChart& ch = baked_.charts[c];
  const std::size_t nv = ch.vertices.size();
  auto linked = [&](std::uint32_t a, std::uint32_t b) {
    const auto ia = charts_of_.find(a), ib = charts_of_.find(b);
    if (ia == charts_of_.end() || ib == charts_of_.end()) return false;
    for (auto x : ia->second)
      if (x != c && std::find(ib->second.begin(), ib->second.end(), x) != ib->second.end()) return true;
    return false;
  };
  auto full_edges = [&]() -> const std::vector<std::uint64_t>& {
    if (!full_done_[c]) {  // the chart's full triangulation: diagonals there are mesh edges
      for (const Tri& t : rebuild_chart(ch).triangles)
        for (int k = 0; k < 3; ++k) full_edges_[c].push_back(edge_key(t[k], t[(k + 1) % 3]));
      std::sort(full_edges_[c].begin(), full_edges_[c].end());
      full_done_[c] = 1;
    }
    return full_edges_[c];
  };
  std::vector<std::uint8_t> on_boundary(nv, 0);
  for (auto i : ch.boundary) on_boundary[i] = 1;
  std::unordered_map<std::uint32_t, std::uint32_t> local;
  auto uv = [&](std::uint32_t i) { return Vec2{double(ch.uv[2 * i]), double(ch.uv[2 * i + 1])}; };
  std::vector<Vec2> poly;
  for (auto i : ch.boundary)
    if (keep[i]) poly.push_back(uv(i));
  const CirclePolygon inside(poly);
  std::unordered_map<std::uint64_t, int> count;
  for (int iteration = 0; iteration < 64; ++iteration) {
    std::size_t kept_here = 0;
    for (auto k : keep) kept_here += k;
    if (kept_here < 3) {
      if (triangles) triangles->clear();
      return added;
    }
    RegularTriangulation rt = rebuild_chart(ch, keep);
    if (poly.size() < 3 || kept_here == nv) {
      if (triangles) *triangles = std::move(rt.triangles);
      return added;
    }
    count.clear();
    for (const Tri& t : rt.triangles)
      for (int k = 0; k < 3; ++k) ++count[edge_key(t[k], t[(k + 1) % 3])];
    std::vector<std::pair<std::uint32_t, std::uint32_t>> bad;
    for (const auto& [e, n] : count) {
      if (n < 2) continue;  // hull edge
      const std::uint32_t a = std::uint32_t(e >> 32), b = std::uint32_t(e);
      if (local.empty())
        for (std::uint32_t i = 0; i < nv; ++i) local[ch.vertices[i]] = i;
      if (!on_boundary[local[a]] || !on_boundary[local[b]] || !linked(a, b)) continue;
      if (std::binary_search(full_edges().begin(), full_edges().end(), e)) continue;
      bad.emplace_back(local[a], local[b]);
    }
    if (bad.empty()) {
      if (triangles) *triangles = std::move(rt.triangles);
      return added;
    }
    std::sort(bad.begin(), bad.end());  // deterministic order (the map's is not)
    bool progress = false;
    for (auto [a, b] : bad) {
      const Vec2 pa = uv(a), pb = uv(b), mid{(pa.x + pb.x) / 2, (pa.y + pb.y) / 2};
      std::uint32_t best = std::uint32_t(nv);
      double bd = std::numeric_limits<double>::infinity();
      for (std::uint32_t i = 0; i < nv; ++i) {
        if (on_boundary[i] || keep[i]) continue;
        const Vec2 q = uv(i);
        const double d = (q.x - mid.x) * (q.x - mid.x) + (q.y - mid.y) * (q.y - mid.y);
        if (d < bd && inside.contains(q)) bd = d, best = i;
      }
      if (best == nv) continue;
      keep[best] = 1;
      added.push_back(best);
      progress = true;
    }
    if (!progress) {
      if (unresolved) *unresolved += bad.size();
      if (triangles) *triangles = std::move(rt.triangles);
      return added;
    }
  }
  if (triangles) *triangles = rebuild_chart(ch, keep).triangles;
  return added;
}

}  // namespace rtm

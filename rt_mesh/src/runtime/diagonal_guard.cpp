// The linked-diagonal guard (src/runtime/diagonal_guard.h).
#include "diagonal_guard.h"

#include <algorithm>
#include <limits>
#include <unordered_map>

#include "rt_mesh/core/predicates.h"
#include "rt_mesh/runtime/rebuilder.h"

namespace rtm {

namespace {
constexpr std::uint32_t kNone = UINT32_MAX;
}  // namespace

DiagonalGuard::DiagonalGuard(const BakedMesh& baked, std::span<const Tri> mesh_triangles)
    : baked_(baked), charts_(baked.charts.size()) {
  // Which charts hold each boundary vertex (once, for the whole mesh).
  std::unordered_map<std::uint32_t, std::vector<std::uint32_t>> charts_of;
  for (std::uint32_t c = 0; c < baked.charts.size(); ++c)
    for (auto i : baked.charts[c].boundary) charts_of[baked.charts[c].vertices[i]].push_back(c);
  const bool from_mesh = !mesh_triangles.empty() && mesh_triangles.size() == baked.face_chart.size();
  std::vector<std::uint32_t> local;  // mesh vertex -> chart-local, per chart while it is built
  for (std::uint32_t c = 0; c < baked.charts.size(); ++c) {
    const BakedChart& bc = baked.charts[c];
    Chart& ch = charts_[c];
    const std::size_t m = bc.vertices.size();
    ch.on_boundary.assign(m, 0);
    ch.position.assign(m, kNone);
    ch.boundary = bc.boundary;
    for (std::uint32_t k = 0; k < bc.boundary.size(); ++k) {
      const std::uint32_t i = bc.boundary[k];
      ch.on_boundary[i] = 1;
      ch.position[i] = k;
      std::vector<std::uint32_t> others;
      for (std::uint32_t d : charts_of[bc.vertices[i]])
        if (d != c) others.push_back(d);
      std::sort(others.begin(), others.end());
      ch.other_charts.push_back(std::move(others));
    }
  }
  // Full edges between two boundary vertices of a chart: mesh edges, which a
  // diagonal may be.
  if (from_mesh) {
    std::vector<std::vector<std::pair<std::uint32_t, std::uint32_t>>> pos(baked.charts.size());
    std::unordered_map<std::uint64_t, std::uint32_t> at;  // (chart, mesh vertex) -> chart-local, boundary only
    for (std::uint32_t c = 0; c < baked.charts.size(); ++c)
      for (auto i : baked.charts[c].boundary) at[(std::uint64_t(c) << 32) | baked.charts[c].vertices[i]] = i;
    for (std::size_t f = 0; f < mesh_triangles.size(); ++f) {
      const std::uint32_t c = baked.face_chart[f];
      if (c >= charts_.size()) continue;
      const Tri& t = mesh_triangles[f];
      for (int k = 0; k < 3; ++k) {
        const auto a = at.find((std::uint64_t(c) << 32) | t[std::size_t(k)]);
        const auto b = at.find((std::uint64_t(c) << 32) | t[std::size_t((k + 1) % 3)]);
        if (a != at.end() && b != at.end()) charts_[c].full_edges.push_back(edge_key(a->second, b->second));
      }
    }
  } else {
    for (std::uint32_t c = 0; c < baked.charts.size(); ++c) {
      const BakedChart& bc = baked.charts[c];
      local.clear();
      std::vector<std::uint32_t> ids(bc.vertices.size());
      for (std::uint32_t i = 0; i < ids.size(); ++i) ids[i] = i;
      for (const Tri& t : regular_triangulation(std::span<const float>(bc.uv), std::span<const float>(bc.weights), ids)
                              .triangles)
        for (int k = 0; k < 3; ++k) {
          const std::uint32_t a = t[std::size_t(k)], b = t[std::size_t((k + 1) % 3)];
          if (charts_[c].on_boundary[a] && charts_[c].on_boundary[b]) charts_[c].full_edges.push_back(edge_key(a, b));
        }
    }
  }
  for (Chart& ch : charts_) {
    std::sort(ch.full_edges.begin(), ch.full_edges.end());
    ch.full_edges.erase(std::unique(ch.full_edges.begin(), ch.full_edges.end()), ch.full_edges.end());
  }
}

bool DiagonalGuard::linked(const Chart& ch, std::uint32_t a, std::uint32_t b) const {
  const auto& x = ch.other_charts[ch.position[a]];
  const auto& y = ch.other_charts[ch.position[b]];
  for (std::uint32_t d : x)
    if (std::binary_search(y.begin(), y.end(), d)) return true;
  return false;
}

std::vector<std::uint32_t> DiagonalGuard::repair(std::uint32_t c, DynamicRegular& rt, std::vector<std::uint8_t>& keep,
                                                 std::size_t* unresolved) const {
  std::vector<std::uint32_t> added;
  const BakedChart& bc = baked_.charts[c];
  const Chart& ch = charts_[c];
  const std::size_t nv = bc.vertices.size();
  auto uv = [&](std::uint32_t i) { return Vec2{double(bc.uv[2 * i]), double(bc.uv[2 * i + 1])}; };
  // The kept boundary cycle: consecutive kept boundary vertices are hull edges.
  std::vector<std::uint32_t> cycle;
  for (std::uint32_t i : ch.boundary)
    if (keep[i]) cycle.push_back(i);
  if (cycle.size() < 3 || rt.size() == nv || rt.size() < 3) return added;
  std::vector<std::uint32_t> next(nv, kNone);
  for (std::size_t k = 0; k < cycle.size(); ++k) next[cycle[k]] = cycle[(k + 1) % cycle.size()];
  std::vector<Vec2> poly;
  for (std::uint32_t i : cycle) poly.push_back(uv(i));
  const CirclePolygon inside(poly);
  std::vector<std::uint32_t> around;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> bad;
  for (int iteration = 0; iteration < 64; ++iteration) {
    bad.clear();
    for (std::uint32_t a : cycle) {
      rt.neighbours(a, around);
      for (std::uint32_t b : around) {
        if (b <= a || !ch.on_boundary[b] || next[a] == b || next[b] == a) continue;  // hull edge or not boundary
        if (!linked(ch, a, b)) continue;
        if (std::binary_search(ch.full_edges.begin(), ch.full_edges.end(), edge_key(a, b))) continue;
        bad.emplace_back(a, b);
      }
    }
    if (bad.empty()) return added;
    std::sort(bad.begin(), bad.end());  // deterministic
    bool progress = false;
    for (auto [a, b] : bad) {
      const Vec2 pa = uv(a), pb = uv(b), mid{(pa.x + pb.x) / 2, (pa.y + pb.y) / 2};
      std::uint32_t best = kNone;
      double bd = std::numeric_limits<double>::infinity();
      for (std::uint32_t i = 0; i < nv; ++i) {
        if (ch.on_boundary[i] || keep[i]) continue;
        const Vec2 q = uv(i);
        const double d = (q.x - mid.x) * (q.x - mid.x) + (q.y - mid.y) * (q.y - mid.y);
        if (d < bd && inside.contains(q)) bd = d, best = i;
      }
      if (best == kNone) continue;
      keep[best] = 1;
      rt.insert(best);
      added.push_back(best);
      progress = true;
    }
    if (!progress) {
      if (unresolved) *unresolved += bad.size();
      return added;
    }
  }
  return added;
}

}  // namespace rtm

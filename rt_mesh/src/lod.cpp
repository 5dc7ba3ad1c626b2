// Per-vertex LOD keys (roi, curvature, view) and the crack-safe kept set.
#include "rt_mesh/lod.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <queue>
#include <unordered_map>

#include "rt_mesh/triangulation.h"

namespace rtm {
namespace {

Vec3 sub(const Vec3& a, const Vec3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
double dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
Vec3 cross(const Vec3& a, const Vec3& b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }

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

LodKeys rank_keys(std::span<const double> importance, std::span<const std::uint8_t> used) {
  const std::size_t n = importance.size();
  std::vector<std::uint32_t> order;
  order.reserve(n);
  for (std::size_t v = 0; v < n; ++v)
    if (used.empty() || (v < used.size() && used[v])) order.push_back(std::uint32_t(v));
  auto value = [&](std::uint32_t v) {
    const double x = importance[v];
    return std::isnan(x) ? -std::numeric_limits<double>::infinity() : x;
  };
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return value(a) > value(b); });
  LodKeys keys(n, 0.0f);
  const double m = double(order.size());
  constexpr double grid = 16777216.0;  // 2^24: every multiple of 2^-24 in [0,1] is a float, so is 1 - it
  for (std::size_t i = 0; i < order.size(); ++i)
    keys[order[i]] = float(std::floor((m - 1 - double(i)) / m * grid) / grid);
  return keys;
}

std::vector<std::uint8_t> used_vertices(const Mesh& mesh) {
  std::vector<std::uint8_t> used(mesh.positions.size(), 0);
  for (const Tri& t : mesh.triangles)
    for (auto v : t)
      if (v < used.size()) used[v] = 1;
  return used;
}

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
      const Vec3 d = sub(mesh.positions[v], p);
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
      const double nd = d + norm(sub(mesh.positions[w], mesh.positions[v]));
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

std::vector<double> curvature_magnitude(const Mesh& mesh) {
  const std::size_t n = mesh.positions.size();
  std::vector<double> area(n, 0.0), angle(n, 0.0);
  std::vector<Vec3> lap(n);  // sum (cot a + cot b)(p_i - p_j)
  // Boundary: an edge used once (in one direction only).
  std::vector<std::pair<std::uint32_t, std::uint32_t>> directed;
  directed.reserve(mesh.triangles.size() * 3);
  for (const Tri& t : mesh.triangles) {
    if (t[0] >= n || t[1] >= n || t[2] >= n) continue;
    const Vec3 p[3] = {mesh.positions[t[0]], mesh.positions[t[1]], mesh.positions[t[2]]};
    const double a2 = 2 * 0.5 * norm(cross(sub(p[1], p[0]), sub(p[2], p[0])));  // twice the area
    if (!(a2 > 0)) continue;
    double cot[3], ang[3];
    for (int k = 0; k < 3; ++k) {
      const Vec3 u = sub(p[(k + 1) % 3], p[k]), v = sub(p[(k + 2) % 3], p[k]);
      cot[k] = dot(u, v) / a2;
      ang[k] = std::atan2(a2, dot(u, v));
    }
    const bool obtuse = ang[0] > std::numbers::pi / 2 || ang[1] > std::numbers::pi / 2 || ang[2] > std::numbers::pi / 2;
    const double tri_area = a2 / 2;
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t i = t[k];
      angle[i] += ang[k];
      // Edge (i,j) is opposite corner l; edge (i,l) opposite corner j.
      const Vec3 eij = sub(p[k], p[(k + 1) % 3]), eil = sub(p[k], p[(k + 2) % 3]);
      const double cj = cot[(k + 1) % 3], cl = cot[(k + 2) % 3];
      lap[i].x += cl * eij.x + cj * eil.x, lap[i].y += cl * eij.y + cj * eil.y, lap[i].z += cl * eij.z + cj * eil.z;
      if (!obtuse) {
        area[i] += (dot(eij, eij) * cl + dot(eil, eil) * cj) / 8;
      } else {
        area[i] += ang[k] > std::numbers::pi / 2 ? tri_area / 2 : tri_area / 4;
      }
      directed.emplace_back(t[k], t[(k + 1) % 3]);
    }
  }
  std::sort(directed.begin(), directed.end());
  std::vector<std::uint8_t> boundary(n, 0);
  for (auto [a, b] : directed)
    if (!std::binary_search(directed.begin(), directed.end(), std::pair{b, a})) boundary[a] = boundary[b] = 1;
  std::vector<double> out(n, 0.0);
  for (std::size_t v = 0; v < n; ++v) {
    if (!(area[v] > 0)) continue;
    if (boundary[v]) {
      out[v] = std::sqrt(std::abs(std::numbers::pi - angle[v]) / area[v]);
      continue;
    }
    const double h = norm(lap[v]) / (4 * area[v]);  // |2Hn| = |lap| / (2A)
    const double k = (2 * std::numbers::pi - angle[v]) / area[v];
    out[v] = std::sqrt(std::max(0.0, 4 * h * h - 2 * k));
  }
  return out;
}

LodKeys curvature_keys(const Mesh& mesh) { return rank_keys(curvature_magnitude(mesh), used_vertices(mesh)); }

LodKeys view_keys(const Vec3& camera, std::span<const Vec3> positions, std::span<const double> base,
                  std::span<const std::uint8_t> used) {
  std::vector<double> imp(positions.size());
  for (std::size_t v = 0; v < positions.size(); ++v) {
    const double d = std::max(norm(sub(positions[v], camera)), 1e-12);
    const double b = v < base.size() ? base[v] : 1.0;
    imp[v] = b / d;
  }
  return rank_keys(imp, used);
}

namespace {
std::vector<std::uint8_t> held_vertices(const BakedMesh& baked, std::size_t n) {
  std::vector<std::uint8_t> held(n, 0);
  for (const BakedChart& c : baked.charts)
    for (auto v : c.vertices) {
      if (v >= held.size()) held.resize(v + 1, 0);
      held[v] = 1;
    }
  return held;
}
}  // namespace

float level_for_vertex_count(const BakedMesh& baked, std::span<const float> keys, std::size_t target) {
  const auto held = held_vertices(baked, keys.size());
  // Candidate levels: 1 - k for each distinct key k of a held vertex, plus 0.
  std::vector<float> k;
  for (std::size_t v = 0; v < keys.size(); ++v)
    if (held[v]) k.push_back(std::clamp(keys[v], 0.0f, 1.0f));
  std::sort(k.begin(), k.end(), std::greater<>());
  k.erase(std::unique(k.begin(), k.end()), k.end());
  auto level_of = [&](std::size_t i) {  // the smallest level that keeps every key >= k[i]
    float level = std::clamp(1.0f - k[i], 0.0f, 1.0f);
    while (level < 1.0f && 1.0f - level > k[i]) level = std::nextafter(level, 2.0f);
    return level;
  };
  auto count = [&](float level) { return kept_count(baked, kept_vertices(baked, keys, level)); };
  if (count(0.0f) >= target || k.empty()) return 0.0f;
  // The count grows with i (kept sets are nested): binary search the first i reaching the target.
  std::size_t lo = 0, hi = k.size() - 1;
  if (count(level_of(hi)) < target) return 1.0f;
  while (lo < hi) {
    const std::size_t mid = (lo + hi) / 2;
    if (count(level_of(mid)) >= target) hi = mid;
    else lo = mid + 1;
  }
  return level_of(lo);
}

std::size_t drop_outside_hull(const BakedMesh& baked, std::vector<std::uint8_t>& kept) {
  std::size_t dropped = 0;
  std::vector<std::uint8_t> on_boundary;
  std::vector<std::uint32_t> kb;
  std::vector<double> ang;
  for (const BakedChart& c : baked.charts) {
    const std::size_t nv = c.vertices.size();
    on_boundary.assign(nv, 0);
    for (auto i : c.boundary) on_boundary[i] = 1;
    auto is_kept = [&](std::uint32_t i) { return c.vertices[i] < kept.size() && kept[c.vertices[i]]; };
    kb.clear();
    for (auto i : c.boundary)
      if (is_kept(i)) kb.push_back(i);
    auto uv = [&](std::uint32_t i) { return Vec2{double(c.uv[2 * i]), double(c.uv[2 * i + 1])}; };
    if (kb.size() < 3) {
      for (std::size_t i = 0; i < nv; ++i)
        if (!on_boundary[i] && is_kept(std::uint32_t(i))) kept[c.vertices[i]] = 0, ++dropped;
      continue;
    }
    if (kb.size() == c.boundary.size()) continue;  // the full boundary: the bake verified it
    // Angles of the kept boundary vertices, made increasing from the first.
    const double two_pi = 2 * std::numbers::pi;
    ang.resize(kb.size());
    const Vec2 p0 = uv(kb[0]);
    const double a0 = std::atan2(p0.y, p0.x);
    for (std::size_t k = 0; k < kb.size(); ++k) {
      const Vec2 p = uv(kb[k]);
      double a = std::atan2(p.y, p.x) - a0;
      while (a < 0) a += two_pi;
      while (a >= two_pi) a -= two_pi;
      ang[k] = a;
    }
    const std::size_t m = kb.size();
    for (std::size_t i = 0; i < nv; ++i) {
      if (on_boundary[i] || !is_kept(std::uint32_t(i))) continue;
      const Vec2 q = uv(std::uint32_t(i));
      double a = std::atan2(q.y, q.x) - a0;
      while (a < 0) a += two_pi;
      while (a >= two_pi) a -= two_pi;
      // Gap g runs from kb[g] to kb[g+1]; test it and both neighbours (a
      // point inside the polygon is inside every edge's half-plane).
      const std::size_t g = std::size_t(std::upper_bound(ang.begin(), ang.end(), a) - ang.begin() + m - 1) % m;
      bool inside = true;
      for (std::size_t d : {m - 1, std::size_t(0), std::size_t(1)}) {
        const std::size_t e = (g + d) % m;
        if (orientation(uv(kb[e]), uv(kb[(e + 1) % m]), q) <= 0) inside = false;
      }
      if (!inside) kept[c.vertices[i]] = 0, ++dropped;
    }
  }
  return dropped;
}


std::size_t kept_count(const BakedMesh& baked, std::span<const std::uint8_t> kept) {
  const auto held = held_vertices(baked, kept.size());
  std::size_t n = 0;
  for (std::size_t v = 0; v < kept.size(); ++v) n += held[v] && kept[v];
  return n;
}

}  // namespace rtm

namespace rtm {
namespace {

/// Whether uv point q lies strictly inside the convex polygon `poly` (ccw).
bool inside_polygon(const std::vector<Vec2>& poly, Vec2 q) {
  for (std::size_t e = 0; e < poly.size(); ++e)
    if (orientation(poly[e], poly[(e + 1) % poly.size()], q) <= 0) return false;
  return true;
}

std::vector<float> default_grid() {
  std::vector<float> g = {1.0f, 0.75f, 0.35f, 0.02f, 0.01f, 0.0f};
  for (int k = 1; k < 20; ++k) g.push_back(float(k) / 20.0f);
  for (int i = 1; i <= 16; ++i) g.push_back(float(std::pow(2.0, -0.5 * i)));
  std::sort(g.begin(), g.end(), std::greater<>());
  g.erase(std::unique(g.begin(), g.end()), g.end());
  return g;
}

}  // namespace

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
  auto ekey = [](std::uint32_t a, std::uint32_t b) {
    if (a > b) std::swap(a, b);
    return (std::uint64_t(a) << 32) | b;
  };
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
        for (int k = 0; k < 3; ++k) full_edges_[c].push_back(ekey(t[k], t[(k + 1) % 3]));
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
      for (int k = 0; k < 3; ++k) ++count[ekey(t[k], t[(k + 1) % 3])];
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
        if (d < bd && inside_polygon(poly, q)) bd = d, best = i;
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

ProtectReport protect_keys(const BakedMesh& baked, LodKeys& keys, std::span<const float> levels) {
  ProtectReport rep;
  std::vector<std::uint8_t> always(keys.size(), 0);
  for (auto c : baked.corners)
    if (c < always.size()) always[c] = 1;

  // 1. Mesh boundary loops: chart boundary edges whose reverse no chart has.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> directed;
  for (const BakedChart& c : baked.charts)
    for (std::size_t i = 0; i < c.boundary.size(); ++i)
      directed.emplace_back(c.vertices[c.boundary[i]], c.vertices[c.boundary[(i + 1) % c.boundary.size()]]);
  std::sort(directed.begin(), directed.end());
  std::unordered_map<std::uint32_t, std::uint32_t> next;
  for (auto [a, b] : directed)
    if (!std::binary_search(directed.begin(), directed.end(), std::pair{b, a})) next[a] = b;
  std::unordered_map<std::uint32_t, std::uint8_t> seen;
  for (const auto& [start, unused] : next) {
    (void)unused;
    if (seen[start]) continue;
    std::vector<std::uint32_t> loop;
    for (std::uint32_t v = start; !seen[v];) {
      seen[v] = 1;
      loop.push_back(v);
      const auto it = next.find(v);
      if (it == next.end()) break;
      v = it->second;
    }
    std::size_t fixed = 0;
    for (auto v : loop) fixed += v < always.size() && always[v];
    if (fixed >= 3 || loop.size() < 3) continue;
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t v = loop[loop.size() * std::size_t(k) / 3];
      if (v < keys.size() && !always[v]) keys[v] = 1.0f, always[v] = 1, ++rep.loop_vertices;
    }
  }

  // 2. Diagonals between linked boundary vertices, level by level.
  const std::vector<float> grid = levels.empty() ? default_grid() : std::vector<float>(levels.begin(), levels.end());
  DiagonalGuard guard(baked);
  std::vector<std::uint8_t> keep;
  for (float level : grid) {
    std::vector<std::uint8_t> kept = kept_vertices(baked, keys, level);
    const float raised_key = std::clamp(1.0f - std::clamp(level, 0.0f, 1.0f), 0.0f, 1.0f);
    for (std::uint32_t c = 0; c < baked.charts.size(); ++c) {
      const BakedChart& ch = baked.charts[c];
      keep.assign(ch.vertices.size(), 0);
      for (std::size_t i = 0; i < ch.vertices.size(); ++i) keep[i] = ch.vertices[i] < kept.size() && kept[ch.vertices[i]];
      for (std::uint32_t i : guard.repair(c, keep, &rep.unresolved)) {
        const std::uint32_t v = ch.vertices[i];
        if (keys[v] < raised_key) keys[v] = raised_key, ++rep.raised;
        kept[v] = 1;
      }
    }
  }
  return rep;
}

}  // namespace rtm

// The linked-diagonal guard (src/runtime/diagonal_guard.h).
#include "diagonal_guard.h"

#include <algorithm>
#include <limits>

#include "rt_mesh/core/predicates.h"

namespace rtm {

namespace {
constexpr std::uint32_t kNone = UINT32_MAX;
}  // namespace

std::vector<std::vector<Tri>> chart_local_triangles(const BakedMesh& baked, std::span<const Tri> mesh_triangles,
                                                    std::span<const std::uint32_t> weld) {
  const std::size_t K = baked.charts.size();
  std::vector<std::vector<Tri>> local(K);
  if (mesh_triangles.size() != baked.face_chart.size()) return local;
  std::size_t n = weld.size();
  for (const BakedChart& c : baked.charts)
    for (std::uint32_t v : c.vertices) n = std::max<std::size_t>(n, std::size_t(v) + 1);
  for (const Tri& t : mesh_triangles)
    for (std::uint32_t v : t) n = std::max<std::size_t>(n, std::size_t(v) + 1);
  auto W = [&](std::uint32_t v) { return v < weld.size() ? weld[v] : v; };
  std::vector<std::uint32_t> by_id(n, kNone), by_weld(n, kNone);
  std::vector<std::uint32_t> count(K, 0);
  for (std::uint32_t f = 0; f < baked.face_chart.size(); ++f)
    if (baked.face_chart[f] < K) ++count[baked.face_chart[f]];
  for (std::uint32_t c = 0; c < K; ++c) local[c].reserve(count[c]);
  // Faces grouped by chart in one pass: the face lists, then each chart's maps.
  std::vector<std::uint32_t> off(K + 1, 0);
  for (std::uint32_t c = 0; c < K; ++c) off[c + 1] = off[c] + count[c];
  std::vector<std::uint32_t> faces(off[K]);
  {
    std::vector<std::uint32_t> at(off.begin(), off.end() - 1);
    for (std::uint32_t f = 0; f < baked.face_chart.size(); ++f)
      if (baked.face_chart[f] < K) faces[at[baked.face_chart[f]]++] = f;
  }
  for (std::uint32_t c = 0; c < K; ++c) {
    const auto& vs = baked.charts[c].vertices;
    for (std::uint32_t i = 0; i < vs.size(); ++i) {
      by_id[vs[i]] = i;
      if (by_weld[W(vs[i])] == kNone) by_weld[W(vs[i])] = i;
    }
    for (std::uint32_t k = off[c]; k < off[c + 1]; ++k) {
      Tri t = mesh_triangles[faces[k]];
      bool ok = true;
      for (std::uint32_t& v : t) {
        const std::uint32_t l = by_id[v] != kNone ? by_id[v] : by_weld[W(v)];
        if (l == kNone) ok = false;
        v = l;
      }
      local[c].push_back(ok ? t : Tri{kNone, kNone, kNone});
    }
    for (std::uint32_t v : vs) by_id[v] = kNone, by_weld[W(v)] = kNone;
  }
  return local;
}

DiagonalGuard::DiagonalGuard(const BakedMesh& baked, std::span<const Tri> mesh_triangles,
                             std::span<const std::uint32_t> weld)
    : baked_(baked), charts_(baked.charts.size()) {
  std::vector<std::vector<Tri>> local;
  if (!mesh_triangles.empty() && mesh_triangles.size() == baked.face_chart.size()) {
    local = chart_local_triangles(baked, mesh_triangles, weld);
  } else {
    // Each chart's own regular triangulation (chart-local ids: its point indices).
    local.resize(baked.charts.size());
    for (std::uint32_t c = 0; c < baked.charts.size(); ++c)
      local[c] = regular_triangulation(std::span<const float>(baked.charts[c].uv),
                                       std::span<const float>(baked.charts[c].weights))
                     .triangles;
  }
  init(local, weld);
}

DiagonalGuard::DiagonalGuard(const BakedMesh& baked, const std::vector<std::vector<Tri>>& local_triangles,
                             std::span<const std::uint32_t> weld)
    : baked_(baked), charts_(baked.charts.size()) {
  init(local_triangles, weld);
}

void DiagonalGuard::init(const std::vector<std::vector<Tri>>& local, std::span<const std::uint32_t> weld) {
  const BakedMesh& baked = baked_;
  auto W = [&](std::uint32_t v) { return v < weld.size() ? weld[v] : v; };
  // Which charts hold each boundary position (once, for the whole mesh): CSR by welded id.
  std::size_t n = weld.size();
  for (const BakedChart& c : baked.charts)
    for (std::uint32_t v : c.vertices) n = std::max<std::size_t>(n, std::size_t(v) + 1);
  std::vector<std::uint32_t> off(n + 1, 0);
  for (const BakedChart& c : baked.charts)
    for (auto i : c.boundary) ++off[W(c.vertices[i]) + 1];
  for (std::size_t v = 0; v < n; ++v) off[v + 1] += off[v];
  std::vector<std::uint32_t> holder(off[n]);
  {
    std::vector<std::uint32_t> at(off.begin(), off.end() - 1);
    for (std::uint32_t c = 0; c < baked.charts.size(); ++c)
      for (auto i : baked.charts[c].boundary) holder[at[W(baked.charts[c].vertices[i])]++] = c;
  }
  for (std::uint32_t c = 0; c < baked.charts.size(); ++c) {
    const BakedChart& bc = baked.charts[c];
    Chart& ch = charts_[c];
    const std::size_t m = bc.vertices.size();
    ch.on_boundary.assign(m, 0);
    ch.has_links.assign(m, 0);
    ch.position.assign(m, kNone);
    ch.boundary = bc.boundary;
    ch.others_off.assign(1, 0);
    ch.others.clear();
    for (std::uint32_t k = 0; k < bc.boundary.size(); ++k) {
      const std::uint32_t i = bc.boundary[k];
      ch.on_boundary[i] = 1;
      ch.position[i] = k;
      const std::uint32_t w = W(bc.vertices[i]);
      const std::size_t first = ch.others.size();
      for (std::uint32_t j = off[w]; j < off[w + 1]; ++j)  // holder lists charts in increasing order
        if (holder[j] != c && (ch.others.size() == first || ch.others.back() != holder[j])) ch.others.push_back(holder[j]);
      ch.has_links[i] = ch.others.size() > first;
      ch.others_off.push_back(std::uint32_t(ch.others.size()));
    }
    // Full edges between two boundary vertices of the chart: mesh edges,
    // which a diagonal may be.
    if (c < local.size())
      for (const Tri& t : local[c])
        for (int k = 0; k < 3; ++k) {
          const std::uint32_t a = t[std::size_t(k)], b = t[std::size_t((k + 1) % 3)];
          if (a < m && b < m && ch.on_boundary[a] && ch.on_boundary[b]) ch.full_edges.push_back(edge_key(a, b));
        }
    std::sort(ch.full_edges.begin(), ch.full_edges.end());
    ch.full_edges.erase(std::unique(ch.full_edges.begin(), ch.full_edges.end()), ch.full_edges.end());
  }
}

bool DiagonalGuard::linked(const Chart& ch, std::uint32_t a, std::uint32_t b) const {
  const std::uint32_t pa = ch.position[a], pb = ch.position[b];
  const auto* y0 = ch.others.data() + ch.others_off[pb];
  const auto* y1 = ch.others.data() + ch.others_off[pb + 1];
  for (std::uint32_t k = ch.others_off[pa]; k < ch.others_off[pa + 1]; ++k)
    if (std::binary_search(y0, y1, ch.others[k])) return true;
  return false;
}

void DiagonalGuard::repair(std::uint32_t c, DynamicRegular& rt, std::vector<std::uint32_t>& added,
                           std::size_t* unresolved, bool check_all) const {
  const BakedChart& bc = baked_.charts[c];
  const Chart& ch = charts_[c];
  const std::size_t nv = bc.vertices.size();
  if (rt.size() == nv || rt.size() < 3) return;
  auto uv = [&](std::uint32_t i) { return Vec2{double(bc.uv[2 * i]), double(bc.uv[2 * i + 1])}; };
  thread_local std::vector<std::pair<std::uint32_t, std::uint32_t>> bad;
  bad.clear();
  // A diagonal is bad when it joins two boundary vertices that another chart
  // also holds, is not a hull edge (a kept chord), and is not an edge of the
  // chart's full triangulation. Only new edges can be bad diagonals (the
  // state before was repaired), and every new edge is an edge of a face the
  // change created: after an incremental change those faces' edges are
  // checked, after a fresh build every face's.
  auto check = [&](std::uint32_t f) {
    const Tri t = rt.face(f);
    if (t[0] == DynamicRegular::kNone) return;  // gone again, or infinite
    for (int j = 0; j < 3; ++j) {
      const std::uint32_t a = t[std::size_t(j)], b = t[std::size_t((j + 1) % 3)];
      if (!ch.has_links[a] || !ch.has_links[b] || rt.hull_side(f, j) || !linked(ch, a, b)) continue;
      if (std::binary_search(ch.full_edges.begin(), ch.full_edges.end(), edge_key(a, b))) continue;
      bad.emplace_back(std::min(a, b), std::max(a, b));  // an inner edge twice, from both faces: sorted out below
    }
  };
  if (!check_all && rt.last_assign_incremental()) {
    for (std::uint32_t f : rt.log().created) check(f);
  } else {
    for (std::uint32_t f = 0; f < rt.face_capacity(); ++f) check(f);
  }
  if (bad.empty()) return;
  // Rare from here on: the kept boundary polygon, and guard vertices inside it.
  std::vector<std::uint32_t> hull;
  rt.hull(hull);
  std::vector<Vec2> poly;
  for (std::uint32_t i : hull) poly.push_back(uv(i));
  const CirclePolygon inside(poly);
  for (int iteration = 0; iteration < 64; ++iteration) {
    std::sort(bad.begin(), bad.end());  // deterministic
    bad.erase(std::unique(bad.begin(), bad.end()), bad.end());
    bool progress = false;
    for (auto [a, b] : bad) {
      if (!rt.adjacent(a, b)) continue;  // an earlier guard vertex removed it
      const Vec2 pa = uv(a), pb = uv(b), mid{(pa.x + pb.x) / 2, (pa.y + pb.y) / 2};
      std::uint32_t best = kNone;
      double bd = std::numeric_limits<double>::infinity();
      for (std::uint32_t i = 0; i < nv; ++i) {
        if (ch.on_boundary[i] || rt.asked(i)) continue;
        const Vec2 q = uv(i);
        const double d = (q.x - mid.x) * (q.x - mid.x) + (q.y - mid.y) * (q.y - mid.y);
        if (d < bd && inside.contains(q)) bd = d, best = i;
      }
      if (best == kNone) continue;
      rt.insert(best);
      added.push_back(best);
      progress = true;
    }
    // Inserting an interior point only takes edges away: what is left bad is
    // among the diagonals already found.
    std::erase_if(bad, [&](const auto& e) { return !rt.adjacent(e.first, e.second); });
    if (bad.empty()) return;
    if (!progress) break;
  }
  if (unresolved) *unresolved += bad.size();
}

}  // namespace rtm

// Morph evaluation at t (paper §V.A.4 "Creating Intermediary Meshes";
// runtime/morph_eval.h): threshold insertion on w_min, interpolated uv and
// weights, one regular triangulation per chart, and the two guards that keep
// every t a closed manifold.
#include "rt_mesh/runtime/morph_eval.h"

#include "rt_mesh/runtime/executor.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <unordered_map>

#include "rt_mesh/core/predicates.h"
#include "rt_mesh/core/regular.h"

namespace rtm {
namespace {
constexpr double kTwoPi = 2 * std::numbers::pi;
}  // namespace

namespace {

/// morph_chart_points() with vertices to leave out; returns how many of the
/// points (they come first) are on the circle.
std::size_t chart_points(const MorphMesh& m, std::size_t chart, double t, std::span<const std::uint8_t> excluded,
                         std::vector<Vec2>& uv, std::vector<double>& weights, std::vector<std::uint32_t>& ids,
                         MorphFrameStats* stats) {
  uv.clear(), weights.clear(), ids.clear();
  const MorphChart& ch = m.charts[chart];
  const std::size_t n = ch.vertices.size();
  const bool at0 = t <= 0, at1 = t >= 1;
  t = std::clamp(t, 0.0, 1.0);
  auto inserted = [&](std::uint32_t u) {
    if (!excluded.empty() && excluded[u]) return false;
    return (1 - t) * double(m.decide0[u]) + t * double(m.decide1[u]) >= double(m.threshold);
  };
  std::vector<std::uint8_t> on_circle(n, 0);
  for (std::uint32_t b : ch.boundary) on_circle[b] = 1;
  struct Rim {
    double angle;
    Vec2 p;
    std::size_t i;
  };
  std::vector<Rim> rim;
  auto point = [&](std::size_t i) -> Vec2 {
    const Vec2 a{ch.uv0[2 * i], ch.uv0[2 * i + 1]}, b{ch.uv1[2 * i], ch.uv1[2 * i + 1]};
    if (at0) return a;
    if (at1) return b;
    if (on_circle[i]) {
      const double a0 = std::atan2(a.y, a.x), a1 = std::atan2(b.y, b.x);
      const double ang = a0 + t * std::remainder(a1 - a0, kTwoPi);
      return {std::cos(ang), std::sin(ang)};
    }
    return {(1 - t) * a.x + t * b.x, (1 - t) * a.y + t * b.y};
  };
  std::vector<std::size_t> interior;
  for (std::size_t i = 0; i < n; ++i) {
    if (!inserted(ch.vertices[i])) continue;
    if (!on_circle[i]) {
      interior.push_back(i);
      continue;
    }
    const Vec2 p = point(i);
    double ang = std::atan2(p.y, p.x);
    if (ang < 0) ang += kTwoPi;
    rim.push_back({ang, p, i});
  }
  // Rim points first, in counter-clockwise order.
  std::sort(rim.begin(), rim.end(), [](const Rim& a, const Rim& b) { return a.angle < b.angle; });
  for (const Rim& r : rim) {
    uv.push_back(r.p);
    weights.push_back((1 - t) * double(ch.weight0[r.i]) + t * double(ch.weight1[r.i]));
    ids.push_back(ch.vertices[r.i]);
  }
  // Interior points strictly inside the polygon of the inserted rim points.
  const std::size_t nr = rim.size();
  const CirclePolygon polygon(std::span<const Vec2>(uv.data(), nr));
  for (std::size_t i : interior) {
    const Vec2 p = point(i);
    const bool inside = polygon.contains(p);
    if (!inside) {
      if (stats) ++stats->dropped;
      continue;
    }
    uv.push_back(p);
    weights.push_back((1 - t) * double(ch.weight0[i]) + t * double(ch.weight1[i]));
    ids.push_back(ch.vertices[i]);
  }
  if (stats) stats->inserted += ids.size();
  return rim.size();
}

}  // namespace

void morph_chart_points(const MorphMesh& m, std::size_t chart, double t, std::vector<Vec2>& uv,
                        std::vector<double>& weights, std::vector<std::uint32_t>& ids, MorphFrameStats* stats) {
  chart_points(m, chart, t, {}, uv, weights, ids, stats);
}

std::vector<std::vector<Tri>> morph_chart_triangles(const MorphMesh& m, double t, MorphFrameStats* stats,
                                                    Executor* executor) {
  const std::size_t K = m.charts.size();
  std::vector<std::vector<Tri>> per(K);
  std::vector<std::vector<std::uint32_t>> rim_ids(K), rim_order(K);  // sorted / counter-clockwise
  std::vector<MorphFrameStats> chart_stats(K);
  std::vector<std::uint8_t> excluded;
  // One chart from its excluded flags; scratch per call, so charts may run on several threads.
  auto build = [&](std::size_t c) {
    std::vector<Vec2> uv;
    std::vector<double> w;
    std::vector<std::uint32_t> ids;
    chart_stats[c] = {};
    const std::size_t nrim = chart_points(m, c, t, excluded, uv, w, ids, &chart_stats[c]);
    rim_order[c].assign(ids.begin(), ids.begin() + std::ptrdiff_t(nrim));
    rim_ids[c] = rim_order[c];
    std::sort(rim_ids[c].begin(), rim_ids[c].end());
    per[c].clear();
    if (ids.size() < 3) return;
    const RegularTriangulation rt = regular_triangulation(uv, w, ids);
    chart_stats[c].hidden = rt.hidden;
    per[c] = rt.triangles;
  };
  parallel_for(executor, K, build, 1);
  // Two charts sharing a curve can both close a stretch of it with
  // triangles made of curve vertices only (no interior vertex of either
  // chart near it): both then have the chord between the stretch's ends, so
  // that edge is in four faces and the stretch becomes a closed pocket. The
  // curve vertices strictly inside such a stretch are left out of both
  // charts (a decision per vertex, so the two charts stay consistent), and
  // the chord becomes their shared boundary edge.
  auto on_rim = [&](std::size_t c, std::uint32_t v) {
    return std::binary_search(rim_ids[c].begin(), rim_ids[c].end(), v);
  };
  std::vector<std::vector<EdgeKey>> rim_edges(K);
  std::vector<std::pair<EdgeKey, int>> count;
  for (int round = 0; round < 64; ++round) {
    // Only an edge between two rim vertices of its chart can be in more
    // than two faces (a chord of two charts): count those, per chart in
    // parallel, then merged in key order.
    parallel_for(executor, K, [&](std::size_t c) {
      rim_edges[c].clear();
      for (const Tri& f : per[c])
        for (int k = 0; k < 3; ++k)
          if (on_rim(c, f[k]) && on_rim(c, f[(k + 1) % 3])) rim_edges[c].push_back(edge_key(f[k], f[(k + 1) % 3]));
    });
    std::vector<EdgeKey> all;
    for (const auto& e : rim_edges) all.insert(all.end(), e.begin(), e.end());
    std::sort(all.begin(), all.end());
    count.clear();
    for (std::size_t i = 0; i < all.size();) {
      std::size_t j = i;
      while (j < all.size() && all[j] == all[i]) ++j;
      count.emplace_back(all[i], int(j - i));
      i = j;
    }
    std::vector<std::uint32_t> drop;
    for (const auto& [key, n] : count) {
      if (n <= 2) continue;
      const std::uint32_t u = std::uint32_t(key >> 32), v = std::uint32_t(key);
      for (std::size_t c = 0; c < K; ++c) {
        if (!on_rim(c, u) || !on_rim(c, v)) continue;
        const auto& order = rim_order[c];
        const std::size_t nr = order.size();
        const std::size_t iu = std::size_t(std::find(order.begin(), order.end(), u) - order.begin());
        const std::size_t iv = std::size_t(std::find(order.begin(), order.end(), v) - order.begin());
        const std::size_t fwd = (iv + nr - iu) % nr, bwd = (iu + nr - iv) % nr;  // steps u->v, v->u
        if (fwd <= 1 || bwd <= 1) continue;  // consecutive: a boundary edge of this chart
        const std::size_t from = fwd <= bwd ? iu : iv, steps = std::min(fwd, bwd);
        std::vector<std::uint32_t> inside;
        bool ok = true;
        for (std::size_t k = 1; k < steps && ok; ++k) {
          const std::uint32_t x = order[(from + k) % nr];
          std::size_t charts_of_x = 0;
          for (std::size_t d = 0; d < K; ++d) charts_of_x += on_rim(d, x);
          ok = charts_of_x == 2;  // a corner stays
          inside.push_back(x);
        }
        if (ok) drop.insert(drop.end(), inside.begin(), inside.end());
        break;
      }
    }
    if (drop.empty()) break;
    if (excluded.empty()) excluded.assign(m.position0.size(), 0);
    std::vector<std::uint8_t> dirty(K, 0);
    for (std::uint32_t v : drop) {
      if (excluded[v]) continue;
      excluded[v] = 1;
      if (stats) ++stats->dropped;
      for (std::size_t c = 0; c < K; ++c) dirty[c] |= on_rim(c, v);
    }
    std::vector<std::size_t> redo;
    for (std::size_t c = 0; c < K; ++c)
      if (dirty[c]) redo.push_back(c);
    parallel_for(executor, redo.size(), [&](std::size_t k) { build(redo[k]); }, 1);
  }
  for (std::size_t c = 0; c < K && stats; ++c) {
    stats->inserted += chart_stats[c].inserted;
    stats->hidden += chart_stats[c].hidden;
    stats->dropped += chart_stats[c].dropped;
  }
  return per;
}

std::vector<Tri> morph_triangles(const MorphMesh& m, double t, MorphFrameStats* stats) {
  std::vector<Tri> out;
  for (const auto& tris : morph_chart_triangles(m, t, stats)) out.insert(out.end(), tris.begin(), tris.end());
  return out;
}

}  // namespace rtm

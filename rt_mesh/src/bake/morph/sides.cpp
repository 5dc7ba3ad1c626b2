// The morph bake's two sides of one chart graph (paper §V.A.1-3): charts
// grown from the control pairs on each mesh, corners matched chart by chart,
// and each chart pair laid onto the unit circle with its corners at common
// angles (docs/DESIGN.md "Morph boundaries").
#include <algorithm>
#include <array>
#include <string>
#include <cmath>
#include <numbers>

#include "internal.h"
#include "rt_mesh/bake/charts.h"
#include "rt_mesh/core/regular.h"
#include "rt_mesh/core/topology.h"
#include "rt_mesh/core/triangulation.h"
#include "rt_mesh/core/weights.h"

namespace rtm::morph_detail {
namespace {
constexpr double kTwoPi = 2 * std::numbers::pi;
}  // namespace

Status build_side(const Mesh& mesh, const std::vector<MorphPair>& pairs, bool source, Side& side) {
  const char* who = source ? "source" : "destination";
  ChartOptions co;
  co.exact_seeds = true;
  for (const MorphPair& p : pairs) co.seeds.push_back(source ? p.source : p.destination);
  auto charting = grow_charts(mesh, co);
  if (!charting) return make_error(std::string(who) + ": " + charting.error().message);
  return build_side_from(mesh, *charting, source, side);
}

Status build_side_from(const Mesh& mesh, const Charting& charting_in, bool source, Side& side) {
  const char* who = source ? "source" : "destination";
  const Charting* charting = &charting_in;
  const std::uint32_t K = charting->count;
  side.mesh = &mesh;
  side.charts.resize(K);
  side.corner.assign(mesh.positions.size(), 0);
  const EdgeTable edges(mesh.triangles);
  for (std::uint32_t c = 0; c < K; ++c) {
    ChartMesh cm = extract_chart(mesh, *charting, c);
    SideChart& sc = side.charts[c];
    auto loop = disk_boundary_loop(cm.mesh);
    if (!loop) return make_error(std::string(who) + ": chart " + str(c) + ": " + loop.error().message);
    sc.loop = std::move(loop.value());
    sc.global = cm.global;
    for (std::uint32_t i = 0; i < sc.global.size(); ++i) sc.local[sc.global[i]] = i;
    sc.mesh = std::move(cm.mesh);
    sc.on_loop.assign(sc.global.size(), 0);
    for (std::uint32_t v : sc.loop) sc.on_loop[v] = 1;
    const std::size_t nb = sc.loop.size();
    sc.label.resize(nb);
    for (std::size_t i = 0; i < nb; ++i) {
      const std::uint32_t a = sc.global[sc.loop[i]], b = sc.global[sc.loop[(i + 1) % nb]];
      std::uint32_t other = K;
      for (std::uint32_t side_id : edges.sides(edges.find(a, b)))
        if (charting->face_chart[side_id / 3] != c) other = charting->face_chart[side_id / 3];
      sc.label[i] = other;
    }
    for (std::size_t i = 0; i < nb; ++i)
      if (sc.label[(i + nb - 1) % nb] != sc.label[i]) side.corner[sc.global[sc.loop[i]]] = 1;
  }
  return {};
}

/// Loop positions of the corners of a chart (label changes or marked corners).
std::vector<std::size_t> corners_of(const SideChart& sc, const Side& side) {
  std::vector<std::size_t> at;
  for (std::size_t i = 0; i < sc.loop.size(); ++i)
    if (side.corner[sc.global[sc.loop[i]]]) at.push_back(i);
  return at;
}

double loop_edge_length(const SideChart& sc, std::size_t i) {
  const std::size_t nb = sc.loop.size();
  return distance(sc.mesh.positions[sc.loop[i]], sc.mesh.positions[sc.loop[(i + 1) % nb]]);
}

/// Arc-length fractions of the loop positions start..end (cyclic, inclusive).
std::vector<double> arc_fractions(const SideChart& sc, std::size_t start, std::size_t end) {
  const std::size_t nb = sc.loop.size();
  std::vector<double> len;
  for (std::size_t i = start; i != end; i = (i + 1) % nb) len.push_back(loop_edge_length(sc, i));
  // Arcs along genus-2 cuts carry runs of split edges (split_chords,
  // unpinch): spaced by length alone, their points come within float32
  // rounding of collinear on the circle. There, no edge counts as shorter
  // than a quarter of the arc's mean.
  if (sc.even_arcs && !len.empty()) {
    double mean = 0;
    for (double l : len) mean += l;
    mean /= double(len.size());
    for (double& l : len) l = std::max(l, 0.25 * mean);
  }
  std::vector<double> cum{0.0};
  for (double l : len) cum.push_back(cum.back() + l);
  const double total = cum.back();
  for (double& c : cum) c = total > 0 ? c / total : 0.0;
  cum.back() = 1.0;
  return cum;
}

Status match_corners(Side& S, Side& D) {
  const std::uint32_t K = std::uint32_t(S.charts.size());
  // Corners where the neighbour changes, matched by (label before, label after).
  std::unordered_map<std::uint32_t, std::uint32_t> s2d;
  auto signature = [](const SideChart& sc, std::size_t i) {
    const std::size_t nb = sc.loop.size();
    return std::pair{sc.label[(i + nb - 1) % nb], sc.label[i]};
  };
  for (std::uint32_t c = 0; c < K; ++c) {
    SideChart &a = S.charts[c], &b = D.charts[c];
    const auto ca = corners_of(a, S), cb = corners_of(b, D);
    if (ca.size() != cb.size())
      return make_error("chart " + str(c) + ": " + str(ca.size()) + " corners on the source, " + str(cb.size()) +
                        " on the destination (the chart graphs differ; move or add control pairs)");
    if (ca.empty()) continue;
    std::vector<std::pair<std::uint32_t, std::uint32_t>> sa, sb;
    for (std::size_t i : ca) sa.push_back(signature(a, i));
    for (std::size_t i : cb) sb.push_back(signature(b, i));
    std::size_t rotation = SIZE_MAX, matches = 0;
    for (std::size_t r = 0; r < sb.size(); ++r) {
      bool ok = true;
      for (std::size_t i = 0; i < sa.size() && ok; ++i) ok = sa[i] == sb[(i + r) % sb.size()];
      if (ok) rotation = r, ++matches;
    }
    if (matches == 0)
      return make_error("chart " + str(c) + ": its neighbours differ between source and destination "
                        "(the chart graphs differ; move or add control pairs)");
    if (matches > 1)
      return make_error("chart " + str(c) + ": meets the same neighbours in a repeating pattern; "
                        "the corner correspondence is ambiguous (add control pairs)");
    for (std::size_t i = 0; i < ca.size(); ++i) {
      const std::uint32_t s = a.global[a.loop[ca[i]]], d = b.global[b.loop[cb[(i + rotation) % cb.size()]]];
      if (auto [it, fresh] = s2d.emplace(s, d); !fresh && it->second != d)
        return make_error("source vertex " + str(s) + ": corner matched to destination vertices " +
                          str(it->second) + " and " + str(d) + " (the chart graphs differ)");
    }
  }
  // Charts with fewer than three corners get extra ones in the middle of
  // their longest arc, on both sides (the curve's other chart sees them too).
  for (int guard = 0; guard < 64; ++guard) {
    bool changed = false;
    for (std::uint32_t c = 0; c < K; ++c) {
      SideChart &a = S.charts[c], &b = D.charts[c];
      const auto ca = corners_of(a, S);
      if (ca.size() >= 3) continue;
      if (ca.empty())
        return make_error("chart " + str(c) + ": its boundary is one closed curve without corners "
                          "(add a control pair next to it)");
      // Matched positions in b.
      std::vector<std::size_t> cb;
      for (std::size_t i : ca) {
        const std::uint32_t d = s2d.at(a.global[a.loop[i]]);
        cb.push_back(std::find(b.loop.begin(), b.loop.end(), b.local.at(d)) - b.loop.begin());
      }
      std::size_t best = 0;
      double best_len = -1;
      for (std::size_t i = 0; i < ca.size(); ++i) {
        const std::size_t e = ca[(i + 1) % ca.size()];
        double l = 0;
        for (std::size_t p = ca[i];; p = (p + 1) % a.loop.size()) {
          l += loop_edge_length(a, p);
          if ((p + 1) % a.loop.size() == e) break;
        }
        if (l > best_len) best_len = l, best = i;
      }
      auto midpoint = [](const SideChart& sc, std::size_t s, std::size_t e) -> std::size_t {
        const std::size_t nb = sc.loop.size();
        const std::vector<double> f = arc_fractions(sc, s, e == s ? s : e);
        std::size_t pick = SIZE_MAX;
        double bd = 2;
        std::size_t k = 0;
        for (std::size_t p = s;; p = (p + 1) % nb, ++k) {
          if (k > 0 && p != e && std::abs(f[k] - 0.5) < bd) bd = std::abs(f[k] - 0.5), pick = p;
          if (k > 0 && p == e) break;
        }
        return pick;
      };
      const std::size_t pa = midpoint(a, ca[best], ca[(best + 1) % ca.size()]);
      const std::size_t pb = midpoint(b, cb[best], cb[(best + 1) % cb.size()]);
      if (pa == SIZE_MAX || pb == SIZE_MAX)
        return make_error("chart " + str(c) + ": fewer than three corners and no vertex to add one");
      const std::uint32_t s = a.global[a.loop[pa]], d = b.global[b.loop[pb]];
      S.corner[s] = 1, D.corner[d] = 1;
      s2d[s] = d;
      changed = true;
    }
    if (!changed) break;
  }
  // Align every chart's corner list with the other side's; fractions.
  for (std::uint32_t c = 0; c < K; ++c) {
    SideChart &a = S.charts[c], &b = D.charts[c];
    a.corner_at = corners_of(a, S);
    const auto cb = corners_of(b, D);
    if (a.corner_at.size() != cb.size() || a.corner_at.size() < 3)
      return make_error("chart " + str(c) + ": corners do not match between source and destination");
    b.corner_at.clear();
    for (std::size_t i : a.corner_at) {
      const auto it = s2d.find(a.global[a.loop[i]]);
      if (it == s2d.end()) return make_error("chart " + str(c) + ": a corner without partner");
      const auto lb = b.local.find(it->second);
      const auto pos = lb == b.local.end() ? b.loop.end() : std::find(b.loop.begin(), b.loop.end(), lb->second);
      if (pos == b.loop.end())
        return make_error("chart " + str(c) + ": corner partner " + str(it->second) + " is not on the chart's boundary");
      b.corner_at.push_back(std::size_t(pos - b.loop.begin()));
    }
    // The destination corners must come in the same cyclic order.
    const std::size_t k = b.corner_at.size();
    for (std::size_t i = 0; i < k; ++i) {
      const std::size_t nb = b.loop.size();
      const std::size_t p = b.corner_at[i], q = b.corner_at[(i + 1) % k], r = b.corner_at[(i + 2) % k];
      if ((q + nb - p) % nb + (r + nb - q) % nb > nb && k > 2)
        return make_error("chart " + str(c) + ": corners in a different cyclic order on the destination");
    }
    for (SideChart* sc : {&a, &b}) {
      const std::size_t nb = sc->loop.size();
      sc->arc_fraction.assign(nb, 0.0);
      sc->corner_fraction.clear();
      double total = 0;
      for (std::size_t i = 0; i < nb; ++i) total += loop_edge_length(*sc, i);
      double run = 0;
      for (std::size_t i = 0; i < k; ++i) {
        const std::size_t s = sc->corner_at[i], e = sc->corner_at[(i + 1) % k];
        sc->corner_fraction.push_back(total > 0 ? run / total : double(i) / double(k));
        const auto f = arc_fractions(*sc, s, e);
        std::size_t j = 0;
        for (std::size_t p = s; p != e || j == 0; p = (p + 1) % nb, ++j) {
          sc->arc_fraction[p] = f[j];
          run += loop_edge_length(*sc, p);
          if ((p + 1) % nb == e) break;
        }
      }
    }
  }
  return {};
}

/// The lifted heights h = |uv|^2 - w of a regular triangulation can be
/// scaled by any positive factor and shifted by any affine function without
/// changing it. Source and destination weights are interpolated against each
/// other, so both sides are brought to the same scale: heights with their
/// affine part removed and a range of 1. Kept only if the float32 values
/// still rebuild the chart exactly.
void normalize_heights(SideChart& sc) {
  const std::size_t n = sc.w.size();
  std::vector<Vec2> pts(n);
  std::vector<double> h(n);
  for (std::size_t i = 0; i < n; ++i) {
    pts[i] = uv_of(sc, std::uint32_t(i));
    h[i] = pts[i].x * pts[i].x + pts[i].y * pts[i].y - double(sc.w[i]);
  }
  subtract_affine_fit(pts, h);
  const auto [lo, hi] = std::minmax_element(h.begin(), h.end());
  if (!(*hi > *lo)) return;
  const double scale = 1.0 / (*hi - *lo), base = *lo;
  std::vector<float> w(n);
  for (std::size_t i = 0; i < n; ++i)
    w[i] = float(pts[i].x * pts[i].x + pts[i].y * pts[i].y - scale * (h[i] - base));
  const RegularTriangulation rt = regular_triangulation(sc.uv, w);
  if (rt.hidden == 0 && compare_triangles(sc.mesh.triangles, rt.triangles).exact()) sc.w = std::move(w);
}

constexpr std::size_t kLpFirstVertices = 1000, kLpMaxVertices = 1500;

namespace {

/// A side's stored uv and float32 weights from its map (verified).
Status weigh_side(SideChart& side, const DiskMap& map, const char* who, std::uint32_t c, WeightCache* cache) {
  if (cache)
    if (const auto* known = cache->find(map, side.mesh.triangles)) {
      side.uv = known->first, side.w = known->second;
      normalize_heights(side);
      return {};
    }
  Triangulation2 t{map.uv, side.mesh.triangles};
  auto info = analyze_triangulation(t);
  if (!info) return make_error(std::string(who) + " chart " + str(c) + ": parameterization is not an embedding: " +
                               info.error().message);
  // The paper LP (smallest weights, w >= 0) keeps the weights close to
  // Delaunay's, so interpolating them between two different meshes hides
  // few vertices; the lift is the fallback.
  WeightOptions wo;
  // Past a thousand vertices the LP takes seconds (2.6-6.5 s on the
  // armadillo's 2-7k-vertex charts) and its float32 rounding rarely
  // reproduces the chart there: the lift comes first, the LP after it, and
  // past kLpMaxVertices not at all (minutes; the caller gets an error and
  // can try smaller charts).
  const std::size_t nv = side.mesh.positions.size();
  wo.method = nv <= kLpFirstVertices ? WeightMethod::lp : nv <= kLpMaxVertices ? WeightMethod::automatic : WeightMethod::lift;
  wo.objective = LpObjective::paper;
  wo.edge_stress = edge_stress(map, *info);
  auto f32 = float32_weights(t, wo);
  if ((!f32 || !f32->exact) && wo.method == WeightMethod::lp) {
    wo.method = WeightMethod::automatic;
    f32 = float32_weights(t, wo);
  }
  if (!f32) return make_error(std::string(who) + " chart " + str(c) + ": " + f32.error().message);
  if (!f32->exact)
    return make_error(std::string(who) + " chart " + str(c) + " (" + str(nv) + " vertices): float32 weights do not reproduce the chart (" +
                      str(f32->mismatched_triangles) + " triangles differ" +
                      (wo.method == WeightMethod::lift ? ", lift only past " + str(kLpMaxVertices) + " vertices" : std::string()) +
                      "); add control pairs to make charts smaller");
  side.uv = std::move(f32->uv);
  side.w = std::move(f32->weights);
  if (cache) cache->add(map, side.mesh.triangles, side.uv, side.w);
  normalize_heights(side);
  return {};
}

}  // namespace

Result<PairMaps> map_pair(const SideChart& a, const SideChart& b, std::uint32_t c, EdgeWeighting weighting) {
  const std::size_t k = a.corner_at.size();
  std::vector<double> theta(k + 1);
  for (std::size_t i = 0; i < k; ++i) theta[i] = std::numbers::pi * (a.corner_fraction[i] + b.corner_fraction[i]);
  theta[k] = kTwoPi;
  PairMaps maps;
  for (int side = 0; side < 2; ++side) {
    const SideChart* sc = side == 0 ? &a : &b;
    const std::size_t nb = sc->loop.size();
    std::vector<Vec2> at(nb);
    for (std::size_t i = 0; i < k; ++i) {
      const std::size_t s = sc->corner_at[i], e = sc->corner_at[(i + 1) % k];
      for (std::size_t p = s;; p = (p + 1) % nb) {
        const double ang = theta[i] + (theta[i + 1] - theta[i]) * (p == s ? 0.0 : sc->arc_fraction[p]);
        at[p] = {std::cos(ang), std::sin(ang)};
        if ((p + 1) % nb == e) break;
      }
    }
    auto map = tutte_disk_fixed(sc->mesh, sc->loop, at, weighting);
    if (!map) return make_error(std::string(side == 0 ? "source" : "destination") + " chart " + str(c) + ": " + map.error().message);
    maps[std::size_t(side)] = std::move(*map);
  }
  return maps;
}

std::uint64_t WeightCache::key(const DiskMap& map, const std::vector<Tri>& triangles) {
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a over the bits
  auto mix = [&](const void* data, std::size_t bytes) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < bytes; ++i) h = (h ^ p[i]) * 1099511628211ull;
  };
  mix(map.uv.data(), map.uv.size() * sizeof(Vec2));
  mix(triangles.data(), triangles.size() * sizeof(Tri));
  for (const DiskMap::EdgeWeight& e : map.edge_weights) mix(&e.a, sizeof e.a), mix(&e.b, sizeof e.b), mix(&e.weight, sizeof e.weight);
  return h;
}

const std::pair<std::vector<float>, std::vector<float>>* WeightCache::find(const DiskMap& map,
                                                                           const std::vector<Tri>& triangles) const {
  auto same = [](const DiskMap& x, const DiskMap& y) {
    if (x.uv.size() != y.uv.size() || x.edge_weights.size() != y.edge_weights.size() || x.boundary != y.boundary)
      return false;
    for (std::size_t i = 0; i < x.uv.size(); ++i)
      if (!(x.uv[i].x == y.uv[i].x && x.uv[i].y == y.uv[i].y)) return false;
    for (std::size_t i = 0; i < x.edge_weights.size(); ++i)
      if (x.edge_weights[i].a != y.edge_weights[i].a || x.edge_weights[i].b != y.edge_weights[i].b ||
          !(x.edge_weights[i].weight == y.edge_weights[i].weight))
        return false;
    return true;
  };
  const auto [lo, hi] = entries_.equal_range(key(map, triangles));
  for (auto it = lo; it != hi; ++it)
    if (it->second.triangles == triangles && same(it->second.map, map)) return ++hits_, &it->second.weights;
  return nullptr;
}

void WeightCache::add(const DiskMap& map, const std::vector<Tri>& triangles, std::vector<float> uv, std::vector<float> w) {
  entries_.emplace(key(map, triangles), Entry{map, triangles, {std::move(uv), std::move(w)}});
}

Status weigh_pair(SideChart& a, SideChart& b, std::uint32_t c, const PairMaps& maps, WeightCache* cache) {
  if (Status st = weigh_side(a, maps[0], "source", c, cache); !st) return st;
  return weigh_side(b, maps[1], "destination", c, cache);
}

Status weigh_pair_or_uniform(SideChart& a, SideChart& b, std::uint32_t c, const PairMaps& maps, EdgeWeighting weighting,
                             WeightCache* cache) {
  Status st = weigh_pair(a, b, c, maps, cache);
  if (st || weighting == EdgeWeighting::uniform) return st;
  // Cotangent maps make slivers where the chart is curved; float32 weights
  // may not reproduce them. Uniform Tutte maps on both sides instead.
  auto uniform = map_pair(a, b, c, EdgeWeighting::uniform);
  if (!uniform) return st;
  return weigh_pair(a, b, c, *uniform, cache);
}

Status parameterize_pair(SideChart& a, SideChart& b, std::uint32_t c, EdgeWeighting weighting) {
  auto maps = map_pair(a, b, c, weighting);
  if (!maps) return maps.error();
  return weigh_pair(a, b, c, *maps);
}

}  // namespace rtm::morph_detail

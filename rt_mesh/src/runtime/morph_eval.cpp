// Morph evaluation at t (paper §V.A.4 "Creating Intermediary Meshes";
// runtime/morph_eval.h): threshold insertion on w_min, interpolated uv and
// weights, one regular triangulation per chart, and the two guards that keep
// every t a closed manifold.
#include "rt_mesh/runtime/morph_eval.h"

#include "rt_mesh/runtime/executor.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <unordered_map>

#include "rt_mesh/core/face_grid.h"
#include "rt_mesh/core/predicates.h"
#include "rt_mesh/core/regular.h"

namespace rtm {
namespace {
constexpr double kTwoPi = 2 * std::numbers::pi;
}  // namespace

namespace {

/// The lifting of one end's regular triangulation of a chart: the convex
/// piecewise-linear function whose lower hull projects to that
/// triangulation (height |p|^2 - w at each vertex, linear on each face),
/// evaluated anywhere in the unit disk (located by a FaceGrid). Outside the triangulation's polygon
/// (a circular segment beyond a hull edge) the plane of the face on that
/// edge is extended.
class EndLifting {
 public:
  /// The points of one chart end (uv, weight), rim points first in
  /// counter-clockwise order (`rim` of them).
  void build(std::span<const Vec2> p, std::span<const double> w, std::size_t rim) {
    p_.assign(p.begin(), p.end());
    h_.resize(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) h_[i] = p[i].x * p[i].x + p[i].y * p[i].y - w[i];
    tris_ = p.size() >= 3 ? regular_triangulation(p, w).triangles : std::vector<Tri>{};
    grid_.build(p_, tris_);
    // The face on each hull edge (rim point r to r + 1), for points beyond it.
    rim_angle_.clear(), rim_face_.assign(rim, kNoFace);
    for (std::size_t r = 0; r < rim; ++r) {
      double a = std::atan2(p_[r].y, p_[r].x);
      if (a < 0) a += kTwoPi;
      rim_angle_.push_back(a);
    }
    for (std::uint32_t k = 0; k < tris_.size(); ++k)
      for (int e = 0; e < 3; ++e) {
        const std::uint32_t a = tris_[k][e], b = tris_[k][(e + 1) % 3];
        if (a < rim && b < rim && (a + 1) % rim == b) rim_face_[a] = k;
      }
    // Per face: its barycentric coordinates and its plane as affine functions.
    face_.resize(tris_.size());
    for (std::size_t k = 0; k < tris_.size(); ++k) {
      const Tri& f = tris_[k];
      const Vec2 a = p_[f[0]], b = p_[f[1]], c = p_[f[2]];
      const double d = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
      Face& F = face_[k];
      // l1 = ((x - a) x (c - a)) / d, l2 = ((b - a) x (x - a)) / d, l0 = 1 - l1 - l2.
      F.l[1] = {(c.y - a.y) / d, -(c.x - a.x) / d, (-a.x * (c.y - a.y) + a.y * (c.x - a.x)) / d};
      F.l[2] = {-(b.y - a.y) / d, (b.x - a.x) / d, (a.x * (b.y - a.y) - a.y * (b.x - a.x)) / d};
      F.l[0] = {-F.l[1][0] - F.l[2][0], -F.l[1][1] - F.l[2][1], 1 - F.l[1][2] - F.l[2][2]};
      for (int i = 0; i < 3; ++i)
        F.plane[std::size_t(i)] = F.l[0][std::size_t(i)] * h_[f[0]] + F.l[1][std::size_t(i)] * h_[f[1]] +
                                  F.l[2][std::size_t(i)] * h_[f[2]];
    }
  }

  std::size_t cells() const { return grid_.cells(); }
  std::size_t cell_of(Vec2 x) const { return grid_.cell_of(x); }

  double operator()(Vec2 x) const {
    if (tris_.empty()) return x.x * x.x + x.y * x.y;
    double best = -std::numeric_limits<double>::infinity();
    std::uint32_t face = kNoFace;
    for (const std::uint32_t k : grid_.candidates(x)) {
      const Face& F = face_[k];
      double m = std::numeric_limits<double>::infinity();
      for (const auto& l : F.l) m = std::min(m, l[0] * x.x + l[1] * x.y + l[2]);
      if (m > best) best = m, face = k;
      if (m >= 0) break;
    }
    if (best < -1e-9 && !rim_angle_.empty()) {  // beyond a hull edge: that face's plane
      double a = std::atan2(x.y, x.x);
      if (a < 0) a += kTwoPi;
      std::size_t r = std::size_t(std::upper_bound(rim_angle_.begin(), rim_angle_.end(), a) - rim_angle_.begin());
      r = (r + rim_angle_.size() - 1) % rim_angle_.size();
      if (rim_face_[r] != kNoFace) face = rim_face_[r];
    }
    if (face == kNoFace) return x.x * x.x + x.y * x.y;
    const auto& P = face_[face].plane;
    return P[0] * x.x + P[1] * x.y + P[2];
  }

 private:
  static constexpr std::uint32_t kNoFace = std::numeric_limits<std::uint32_t>::max();
  struct Face {
    std::array<std::array<double, 3>, 3> l;  // barycentric coordinate i = l[i] . (x, y, 1)
    std::array<double, 3> plane;             // the lifting on this face = plane . (x, y, 1)
  };
  std::vector<Face> face_;
  std::vector<Vec2> p_;
  std::vector<double> h_;
  std::vector<Tri> tris_;
  FaceGrid grid_;
  std::vector<double> rim_angle_;
  std::vector<std::uint32_t> rim_face_;
};

/// k of the bowl 4 k t (1 - t) |x|^2 (lift_weights). Measured on armadillo ->
/// bunny: 0.01 / 0.02 / 0.1 / 0.5 / 2 gave 2.0-3.0 / 2.0-3.1 / 2.0-3.1 /
/// 2.3-4.2 / 3.2-5.8 % self-intersecting faces mid-morph; smaller is
/// flatter but nearer float rounding at the ends.
constexpr double kBowl = 0.02;

}  // namespace

struct MorphEnds::Chart {
  EndLifting end[2];
};

namespace {

/// One end's points of a chart (those inserted at that end), rim points
/// first in counter-clockwise order; returns the rim count.
std::size_t end_points(const MorphMesh& m, const MorphChart& ch, bool destination, std::vector<Vec2>& uv,
                       std::vector<double>& w) {
  uv.clear(), w.clear();
  const auto& decide = destination ? m.decide1 : m.decide0;
  const auto& cuv = destination ? ch.uv1 : ch.uv0;
  const auto& cw = destination ? ch.weight1 : ch.weight0;
  std::vector<std::uint8_t> on_circle(ch.vertices.size(), 0);
  for (std::uint32_t b : ch.boundary) on_circle[b] = 1;
  std::vector<std::pair<double, std::size_t>> rim;
  for (std::uint32_t b : ch.boundary) {
    if (!(double(decide[ch.vertices[b]]) >= double(m.threshold))) continue;
    double a = std::atan2(double(cuv[2 * b + 1]), double(cuv[2 * b]));
    if (a < 0) a += kTwoPi;
    rim.emplace_back(a, b);
  }
  std::sort(rim.begin(), rim.end());
  for (const auto& [a, i] : rim) uv.push_back({cuv[2 * i], cuv[2 * i + 1]}), w.push_back(cw[i]);
  for (std::size_t i = 0; i < ch.vertices.size(); ++i)
    if (!on_circle[i] && double(decide[ch.vertices[i]]) >= double(m.threshold))
      uv.push_back({cuv[2 * i], cuv[2 * i + 1]}), w.push_back(cw[i]);
  return rim.size();
}

MorphEnds::Chart make_ends(const MorphMesh& m, std::size_t chart) {
  std::vector<Vec2> eu;
  std::vector<double> ew;
  MorphEnds::Chart out;
  for (int e = 0; e < 2; ++e) {
    const std::size_t rim = end_points(m, m.charts[chart], e == 1, eu, ew);
    out.end[e].build(eu, ew, rim);
  }
  return out;
}

/// Weights at 0 < t < 1 under which no inserted point is hidden: the
/// points' heights are read off the blend (1 - t) L0 + t L1 + e(t) |x|^2 of
/// the two ends' liftings (L0, L1: convex, piecewise linear) and a strictly
/// convex bowl with e(t) = 4 k t (1 - t). Every point then lies on a
/// strictly convex surface, so every one is a vertex of the lower hull: of
/// the regular triangulation. At t -> 0 and 1 the heights tend to the ends'
/// own (their triangulations exactly).
/// own0 / own1: per point its own height at that end when the point is a
/// vertex there and stands at its uv of that end (the lifting's value there,
/// no lookup), else NaN.
void lift_weights(const MorphEnds::Chart& ends, double t, std::span<const Vec2> uv, std::vector<double>& w,
                  std::span<const double> own0, std::span<const double> own1) {
  const EndLifting &l0 = ends.end[0], &l1 = ends.end[1];
  const double e = 4 * kBowl * t * (1 - t);
  // Evaluated in grid-cell order (a counting sort), so that neighbouring
  // queries read neighbouring faces.
  thread_local std::vector<std::uint32_t> order, start;
  const std::size_t cells = l0.cells();
  start.assign(cells + 1, 0);
  for (const Vec2& x : uv) ++start[l0.cell_of(x) + 1];
  for (std::size_t c = 0; c < cells; ++c) start[c + 1] += start[c];
  order.resize(uv.size());
  for (std::uint32_t i = 0; i < uv.size(); ++i) order[start[l0.cell_of(uv[i])]++] = i;
  for (const std::uint32_t i : order) {
    const Vec2 x = uv[i];
    const double r2 = x.x * x.x + x.y * x.y;
    const double h0 = std::isnan(own0[i]) ? l0(x) : own0[i], h1 = std::isnan(own1[i]) ? l1(x) : own1[i];
    w[i] = (1 - e) * r2 - (1 - t) * h0 - t * h1;
  }
}

/// morph_chart_points() with vertices to leave out; returns how many of the
/// points (they come first) are on the circle.
std::size_t chart_points(const MorphMesh& m, std::size_t chart, double t, std::span<const std::uint8_t> excluded,
                         std::vector<Vec2>& uv, std::vector<double>& weights, std::vector<std::uint32_t>& ids,
                         MorphFrameStats* stats, const MorphEnds* ends, std::vector<std::uint32_t>* local = nullptr) {
  uv.clear(), weights.clear(), ids.clear();
  thread_local std::vector<std::uint32_t> slot_scratch;
  std::vector<std::uint32_t>& slot = local ? *local : slot_scratch;
  slot.clear();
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
    if (at0 || a == b) return a;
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
    slot.push_back(std::uint32_t(r.i));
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
    slot.push_back(std::uint32_t(i));
  }
  if (!at0 && !at1 && ids.size() >= 3) {
    // A point that is a vertex of an end's triangulation and stands at its
    // uv of that end (followers, fade-ins: their uv does not move) has its
    // own height there: |uv|^2 - weight.
    thread_local std::vector<double> own0, own1;
    own0.resize(ids.size()), own1.resize(ids.size());
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double thr = double(m.threshold);
    for (std::size_t k = 0; k < ids.size(); ++k) {
      own0[k] = own1[k] = nan;
      const std::size_t i = slot[k];
      const Vec2 a{ch.uv0[2 * i], ch.uv0[2 * i + 1]}, b{ch.uv1[2 * i], ch.uv1[2 * i + 1]};
      if (!(a == b) || !(uv[k] == a)) continue;
      const double r2 = a.x * a.x + a.y * a.y;
      if (double(m.decide0[ids[k]]) >= thr) own0[k] = r2 - double(ch.weight0[i]);
      if (double(m.decide1[ids[k]]) >= thr) own1[k] = r2 - double(ch.weight1[i]);
    }
    if (ends) lift_weights(ends->chart(chart), t, uv, weights, own0, own1);
    else lift_weights(make_ends(m, chart), t, uv, weights, own0, own1);
  }
  if (stats) stats->inserted += ids.size();
  return rim.size();
}

}  // namespace

void morph_chart_points(const MorphMesh& m, std::size_t chart, double t, std::vector<Vec2>& uv,
                        std::vector<double>& weights, std::vector<std::uint32_t>& ids, MorphFrameStats* stats) {
  chart_points(m, chart, t, {}, uv, weights, ids, stats, nullptr);
}

MorphEnds::MorphEnds(const MorphMesh& m, Executor* executor) : charts_(m.charts.size()) {
  parallel_for(executor, charts_.size(), [&](std::size_t c) { charts_[c] = std::make_unique<Chart>(make_ends(m, c)); }, 1);
}
MorphEnds::~MorphEnds() = default;
MorphEnds::MorphEnds(MorphEnds&&) noexcept = default;

namespace {

/// An input's own triangles (union ids), each in a chart it has a vertex in:
/// the chart of a vertex inside one, else the first chart holding all three,
/// else the first chart of its first vertex.
std::vector<std::vector<Tri>> input_chart_triangles(const MorphMesh& m, bool destination, MorphFrameStats* stats) {
  const std::size_t K = m.charts.size(), nu = m.position0.size();
  std::vector<std::vector<Tri>> per(std::max<std::size_t>(K, 1));
  constexpr std::uint32_t kFree = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> inside(nu, kFree), first(nu, kFree);
  std::vector<std::vector<std::uint32_t>> charts_of(nu);  // only for rim vertices
  for (std::uint32_t c = 0; c < K; ++c) {
    const MorphChart& ch = m.charts[c];
    std::vector<std::uint8_t> rim(ch.vertices.size(), 0);
    for (std::uint32_t b : ch.boundary) rim[b] = 1;
    for (std::size_t i = 0; i < ch.vertices.size(); ++i) {
      const std::uint32_t v = ch.vertices[i];
      if (first[v] == kFree) first[v] = c;
      if (rim[i]) charts_of[v].push_back(c);
      else inside[v] = c;
    }
  }
  std::vector<std::uint8_t> used(nu, 0);
  for (Tri t : destination ? m.destination_input_triangles : m.source_input_triangles) {
    if (destination)
      for (auto& v : t) v = m.destination_vertex[v];
    std::uint32_t c = kFree;
    for (std::uint32_t v : t)
      if (c == kFree && inside[v] != kFree) c = inside[v];
    for (std::size_t k = 0; c == kFree && k < charts_of[t[0]].size(); ++k) {
      const std::uint32_t x = charts_of[t[0]][k];
      auto has = [&](std::uint32_t v) {
        return std::find(charts_of[v].begin(), charts_of[v].end(), x) != charts_of[v].end();
      };
      if (has(t[1]) && has(t[2])) c = x;
    }
    if (c == kFree) c = first[t[0]] == kFree ? 0 : first[t[0]];
    per[c].push_back(t);
    for (std::uint32_t v : t) used[v] = 1;
  }
  if (stats)
    for (std::uint8_t u : used) stats->inserted += u;
  per.resize(K);
  return per;
}

/// One chart's triangulation kept from the last t (MorphEvaluator): a
/// DynamicRegular over all of the chart's vertices (chart-local ids), the
/// values it was last given, and the t they were for.
struct ChartState {
  std::unique_ptr<DynamicRegular> rt;
  std::vector<Vec2> p;
  std::vector<double> w;
  std::vector<std::uint8_t> wanted;
  std::vector<std::uint32_t> removed, added;
  double t = -1;
};

/// The triangles of chart c at t from its points (uv, w, union ids, chart-
/// local ids): afresh (no state), or by updating the chart's kept
/// triangulation — the points that left go at the old values, every point
/// moves to its value at t (flips when the faces stay valid), the points that
/// came are inserted. The same regular triangulation either way.
void triangulate_chart(const MorphChart& ch, double t, std::span<const Vec2> uv, std::span<const double> w,
                       std::span<const std::uint32_t> ids, std::span<const std::uint32_t> local, ChartState* state,
                       std::vector<Tri>& out, MorphFrameStats& stats, MorphEvalCounts* counts) {
  out.clear();
  if (!state) {
    if (ids.size() < 3) return;
    const RegularTriangulation rt = regular_triangulation(uv, w, ids);
    stats.hidden = rt.hidden;
    out = rt.triangles;
    return;
  }
  ChartState& S = *state;
  const std::size_t n = ch.vertices.size();
  S.wanted.assign(n, 0);
  for (std::uint32_t i : local) S.wanted[i] = 1;
  // The inserted points' values at t (the others keep their last ones: unused until inserted).
  auto take_values = [&] {
    for (std::size_t k = 0; k < local.size(); ++k) S.p[local[k]] = uv[k], S.w[local[k]] = w[k];
  };
  if (!S.rt) {
    S.p.resize(n), S.w.assign(n, 0.0);
    for (std::size_t i = 0; i < n; ++i) S.p[i] = {ch.uv0[2 * i], ch.uv0[2 * i + 1]};
    take_values();
    S.rt = std::make_unique<DynamicRegular>(S.p, S.w);
    S.rt->assign(S.wanted);
    if (counts) ++counts->rebuilt;
  } else {
    S.removed.clear(), S.added.clear();
    for (std::uint32_t i = 0; i < n; ++i)
      if (S.rt->asked(i) != bool(S.wanted[i])) (S.wanted[i] ? S.added : S.removed).push_back(i);
    S.rt->apply(S.removed, {});  // at the old values
    if (t != S.t) {              // (the pocket rule's second pass at the same t moves nothing)
      take_values();
      const bool kept = S.rt->move(S.p, S.w);
      if (counts) ++(kept ? counts->kept : counts->rebuilt);
    }
    S.rt->apply({}, S.added);
  }
  S.t = t;
  stats.hidden = S.rt->hidden();
  if (S.rt->triangle_count() > 0) S.rt->triangles(ch.vertices, out);
}

std::vector<std::vector<Tri>> evaluate(const MorphMesh& m, double t, MorphFrameStats* stats, Executor* executor,
                                       const MorphEnds* ends, MorphEndTriangles end,
                                       std::vector<ChartState>* states, MorphEvalCounts* counts) {
  if (end == MorphEndTriangles::inputs) {
    if (t <= 0 && !m.source_input_triangles.empty()) return input_chart_triangles(m, false, stats);
    if (t >= 1 && !m.destination_input_triangles.empty()) return input_chart_triangles(m, true, stats);
  }
  if (ends && ends->charts() != m.charts.size()) ends = nullptr;  // not this morph's
  const std::size_t K = m.charts.size();
  std::vector<std::vector<Tri>> per(K);
  std::vector<std::vector<std::uint32_t>> rim_ids(K), rim_order(K);  // sorted / counter-clockwise
  std::vector<MorphFrameStats> chart_stats(K);
  std::vector<MorphEvalCounts> chart_counts(K);
  std::vector<std::uint8_t> excluded;
  // One chart from its excluded flags; scratch per call, so charts may run on several threads.
  auto build = [&](std::size_t c) {
    std::vector<Vec2> uv;
    std::vector<double> w;
    std::vector<std::uint32_t> ids, local;
    chart_stats[c] = {};
    const std::size_t nrim = chart_points(m, c, t, excluded, uv, w, ids, &chart_stats[c], ends, &local);
    rim_order[c].assign(ids.begin(), ids.begin() + std::ptrdiff_t(nrim));
    rim_ids[c] = rim_order[c];
    std::sort(rim_ids[c].begin(), rim_ids[c].end());
    triangulate_chart(m.charts[c], t, uv, w, ids, local, states ? &(*states)[c] : nullptr, per[c], chart_stats[c],
                      &chart_counts[c]);
  };
  parallel_for(executor, K, build, 1);
  // Two charts sharing a curve can both close a stretch of it with
  // triangles made of curve vertices only (no interior vertex of either
  // chart near it): both then have the chord between the stretch's ends, so
  // that edge is in four faces and the stretch becomes a closed pocket. The
  // curve vertices strictly inside such a stretch are left out of both
  // charts (a decision per vertex, so the two charts stay consistent), and
  // the chord becomes their shared boundary edge.
  // On some chart's rim at all (a flag per union vertex): most triangle
  // corners are interior, and the per-chart search is only for the others.
  std::vector<std::uint8_t> any_rim(m.position0.size(), 0);
  for (const auto& r : rim_ids)
    for (std::uint32_t v : r) any_rim[v] = 1;
  auto on_rim = [&](std::size_t c, std::uint32_t v) {
    return any_rim[v] && std::binary_search(rim_ids[c].begin(), rim_ids[c].end(), v);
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
  for (std::size_t c = 0; c < K && counts; ++c)
    counts->kept += chart_counts[c].kept, counts->rebuilt += chart_counts[c].rebuilt;
  return per;
}

}  // namespace

std::vector<std::vector<Tri>> morph_chart_triangles(const MorphMesh& m, double t, MorphFrameStats* stats,
                                                    Executor* executor, const MorphEnds* ends, MorphEndTriangles end) {
  return evaluate(m, t, stats, executor, ends, end, nullptr, nullptr);
}

struct MorphEvaluator::State {
  std::vector<ChartState> charts;
  // The inputs' own triangles per chart (t = 0 / 1: the engine's rest
  // states), assigned to charts once.
  std::vector<std::vector<Tri>> input[2];  // empty: not assigned yet (else one list per chart)
  std::size_t input_inserted[2] = {0, 0};
};

MorphEvaluator::MorphEvaluator(const MorphMesh& morph, Executor* executor)
    : morph_(morph), ends_(morph, executor), state_(std::make_unique<State>()) {
  state_->charts.resize(morph.charts.size());
}
MorphEvaluator::~MorphEvaluator() = default;

std::vector<std::vector<Tri>> MorphEvaluator::chart_triangles(double t, MorphFrameStats* stats, Executor* executor,
                                                              MorphEndTriangles end) {
  t = std::clamp(t, 0.0, 1.0);
  if (end == MorphEndTriangles::inputs && (t <= 0 || t >= 1)) {
    const int e = t >= 1 ? 1 : 0;
    if (!(e ? morph_.destination_input_triangles : morph_.source_input_triangles).empty()) {
      State& S = *state_;
      if (S.input[e].empty()) {
        MorphFrameStats s;
        S.input[e] = input_chart_triangles(morph_, e == 1, &s);
        S.input_inserted[e] = s.inserted;
      }
      if (stats) stats->inserted += S.input_inserted[e];
      return S.input[e];
    }
  }
  return evaluate(morph_, t, stats, executor, &ends_, end, &state_->charts, &counts_);
}

std::vector<Tri> morph_triangles(const MorphMesh& m, double t, MorphFrameStats* stats, const MorphEnds* ends,
                                 MorphEndTriangles end) {
  std::vector<Tri> out;
  for (const auto& tris : morph_chart_triangles(m, t, stats, nullptr, ends, end)) out.insert(out.end(), tris.begin(), tris.end());
  return out;
}

}  // namespace rtm

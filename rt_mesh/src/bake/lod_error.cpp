// The error-driven removal order (bake/lod_error.h): a greedy over the
// charts' regular triangulations, each removal priced by retriangulating the
// removed vertex's star with the regular triangulation of its link
// (regular_fill, the runtime kernel's own removal: an ear whose power circle
// holds no vertex of the link is a triangle of it — Devillers, "On deletion
// in Delaunay triangulations", 2002, for the weighted case as well).
#include "rt_mesh/bake/lod_error.h"

#include "lod_attributes.h"
#include "lod_faces.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <limits>
#include <queue>
#include <span>
#include <tuple>

#include "rt_mesh/core/predicates.h"
#include "rt_mesh/core/regular.h"
#include "rt_mesh/runtime/executor.h"
#include "rt_mesh/runtime/keys.h"

namespace rtm {
namespace {

constexpr std::uint32_t kNone = UINT32_MAX;

/// One chart's regular triangulation as the greedy changes it.
struct Chart {
  std::vector<std::uint32_t> global;  // local -> mesh vertex
  // Local points: the chart's vertices (0 .. global.size()), then samples of
  // the original surface between them (edge midpoints), each with its uv
  // and 3D position.
  std::vector<Vec2> uv;
  std::vector<Vec3> p3;
  std::vector<float> attr;  // RemovalAttributes::stride per local point (empty: positions only)
  std::vector<double> w;
  std::vector<std::uint8_t> on_circle, kept;
  std::vector<Tri> tris;  // local ids, counter-clockwise
  std::vector<std::vector<std::uint32_t>> vtris;  // per local vertex: its live triangles, in creation order
  std::vector<std::vector<std::uint32_t>> owned;  // per triangle: removed local vertices whose uv it holds
  std::vector<std::uint32_t> hull_next, hull_prev;
  std::size_t hull_size = 0;  // kept boundary vertices
  std::vector<std::vector<std::uint32_t>> chord_owned;  // per boundary vertex a: removed points on hull edge a -> next
  std::vector<EdgeKey> full_edges;                       // sorted: the chart's full triangulation
  OriginalFaces faces;  // the other side of the error (lod_faces.h)

  // The chart's own greedy (vertices in this chart only), run on one thread
  // at a time: its queue, the vertices in two charts it touched (priced
  // later, serially), and its removals of the current sub-round.
  using Item = std::tuple<double, std::uint32_t, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  std::vector<std::uint32_t> deferred, blockers;
  // (blocker, blocked) pairs whose blocker is in two charts (a pinched
  // vertex interior to both): its wait list is shared, written serially.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> waits;
  struct Removal {
    double key, error;
    std::uint32_t v;
  };
  std::vector<Removal> log;
  std::size_t evaluations = 0;
};

/// A priced removal of one vertex from one chart.
struct Plan {
  std::uint32_t chart = 0, local = 0;
  std::vector<std::uint32_t> star;     // triangles that go
  std::vector<std::uint32_t> polygon;  // the hole, counter-clockwise (a boundary vertex: closed by the chord)
  std::vector<Tri> fresh;              // its triangles
  std::vector<std::pair<std::uint32_t, std::uint32_t>> placed;  // (removed point, fresh index or kNone = chord)
  bool boundary = false;
  double cost = 0;    // the largest distance of a measured point to the new surface
  double sq_sum = 0;  // the sum of their squares, attribute differences included
  double worst = 0;   // the largest root of a point's squared distance plus attribute difference
};

/// The core's exact orientation (its filter is inline).
int orient(const Vec2& a, const Vec2& b, const Vec2& c) { return orientation(a, b, c); }

double point_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  return distance(p, closest_on_triangle(p, a, b, c));
}


class Greedy {
 public:
  Greedy(const Mesh& mesh, const BakedMesh& baked, const RemovalAttributes* attributes)
      : mesh_(mesh), baked_(baked), attributes_(attributes && attributes->stride ? attributes : nullptr) {}

  Result<RemovalOrder> run(Executor* executor);

 private:
  bool build(Executor* executor);
  void build_chart(std::uint32_t c);
  /// Prices removing `local` from chart `c`; false when it may not be
  /// removed now (blockers collected when a kept interior vertex is in the way).
  bool plan(std::uint32_t c, std::uint32_t local, Plan& out, std::vector<std::uint32_t>& blockers);
  bool fill(const Chart& ch, const std::vector<std::uint32_t>& polygon, std::vector<Tri>& out) const;
  bool linked(std::uint32_t a, std::uint32_t b, std::uint32_t chart) const;
  void commit(Plan& p);
  /// Prices the removal of mesh vertex v in all of its charts and queues it
  /// (a vertex of one chart in that chart's queue, one of two charts in the
  /// shared queue). From a chart's own greedy (`own` = that chart), a vertex
  /// of two charts is only noted for the serial pass.
  void evaluate(std::uint32_t v, Chart* own = nullptr);
  /// Prices removing v from all of its charts (false: blocked, blockers
  /// filled); changes nothing (so pricings may run in parallel).
  bool price(std::uint32_t v, std::vector<std::uint32_t>& blockers, double& key);
  /// Marks v's queued price stale and queues it for pricing in the next
  /// sub-round (its chart's greedy, or the shared pass).
  void reprice_later(std::uint32_t v);
  /// Chart c's greedy: re-prices what it was given, then removes its own
  /// vertices priced at most `bound`, in order.
  void run_chart(std::uint32_t c, double bound);
  /// The charts' waits on blockers in two charts, into waiting_ (serially).
  void flush_waits();
  /// Prices the chart-boundary vertices in shared_ (in parallel) and queues them.
  void price_shared(Executor* executor);

  const Mesh& mesh_;
  const BakedMesh& baked_;
  const RemovalAttributes* attributes_;
  std::vector<Chart> charts_;
  std::vector<std::vector<std::pair<std::uint32_t, std::uint32_t>>> where_;  // mesh vertex -> (chart, local)
  std::vector<std::uint8_t> fixed_, removed_;
  std::vector<std::uint32_t> stamp_;
  std::vector<std::vector<std::uint32_t>> waiting_;  // blocker -> vertices it blocks
  using Item = std::tuple<double, std::uint32_t, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue_;
  std::size_t evaluations_ = 0;
  std::vector<std::uint32_t> blockers_;
  std::vector<std::uint32_t> shared_;  // chart-boundary vertices to price
};

bool Greedy::build(Executor* executor) {
  const std::size_t n = mesh_.positions.size();
  where_.assign(n, {});
  charts_.resize(baked_.charts.size());
  for (std::uint32_t c = 0; c < baked_.charts.size(); ++c) {
    const BakedChart& bc = baked_.charts[c];
    for (std::size_t i = 0; i < bc.vertices.size(); ++i) {
      if (bc.vertices[i] >= n) return false;
      where_[bc.vertices[i]].push_back({c, std::uint32_t(i)});
    }
  }
  parallel_for(executor, charts_.size(), [&](std::size_t c) { build_chart(std::uint32_t(c)); }, 1);
  // What every level keeps (corners, three vertices of an uncornered rim
  // loop) is never removed.
  fixed_ = always_kept(baked_, n);
  for (std::uint32_t v = 0; v < n; ++v)
    if (where_[v].size() > 2) fixed_[v] = 1;  // in three or more charts: a corner
  removed_.assign(n, 0);
  stamp_.assign(n, 0);
  waiting_.assign(n, {});
  return true;
}

void Greedy::build_chart(std::uint32_t c) {
  {
    const BakedChart& bc = baked_.charts[c];
    Chart& ch = charts_[c];
    const std::size_t m = bc.vertices.size();
    ch.global = bc.vertices;
    ch.uv.resize(m);
    ch.w.resize(m);
    for (std::size_t i = 0; i < m; ++i) {
      ch.uv[i] = {double(bc.uv[2 * i]), double(bc.uv[2 * i + 1])};
      ch.w[i] = double(bc.weights[i]);
    }
    ch.on_circle.assign(m, 0);
    for (std::uint32_t b : bc.boundary) ch.on_circle[b] = 1;
    ch.kept.assign(m, 1);
    ch.hull_next.assign(m, kNone), ch.hull_prev.assign(m, kNone);
    for (std::size_t k = 0; k < bc.boundary.size(); ++k) {
      const std::uint32_t a = bc.boundary[k], b = bc.boundary[(k + 1) % bc.boundary.size()];
      ch.hull_next[a] = b, ch.hull_prev[b] = a;
    }
    ch.hull_size = bc.boundary.size();
    ch.chord_owned.assign(m, {});
    // The chart's triangulation from its stored values (the bake verified it
    // is the chart's faces), in local ids.
    ch.tris = regular_triangulation(std::span<const float>(bc.uv), std::span<const float>(bc.weights)).triangles;
    ch.owned.assign(ch.tris.size(), {});
    ch.vtris.assign(m, {});
    for (std::uint32_t t = 0; t < ch.tris.size(); ++t) {
      for (std::uint32_t v : ch.tris[t]) ch.vtris[v].push_back(t);
      for (int k = 0; k < 3; ++k) ch.full_edges.push_back(edge_key(ch.tris[t][k], ch.tris[t][(k + 1) % 3]));
    }
    std::sort(ch.full_edges.begin(), ch.full_edges.end());
    ch.full_edges.erase(std::unique(ch.full_edges.begin(), ch.full_edges.end()), ch.full_edges.end());
    // The original surface is measured at its vertices and at the midpoints
    // of its edges: a removal that flips an edge between kept vertices moves
    // the surface where no vertex is. A midpoint starts in a face holding its
    // edge, or on the hull edge it halves. (Float uv averaged in double: exact.)
    ch.p3.resize(m);
    for (std::size_t i = 0; i < m; ++i) ch.p3[i] = mesh_.positions[ch.global[i]];
    ch.faces.build(ch.tris, ch.p3, m, ch.vtris);
    const std::size_t S = attributes_ ? attributes_->stride : 0;
    if (S) {
      const std::vector<std::uint32_t>& av = attributes_->chart_vertices[c];
      ch.attr.resize(m * S);
      for (std::size_t i = 0; i < m; ++i)
        std::copy_n(attributes_->values.begin() + std::ptrdiff_t(av[i] * S), S, ch.attr.begin() + std::ptrdiff_t(i * S));
    }
    for (std::uint32_t t = 0; t < ch.tris.size(); ++t)
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t x = ch.tris[t][std::size_t(k)], y = ch.tris[t][std::size_t((k + 1) % 3)];
        const bool hull = ch.on_circle[x] && ch.hull_next[x] == y;
        if (!hull && x > y) continue;  // an interior edge is in two faces: once
        const std::uint32_t id = std::uint32_t(ch.uv.size());
        ch.uv.push_back({(ch.uv[x].x + ch.uv[y].x) / 2, (ch.uv[x].y + ch.uv[y].y) / 2});
        ch.p3.push_back((ch.p3[x] + ch.p3[y]) * 0.5);
        for (std::size_t j = 0; j < S; ++j) ch.attr.push_back(0.5f * (ch.attr[x * S + j] + ch.attr[y * S + j]));
        (hull ? ch.chord_owned[x] : ch.owned[t]).push_back(id);
      }
  }
}

bool Greedy::linked(std::uint32_t a, std::uint32_t b, std::uint32_t chart) const {
  for (const auto& [ca, la] : where_[charts_[chart].global[a]]) {
    if (ca == chart) continue;
    for (const auto& [cb, lb] : where_[charts_[chart].global[b]])
      if (cb == ca) return true;
  }
  return false;
}

bool Greedy::fill(const Chart& ch, const std::vector<std::uint32_t>& polygon, std::vector<Tri>& out) const {
  // The same retriangulation as the runtime kernel's removals (core/regular.h
  // regular_fill: exact, perturbed), so every level is a state the runtime builds.
  out.clear();
  thread_local std::vector<std::uint32_t> scratch;
  return regular_fill(polygon, std::span<const Vec2>(ch.uv), std::span<const double>(ch.w), out, scratch);
}

bool Greedy::plan(std::uint32_t c, std::uint32_t l, Plan& out, std::vector<std::uint32_t>& blockers) {
  Chart& ch = charts_[c];
  out = Plan{};
  out.chart = c, out.local = l, out.boundary = ch.on_circle[l] != 0;
  // The star (l's live triangles: commit keeps the lists exact) and its link, counter-clockwise.
  out.star = ch.vtris[l];
  if (out.star.empty()) return false;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> link;  // x -> y of each star triangle (l, x, y)
  for (std::uint32_t t : out.star) {
    const Tri& tri = ch.tris[t];
    const int at = tri[0] == l ? 0 : (tri[1] == l ? 1 : 2);
    link.push_back({tri[std::size_t((at + 1) % 3)], tri[std::size_t((at + 2) % 3)]});
  }
  std::uint32_t start = link[0].first;
  if (out.boundary) {  // the chain starts at the x that is no triangle's y
    start = kNone;
    for (const auto& xy : link) {
      const std::uint32_t x = xy.first;
      if (std::none_of(link.begin(), link.end(), [x](const auto& e) { return e.second == x; })) start = x;
    }
    if (start == kNone) return false;
  }
  out.polygon.push_back(start);
  for (std::size_t guard = 0; guard <= link.size(); ++guard) {
    const std::uint32_t x = out.polygon.back();
    const auto e = std::find_if(link.begin(), link.end(), [&](const auto& p) { return p.first == x; });
    if (e == link.end()) break;
    if (e->second == start) break;
    out.polygon.push_back(e->second);
  }
  if (out.polygon.size() != link.size() + (out.boundary ? 1 : 0)) return false;  // not a single fan
  // A boundary vertex whose star is one triangle: the triangle goes and its
  // third edge becomes the hull edge, if the chart keeps a polygon.
  if (out.polygon.size() < (out.boundary && ch.hull_size > 3 ? 2u : 3u)) return false;
  if (out.polygon.size() >= 3 && !fill(ch, out.polygon, out.fresh)) return false;
  const std::uint32_t a = out.polygon.back(), b = out.polygon.front();  // the chord a -> b (boundary)
  if (out.boundary) {
    if (ch.hull_prev[l] != a || ch.hull_next[l] != b) return false;
    // Every kept interior vertex stays strictly inside the new hull polygon.
    // Only the link can fail it: a kept vertex on l's side of the chord a-b
    // lies in the triangle (a, l, b); if every link vertex is strictly on the
    // other side, that triangle is inside l's star, which holds no vertex but
    // l. And a vertex inside it that is not in the link is shielded by a link
    // vertex that is on l's side too. So the last offender is always a link
    // vertex: blocking on the link's offenders re-prices l exactly when the
    // last one goes, as blocking on all of them would.
    bool clear = true;
    for (std::size_t i = 1; i + 1 < out.polygon.size(); ++i) {
      const std::uint32_t u = out.polygon[i];
      if (ch.kept[u] && !ch.on_circle[u] && orient(ch.uv[a], ch.uv[b], ch.uv[u]) <= 0)
        blockers.push_back(ch.global[u]), clear = false;
    }
    if (!clear) return false;
  }
  // No new diagonal between two boundary vertices that share another chart
  // (unless the chart's full triangulation has it: a mesh edge).
  auto is_polygon_edge = [&](std::uint32_t x, std::uint32_t y) {
    const std::size_t m = out.polygon.size();
    for (std::size_t i = 0; i < m; ++i) {
      const std::uint32_t p = out.polygon[i], q = out.polygon[(i + 1) % m];
      if ((p == x && q == y) || (p == y && q == x)) return true;
    }
    return false;
  };
  for (const Tri& t : out.fresh)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t x = t[std::size_t(k)], y = t[std::size_t((k + 1) % 3)];
      if (!ch.on_circle[x] || !ch.on_circle[y] || is_polygon_edge(x, y)) continue;
      if (linked(x, y, c) && !std::binary_search(ch.full_edges.begin(), ch.full_edges.end(), edge_key(x, y)))
        return false;
    }
  // The error: every original vertex and edge midpoint of the region against
  // the new surface.
  std::vector<std::uint32_t> points{l};
  for (std::uint32_t t : out.star) points.insert(points.end(), ch.owned[t].begin(), ch.owned[t].end());
  if (out.boundary) {
    points.insert(points.end(), ch.chord_owned[a].begin(), ch.chord_owned[a].end());
    points.insert(points.end(), ch.chord_owned[l].begin(), ch.chord_owned[l].end());
  }
  auto pos = [&](std::uint32_t local) { return ch.p3[local]; };
  for (std::uint32_t q : points) {
    std::uint32_t at = kNone;
    for (std::uint32_t f = 0; f < out.fresh.size() && at == kNone; ++f) {
      const Tri& t = out.fresh[f];
      if (orient(ch.uv[t[0]], ch.uv[t[1]], ch.uv[q]) >= 0 && orient(ch.uv[t[1]], ch.uv[t[2]], ch.uv[q]) >= 0 &&
          orient(ch.uv[t[2]], ch.uv[t[0]], ch.uv[q]) >= 0)
        at = f;
    }
    double e = 0, ea = 0;
    if (at != kNone) {
      const Tri& t = out.fresh[at];
      e = point_triangle(pos(q), pos(t[0]), pos(t[1]), pos(t[2]));
      if (attributes_) ea = attribute_sq(ch.uv, ch.attr, attributes_->stride, q, t) * longest_sq(pos(t[0]), pos(t[1]), pos(t[2]));
    } else if (out.boundary) {
      e = distance(pos(q), closest_on_segment(pos(q), pos(a), pos(b)));
      if (attributes_) ea = attribute_sq(ch.uv, ch.attr, attributes_->stride, q, a, b) * dot(pos(b) - pos(a), pos(b) - pos(a));
    } else {  // rounding at the rim of the hole: the nearest fresh triangle
      e = std::numeric_limits<double>::infinity();
      for (std::uint32_t f = 0; f < out.fresh.size(); ++f) {
        const Tri& t = out.fresh[f];
        const double d = point_triangle(pos(q), pos(t[0]), pos(t[1]), pos(t[2]));
        if (d < e) e = d, at = f;
      }
      if (attributes_ && at != kNone) {
        const Tri& t = out.fresh[at];
        ea = attribute_sq(ch.uv, ch.attr, attributes_->stride, q, t) * longest_sq(pos(t[0]), pos(t[1]), pos(t[2]));
      }
    }
    out.placed.push_back({q, at});
    out.cost = std::max(out.cost, e);
    out.sq_sum += e * e + ea;
    out.worst = attributes_ ? std::max(out.worst, std::sqrt(e * e + ea)) : out.cost;  // off: exactly as before
  }
  // The other side: each fresh triangle against the original faces it replaces.
  ch.faces.price_fresh(out.fresh, out.placed, std::span<const Vec3>(ch.p3), [&](std::uint32_t x, std::uint32_t y) {
    return out.boundary && ((x == a && y == b) || (x == b && y == a)) ? 2 : is_polygon_edge(x, y) ? 0 : 1;
  }, out.cost, out.sq_sum, out.worst);
  return true;
}

void Greedy::commit(Plan& p) {
  Chart& ch = charts_[p.chart];
  // The star's triangles go (from their vertices' lists too), and the fresh
  // ones take their places: a removal makes one or two triangles fewer, so
  // the chart's triangle arrays never grow.
  for (std::uint32_t t : p.star) {
    ch.owned[t].clear();
    for (std::uint32_t u : ch.tris[t]) {
      if (u == p.local) continue;
      auto& vt = ch.vtris[u];
      if (const auto it = std::find(vt.begin(), vt.end(), t); it != vt.end()) vt.erase(it);  // order kept: the same plans
    }
  }
  thread_local std::vector<std::uint32_t> slot;
  slot.resize(p.fresh.size());
  for (std::size_t f = 0; f < p.fresh.size(); ++f) {
    std::uint32_t id;
    if (f < p.star.size()) {
      id = p.star[f];
    } else {  // not reached (fresh < star), kept for safety
      id = std::uint32_t(ch.tris.size());
      ch.tris.emplace_back(), ch.owned.emplace_back();
    }
    ch.tris[id] = p.fresh[f];
    for (std::uint32_t v : p.fresh[f]) ch.vtris[v].push_back(id);
    slot[f] = id;
  }
  const std::uint32_t a = p.polygon.back(), b = p.polygon.front();
  std::vector<std::uint32_t> chord;
  for (const auto& [q, at] : p.placed) {
    if (at == kNone) chord.push_back(q);
    else ch.owned[slot[at]].push_back(q);
  }
  if (p.boundary) {
    ch.chord_owned[a] = std::move(chord);
    ch.chord_owned[p.local].clear();
    ch.hull_next[a] = b, ch.hull_prev[b] = a;
    ch.hull_next[p.local] = ch.hull_prev[p.local] = kNone;
    --ch.hull_size;
  }
  ch.kept[p.local] = 0;
  ch.vtris[p.local].clear();
}

// The price: the integrated error (the root of the summed squared distances,
// ~ RMS times area: what meshopt's quadrics measure) plus kLargestWeight x
// the largest distance. lod_bench, worst RT / meshopt ratio over the 6
// meshes other than the torus knot at 10 / 25 / 50 %, Hausdorff; RMS:
//   weight 0: 1.42 / 1.93 / 2.19; 1.50 / 1.25 / 1.22
//   weight 1: 1.81 / 1.65 / 1.60; 1.59 / 1.36 / 1.23
//   weight 2: 1.30 / 1.65 / 1.41; 1.73 / 1.42 / 1.27  (the default: the
//             smallest worst case over both measures)
//   weight 4: 1.42 / 1.34 / 1.41; 1.83 / 1.49 / 1.24
// (ordering by the largest distance alone was worse still at 10 %: 2.29x).
constexpr double kLargestWeight = 2.0;

bool Greedy::price(std::uint32_t v, std::vector<std::uint32_t>& blockers, double& key) {
  double sq = 0, mx = 0;
  Plan p;
  for (const auto& [c, l] : where_[v]) {
    blockers.clear();
    if (!plan(c, l, p, blockers)) return false;
    sq += p.sq_sum;
    mx = std::max(mx, p.worst);
  }
  key = std::sqrt(sq) + kLargestWeight * mx;
  // A degenerate region (zero-area faces) can price NaN or infinity: such
  // removals go last, at the largest finite price, so every queue drains.
  if (!(key <= std::numeric_limits<double>::max())) key = std::numeric_limits<double>::max();
  return true;
}

void Greedy::evaluate(std::uint32_t v, Chart* own) {
  const bool single = where_[v].size() == 1;
  if (own && !single) {
    own->deferred.push_back(v);
    return;
  }
  ++stamp_[v];
  if (fixed_[v] || removed_[v] || where_[v].empty()) return;
  Chart* home = single ? &charts_[where_[v][0].first] : nullptr;
  std::vector<std::uint32_t>& blockers = home ? home->blockers : blockers_;
  ++(home ? home->evaluations : evaluations_);
  double key = 0;
  if (!price(v, blockers, key)) {
    for (std::uint32_t u : blockers) {
      if (own && where_[u].size() != 1) own->waits.push_back({u, v});
      else waiting_[u].push_back(v);  // a blocker of own's chart only: its thread's
    }
    return;
  }
  // The recorded error is the largest distance (run()).
  (home ? home->queue : queue_).push({key, v, stamp_[v]});
}

void Greedy::flush_waits() {
  for (Chart& ch : charts_) {
    for (const auto& [u, v] : ch.waits) waiting_[u].push_back(v);
    ch.waits.clear();
  }
}

void Greedy::reprice_later(std::uint32_t v) {
  ++stamp_[v];  // its queued price is stale from now on
  if (where_[v].size() == 1) charts_[where_[v][0].first].deferred.push_back(v);
  else shared_.push_back(v);
}

void Greedy::run_chart(std::uint32_t c, double bound) {
  Chart& ch = charts_[c];
  // Re-price what the shared pass touched in this chart (deferred holds only
  // this chart's own vertices here).
  std::sort(ch.deferred.begin(), ch.deferred.end());
  ch.deferred.erase(std::unique(ch.deferred.begin(), ch.deferred.end()), ch.deferred.end());
  std::vector<std::uint32_t> todo = std::move(ch.deferred);
  ch.deferred.clear();
  for (std::uint32_t u : todo) evaluate(u, &ch);
  Plan p;
  std::vector<std::uint32_t> touched;
  while (!ch.queue.empty() && std::get<0>(ch.queue.top()) <= bound) {
    const auto [cost, v, s] = ch.queue.top();
    ch.queue.pop();
    if (s != stamp_[v] || removed_[v]) continue;
    ch.blockers.clear();
    if (!plan(c, where_[v][0].second, p, ch.blockers)) {
      evaluate(v, &ch);
      continue;
    }
    touched.clear();
    for (std::uint32_t x : p.polygon) touched.push_back(ch.global[x]);
    commit(p);
    removed_[v] = 1;
    ch.log.push_back({cost, p.cost, v});
    for (std::uint32_t u : touched) evaluate(u, &ch);
    std::vector<std::uint32_t> woken = std::move(waiting_[v]);
    waiting_[v].clear();
    for (std::uint32_t u : woken) evaluate(u, &ch);
  }
}

void Greedy::price_shared(Executor* executor) {
  std::sort(shared_.begin(), shared_.end());
  shared_.erase(std::unique(shared_.begin(), shared_.end()), shared_.end());
  struct Priced {
    double key = 0;
    bool ok = false, skip = false;
    std::vector<std::uint32_t> blockers;
  };
  std::vector<Priced> out(shared_.size());
  // In parallel: plans only read the charts.
  parallel_for(executor, shared_.size(), [&](std::size_t i) {
    const std::uint32_t v = shared_[i];
    Priced& r = out[i];
    r.skip = fixed_[v] || removed_[v] || where_[v].empty();
    if (!r.skip) r.ok = price(v, r.blockers, r.key);
  });
  for (std::size_t i = 0; i < shared_.size(); ++i) {
    const std::uint32_t v = shared_[i];
    ++stamp_[v];
    if (out[i].skip) continue;
    ++evaluations_;
    if (!out[i].ok) {
      for (std::uint32_t u : out[i].blockers) waiting_[u].push_back(v);
      continue;
    }
    queue_.push({out[i].key, v, stamp_[v]});
  }
  shared_.clear();
}

// The greedy in rounds, so that charts run in parallel. A vertex of one
// chart changes only that chart: each chart pops its own queue while the
// price is at most the round's bound, on any thread; then the vertices of
// two charts (chart boundaries) that changed are priced (in parallel) and
// the shared queue is popped up to the same bound (serially; what those
// removals touch is re-priced in the next sub-round); a round repeats until
// nothing is left under its bound, and the next bound is kRoundFactor x the
// smallest price left. The global order is each sub-round's chart removals
// merged by price, then its boundary removals: restricted to one chart it
// is exactly the order that chart removed its vertices in, so every level is
// a state the greedy measured. The result does not depend on the number of
// threads. lod_bench against one global queue (the order before): the same
// Hausdorff ratios to meshopt on all 21 rows but one (spot 10 %: 0.82 ->
// 0.84x) at 1.02; 1.1 moved hammer 10 % from 0.62 to 0.85x.
constexpr double kRoundFactor = 1.02;

Result<RemovalOrder> Greedy::run(Executor* executor) {
  const std::size_t n = mesh_.positions.size();
  if (!build(executor)) return make_error("removal order: a chart vertex is out of range of the mesh");
  const std::uint32_t nc = std::uint32_t(charts_.size());
  parallel_for(executor, nc, [&](std::size_t c) {
    Chart& ch = charts_[c];
    for (std::uint32_t g : ch.global)
      if (where_[g].size() == 1) evaluate(g, &ch);
    ch.deferred.clear();
  }, 1);
  flush_waits();
  for (std::uint32_t v = 0; v < n; ++v)
    if (where_[v].size() > 1) shared_.push_back(v);
  price_shared(executor);
  RemovalOrder out;
  out.error.assign(n, 0.0f);
  out.cost.assign(n, 0.0f);
  std::vector<double> step(n, -1.0);  // removal step; -1: never
  double running = 0;
  std::size_t k = 0;
  auto record = [&](std::uint32_t v, double error) {
    running = std::max(running, error);
    out.error[v] = float(running);
    out.cost[v] = float(error);
    step[v] = double(k++);
  };
  std::vector<Plan> plans;
  std::vector<std::uint32_t> touched;
  using Head = std::pair<double, std::uint32_t>;  // (price, chart)
  std::priority_queue<Head, std::vector<Head>, std::greater<>> heads;
  std::vector<std::size_t> next(nc, 0);
  for (;;) {
    double low = std::numeric_limits<double>::infinity();
    bool left = !queue_.empty();
    for (const Chart& ch : charts_)
      if (!ch.queue.empty()) low = std::min(low, std::get<0>(ch.queue.top())), left = true;
    if (!queue_.empty()) low = std::min(low, std::get<0>(queue_.top()));
    if (!left) break;
    const double bound = low * kRoundFactor;  // the largest finite price (degenerate ones): infinity, all at once
    for (bool busy = true; busy;) {
      parallel_for(executor, nc, [&](std::size_t c) { run_chart(std::uint32_t(c), bound); }, 1);
      // The charts' removals, merged by price (each chart's in its order).
      for (std::uint32_t c = 0; c < nc; ++c) {
        next[c] = 0;
        if (!charts_[c].log.empty()) heads.push({charts_[c].log[0].key, c});
      }
      while (!heads.empty()) {
        const std::uint32_t c = heads.top().second;
        heads.pop();
        const Chart::Removal& r = charts_[c].log[next[c]++];
        record(r.v, r.error);
        if (next[c] < charts_[c].log.size()) heads.push({charts_[c].log[next[c]].key, c});
      }
      flush_waits();
      for (Chart& ch : charts_) {
        ch.log.clear();
        shared_.insert(shared_.end(), ch.deferred.begin(), ch.deferred.end());
        ch.deferred.clear();
      }
      price_shared(executor);
      busy = false;
      while (!queue_.empty() && std::get<0>(queue_.top()) <= bound) {
        const auto [cost, v, s] = queue_.top();
        queue_.pop();
        if (s != stamp_[v] || removed_[v]) continue;
        // The state of v's stars has not changed since it was priced (any
        // change re-prices it): plan again to commit exactly that removal.
        plans.assign(where_[v].size(), Plan{});
        bool ok = true;
        for (std::size_t i = 0; i < where_[v].size() && ok; ++i) {
          blockers_.clear();
          ok = plan(where_[v][i].first, where_[v][i].second, plans[i], blockers_);
        }
        if (!ok) {
          evaluate(v);
          continue;
        }
        touched.clear();
        for (Plan& p : plans) {
          for (std::uint32_t x : p.polygon) touched.push_back(charts_[p.chart].global[x]);
          commit(p);
        }
        removed_[v] = 1;
        double removal_error = 0;
        for (const Plan& p : plans) removal_error = std::max(removal_error, p.cost);
        record(v, removal_error);
        for (std::uint32_t u : touched) reprice_later(u);
        std::vector<std::uint32_t> woken = std::move(waiting_[v]);
        waiting_[v].clear();
        for (std::uint32_t u : woken) reprice_later(u);
        busy = true;
      }
      busy = busy || !shared_.empty();
      for (const Chart& ch : charts_) busy = busy || !ch.deferred.empty();
    }
  }
  for (const Chart& ch : charts_) evaluations_ += ch.evaluations;
  std::vector<std::uint8_t> used(n, 0);
  for (std::uint32_t v = 0; v < n; ++v) used[v] = !where_[v].empty();
  for (std::uint32_t v = 0; v < n; ++v) {
    if (!used[v]) continue;
    if (step[v] < 0) {
      step[v] = std::numeric_limits<double>::infinity();
      out.error[v] = out.cost[v] = FLT_MAX;
      ++out.kept;
    }
  }
  out.removed = k;
  out.evaluations = evaluations_;
  out.keys = rank_keys(step, used);
  // What the greedy never removed stays at every level, like the corners:
  // then even L = 0 is one of its states.
  for (std::uint32_t v = 0; v < n; ++v)
    if (used[v] && !std::isfinite(step[v])) out.keys[v] = 1.0f;
  return out;
}

}  // namespace

Result<RemovalOrder> removal_order(const Mesh& mesh, const BakedMesh& baked, Executor* executor,
                                   const RemovalAttributes* attributes) {
  if (attributes && attributes->stride) {
    if (attributes->chart_vertices.size() != baked.charts.size())
      return make_error("removal order: attributes for " + std::to_string(attributes->chart_vertices.size()) +
                        " charts, the bake has " + std::to_string(baked.charts.size()));
    const std::size_t count = attributes->values.size() / attributes->stride;
    for (std::size_t c = 0; c < baked.charts.size(); ++c) {
      if (attributes->chart_vertices[c].size() != baked.charts[c].vertices.size())
        return make_error("removal order: chart " + std::to_string(c) + ": attribute vertices do not match its vertices");
      for (std::uint32_t a : attributes->chart_vertices[c])
        if (a >= count) return make_error("removal order: chart " + std::to_string(c) + ": attribute vertex " +
                                          std::to_string(a) + " out of range");
    }
  }
  Greedy g(mesh, baked, attributes);
  return g.run(executor);
}

}  // namespace rtm

// The error-driven removal order (bake/lod_error.h): a greedy over the
// charts' regular triangulations, each removal priced by retriangulating the
// removed vertex's star with the regular triangulation of its link
// (regular_fill, the runtime kernel's own removal: an ear whose power circle
// holds no vertex of the link is a triangle of it — Devillers, "On deletion
// in Delaunay triangulations", 2002, for the weighted case as well).
#include "rt_mesh/bake/lod_error.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <limits>
#include <queue>
#include <span>
#include <tuple>

#include "rt_mesh/core/predicates.h"
#include "rt_mesh/core/regular.h"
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
  std::vector<double> w;
  std::vector<std::uint8_t> on_circle, kept;
  std::vector<Tri> tris;  // local ids, counter-clockwise
  std::vector<std::uint8_t> alive;
  std::vector<std::vector<std::uint32_t>> vtris;  // per local vertex: its triangles (dead ones dropped lazily)
  std::vector<std::vector<std::uint32_t>> owned;  // per triangle: removed local vertices whose uv it holds
  std::vector<std::uint32_t> hull_next, hull_prev;
  std::size_t hull_size = 0;  // kept boundary vertices
  std::vector<std::vector<std::uint32_t>> chord_owned;  // per boundary vertex a: removed points on hull edge a -> next
  std::vector<EdgeKey> full_edges;                       // sorted: the chart's full triangulation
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
  double sq_sum = 0;  // the sum of their squares
};

/// The core's exact orientation (its filter is inline).
int orient(const Vec2& a, const Vec2& b, const Vec2& c) { return orientation(a, b, c); }

double point_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  return distance(p, closest_on_triangle(p, a, b, c));
}

class Greedy {
 public:
  Greedy(const Mesh& mesh, const BakedMesh& baked) : mesh_(mesh), baked_(baked) {}

  Result<RemovalOrder> run();

 private:
  bool build();
  /// Prices removing `local` from chart `c`; false when it may not be
  /// removed now (blockers collected when a kept interior vertex is in the way).
  bool plan(std::uint32_t c, std::uint32_t local, Plan& out, std::vector<std::uint32_t>& blockers);
  bool fill(const Chart& ch, const std::vector<std::uint32_t>& polygon, std::vector<Tri>& out) const;
  bool linked(std::uint32_t a, std::uint32_t b, std::uint32_t chart) const;
  void commit(Plan& p);
  /// Prices the removal of mesh vertex v in all of its charts and queues it.
  void evaluate(std::uint32_t v);

  const Mesh& mesh_;
  const BakedMesh& baked_;
  std::vector<Chart> charts_;
  std::vector<std::vector<std::pair<std::uint32_t, std::uint32_t>>> where_;  // mesh vertex -> (chart, local)
  std::vector<std::uint8_t> fixed_, removed_;
  std::vector<std::uint32_t> stamp_;
  std::vector<std::vector<std::uint32_t>> waiting_;  // blocker -> vertices it blocks
  using Item = std::tuple<double, std::uint32_t, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue_;
  std::size_t evaluations_ = 0;
  std::vector<std::uint32_t> blockers_;
};

bool Greedy::build() {
  const std::size_t n = mesh_.positions.size();
  where_.assign(n, {});
  charts_.resize(baked_.charts.size());
  for (std::uint32_t c = 0; c < baked_.charts.size(); ++c) {
    const BakedChart& bc = baked_.charts[c];
    Chart& ch = charts_[c];
    const std::size_t m = bc.vertices.size();
    ch.global = bc.vertices;
    ch.uv.resize(m);
    ch.w.resize(m);
    for (std::size_t i = 0; i < m; ++i) {
      ch.uv[i] = {double(bc.uv[2 * i]), double(bc.uv[2 * i + 1])};
      ch.w[i] = double(bc.weights[i]);
      if (bc.vertices[i] >= n) return false;
      where_[bc.vertices[i]].push_back({c, std::uint32_t(i)});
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
    ch.alive.assign(ch.tris.size(), 1);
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
    for (std::uint32_t t = 0; t < ch.tris.size(); ++t)
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t x = ch.tris[t][std::size_t(k)], y = ch.tris[t][std::size_t((k + 1) % 3)];
        const bool hull = ch.on_circle[x] && ch.hull_next[x] == y;
        if (!hull && x > y) continue;  // an interior edge is in two faces: once
        const std::uint32_t id = std::uint32_t(ch.uv.size());
        ch.uv.push_back({(ch.uv[x].x + ch.uv[y].x) / 2, (ch.uv[x].y + ch.uv[y].y) / 2});
        ch.p3.push_back((ch.p3[x] + ch.p3[y]) * 0.5);
        (hull ? ch.chord_owned[x] : ch.owned[t]).push_back(id);
      }
  }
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
  // The star (alive triangles at l) and its link, counter-clockwise.
  auto& vt = ch.vtris[l];
  vt.erase(std::remove_if(vt.begin(), vt.end(), [&](std::uint32_t t) { return !ch.alive[t]; }), vt.end());
  out.star = vt;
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
    double e = 0;
    if (at != kNone) {
      const Tri& t = out.fresh[at];
      e = point_triangle(pos(q), pos(t[0]), pos(t[1]), pos(t[2]));
    } else if (out.boundary) {
      e = distance(pos(q), closest_on_segment(pos(q), pos(a), pos(b)));
    } else {  // rounding at the rim of the hole: the nearest fresh triangle
      e = std::numeric_limits<double>::infinity();
      for (std::uint32_t f = 0; f < out.fresh.size(); ++f) {
        const Tri& t = out.fresh[f];
        const double d = point_triangle(pos(q), pos(t[0]), pos(t[1]), pos(t[2]));
        if (d < e) e = d, at = f;
      }
    }
    out.placed.push_back({q, at});
    out.cost = std::max(out.cost, e);
    out.sq_sum += e * e;
  }
  return true;
}

void Greedy::commit(Plan& p) {
  Chart& ch = charts_[p.chart];
  for (std::uint32_t t : p.star) ch.alive[t] = 0;
  const std::uint32_t first = std::uint32_t(ch.tris.size());
  for (const Tri& t : p.fresh) {
    const std::uint32_t id = std::uint32_t(ch.tris.size());
    ch.tris.push_back(t);
    ch.alive.push_back(1);
    ch.owned.emplace_back();
    for (std::uint32_t v : t) ch.vtris[v].push_back(id);
  }
  const std::uint32_t a = p.polygon.back(), b = p.polygon.front();
  std::vector<std::uint32_t> chord;
  for (const auto& [q, at] : p.placed) {
    if (at == kNone) chord.push_back(q);
    else ch.owned[first + at].push_back(q);
  }
  for (std::uint32_t t : p.star) ch.owned[t].clear();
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

void Greedy::evaluate(std::uint32_t v) {
  ++stamp_[v];
  if (fixed_[v] || removed_[v] || where_[v].empty()) return;
  ++evaluations_;
  double sq = 0;
  for (const auto& [c, l] : where_[v]) {
    Plan p;
    blockers_.clear();
    if (!plan(c, l, p, blockers_)) {
      for (std::uint32_t u : blockers_) waiting_[u].push_back(v);
      return;
    }
    sq += p.sq_sum;
  }
  // The order follows the integrated error (the root of the summed squared
  // distances, ~ RMS times area: what meshopt's quadrics measure); the
  // recorded error is the largest distance (lod_bench: this order beats
  // ordering by the largest distance, 1.4x vs 2.3x meshopt's Hausdorff at 10 %).
  queue_.push({std::sqrt(sq), v, stamp_[v]});
}

Result<RemovalOrder> Greedy::run() {
  const std::size_t n = mesh_.positions.size();
  if (!build()) return make_error("removal order: a chart vertex is out of range of the mesh");
  for (std::uint32_t v = 0; v < n; ++v) evaluate(v);
  RemovalOrder out;
  out.error.assign(n, 0.0f);
  std::vector<double> step(n, -1.0);  // removal step; -1: never
  double running = 0;
  std::size_t k = 0;
  std::vector<Plan> plans;
  std::vector<std::uint32_t> touched;
  while (!queue_.empty()) {
    const auto [cost, v, s] = queue_.top();
    queue_.pop();
    if (s != stamp_[v] || removed_[v]) continue;
    // The state of v's stars has not changed since it was priced (any change
    // re-prices it): plan again to commit exactly that removal.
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
    running = std::max(running, removal_error);
    out.error[v] = float(running);
    step[v] = double(k++);
    for (std::uint32_t u : touched) evaluate(u);
    std::vector<std::uint32_t> woken = std::move(waiting_[v]);
    waiting_[v].clear();
    for (std::uint32_t u : woken) evaluate(u);
  }
  std::vector<std::uint8_t> used(n, 0);
  for (std::uint32_t v = 0; v < n; ++v) used[v] = !where_[v].empty();
  for (std::uint32_t v = 0; v < n; ++v) {
    if (!used[v]) continue;
    if (step[v] < 0) {
      step[v] = std::numeric_limits<double>::infinity();
      out.error[v] = FLT_MAX;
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

Result<RemovalOrder> removal_order(const Mesh& mesh, const BakedMesh& baked) {
  Greedy g(mesh, baked);
  return g.run();
}

}  // namespace rtm

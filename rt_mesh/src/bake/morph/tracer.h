// Internal to the bake part: the curve tracer behind the morph bake's
// consistent layouts (morph/layout.cpp: genus 0, greedy with Steiner points;
// morph/handles.cpp: genus 1, a prescribed graph). One Tracer per mesh holds
// the curves traced on it so far: blocked vertices, per control point its
// one-ring and the cyclic order of its curves, and the shortest admissible
// path between two control points.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <queue>
#include <span>
#include <unordered_map>
#include <vector>

#include "internal.h"
#include "rt_mesh/core/topology.h"

namespace rtm::morph_detail {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

/// The bounding-box diagonal of a mesh's positions (0 for none).
inline double bounding_diagonal(const Mesh& m) {
  if (m.positions.empty()) return 0;
  Vec3 lo = m.positions[0], hi = lo;
  for (const Vec3& p : m.positions)
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)},
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  return distance(lo, hi);
}
/// A path step next to an existing curve costs this many times its length.
inline constexpr double kNearCost = 8.0;

/// Splits every edge of `keys` at its midpoint: each face (u, v, w) on it
/// becomes (u, m, w) and (m, v, w). Returns the vertices added. O(F + keys).
std::size_t split_edges(Mesh& mesh, std::vector<EdgeKey> keys);

/// Splits the ring edges of vertex c that `can_split` allows until c has at
/// least `min_valence` faces (at most 4 passes). Returns the vertices added.
std::size_t refine_ring(Mesh& mesh, std::uint32_t c, std::size_t min_valence,
                        const std::function<bool(EdgeKey)>& can_split);

/// One mesh and the curves traced on it so far.
class Tracer {
 public:
  Tracer(Mesh& mesh, std::vector<std::uint32_t> control) : mesh_(mesh), control_(std::move(control)) {
    order_.resize(control_.size());
    rebuild();
  }

  /// Adjacency, rings and the per-vertex flags from the mesh and the curves
  /// (after the mesh changed).
  void rebuild() {
    const std::size_t n = mesh_.positions.size();
    // Per vertex its wedges (a, b, f): face f is (v, a, b), so around v the
    // neighbour after a is b (counter-clockwise); sorted by a.
    wedge_at_.assign(n + 1, 0);
    for (const Tri& t : mesh_.triangles)
      for (std::uint32_t v : t) ++wedge_at_[v + 1];
    for (std::size_t v = 0; v < n; ++v) wedge_at_[v + 1] += wedge_at_[v];
    wedges_.resize(3 * mesh_.triangles.size());
    {
      std::vector<std::uint32_t> cursor(wedge_at_.begin(), wedge_at_.end() - 1);
      for (std::uint32_t f = 0; f < mesh_.triangles.size(); ++f) {
        const Tri& t = mesh_.triangles[f];
        for (int k = 0; k < 3; ++k) wedges_[cursor[t[k]]++] = {t[(k + 1) % 3], t[(k + 2) % 3], f};
      }
    }
    for (std::size_t v = 0; v < n; ++v)
      std::sort(wedges_.begin() + wedge_at_[v], wedges_.begin() + wedge_at_[v + 1],
                [](const Wedge& x, const Wedge& y) { return x.a < y.a; });
    blocked_.assign(n, 0);
    near_.assign(n, 0);
    for (std::uint32_t c : control_) blocked_[c] = 1;
    for (const auto& path : paths_)
      for (std::size_t k = 1; k + 1 < path.size(); ++k) {
        blocked_[path[k]] = 1;
        for (const Wedge& x : wedges(path[k])) near_[x.a] = 1;
      }
    ring_.resize(control_.size());
    in_ring_.assign(n, 0);
    for (std::size_t i = 0; i < control_.size(); ++i) {
      ring_[i] = ring(control_[i]);
      for (std::uint32_t v : ring_[i]) in_ring_[v] = 1;
    }
    departure_pos_.clear();
    for (const auto& [key, v] : departure_vertex_) departure_pos_[key] = ring_pos(key.first, v);
  }

  /// Splits every edge that is on no curve but joins two blocked vertices
  /// (curve vertices or control points): where two curves run side by side,
  /// or leave a control point through neighbouring ring vertices, a free
  /// vertex appears between them. The embedded graph is unchanged. Returns
  /// the vertices added.
  /// With a zone set, only edges of its faces.
  std::size_t unpinch() {
    std::vector<EdgeKey> pinched;
    const std::vector<std::uint8_t> zone = zone_faces();
    for (std::uint32_t f = 0; f < mesh_.triangles.size(); ++f) {
      if (!zone.empty() && !zone[f]) continue;
      const Tri& t = mesh_.triangles[f];
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t a = t[k], b = t[(k + 1) % 3];
        if (blocked_[a] && blocked_[b] && !curve_edges_.count(edge_key(a, b))) pinched.push_back(edge_key(a, b));
      }
    }
    const std::size_t added = split_edges(mesh_, std::move(pinched));
    if (added) rebuild();
    return added;
  }

  /// Where `shortest` finds no path: a shortest path that may also cross
  /// pinched edges (on no curve, both ends blocked) through their midpoints,
  /// and only the pinched edges it crosses are split — a local unpinch
  /// (global `unpinch` splits every pinched edge on the mesh). The same
  /// rules at i, j and the rings as `shortest`, the curve going in after
  /// curve after_i at i and after_j at j (kNone: anywhere). Returns the vertices added
  /// (0: no such path either).
  std::size_t unpinch_toward(std::size_t i, std::uint32_t after_i, std::size_t j, std::uint32_t after_j,
                             bool avoid_rings = true) {
    const std::vector<std::uint8_t> start_ok = allowed(i, after_i), end_ok = allowed(j, after_j);
    const std::size_t n = mesh_.positions.size();
    // The pinched edges, their faces and midpoints: nodes n, n + 1, ...
    std::unordered_map<EdgeKey, std::uint32_t> pinched;
    std::vector<EdgeKey> keys;
    std::vector<std::array<std::uint32_t, 2>> faces_of;
    std::vector<std::uint8_t> ring_end(n, 0);  // ends of a pinched edge: a control point
    const std::vector<std::uint8_t> zone = zone_faces();
    for (std::uint32_t f = 0; f < mesh_.triangles.size(); ++f)
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t a = mesh_.triangles[f][k], b = mesh_.triangles[f][(k + 1) % 3];
        if (!blocked_[a] || !blocked_[b] || curve_edges_.count(edge_key(a, b))) continue;
        if (!zone.empty() && !zone[f]) continue;
        auto [it, fresh] = pinched.emplace(edge_key(a, b), std::uint32_t(keys.size()));
        if (fresh) keys.push_back(it->first), faces_of.push_back({f, kNone});
        else faces_of[it->second][1] = f;
      }
    if (keys.empty()) return 0;
    for (std::uint32_t c : control_) ring_end[c] = 1;
    const std::size_t nodes = n + keys.size();
    auto pos = [&](std::size_t x) {
      if (x < n) return mesh_.positions[x];
      const Vec3 pa = mesh_.positions[key_first(keys[x - n])], pb = mesh_.positions[key_second(keys[x - n])];
      return Vec3{(pa.x + pb.x) / 2, (pa.y + pb.y) / 2, (pa.z + pb.z) / 2};
    };
    const std::uint32_t vi = control_[i], vj = control_[j];
    const auto& ri = ring_[i];
    const auto& rj = ring_[j];
    std::vector<std::uint8_t> is_end(n, 0);
    for (std::size_t p = 0; p < rj.size(); ++p)
      if (end_ok[p]) is_end[rj[p]] = 1;
    // A midpoint next to a control point would join its ring: not a way.
    auto mid_ok = [&](std::uint32_t e) {
      return !avoid_rings || (!ring_end[key_first(keys[e])] && !ring_end[key_second(keys[e])]);
    };
    auto free_ok = [&](std::uint32_t w) { return !blocked_[w] && (!avoid_rings || !in_ring_[w] || is_end[w]); };
    std::vector<double> dist(nodes, kInf);
    std::vector<std::uint32_t> prev(nodes, kNone);
    using Item = std::pair<double, std::uint32_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
    auto relax = [&](std::uint32_t from, std::uint32_t to, double d0) {
      const double nd = d0 + distance(pos(from), pos(to)) * (to >= n || near_[to] ? kNearCost : 1.0);
      if (nd < dist[to]) dist[to] = nd, prev[to] = from, heap.push({nd, to});
    };
    for (std::size_t p = 0; p < ri.size(); ++p)
      if (start_ok[p] && !blocked_[ri[p]]) {
        const std::uint32_t x = ri[p];
        const double d = distance(mesh_.positions[vi], mesh_.positions[x]);
        if (d < dist[x]) dist[x] = d, prev[x] = vi, heap.push({d, x});
      }
    // A pinched edge of i's or j's ring in the sector (between two allowed
    // positions, or next to one) becomes a ring vertex there when split.
    auto ring_gaps = [&](std::size_t c, std::uint32_t after) {
      const auto& r = ring_[c];
      const auto& ord = order_[c];
      std::size_t from = 0, to = r.size();  // gaps from..to-1 (cyclic), gap p between p and p + 1
      if (after != kNone && ord.size() >= 2) {
        const auto at = std::find(ord.begin(), ord.end(), after);
        from = departure_pos_.at({std::uint32_t(c), after});
        to = departure_pos_.at({std::uint32_t(c), ord[(std::size_t(at - ord.begin()) + 1) % ord.size()]});
        if (to <= from) to += r.size();
      }
      std::vector<std::uint32_t> out;
      for (std::size_t k = from; k < to; ++k) {
        const std::size_t p = k % r.size(), q = (k + 1) % r.size();
        if (auto it = pinched.find(edge_key(r[p], r[q])); it != pinched.end()) out.push_back(it->second);
      }
      return out;
    };
    for (std::uint32_t e : ring_gaps(i, after_i)) {
      const std::uint32_t m = std::uint32_t(n + e);
      const double d = distance(mesh_.positions[vi], pos(m));
      if (d < dist[m]) dist[m] = d, prev[m] = vi, heap.push({d, m});
    }
    std::vector<std::uint8_t> end_mid(keys.size(), 0);
    for (std::uint32_t e : ring_gaps(j, after_j)) end_mid[e] = 1;
    std::uint32_t last = kNone;
    double best = kInf;
    while (!heap.empty()) {
      const auto [d, v] = heap.top();
      heap.pop();
      if (d > dist[v] || d >= best) continue;
      if ((v < n && is_end[v]) || (v >= n && end_mid[v - n])) {
        if (const double t = d + distance(pos(v), mesh_.positions[vj]); t < best) best = t, last = v;
        continue;
      }
      if (v < n) {
        for (const Wedge& x : wedges(v)) {
          if (free_ok(x.a)) relax(v, x.a, d);
          if (auto it = pinched.find(edge_key(x.a, x.b)); it != pinched.end() && mid_ok(it->second))
            relax(v, std::uint32_t(n + it->second), d);
        }
        continue;
      }
      // A midpoint: the far corners and the other pinched edges of its faces.
      const std::uint32_t e = v - std::uint32_t(n);
      for (std::uint32_t f : faces_of[e]) {
        if (f == kNone) continue;
        const Tri& t = mesh_.triangles[f];
        for (int k = 0; k < 3; ++k) {
          const std::uint32_t a = t[k], b = t[(k + 1) % 3], c = t[(k + 2) % 3];
          if (edge_key(a, b) != keys[e]) continue;
          if (free_ok(c)) relax(v, c, d);
          for (const EdgeKey o : {edge_key(b, c), edge_key(c, a)})
            if (auto it = pinched.find(o); it != pinched.end() && mid_ok(it->second))
              relax(v, std::uint32_t(n + it->second), d);
        }
      }
    }
    if (last == kNone) return 0;
    std::vector<EdgeKey> cross;
    for (std::uint32_t v = last; v != vi && v != kNone; v = prev[v])
      if (v >= n) cross.push_back(keys[v - n]);
    const std::size_t added = split_edges(mesh_, std::move(cross));
    if (added) rebuild();
    return added;
  }

  /// Room for a curve from i to j (going in after after_i and after_j) that
  /// found none: in the first rounds (`targeted`, round < 6) the pinched
  /// edges one path crosses, away from other control points' rings and then
  /// (with `through_rings`) through them; else, or when no such path exists,
  /// every pinched edge (`unpinch`). Returns the vertices added.
  std::size_t make_room(std::size_t i, std::uint32_t after_i, std::size_t j, std::uint32_t after_j, int round,
                        bool targeted, bool through_rings) {
    std::size_t n = 0;
    if (targeted && round < 6) {
      n = unpinch_toward(i, after_i, j, after_j);
      if (n == 0 && through_rings) n = unpinch_toward(i, after_i, j, after_j, false);
    }
    return n > 0 ? n : unpinch();
  }

  /// The neighbours of v in counter-clockwise order (a closed manifold).
  std::vector<std::uint32_t> ring(std::uint32_t v) const {
    std::vector<std::uint32_t> r;
    const auto ws = wedges(v);
    if (ws.empty()) return r;
    const std::uint32_t first = ws[0].a;
    std::uint32_t cur = first;
    do {
      r.push_back(cur);
      const Wedge* x = wedge_from(v, cur);
      if (!x) return {};
      cur = x->b;
    } while (cur != first && r.size() <= ws.size());
    return r;
  }

  struct Wedge {
    std::uint32_t a, b, f;
  };
  std::span<const Wedge> wedges(std::uint32_t v) const {
    return {wedges_.data() + wedge_at_[v], wedge_at_[v + 1] - wedge_at_[v]};
  }
  /// The wedge of v whose first neighbour is a (nullptr if none).
  const Wedge* wedge_from(std::uint32_t v, std::uint32_t a) const {
    const auto ws = wedges(v);
    const auto it = std::lower_bound(ws.begin(), ws.end(), a, [](const Wedge& x, std::uint32_t k) { return x.a < k; });
    return it != ws.end() && it->a == a ? &*it : nullptr;
  }

  /// Ring positions (of control point i's ring) a new curve may leave
  /// through, given that it goes into the cyclic order at i right after curve
  /// `after` (npos: anywhere).
  std::vector<std::uint8_t> allowed(std::size_t i, std::uint32_t after) const {
    const auto& r = ring_[i];
    std::vector<std::uint8_t> ok(r.size(), 1);
    const auto& ord = order_[i];
    if (ord.empty() || after == kNone) return ok;
    // Positions of the curves at i in the ring.
    auto pos_of = [&](std::uint32_t curve) { return departure_pos_.at({std::uint32_t(i), curve}); };
    if (ord.size() == 1) {
      ok[pos_of(ord[0])] = 0;
      return ok;
    }
    const auto at = std::find(ord.begin(), ord.end(), after);
    const std::size_t a = pos_of(*at), b = pos_of(ord[(std::size_t(at - ord.begin()) + 1) % ord.size()]);
    std::fill(ok.begin(), ok.end(), 0);
    for (std::size_t p = (a + 1) % r.size(); p != b; p = (p + 1) % r.size()) ok[p] = 1;
    return ok;
  }

  /// The curve in control point i's cyclic order after which a curve leaving
  /// through ring position p goes (kNone while i has no curve).
  std::uint32_t sector_of(std::size_t i, std::size_t p) const {
    const auto& ord = order_[i];
    if (ord.empty()) return kNone;
    const std::size_t n = ring_[i].size();
    std::uint32_t best = kNone;
    std::size_t best_gap = SIZE_MAX;
    for (std::uint32_t c : ord) {
      const std::size_t q = departure_pos_.at({std::uint32_t(i), c});
      const std::size_t gap = (p + n - q) % n;  // how far CCW p lies after the curve
      if (gap != 0 && gap < best_gap) best_gap = gap, best = c;
    }
    return best;
  }

  /// Shortest edge path from control point i to j over free vertices,
  /// leaving i and entering j only through the allowed ring positions.
  /// `avoid_rings`: nor through the ring of any other control point.
  std::vector<std::uint32_t> shortest(std::size_t i, std::size_t j, const std::vector<std::uint8_t>& start_ok,
                                      const std::vector<std::uint8_t>& end_ok, bool avoid_rings = true) const {
    const std::uint32_t vi = control_[i], vj = control_[j];
    const auto& ri = ring_[i];
    const auto& rj = ring_[j];
    std::unordered_map<std::uint32_t, std::size_t> end_pos;
    for (std::size_t p = 0; p < rj.size(); ++p)
      if (end_ok[p]) end_pos[rj[p]] = p;
    // A*: every step costs at least its length (step_factor >= 1), so the
    // straight distance to j is a consistent lower bound on what is left, and
    // vertices are taken in the order of d + that bound: the same shortest
    // path as Dijkstra's, with far fewer vertices visited on a large mesh.
    const Vec3 target = mesh_.positions[vj];
    auto bound = [&](std::uint32_t v) { return distance(mesh_.positions[v], target); };
    std::vector<double> dist(mesh_.positions.size(), kInf);
    std::vector<std::uint32_t> prev(mesh_.positions.size(), kNone);
    using Item = std::pair<double, std::uint32_t>;  // (d + bound, vertex)
    std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
    double best = kInf;
    std::uint32_t best_last = kNone;  // the vertex before vj (vi for a direct edge)
    for (std::size_t p = 0; p < ri.size(); ++p) {
      if (!start_ok[p]) continue;
      const std::uint32_t x = ri[p];
      const double d = distance(mesh_.positions[vi], mesh_.positions[x]) * step_factor(x);
      if (x == vj) {
        if (end_pos.count(vi) && d < best) best = d, best_last = vi;
        continue;
      }
      if (blocked_[x] || !(d < dist[x])) continue;
      dist[x] = d, prev[x] = vi;
      heap.push({d + bound(x), x});
    }
    while (!heap.empty()) {
      const auto [f, v] = heap.top();
      heap.pop();
      if (f >= best) break;  // nothing left can end shorter
      const double d = dist[v];
      if (f > d + bound(v)) continue;  // a stale entry
      if (end_pos.count(v)) {  // next to j: the path ends here, it does not walk along j's ring
        const double total = d + distance(mesh_.positions[v], mesh_.positions[vj]);
        if (total < best) best = total, best_last = v;
        continue;
      }
      for (const Wedge& x : wedges(v)) {
        const std::uint32_t w = x.a;
        // No curve vertex, and no ring vertex of a control point but the
        // allowed ones around j: a curve along a control point's ring would
        // close the sectors there to the curves that come later.
        if (blocked_[w] || (avoid_rings && in_ring_[w] && !end_pos.count(w))) continue;
        const double nd = d + distance(mesh_.positions[v], mesh_.positions[w]) * step_factor(w);
        if (nd < dist[w]) dist[w] = nd, prev[w] = v, heap.push({nd + bound(w), w});
      }
    }
    if (best_last == kNone) return {};
    std::vector<std::uint32_t> path{vj};
    for (std::uint32_t v = best_last; v != vi; v = prev[v]) path.push_back(v);
    path.push_back(vi);
    std::reverse(path.begin(), path.end());
    return path;
  }

  /// Adds the path as curve `id` between control points i and j, inserted
  /// after curve ai at i and after aj at j (kNone: first curve there).
  void add(std::uint32_t id, std::size_t i, std::size_t j, const std::vector<std::uint32_t>& path, std::uint32_t ai,
           std::uint32_t aj) {
    for (std::size_t k = 1; k + 1 < path.size(); ++k) {
      blocked_[path[k]] = 1;
      for (const Wedge& x : wedges(path[k])) near_[x.a] = 1;
    }
    for (std::size_t k = 0; k + 1 < path.size(); ++k) curve_edges_[edge_key(path[k], path[k + 1])] = id;
    if (paths_.size() <= id) paths_.resize(id + 1);
    paths_[id] = path;
    auto insert = [&](std::size_t c, std::uint32_t after, std::uint32_t toward) {
      departure_vertex_[{std::uint32_t(c), id}] = toward;
      departure_pos_[{std::uint32_t(c), id}] = ring_pos(c, toward);
      auto& ord = order_[c];
      if (after == kNone) ord.push_back(id);
      else ord.insert(std::find(ord.begin(), ord.end(), after) + 1, id);
    };
    insert(i, ai, path[1]);
    insert(j, aj, path[path.size() - 2]);
  }

  std::size_t ring_pos(std::size_t i, std::uint32_t v) const {
    const auto& r = ring_[i];
    return std::size_t(std::find(r.begin(), r.end(), v) - r.begin());
  }

  bool has_ring(std::size_t i) const { return !ring_[i].empty(); }
  const std::vector<std::uint32_t>& path(std::uint32_t curve) const { return paths_[curve]; }

  /// A new control point at free vertex v (a Steiner point of the layout),
  /// its ring refined to at least `valence` first. Returns its index.
  std::uint32_t add_control(std::uint32_t v, std::size_t valence) {
    // As refine_control_rings, but never through a curve's edge.
    refine_ring(mesh_, v, valence, [&](EdgeKey e) { return !curve_edges_.count(e); });
    control_.push_back(v);
    order_.emplace_back();
    rebuild();
    return std::uint32_t(control_.size() - 1);
  }

  /// The sectors of the control points that open into region r (of
  /// `face_region`): per sector the control point and the curve it follows
  /// in the cyclic order there (kNone: a point with no curve yet).
  std::vector<std::pair<std::uint32_t, std::uint32_t>> sectors_into(const std::vector<std::uint32_t>& face_region,
                                                                   std::uint32_t r) const {
    std::vector<std::pair<std::uint32_t, std::uint32_t>> out;
    for (std::uint32_t i = 0; i < control_.size(); ++i) {
      const auto& ring = ring_[i];
      if (ring.empty()) continue;
      for (std::uint32_t c : order_[i]) {
        // The face right after the curve's departure (CCW) is in its sector.
        const Wedge* x = wedge_from(control_[i], ring[departure_pos_.at({i, c})]);
        if (x && face_region[x->f] == r) out.push_back({i, c});
      }
    }
    return out;
  }

  /// The vertex of region r farthest (along edges) from the region's
  /// boundary, or kNone when every vertex of r is on a curve or a ring.
  /// `strict` false: vertices next to a curve or in a ring may be picked
  /// (a face one vertex across).
  std::uint32_t center_of(const std::vector<std::uint32_t>& face_region, std::uint32_t r, bool strict = true) const {
    const std::size_t n = mesh_.positions.size();
    std::vector<std::uint8_t> inside(n, 0), on_edge(n, 0);
    for (std::uint32_t f = 0; f < mesh_.triangles.size(); ++f)
      for (std::uint32_t v : mesh_.triangles[f]) (face_region[f] == r ? inside : on_edge)[v] = 1;
    std::vector<double> dist(n, kInf);
    using Item = std::pair<double, std::uint32_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
    for (std::uint32_t v = 0; v < n; ++v)
      if (inside[v] && (on_edge[v] || blocked_[v] || (strict && (in_ring_[v] || near_[v])))) dist[v] = 0, heap.push({0, v});
    while (!heap.empty()) {
      const auto [d, v] = heap.top();
      heap.pop();
      if (d > dist[v]) continue;
      for (const Wedge& x : wedges(v)) {
        const std::uint32_t w = x.a;
        if (!inside[w]) continue;
        const double nd = d + distance(mesh_.positions[v], mesh_.positions[w]);
        if (nd < dist[w]) dist[w] = nd, heap.push({nd, w});
      }
    }
    std::uint32_t best = kNone;
    double bd = 0;
    for (std::uint32_t v = 0; v < n; ++v)
      if (inside[v] && dist[v] > bd && dist[v] < kInf) bd = dist[v], best = v;
    return best;
  }

  /// Splits every edge inside region r (on no curve, between two faces of
  /// r); with none, its largest triangle at the centroid. Returns the
  /// vertices added.
  std::size_t split_inside(const std::vector<std::uint32_t>& face_region, std::uint32_t r) {
    std::vector<EdgeKey> inner;
    std::unordered_map<EdgeKey, int> seen;
    for (std::uint32_t f = 0; f < face_region.size(); ++f)
      if (face_region[f] == r)
        for (int k = 0; k < 3; ++k) {
          const EdgeKey e = edge_key(mesh_.triangles[f][k], mesh_.triangles[f][(k + 1) % 3]);
          if (!curve_edges_.count(e) && ++seen[e] == 2) inner.push_back(e);
        }
    std::size_t added = split_edges(mesh_, std::move(inner));
    if (added == 0) {
      // No inner edge (a face of one triangle, or triangles joined only at
      // corners): the largest triangle gets a vertex at its centroid.
      std::uint32_t big = kNone;
      double area = 0;
      for (std::uint32_t f = 0; f < face_region.size(); ++f)
        if (face_region[f] == r) {
          const Tri& t = mesh_.triangles[f];
          const Vec3 a = mesh_.positions[t[0]];
          const Vec3 n = cross(mesh_.positions[t[1]] - a, mesh_.positions[t[2]] - a);
          if (const double ar = dot(n, n); ar > area) area = ar, big = f;
        }
      if (big != kNone) {
        const Tri t = mesh_.triangles[big];
        const std::uint32_t m = std::uint32_t(mesh_.positions.size());
        const Vec3 a = mesh_.positions[t[0]], b = mesh_.positions[t[1]], c = mesh_.positions[t[2]];
        mesh_.positions.push_back({(a.x + b.x + c.x) / 3, (a.y + b.y + c.y) / 3, (a.z + b.z + c.z) / 3});
        mesh_.triangles[big] = {t[0], t[1], m};
        mesh_.triangles.push_back({t[1], t[2], m});
        mesh_.triangles.push_back({t[2], t[0], m});
        added = 1;
      }
    }
    if (added) rebuild();
    return added;
  }

  /// Limits unpinch to the face of the layout that holds vertex v now (a
  /// face being split: its new curves stay inside it), as bounded by the
  /// curves traced so far; `clear_zone` lifts the limit.
  void set_zone(std::uint32_t v) { zone_seed_ = v, zone_curves_ = paths_.size(); }
  void clear_zone() { zone_seed_ = kNone; }
  /// The zone's faces now (flooded from the seed across edges on no curve
  /// older than the zone; empty: no zone).
  std::vector<std::uint8_t> zone_faces() const {
    if (zone_seed_ == kNone) return {};
    std::vector<std::uint8_t> in(mesh_.triangles.size(), 0);
    std::vector<std::uint32_t> stack;
    for (const Wedge& x : wedges(zone_seed_)) in[x.f] = 1, stack.push_back(x.f);
    while (!stack.empty()) {
      const std::uint32_t f = stack.back();
      stack.pop_back();
      const Tri& t = mesh_.triangles[f];
      for (int k = 0; k < 3; ++k) {
        if (auto it = curve_edges_.find(edge_key(t[k], t[(k + 1) % 3])); it != curve_edges_.end() && it->second < zone_curves_)
          continue;
        if (const Wedge* w = wedge_from(t[(k + 1) % 3], t[k]); w && !in[w->f]) in[w->f] = 1, stack.push_back(w->f);
      }
    }
    return in;
  }

  std::size_t faces_in(const std::vector<std::uint32_t>& face_region, std::uint32_t r) const {
    return std::size_t(std::count(face_region.begin(), face_region.end(), r));
  }
  std::uint32_t control(std::size_t i) const { return control_[i]; }

  /// Faces flooded across the edges that are not on a curve; per region the
  /// sorted ids of the curves on its boundary.
  void regions(std::vector<std::uint32_t>& face_region, std::vector<std::vector<std::uint32_t>>& region_curves) const {
    const std::size_t nf = mesh_.triangles.size();
    face_region.assign(nf, kNone);
    region_curves.clear();
    for (std::uint32_t seed = 0; seed < nf; ++seed) {
      if (face_region[seed] != kNone) continue;
      const std::uint32_t r = std::uint32_t(region_curves.size());
      std::vector<std::uint32_t> stack{seed}, curves;
      face_region[seed] = r;
      while (!stack.empty()) {
        const std::uint32_t f = stack.back();
        stack.pop_back();
        const Tri& t = mesh_.triangles[f];
        for (int k = 0; k < 3; ++k) {
          if (auto it = curve_edges_.find(edge_key(t[k], t[(k + 1) % 3])); it != curve_edges_.end()) {
            curves.push_back(it->second);
            continue;
          }
          if (const Wedge* w = wedge_from(t[(k + 1) % 3], t[k]); w && face_region[w->f] == kNone)
            face_region[w->f] = r, stack.push_back(w->f);
        }
      }
      std::sort(curves.begin(), curves.end());
      curves.erase(std::unique(curves.begin(), curves.end()), curves.end());
      region_curves.push_back(std::move(curves));
    }
  }

  /// The paths traced next follow `points` (the other mesh's path, mapped
  /// into this mesh's frame): a step onto a vertex at distance d from the
  /// nearest of them costs 1 + weight (d / h)^2 times more, at most
  /// 1 + 16 weight (d >= 4 h: also every vertex added after the call). Where
  /// the two surfaces lie apart everywhere near the path, every step costs
  /// the cap and the shortest path is the unguided one. Empty points: no
  /// guide. O(points * vertices near them) (tracer.cpp).
  void set_guide(const std::vector<Vec3>& points, double h, double weight);

  /// The bounding-box diagonal.
  double size() const { return std::max(bounding_diagonal(mesh_), 1e-300); }

  Vec3 position(std::uint32_t v) const { return mesh_.positions[v]; }

  double length(const std::vector<std::uint32_t>& path) const {
    double l = 0;
    for (std::size_t k = 0; k + 1 < path.size(); ++k) l += distance(mesh_.positions[path[k]], mesh_.positions[path[k + 1]]);
    return l;
  }

 private:
  struct PairHash {
    std::size_t operator()(const std::pair<std::uint32_t, std::uint32_t>& p) const {
      return std::hash<std::uint64_t>()((std::uint64_t(p.first) << 32) | p.second);
    }
  };
  Mesh& mesh_;
  std::vector<std::uint32_t> control_;
  std::vector<std::vector<std::uint32_t>> paths_;  // per curve: its vertices, i to j
  std::vector<std::uint32_t> wedge_at_;  // per vertex: its range in wedges_ (CSR)
  std::vector<Wedge> wedges_;
  std::vector<std::uint8_t> blocked_;
  // Next to a curve: a path there costs kNearCost times its length, so curves
  // keep a vertex between them where they can, leaving room for later ones.
  std::vector<std::uint8_t> near_;
  // Per vertex the guide's cost factor (set_guide; empty: none), and the cap.
  std::vector<float> guide_;
  float guide_cap_ = 1;
  double step_factor(std::uint32_t v) const {
    const double g = guide_.empty() ? 1.0 : v < guide_.size() ? guide_[v] : guide_cap_;
    return (near_[v] ? kNearCost : 1.0) * g;
  }
  std::vector<std::uint8_t> in_ring_;  // in the one-ring of a control point
  std::vector<std::vector<std::uint32_t>> ring_;   // per control point
  std::vector<std::vector<std::uint32_t>> order_;  // per control point: curve ids, CCW
  std::unordered_map<std::pair<std::uint32_t, std::uint32_t>, std::size_t, PairHash> departure_pos_;  // (point, curve)
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> departure_vertex_;             // (point, curve)
  std::unordered_map<EdgeKey, std::uint32_t> curve_edges_;
  std::uint32_t zone_seed_ = kNone;  // kNone: the whole mesh
  std::size_t zone_curves_ = 0;
};

/// Traces the curve from control point i to j on both meshes (morph/layout.cpp):
/// the source's shortest admissible path first, the sectors it takes at i and
/// j then required on the destination; entering j after curve *end_after when
/// set. Pinched edges are split where there is no room (3 rounds; with
/// `targeted`, first only those a path would cross). Returns
/// whether the curve was added to both tracers and `out.curves`.
bool trace_curve(Tracer& ts, Tracer& td, TracedLayout& out, std::uint32_t i, std::uint32_t j,
                 std::optional<std::uint32_t> end_after, bool ring_fallback, bool targeted);
/// Steiner points (Kraevoy and Sheffer 2004) in faces of a traced layout:
/// non-triangles (with `split_non_triangles`), faces over a size cap, then
/// the faces `split_faces` names (by their sorted curve ids), each split by a
/// new control point joined to its corners on both meshes (a face named with
/// no interior vertex has its inner edges split instead, the first time). Returns the faces
/// added (a k-cornered face becomes k). `targeted`: as in trace_curve.
Result<std::size_t> add_steiner_points(Tracer& ts, Tracer& td, TracedLayout& out,
                                       const std::vector<std::vector<std::uint32_t>>& split_faces,
                                       bool split_non_triangles, bool targeted);

/// The faces between the curves on both meshes, matched by the curves around
/// them: `patches` triangles (three curves each) with the same ids.
Status cut_into_patches(const Tracer& ts, const Tracer& td, std::size_t patches, TracedLayout& out);

}  // namespace rtm::morph_detail

// Consistent patch layouts for the morph bake (issue 16): Praun, Sweldens and
// Schröder, "Consistent Mesh Parameterizations" (SIGGRAPH 2001), §3. The
// curves between matched control points are traced in the same order on both
// meshes, each a shortest edge path that touches no curve traced before it
// (vertex-disjoint, so it crosses none) and leaves and enters its control
// points between the same two curves on both meshes. First a spanning tree
// (shortest first, Kruskal), then the remaining pairs, shortest first, until
// the layout is a triangulation (3K - 6 curves on a closed genus-0 mesh).
// Both meshes then hold the same embedded graph, and the faces it cuts them
// into are disk charts with the same ids and neighbours by construction.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <queue>
#include <span>
#include <unordered_map>

#include "morph_internal.h"
#include "rt_mesh/core/topology.h"

namespace rtm::morph_detail {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNearCost = 8.0;
constexpr std::size_t kSplitFaces = 50000;  // a cap; charts whose weights fail are split on demand
constexpr int kMaxSteiner = 48;

/// Splits every edge of `keys` at its midpoint: each face (u, v, w) on it
/// becomes (u, m, w) and (m, v, w). Returns the vertices added. O(F + keys).
std::size_t split_edges(Mesh& mesh, std::vector<EdgeKey> keys) {
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  if (keys.empty()) return 0;
  std::unordered_map<EdgeKey, std::vector<std::uint32_t>> on;  // key -> the faces holding it
  for (const EdgeKey k : keys) on[k];
  for (std::uint32_t f = 0; f < mesh.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k)
      if (auto it = on.find(edge_key(mesh.triangles[f][k], mesh.triangles[f][(k + 1) % 3])); it != on.end())
        it->second.push_back(f);
  for (const EdgeKey key : keys) {
    const std::uint32_t m = std::uint32_t(mesh.positions.size());
    const Vec3 pa = mesh.positions[key_first(key)], pb = mesh.positions[key_second(key)];
    mesh.positions.push_back({(pa.x + pb.x) / 2, (pa.y + pb.y) / 2, (pa.z + pb.z) / 2});
    for (const std::uint32_t f : std::vector<std::uint32_t>(on[key])) {
      const Tri t = mesh.triangles[f];
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t u = t[k], v = t[(k + 1) % 3], w = t[(k + 2) % 3];
        if (edge_key(u, v) != key) continue;
        const auto g = std::uint32_t(mesh.triangles.size());
        mesh.triangles[f] = {u, m, w};
        mesh.triangles.push_back({m, v, w});
        // Edge (v, w) moved from f to g.
        if (auto it = on.find(edge_key(v, w)); it != on.end())
          std::replace(it->second.begin(), it->second.end(), f, g);
        break;
      }
    }
  }
  return keys.size();
}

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
  std::size_t unpinch() {
    std::vector<EdgeKey> pinched;
    for (const Tri& t : mesh_.triangles)
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t a = t[k], b = t[(k + 1) % 3];
        if (a < b && blocked_[a] && blocked_[b] && !curve_edges_.count(edge_key(a, b))) pinched.push_back(edge_key(a, b));
      }
    const std::size_t added = split_edges(mesh_, std::move(pinched));
    if (added) rebuild();
    return added;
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
    std::vector<double> dist(mesh_.positions.size(), kInf);
    std::vector<std::uint32_t> prev(mesh_.positions.size(), kNone);
    using Item = std::pair<double, std::uint32_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
    double best = kInf;
    std::uint32_t best_last = kNone;  // the vertex before vj (vi for a direct edge)
    for (std::size_t p = 0; p < ri.size(); ++p) {
      if (!start_ok[p]) continue;
      const std::uint32_t x = ri[p];
      const double d = distance(mesh_.positions[vi], mesh_.positions[x]) * (near_[x] ? kNearCost : 1.0);
      if (x == vj) {
        if (end_pos.count(vi) && d < best) best = d, best_last = vi;
        continue;
      }
      if (blocked_[x] || !(d < dist[x])) continue;
      dist[x] = d, prev[x] = vi;
      heap.push({d, x});
    }
    while (!heap.empty()) {
      const auto [d, v] = heap.top();
      heap.pop();
      if (d > dist[v] || d >= best) continue;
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
        const double nd = d + distance(mesh_.positions[v], mesh_.positions[w]) * (near_[w] ? kNearCost : 1.0);
        if (nd < dist[w]) dist[w] = nd, prev[w] = v, heap.push({nd, w});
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

  /// A new control point at free vertex v (a Steiner point of the layout),
  /// its ring refined to at least `valence` first. Returns its index.
  std::uint32_t add_control(std::uint32_t v, std::size_t valence) {
    // As refine_control_rings, but never through a curve's edge.
    for (int pass = 0; pass < 4; ++pass) {
      const auto r = ring(v);
      if (r.size() >= valence || r.empty()) break;
      std::vector<EdgeKey> split;
      for (std::size_t k = 0; k < r.size(); ++k)
        if (const EdgeKey e = edge_key(r[k], r[(k + 1) % r.size()]); !curve_edges_.count(e)) split.push_back(e);
      if (split.empty()) break;
      split_edges(mesh_, std::move(split));
      rebuild();
    }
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
  std::uint32_t center_of(const std::vector<std::uint32_t>& face_region, std::uint32_t r) const {
    const std::size_t n = mesh_.positions.size();
    std::vector<std::uint8_t> inside(n, 0), on_edge(n, 0);
    for (std::uint32_t f = 0; f < mesh_.triangles.size(); ++f)
      for (std::uint32_t v : mesh_.triangles[f]) (face_region[f] == r ? inside : on_edge)[v] = 1;
    std::vector<double> dist(n, kInf);
    using Item = std::pair<double, std::uint32_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
    for (std::uint32_t v = 0; v < n; ++v)
      if (inside[v] && (on_edge[v] || blocked_[v] || in_ring_[v] || near_[v])) dist[v] = 0, heap.push({0, v});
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
  /// r). Returns the vertices added.
  std::size_t split_inside(const std::vector<std::uint32_t>& face_region, std::uint32_t r) {
    std::vector<EdgeKey> inner;
    std::unordered_map<EdgeKey, int> seen;
    for (std::uint32_t f = 0; f < face_region.size(); ++f)
      if (face_region[f] == r)
        for (int k = 0; k < 3; ++k) {
          const EdgeKey e = edge_key(mesh_.triangles[f][k], mesh_.triangles[f][(k + 1) % 3]);
          if (!curve_edges_.count(e) && ++seen[e] == 2) inner.push_back(e);
        }
    const std::size_t added = split_edges(mesh_, std::move(inner));
    if (added) rebuild();
    return added;
  }

  std::size_t faces_in(const std::vector<std::uint32_t>& face_region, std::uint32_t r) const {
    return std::size_t(std::count(face_region.begin(), face_region.end(), r));
  }
  std::uint32_t control(std::size_t i) const { return control_[i]; }

  /// Faces flooded across the edges that are not on a curve; per region the
  /// sorted ids of the curves on its boundary.
  void regions(std::vector<std::uint32_t>& face_region, std::vector<std::vector<std::uint32_t>>& region_curves) const {
    const EdgeTable edges(mesh_.triangles);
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
          for (std::uint32_t side : edges.sides(edges.side_edge(f, k))) {
            const std::uint32_t g = side / 3;
            if (face_region[g] == kNone) face_region[g] = r, stack.push_back(g);
          }
        }
      }
      std::sort(curves.begin(), curves.end());
      curves.erase(std::unique(curves.begin(), curves.end()), curves.end());
      region_curves.push_back(std::move(curves));
    }
  }

  /// The bounding-box diagonal.
  double size() const {
    Vec3 lo = mesh_.positions[0], hi = lo;
    for (const Vec3& p : mesh_.positions)
      lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)},
      hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
    return std::max(distance(lo, hi), 1e-300);
  }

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
  std::vector<std::uint8_t> in_ring_;  // in the one-ring of a control point
  std::vector<std::vector<std::uint32_t>> ring_;   // per control point
  std::vector<std::vector<std::uint32_t>> order_;  // per control point: curve ids, CCW
  std::unordered_map<std::pair<std::uint32_t, std::uint32_t>, std::size_t, PairHash> departure_pos_;  // (point, curve)
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> departure_vertex_;             // (point, curve)
  std::unordered_map<EdgeKey, std::uint32_t> curve_edges_;
};

/// The faces between the curves on both meshes, matched by the curves around
/// them: `patches` triangles (three curves each) with the same ids.
Status cut_into_patches(const Tracer& ts, const Tracer& td, std::size_t patches, TracedLayout& out) {
  std::vector<std::vector<std::uint32_t>> rs, rd;
  ts.regions(out.source.face_chart, rs);
  td.regions(out.destination.face_chart, rd);
  if (rs.size() != patches || rd.size() != patches)
    return make_error("traced layout: the curves cut the meshes into " + str(rs.size()) + " and " + str(rd.size()) +
                      " regions, not " + str(patches));
  std::map<std::vector<std::uint32_t>, std::uint32_t> by_curves;
  for (std::uint32_t r = 0; r < rs.size(); ++r) {
    if (rs[r].size() != 3) return make_error("traced layout: source patch " + str(r) + " is bounded by " + str(rs[r].size()) + " curves");
    if (!by_curves.emplace(rs[r], r).second) return make_error("traced layout: two source patches have the same curves");
  }
  std::vector<std::uint32_t> d2s(rd.size(), kNone);
  for (std::uint32_t r = 0; r < rd.size(); ++r) {
    auto it = by_curves.find(rd[r]);
    if (it == by_curves.end()) return make_error("traced layout: destination patch " + str(r) + " has no source partner");
    d2s[r] = it->second;
  }
  for (std::uint32_t& f : out.destination.face_chart) f = d2s[f];
  out.source.count = out.destination.count = std::uint32_t(patches);
  out.chart_curves = rs;
  return {};
}

}  // namespace

std::size_t refine_control_rings(Mesh& mesh, const std::vector<std::uint32_t>& control, std::size_t min_valence) {
  std::size_t added = 0;
  for (std::uint32_t c : control) {
    for (int pass = 0; pass < 4; ++pass) {
      // The faces around c and its ring, CCW: face (c, r_k, r_k+1).
      std::vector<std::uint32_t> around;
      for (std::uint32_t f = 0; f < mesh.triangles.size(); ++f)
        if (std::find(mesh.triangles[f].begin(), mesh.triangles[f].end(), c) != mesh.triangles[f].end())
          around.push_back(f);
      if (around.size() >= min_valence || around.empty()) break;
      // Split every ring edge (a, b) of c at its midpoint: (c, a, b) and the
      // face across, (b, a, x), become two faces each.
      std::vector<EdgeKey> ring_edges;
      for (std::uint32_t f : around) {
        const Tri& t = mesh.triangles[f];
        const int k = int(std::find(t.begin(), t.end(), c) - t.begin());
        ring_edges.push_back(edge_key(t[(k + 1) % 3], t[(k + 2) % 3]));
      }
      added += split_edges(mesh, std::move(ring_edges));
    }
  }
  return added;
}

Result<TracedLayout> trace_layout(Mesh& source, Mesh& destination, const std::vector<std::uint32_t>& cs,
                                  const std::vector<std::uint32_t>& cd,
                                  const std::vector<std::vector<std::uint32_t>>& split_faces) {
  const std::size_t K = cs.size();
  if (K < 4 || cd.size() != K) return make_error("traced layout: needs at least 4 control pairs");
  for (const auto& [c, who] : {std::pair{&cs, "source"}, std::pair{&cd, "destination"}}) {
    std::vector<std::uint32_t> s = *c;
    std::sort(s.begin(), s.end());
    if (std::adjacent_find(s.begin(), s.end()) != s.end())
      return make_error(std::string("traced layout: two control pairs meet at one ") + who + " vertex");
  }
  for (const auto& [m, who] : {std::pair{&source, "source"}, std::pair{&destination, "destination"}}) {
    const EdgeTable edges(m->triangles);
    if (euler_characteristic(m->triangles, edges) != 2 || !boundary_loops(m->triangles, edges).empty())
      return make_error(std::string("traced layout: the ") + who +
                        " is not a closed genus-0 surface (curves for handles are not traced yet)");
  }
  Tracer ts(source, cs), td(destination, cd);
  for (std::size_t i = 0; i < K; ++i)
    if (!ts.has_ring(i) || !td.has_ring(i))
      return make_error("traced layout: control pair " + str(i) + " is not on a closed manifold vertex");
  // Candidates, shortest first: unconstrained path lengths on both meshes.
  struct Candidate {
    double length;
    std::uint32_t i, j;
  };
  std::vector<Candidate> cand;
  {
    for (std::uint32_t i = 0; i < K; ++i)
      for (std::uint32_t j = i + 1; j < K; ++j) {
        const auto ps = ts.shortest(i, j, ts.allowed(i, kNone), ts.allowed(j, kNone));
        const auto pd = td.shortest(i, j, td.allowed(i, kNone), td.allowed(j, kNone));
        if (ps.empty() || pd.empty()) continue;
        cand.push_back({ts.length(ps) / ts.size() + td.length(pd) / td.size(), i, j});
      }
  }
  // Ordered by the sum of both lengths, each relative to its mesh's size
  // (bounding-box diagonal): the meshes are not aligned yet.
  std::sort(cand.begin(), cand.end(), [](const Candidate& a, const Candidate& b) {
    return a.length < b.length || (a.length == b.length && std::pair{a.i, a.j} < std::pair{b.i, b.j});
  });
  TracedLayout out;
  std::vector<std::uint32_t> parent(K);
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  std::vector<std::uint8_t> used(cand.size(), 0);
  auto try_add = [&](std::size_t ci) {
    const Candidate& c = cand[ci];
    // Where a curve finds no room, the edges between curves are split and it
    // is traced again (Kraevoy and Sheffer's Steiner vertices, in the spirit).
    for (int round = 0; round < 3; ++round) {
      // On the source: the shortest path through any sector.
      const auto ps = ts.shortest(c.i, c.j, ts.allowed(c.i, kNone), ts.allowed(c.j, kNone));
      if (ps.empty()) {
        if (const std::size_t n = ts.unpinch(); n > 0) {
          out.refined_source += n;
          continue;
        }
        return false;
      }
      const std::uint32_t ai = ts.sector_of(c.i, ts.ring_pos(c.i, ps[1]));
      const std::uint32_t aj = ts.sector_of(c.j, ts.ring_pos(c.j, ps[ps.size() - 2]));
      // On the destination: the same sectors at both ends.
      const auto pd = td.shortest(c.i, c.j, td.allowed(c.i, ai), td.allowed(c.j, aj));
      if (pd.empty()) {
        if (const std::size_t n = td.unpinch(); n > 0) {
          out.refined_destination += n;
          continue;
        }
        return false;
      }
      const std::uint32_t id = std::uint32_t(out.curves.size());
      ts.add(id, c.i, c.j, ps, ai, aj);
      td.add(id, c.i, c.j, pd, ai, aj);
      out.curves.push_back({c.i, c.j});
      used[ci] = 1;
      return true;
    }
    return false;
  };
  // 1. A spanning tree.
  for (std::size_t ci = 0; ci < cand.size(); ++ci) {
    if (find(cand[ci].i) == find(cand[ci].j)) continue;
    if (try_add(ci)) parent[find(cand[ci].i)] = find(cand[ci].j);
  }
  if (out.curves.size() != K - 1)
    return make_error("traced layout: the control points could not be joined into a tree on both meshes");
  // 2. The remaining curves until every face is a triangle.
  const std::size_t target = 3 * K - 6;
  for (std::size_t ci = 0; ci < cand.size() && out.curves.size() < target; ++ci)
    if (!used[ci]) try_add(ci);
  // 3. Steiner points (Kraevoy and Sheffer 2004): a face of the layout that
  // is not a triangle (a diagonal found no room), or that holds more than
  // kSplitFaces faces on either mesh, gets a new control point at its centre
  // on both meshes, joined to every corner of the face. The face is a disk
  // with the same corners on both meshes, so the new curves keep the layouts
  // equal.
  std::size_t k_total = K;
  // A curve from control point i (any sector) to j, entering j after curve aj.
  auto trace_to = [&](std::uint32_t i, std::uint32_t j, std::uint32_t aj) {
    auto path = [&](const Tracer& t, std::uint32_t ai) {
      auto p = t.shortest(i, j, t.allowed(i, ai), t.allowed(j, aj));
      return p.empty() ? t.shortest(i, j, t.allowed(i, ai), t.allowed(j, aj), false) : p;
    };
    for (int round = 0; round < 3; ++round) {
      const auto ps = path(ts, kNone);
      if (ps.empty()) {
        if (const std::size_t n = ts.unpinch(); n > 0) { out.refined_source += n; continue; }
        return false;
      }
      const std::uint32_t ai = ts.sector_of(i, ts.ring_pos(i, ps[1]));
      const auto pd = path(td, ai);
      if (pd.empty()) {
        if (const std::size_t n = td.unpinch(); n > 0) { out.refined_destination += n; continue; }
        return false;
      }
      const std::uint32_t id = std::uint32_t(out.curves.size());
      ts.add(id, i, j, ps, ai, aj);
      td.add(id, i, j, pd, ai, aj);
      out.curves.push_back({i, j});
      return true;
    }
    return false;
  };
  int splits = 0;
  for (int round = 0; round < kMaxSteiner; ++round) {
    std::vector<std::uint32_t> fs, fd;
    std::vector<std::vector<std::uint32_t>> rs, rd;
    ts.regions(fs, rs);
    td.regions(fd, rd);
    std::map<std::vector<std::uint32_t>, std::uint32_t> dest_by;
    for (std::uint32_t r = 0; r < rd.size(); ++r) dest_by.emplace(rd[r], r);
    std::uint32_t pick = kNone, pick_d = kNone;
    for (std::uint32_t r = 0; r < rs.size() && pick == kNone; ++r) {
      const auto it = dest_by.find(rs[r]);
      if (it == dest_by.end() || rs.size() != rd.size()) {
        return make_error("traced layout: the curves cut the meshes differently (source face " + str(r) + ")");
      }
      if (rs[r].size() != 3 || ts.faces_in(fs, r) > kSplitFaces || td.faces_in(fd, it->second) > kSplitFaces)
        pick = r, pick_d = it->second;
    }
    // Then the faces asked for, in the order asked (so the rounds before
    // them, and the curve ids they name, are those of the earlier trace).
    for (const auto& want : split_faces) {
      if (pick != kNone) break;
      for (std::uint32_t r = 0; r < rs.size(); ++r)
        if (rs[r] == want) {
          pick = r, pick_d = dest_by.at(rs[r]);
          break;
        }
    }
    if (pick == kNone) break;
    auto sectors = ts.sectors_into(fs, pick);
    auto sectors_d = td.sectors_into(fd, pick_d);
    std::sort(sectors.begin(), sectors.end());
    std::sort(sectors_d.begin(), sectors_d.end());
    if (sectors != sectors_d || sectors.size() < 3)
      return make_error("traced layout: face " + str(pick) + " has different corners on the two meshes");
    const std::uint32_t vs = ts.center_of(fs, pick), vd = td.center_of(fd, pick_d);
    if (vs == kNone || vd == kNone) {
      // Every vertex of the face is on or next to its boundary: split the
      // face's inner edges (on the mesh that lacks room) and look again.
      const std::size_t n = vs == kNone ? ts.split_inside(fs, pick) : td.split_inside(fd, pick_d);
      (vs == kNone ? out.refined_source : out.refined_destination) += n;
      if (n == 0 || ++splits > kMaxSteiner)
        return make_error("traced layout: no room for a Steiner point in face " + str(pick));
      --round;
      continue;
    }
    const std::size_t valence = 2 * sectors.size() + 2;
    const std::uint32_t s_idx = ts.add_control(vs, valence);
    td.add_control(vd, valence);
    out.steiner_source.push_back(vs), out.steiner_destination.push_back(vd);
    ++k_total;
    for (const auto& [c, after] : sectors)
      if (!trace_to(s_idx, c, after))
        return make_error("traced layout: Steiner point " + str(s_idx) + " could not be joined to control point " + str(c));
  }
  const std::size_t target_total = 3 * k_total - 6;
  if (out.curves.size() != target_total)
    return make_error("traced layout: " + str(out.curves.size()) + " of " + str(target_total) +
                      " curves traced on both meshes (a patch has no room for its diagonal)");
  // 4. The charts: faces between the curves, matched by their curves.
  if (Status st = cut_into_patches(ts, td, 2 * k_total - 4, out); !st) return st.error();
  return out;
}

Result<TracedLayout> trace_graph(Mesh& source, Mesh& destination, const std::vector<std::uint32_t>& cs,
                                 const std::vector<std::uint32_t>& cd, const LayoutGraph& graph) {
  const std::size_t K = cs.size();
  if (cd.size() != K || graph.order.size() != K) return make_error("traced layout: control points and graph differ");
  Tracer ts(source, cs), td(destination, cd);
  for (std::size_t i = 0; i < K; ++i)
    if (!ts.has_ring(i) || !td.has_ring(i))
      return make_error("traced layout: control point " + str(i) + " is not on a closed manifold vertex");
  TracedLayout out;
  std::vector<std::uint8_t> traced(graph.curves.size(), 0);
  // The traced curve at point i that comes before `curve` in its prescribed
  // cyclic order (kNone while none is traced there).
  auto before = [&](std::uint32_t i, std::uint32_t curve) {
    const auto& ord = graph.order[i];
    const std::size_t n = ord.size(), at = std::size_t(std::find(ord.begin(), ord.end(), curve) - ord.begin());
    for (std::size_t k = 1; k < n; ++k)
      if (const std::uint32_t c = ord[(at + n - k) % n]; traced[c]) return c;
    return kNone;
  };
  for (std::uint32_t id = 0; id < graph.curves.size(); ++id) {
    const std::uint32_t i = graph.curves[id][0], j = graph.curves[id][1];
    const std::uint32_t ai = before(i, id), aj = before(j, id);
    std::vector<std::uint32_t> ps, pd;
    // The order is prescribed, so a curve that finds no room away from the
    // other control points' rings may pass through them (the sectors it
    // closes there are checked when their curves come).
    auto trace = [&](const Tracer& t) {
      auto p = t.shortest(i, j, t.allowed(i, ai), t.allowed(j, aj));
      return p.empty() ? t.shortest(i, j, t.allowed(i, ai), t.allowed(j, aj), false) : p;
    };
    for (int round = 0; round < 4; ++round) {
      ps = trace(ts);
      pd = trace(td);
      if (!ps.empty() && !pd.empty()) break;
      std::size_t added = 0;
      if (ps.empty()) {
        const std::size_t n = ts.unpinch();
        out.refined_source += n, added += n;
      }
      if (pd.empty()) {
        const std::size_t n = td.unpinch();
        out.refined_destination += n, added += n;
      }
      if (added == 0) break;
    }
    if (ps.empty() || pd.empty())
      return make_error("traced layout: curve " + str(id) + " (control points " + str(i) + " - " + str(j) +
                        ") finds no room on the " + (ps.empty() ? "source" : "destination"));
    ts.add(id, i, j, ps, ai, aj);
    td.add(id, i, j, pd, ai, aj);
    out.curves.push_back({i, j});
    traced[id] = 1;
  }
  if (Status st = cut_into_patches(ts, td, graph.faces, out); !st) return st.error();
  return out;
}

}  // namespace rtm::morph_detail

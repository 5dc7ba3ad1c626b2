// Genus-1 layouts for the morph bake (issue 16.3). A torus has no
// triangulation of its control points that shortest paths find by
// themselves: the curves must go round the handle. So both meshes are first
// cut open the same way — along a meridian M (the shortest loop that does not
// separate the surface: Erickson and Whittlesey's greedy homotopy basis from
// a few base points) and a longitude L (the shortest path from one side of M
// back to the other, crossing M once) — into a disk whose boundary reads
// M L M^-1 L^-1. A Tutte map of that disk onto the unit square gives both
// meshes periodic coordinates (u along M, v along L), and the control points
// are the vertices nearest to an nu x nv grid in them. The layout graph is
// the grid with one diagonal per cell, a triangulation of the torus, traced
// on both meshes by trace_graph (below) in its prescribed cyclic
// order: the two layouts agree by construction.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <queue>
#include <unordered_set>

#include "cuts.h"
#include "rt_mesh/bake/parameterize.h"
#include "rt_mesh/core/topology.h"

namespace rtm::morph_detail {

Graph::Graph(const Mesh& m) : nb(m.positions.size()) {
    for (const Tri& t : m.triangles)
      for (int k = 0; k < 3; ++k) nb[t[k]].push_back(t[(k + 1) % 3]), nb[t[(k + 1) % 3]].push_back(t[k]);
    for (auto& n : nb) {
      std::sort(n.begin(), n.end());
      n.erase(std::unique(n.begin(), n.end()), n.end());
    }
}

void dijkstra(const Mesh& m, const Graph& g, std::uint32_t from, const std::vector<std::uint8_t>* blocked,
              std::uint32_t allow, std::vector<double>& dist, std::vector<std::uint32_t>& prev,
              const std::vector<double>* penalty) {
  dist.assign(m.positions.size(), kInf);
  prev.assign(m.positions.size(), kNone);
  using Item = std::pair<double, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
  dist[from] = 0;
  heap.push({0, from});
  while (!heap.empty()) {
    const auto [d, v] = heap.top();
    heap.pop();
    if (d > dist[v]) continue;
    if (v == allow && v != from) continue;  // the target: no path goes on through it
    for (std::uint32_t w : g.nb[v]) {
      if (blocked && (*blocked)[w] && w != allow) continue;
      const double nd = d + distance(m.positions[v], m.positions[w]) + (penalty ? (*penalty)[w] : 0.0);
      if (nd < dist[w]) dist[w] = nd, prev[w] = v, heap.push({nd, w});
    }
  }
}

Cut cut_along(const Mesh& m, const std::unordered_set<EdgeKey>& cut) {
  const std::size_t nc = 3 * m.triangles.size();
  std::vector<std::uint32_t> parent(nc);
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  auto unite = [&](std::uint32_t a, std::uint32_t b) { parent[find(a)] = find(b); };
  const EdgeTable edges(m.triangles);
  for (std::uint32_t e = 0; e < edges.edge_count(); ++e) {
    if (cut.count(edges.key(e))) continue;
    const auto s = edges.sides(e);
    if (s.size() != 2) continue;
    const std::uint32_t f1 = s[0] / 3, k1 = s[0] % 3, f2 = s[1] / 3, k2 = s[1] % 3;
    // Side k1 of f1 runs a -> b; side k2 of f2 runs b -> a.
    unite(3 * f1 + k1, 3 * f2 + (k2 + 1) % 3);        // corner at a
    unite(3 * f1 + (k1 + 1) % 3, 3 * f2 + k2);        // corner at b
  }
  Cut out;
  std::vector<std::uint32_t> id(nc, kNone);
  out.mesh.triangles.resize(m.triangles.size());
  for (std::uint32_t f = 0; f < m.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t r = find(3 * f + std::uint32_t(k));
      if (id[r] == kNone) {
        id[r] = std::uint32_t(out.original.size());
        out.original.push_back(m.triangles[f][k]);
        out.mesh.positions.push_back(m.positions[m.triangles[f][k]]);
      }
      out.mesh.triangles[f][k] = id[r];
    }
  return out;
}

std::unordered_set<EdgeKey> cycle_edges(const std::vector<std::uint32_t>& c, bool closed) {
  std::unordered_set<EdgeKey> s;
  for (std::size_t k = 0; k + 1 < c.size() + (closed ? 1 : 0); ++k) s.insert(edge_key(c[k], c[(k + 1) % c.size()]));
  return s;
}

double cycle_length(const Mesh& m, const std::vector<std::uint32_t>& c) {
  double l = 0;
  for (std::size_t k = 0; k < c.size(); ++k) l += distance(m.positions[c[k]], m.positions[c[(k + 1) % c.size()]]);
  return l;
}

std::vector<std::uint32_t> shortest_basis_loop(const Mesh& m, const Graph& g, const EdgeTable& edges,
                                               std::uint32_t base, const std::vector<double>* penalty) {
  std::vector<double> dist;
  std::vector<std::uint32_t> prev;
  dijkstra(m, g, base, nullptr, kNone, dist, prev, penalty);
  std::unordered_set<EdgeKey> tree;
  for (std::uint32_t v = 0; v < prev.size(); ++v)
    if (prev[v] != kNone) tree.insert(edge_key(v, prev[v]));
  struct Dual {
    double length;
    std::uint32_t edge;
  };
  std::vector<Dual> dual;
  for (std::uint32_t e = 0; e < edges.edge_count(); ++e) {
    if (tree.count(edges.key(e)) || edges.sides(e).size() != 2) continue;
    const std::uint32_t a = key_first(edges.key(e)), b = key_second(edges.key(e));
    dual.push_back({dist[a] + dist[b] + distance(m.positions[a], m.positions[b]), e});
  }
  std::sort(dual.begin(), dual.end(), [](const Dual& x, const Dual& y) {
    return x.length > y.length || (x.length == y.length && x.edge < y.edge);
  });
  std::vector<std::uint32_t> parent(m.triangles.size());
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  std::vector<std::uint32_t> left;  // the basis edges, longest loop first
  for (const Dual& d : dual) {
    const auto s = edges.sides(d.edge);
    const std::uint32_t f1 = find(s[0] / 3), f2 = find(s[1] / 3);
    if (f1 == f2) left.push_back(d.edge);
    else parent[f1] = f2;
  }
  std::vector<std::uint32_t> best;
  double best_len = kInf;
  for (std::uint32_t e : left) {
    const std::uint32_t a = key_first(edges.key(e)), b = key_second(edges.key(e));
    std::vector<std::uint32_t> pa, pb;  // a, ..., base and b, ..., base
    for (std::uint32_t v = a; v != kNone; v = prev[v]) pa.push_back(v);
    for (std::uint32_t v = b; v != kNone; v = prev[v]) pb.push_back(v);
    // Cut the common stem: drop the shared tail but its first vertex.
    while (pa.size() > 1 && pb.size() > 1 && pa[pa.size() - 2] == pb[pb.size() - 2]) pa.pop_back(), pb.pop_back();
    std::vector<std::uint32_t> cyc(pa.rbegin(), pa.rend());  // lca ... a
    for (std::size_t k = 0; k + 1 < pb.size(); ++k) cyc.push_back(pb[k]);  // b ... (before lca)
    if (cyc.size() < 3) continue;
    double l = cycle_length(m, cyc);
    if (penalty)
      for (std::uint32_t v : cyc) l += (*penalty)[v];
    if (l < best_len) best_len = l, best = std::move(cyc);
  }
  return best;
}

Crossing shortest_crossing(const Cut& c, const Graph& g, const std::vector<std::uint32_t>& M,
                           const std::vector<std::vector<std::uint32_t>>& copies, const std::vector<std::uint8_t>& blocked) {
  Crossing best;
  double best_len = kInf;
  const std::size_t step = std::max<std::size_t>(1, M.size() / 16);
  for (std::size_t k = 0; k < M.size(); k += step) {
    const auto& cp = copies[M[k]];
    if (cp.size() != 2) continue;
    std::vector<double> dist;
    std::vector<std::uint32_t> prev;
    dijkstra(c.mesh, g, cp[0], &blocked, cp[1], dist, prev);
    if (!(dist[cp[1]] < best_len)) continue;
    std::vector<std::uint32_t> path;
    for (std::uint32_t v = cp[1]; v != kNone; v = prev[v]) path.push_back(v);
    if (path.size() < 3) continue;
    best_len = dist[cp[1]], best.path = std::move(path), best.at = k;
  }
  return best;
}

std::vector<std::uint32_t> far_apart_bases(const Mesh& m, const Graph& g, std::uint32_t first, int count,
                                           const std::vector<double>* penalty) {
  std::vector<std::uint32_t> bases{first};
  std::vector<double> nearest(m.positions.size(), kInf), dist;
  std::vector<std::uint32_t> prev;
  for (int k = 1; k < count; ++k) {
    dijkstra(m, g, bases.back(), nullptr, kNone, dist, prev);
    for (std::size_t v = 0; v < dist.size(); ++v) nearest[v] = std::min(nearest[v], dist[v]);
    std::uint32_t far = kNone;
    for (std::uint32_t v = 0; v < nearest.size(); ++v)
      if ((!penalty || (*penalty)[v] == 0) && nearest[v] < kInf && (far == kNone || nearest[v] > nearest[far])) far = v;
    if (far == kNone || !(nearest[far] > 0)) break;
    bases.push_back(far);
  }
  return bases;
}


LayoutGraph torus_grid_graph(std::uint32_t nu, std::uint32_t nv) {
  LayoutGraph g;
  const std::uint32_t K = nu * nv;
  auto node = [&](std::uint32_t a, std::uint32_t b) { return (b % nv) * nu + a % nu; };
  std::vector<std::uint32_t> h(K), v(K), d(K);
  for (std::uint32_t b = 0; b < nv; ++b)
    for (std::uint32_t a = 0; a < nu; ++a) h[node(a, b)] = std::uint32_t(g.curves.size()), g.curves.push_back({node(a, b), node(a + 1, b)});
  for (std::uint32_t b = 0; b < nv; ++b)
    for (std::uint32_t a = 0; a < nu; ++a) v[node(a, b)] = std::uint32_t(g.curves.size()), g.curves.push_back({node(a, b), node(a, b + 1)});
  for (std::uint32_t b = 0; b < nv; ++b)
    for (std::uint32_t a = 0; a < nu; ++a) d[node(a, b)] = std::uint32_t(g.curves.size()), g.curves.push_back({node(a, b), node(a + 1, b + 1)});
  g.order.resize(K);
  for (std::uint32_t b = 0; b < nv; ++b)
    for (std::uint32_t a = 0; a < nu; ++a) {
      // Counter-clockwise in (u, v): +u, the diagonal out, +v, -u, the diagonal in, -v.
      g.order[node(a, b)] = {h[node(a, b)], d[node(a, b)], v[node(a, b)], h[node(a + nu - 1, b)],
                             d[node(a + nu - 1, b + nv - 1)], v[node(a, b + nv - 1)]};
    }
  g.faces = 2 * K;
  return g;
}

Result<std::vector<std::uint32_t>> torus_grid_points(const Mesh& m, std::uint32_t nu, std::uint32_t nv) {
  const EdgeTable edges(m.triangles);
  if (euler_characteristic(m.triangles, edges) != 0 || !boundary_loops(m.triangles, edges).empty())
    return make_error("not a closed genus-1 surface");
  const Graph g(m);
  // 1. The meridian: the shortest basis loop over a few far-apart bases.
  const std::vector<std::uint32_t> bases = far_apart_bases(m, g, 0, 9);
  std::vector<std::uint32_t> M;
  double m_len = kInf;
  for (std::uint32_t b : bases) {
    auto c = shortest_basis_loop(m, g, edges, b);
    if (!c.empty()) {
      if (const double l = cycle_length(m, c); l < m_len) m_len = l, M = std::move(c);
    }
  }
  if (M.empty()) return make_error("no loop around the handle found");
  // 2. The longitude: cut along M (a cylinder), the shortest path between the
  // two copies of a point of M through the inside.
  const auto m_edges = cycle_edges(M, true);
  const Cut cyl = cut_along(m, m_edges);
  {
    const EdgeTable ce(cyl.mesh.triangles);
    if (boundary_loops(cyl.mesh.triangles, ce).size() != 2)
      return make_error("the loop around the handle does not cut it open into a cylinder");
  }
  std::vector<std::uint8_t> on_cut(cyl.mesh.positions.size(), 0);
  std::vector<std::vector<std::uint32_t>> copies(m.positions.size());
  for (std::uint32_t v = 0; v < cyl.original.size(); ++v) copies[cyl.original[v]].push_back(v);
  for (std::uint32_t v : M)
    for (std::uint32_t c : copies[v]) on_cut[c] = 1;
  const Graph cg(cyl.mesh);
  const Crossing x = shortest_crossing(cyl, cg, M, copies, on_cut);
  std::vector<std::uint32_t> L;
  for (std::size_t k = 0; k + 1 < x.path.size(); ++k) L.push_back(cyl.original[x.path[x.path.size() - 2 - k]]);
  const std::uint32_t p = L.empty() ? kNone : M[x.at];
  if (L.empty()) return make_error("no loop along the handle found");
  // L runs once round from p (stored once, at its end).
  // 3. Cut along both: a disk with boundary M L M^-1 L^-1, onto the square.
  auto both = m_edges;
  for (const EdgeKey e : cycle_edges(L, true)) both.insert(e);
  const Cut disk = cut_along(m, both);
  const EdgeTable de(disk.mesh.triangles);
  const auto loops = boundary_loops(disk.mesh.triangles, de);
  if (loops.size() != 1 || euler_characteristic(disk.mesh.triangles, de) != 1)
    return make_error("the two loops do not cut the surface open into a disk");
  const auto& loop = loops[0];
  std::vector<std::size_t> corner;
  for (std::size_t i = 0; i < loop.size(); ++i)
    if (disk.original[loop[i]] == p) corner.push_back(i);
  if (corner.size() != 4) return make_error("the two loops do not cross once");
  std::vector<std::uint8_t> on_m(m.positions.size(), 0);
  for (std::uint32_t v : M) on_m[v] = 1;
  // Start at a corner whose side (towards the next corner) runs along M.
  std::size_t first = 0;
  while (first < 4 && !on_m[disk.original[loop[(corner[first] + 1) % loop.size()]]]) ++first;
  if (first == 4) return make_error("the cut disk has no side along the meridian");
  std::vector<Vec2> at(loop.size());
  const Vec2 square[5] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0, 0}};
  for (std::size_t s = 0; s < 4; ++s) {
    const std::size_t from = corner[(first + s) % 4], to = corner[(first + s + 1) % 4];
    const std::size_t n = (to + loop.size() - from) % loop.size();
    std::vector<double> run{0};
    for (std::size_t k = 0; k < n; ++k)
      run.push_back(run.back() + distance(disk.mesh.positions[loop[(from + k) % loop.size()]],
                                          disk.mesh.positions[loop[(from + k + 1) % loop.size()]]));
    for (std::size_t k = 0; k < n; ++k) {
      const double f = run.back() > 0 ? run[k] / run.back() : double(k) / double(n);
      at[(from + k) % loop.size()] = {square[s].x + f * (square[s + 1].x - square[s].x),
                                      square[s].y + f * (square[s + 1].y - square[s].y)};
    }
  }
  auto map = tutte_disk_fixed(disk.mesh, loop, at, EdgeWeighting::uniform);
  if (!map) return map.error();
  // Orientation: the map keeps the mesh's if its faces are counter-clockwise
  // in (u, v); else v is mirrored, so the grid's cyclic orders hold.
  double area = 0;
  for (const Tri& t : disk.mesh.triangles) {
    const Vec2 a = map->uv[t[0]], b = map->uv[t[1]], c = map->uv[t[2]];
    area += (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
  }
  if (area < 0)
    for (Vec2& q : map->uv) q.y = 1.0 - q.y;
  // 4. The grid: per node the vertex nearest in periodic (u, v).
  std::vector<std::uint32_t> control(std::size_t(nu) * nv, kNone);
  for (std::uint32_t b = 0; b < nv; ++b)
    for (std::uint32_t a = 0; a < nu; ++a) {
      const double tu = double(a) / nu, tv = double(b) / nv;
      double bd = kInf;
      for (std::uint32_t v = 0; v < map->uv.size(); ++v) {
        const double du = std::remainder(map->uv[v].x - tu, 1.0), dv = std::remainder(map->uv[v].y - tv, 1.0);
        if (const double d = du * du + dv * dv; d < bd) bd = d, control[b * nu + a] = disk.original[v];
      }
    }
  std::vector<std::uint32_t> sorted = control;
  std::sort(sorted.begin(), sorted.end());
  if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end())
    return make_error("too coarse for a " + str(nu) + " x " + str(nv) + " grid of control points");
  return control;
}

Result<TracedLayout> trace_graph(Mesh& source, Mesh& destination, const std::vector<std::uint32_t>& cs,
                                 const std::vector<std::uint32_t>& cd, const LayoutGraph& graph,
                                 const std::vector<std::vector<std::uint32_t>>* given_source,
                                 const std::vector<std::vector<std::uint32_t>>* given_destination,
                                 const std::vector<std::vector<std::uint32_t>>& split_faces) {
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
    auto given = [&](const std::vector<std::vector<std::uint32_t>>* g) -> const std::vector<std::uint32_t>* {
      return g && id < g->size() && !(*g)[id].empty() ? &(*g)[id] : nullptr;
    };
    const auto *gs = given(given_source), *gd = given(given_destination);
    // A given path must leave and enter in its sectors.
    auto fits = [&](const Tracer& t, const std::vector<std::uint32_t>& p) {
      return p.size() >= 2 && t.allowed(i, ai)[t.ring_pos(i, p[1])] && t.allowed(j, aj)[t.ring_pos(j, p[p.size() - 2])];
    };
    if (gs && !fits(ts, *gs)) return make_error("traced layout: given curve " + str(id) + " breaks the cyclic order on the source");
    if (gd && !fits(td, *gd)) return make_error("traced layout: given curve " + str(id) + " breaks the cyclic order on the destination");
    // No room: first split only the pinched edges a path would cross, then
    // (when that finds none) every pinched edge on the mesh.
    for (int round = 0; round < 10; ++round) {
      ps = gs ? *gs : trace(ts);
      pd = gd ? *gd : trace(td);
      if (!ps.empty() && !pd.empty()) break;
      std::size_t added = 0;
      if (ps.empty()) {
        const std::size_t n = ts.make_room(i, ai, j, aj, round, true, true);
        out.refined_source += n, added += n;
      }
      if (pd.empty()) {
        const std::size_t n = td.make_room(i, ai, j, aj, round, true, true);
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
  auto added = add_steiner_points(ts, td, out, split_faces, false, true);
  if (!added) return added.error();
  if (Status st = cut_into_patches(ts, td, graph.faces + *added, out); !st) return st.error();
  return out;
}

}  // namespace rtm::morph_detail

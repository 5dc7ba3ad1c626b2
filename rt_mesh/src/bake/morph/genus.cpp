// Layouts for genus 2 and above (issue 16.3). Both meshes are cut open the
// same way into one disk, and one template triangulation of that disk (a
// polygon whose sides are glued in pairs) is traced on both:
//  1. meridians: g disjoint loops, the shortest loop of Erickson and
//     Whittlesey's greedy homotopy basis, the mesh cut open along it and both
//     holes capped (so the next loop goes round another handle), g times;
//     the destination's are matched to the source's by position in the
//     aligned pose;
//  2. longitudes: per handle the shortest path from one side of its meridian
//     back to the other in the mesh cut along all meridians, off the other
//     cuts; its start p_i is the handle's base point;
//  3. connectors: the mesh cut along both is a sphere with g holes, each
//     bounded by M_i L_i M_i^-1 L_i^-1; the shortest path from the corner of
//     hole i after its meridian side to the corner of hole i + 1 before it,
//     i = 1 .. g - 1, joins them;
//  4. cut along all three, the mesh is a disk whose boundary has 6g - 2
//     sides, glued in the same pairs on both meshes by construction; a Tutte
//     map onto the regular polygon places the control points: the base
//     points at the corners, two points inside each side (on the cut, so
//     both copies are one vertex), a ring inside and the centre.
// The template (the polygon's sides in 3 segments, a ring of one point per
// segment end, fans to the centre) glued along the side pairs is a
// triangulation of the genus-g surface; its edges are the curves and its
// triangles the charts, traced by trace_graph in the cyclic order of the
// template. The cut graph is traced first: after it the rest is a disk.
#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <unordered_map>

#include "cuts.h"
#include "rt_mesh/bake/parameterize.h"
#include "rt_mesh/core/topology.h"

namespace rtm::morph_detail {
namespace {

constexpr std::uint32_t kSegments = 3;  // per polygon side (its ends may be one vertex)

using Loops = std::vector<std::vector<std::uint32_t>>;

/// Step 1 on one mesh: `genus` vertex-disjoint meridians (original ids).
Result<Loops> find_meridians(const Mesh& m, std::size_t genus) {
  Mesh W = m;
  std::vector<std::uint32_t> orig(m.positions.size());
  std::iota(orig.begin(), orig.end(), 0u);
  std::vector<double> penalty(m.positions.size(), 0.0);
  const double P = 1e3 * (bounding_diagonal(m) + 1.0);
  Loops out;
  for (std::size_t h = 0; h < genus; ++h) {
    const Graph g(W);
    const EdgeTable edges(W.triangles);
    std::uint32_t first = 0;
    while (first < W.positions.size() && penalty[first] > 0) ++first;
    std::vector<std::uint32_t> best;
    double best_cost = kInf;
    for (std::uint32_t b : far_apart_bases(W, g, first, 9, &penalty)) {
      auto c = shortest_basis_loop(W, g, edges, b, &penalty);
      if (c.empty()) continue;
      double cost = cycle_length(W, c);
      for (std::uint32_t v : c) cost += penalty[v];
      if (cost < best_cost) best_cost = cost, best = std::move(c);
    }
    if (best.empty() || std::any_of(best.begin(), best.end(), [&](std::uint32_t v) { return penalty[v] > 0; }))
      return make_error("handle " + str(h + 1) + ": no loop around it keeps off the loops around the others");
    std::vector<std::uint32_t> loop;
    for (std::uint32_t v : best) loop.push_back(orig[v]);
    out.push_back(std::move(loop));
    // Cut open along it and cap both holes (a fan to a penalised centre).
    Cut c = cut_along(W, cycle_edges(best, true));
    std::vector<std::uint32_t> o2(c.original.size());
    std::vector<double> p2(c.original.size());
    for (std::size_t v = 0; v < c.original.size(); ++v) o2[v] = orig[c.original[v]], p2[v] = penalty[c.original[v]];
    const EdgeTable ce(c.mesh.triangles);
    const auto loops = boundary_loops(c.mesh.triangles, ce);
    if (loops.size() != 2) return make_error("handle " + str(h + 1) + ": the loop around it does not cut it open");
    for (const auto& l : loops) {
      const auto cap = std::uint32_t(c.mesh.positions.size());
      Vec3 centre{};
      for (std::uint32_t v : l) centre = centre + c.mesh.positions[v];
      c.mesh.positions.push_back(centre * (1.0 / double(l.size())));
      o2.push_back(kNone), p2.push_back(P);
      for (std::size_t k = 0; k < l.size(); ++k) {
        const std::uint32_t a = l[k], b = l[(k + 1) % l.size()];  // the face lies left of a -> b
        c.mesh.triangles.push_back({b, a, cap});
        p2[a] = P;
      }
    }
    W = std::move(c.mesh), orig = std::move(o2), penalty = std::move(p2);
  }
  return out;
}

Vec3 centroid(const Mesh& m, const std::vector<std::uint32_t>& loop, const Similarity* pose) {
  Vec3 c{};
  for (std::uint32_t v : loop) c = c + (pose ? pose->apply(m.positions[v]) : m.positions[v]);
  return c * (1.0 / double(loop.size()));
}

/// The loop's vector area (its direction round the handle).
Vec3 turning(const Mesh& m, const std::vector<std::uint32_t>& loop, const Similarity* pose) {
  const Vec3 c = centroid(m, loop, pose);
  Vec3 n{};
  for (std::size_t k = 0; k < loop.size(); ++k) {
    auto at = [&](std::uint32_t v) { return (pose ? pose->apply(m.positions[v]) : m.positions[v]) - c; };
    n = n + cross(at(loop[k]), at(loop[(k + 1) % loop.size()]));
  }
  return n;
}

/// One mesh cut open into the disk (steps 2 to 4).
struct Disk {
  Loops meridian, longitude, connector;  // original ids; meridian[i][0] == longitude[i].back() == base[i]
  std::vector<std::uint32_t> base;
  Cut cut;
  std::vector<std::uint32_t> loop;     // the disk's boundary, faces to the left, from corner 0
  std::vector<std::size_t> corner;     // loop positions of the 6g - 2 corners
  std::vector<std::uint32_t> label;    // per side: 3 i (meridian i), 3 i + 1 (longitude), 3 i + 2 (connector)
  std::size_t refined = 0;             // vertices added (split_chords)
};

std::unordered_set<EdgeKey> edges_of(const Loops& loops, bool closed) {
  std::unordered_set<EdgeKey> s;
  for (const auto& l : loops)
    for (const EdgeKey e : cycle_edges(l, closed)) s.insert(e);
  return s;
}

/// Splits every edge that is not on the cuts but joins two of their vertices
/// (the cuts and the surface are unchanged): every corner of the cuts then
/// has a vertex inside it, and no triangle has all its corners on the cuts.
std::size_t split_chords(Mesh& m, const std::unordered_set<EdgeKey>& cut) {
  std::vector<std::uint8_t> on(m.positions.size(), 0);
  for (const EdgeKey e : cut) on[key_first(e)] = on[key_second(e)] = 1;
  std::vector<EdgeKey> chords;
  for (const Tri& t : m.triangles)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = t[k], b = t[(k + 1) % 3];
      if (a < b && on[a] && on[b] && !cut.count(edge_key(a, b))) chords.push_back(edge_key(a, b));
    }
  return split_edges(m, std::move(chords));
}

Status cut_open(Mesh& m, Loops meridian, Disk& d) {
  const std::size_t g = meridian.size();
  // 2. Longitudes, in the mesh cut along every meridian.
  auto cut_set = edges_of(meridian, true);
  {
    const Cut c1 = cut_along(m, cut_set);
    const EdgeTable ce(c1.mesh.triangles);
    if (boundary_loops(c1.mesh.triangles, ce).size() != 2 * g)
      return make_error("the loops round the handles do not cut them open");
    std::vector<std::vector<std::uint32_t>> copies(m.positions.size());
    for (std::uint32_t v = 0; v < c1.original.size(); ++v) copies[c1.original[v]].push_back(v);
    std::vector<std::uint8_t> blocked(c1.mesh.positions.size(), 0);
    for (const auto& l : meridian)
      for (std::uint32_t v : l)
        for (std::uint32_t c : copies[v]) blocked[c] = 1;
    const Graph cg(c1.mesh);
    for (std::size_t i = 0; i < g; ++i) {
      auto& M = meridian[i];
      const Crossing x = shortest_crossing(c1, cg, M, copies, blocked);
      std::vector<std::uint32_t> best = x.path;
      const std::size_t at = x.at;
      if (best.empty()) return make_error("handle " + str(i + 1) + ": no loop along it keeps off the other cuts");
      for (std::size_t k = 1; k + 1 < best.size(); ++k) blocked[best[k]] = 1;
      best.pop_back();  // the start copy: the same vertex as the end
      std::reverse(best.begin(), best.end());
      std::vector<std::uint32_t> L;
      for (std::uint32_t v : best) L.push_back(c1.original[v]);
      std::rotate(M.begin(), M.begin() + std::ptrdiff_t(at), M.end());
      d.base.push_back(M[0]);
      d.longitude.push_back(std::move(L));
    }
  }
  d.meridian = std::move(meridian);
  for (const EdgeKey e : edges_of(d.longitude, true)) cut_set.insert(e);
  d.refined += split_chords(m, cut_set);
  // 3. Connectors between the holes' corners.
  std::vector<std::int32_t> handle_of(m.positions.size(), -1);
  for (std::size_t i = 0; i < g; ++i) handle_of[d.base[i]] = std::int32_t(i);
  // Whether loop position k of a cut mesh's boundary is a corner whose side
  // runs forward along its handle's meridian.
  auto meridian_side = [&](const Cut& c, const std::vector<std::uint32_t>& loop, std::size_t k) {
    const std::int32_t h = handle_of[c.original[loop[k]]];
    return h >= 0 && c.original[loop[(k + 1) % loop.size()]] == d.meridian[std::size_t(h)][1];
  };
  {
    const Cut c2 = cut_along(m, cut_set);
    const EdgeTable ce(c2.mesh.triangles);
    const auto loops = boundary_loops(c2.mesh.triangles, ce);
    if (loops.size() != g) return make_error("the loops round and along the handles do not cut them open");
    std::vector<std::array<std::uint32_t, 2>> ends(g, {kNone, kNone});  // per handle: corner after M, corner before it
    std::vector<std::uint8_t> blocked(c2.mesh.positions.size(), 0);
    for (const auto& l : loops) {
      for (std::uint32_t v : l) blocked[v] = 1;
      // Its four corners (all the same base point), from the meridian side's.
      std::vector<std::size_t> cs;
      std::size_t first = SIZE_MAX;
      for (std::size_t k = 0; k < l.size(); ++k)
        if (handle_of[c2.original[l[k]]] >= 0) {
          if (meridian_side(c2, l, k)) first = cs.size();
          cs.push_back(k);
        }
      const std::int32_t h = cs.empty() ? -1 : handle_of[c2.original[l[cs[0]]]];
      if (first == SIZE_MAX || cs.size() != 4 ||
          std::any_of(cs.begin(), cs.end(), [&](std::size_t k) { return handle_of[c2.original[l[k]]] != h; }) ||
          ends[std::size_t(h)][0] != kNone)
        return make_error("the loops round and along a handle do not cross once");
      ends[std::size_t(h)] = {l[cs[(first + 1) % 4]], l[cs[first]]};
    }
    const Graph cg(c2.mesh);
    for (std::size_t i = 0; i + 1 < g; ++i) {
      std::vector<double> dist;
      std::vector<std::uint32_t> prev;
      const std::uint32_t from = ends[i][0], to = ends[i + 1][1];
      dijkstra(c2.mesh, cg, from, &blocked, to, dist, prev);
      if (!(dist[to] < kInf)) return make_error("no path joins handles " + str(i + 1) + " and " + str(i + 2));
      std::vector<std::uint32_t> path;
      for (std::uint32_t v = to; v != kNone; v = prev[v]) path.push_back(v);
      std::reverse(path.begin(), path.end());
      for (std::size_t k = 1; k + 1 < path.size(); ++k) blocked[path[k]] = 1;
      std::vector<std::uint32_t> C;
      for (std::uint32_t v : path) C.push_back(c2.original[v]);
      d.connector.push_back(std::move(C));
    }
  }
  for (const EdgeKey e : edges_of(d.connector, false)) cut_set.insert(e);
  d.refined += split_chords(m, cut_set);
  handle_of.resize(m.positions.size(), -1);  // the chords' midpoints
  // 4. The disk.
  d.cut = cut_along(m, cut_set);
  const EdgeTable de(d.cut.mesh.triangles);
  const auto loops = boundary_loops(d.cut.mesh.triangles, de);
  if (loops.size() != 1 || euler_characteristic(d.cut.mesh.triangles, de) != 1)
    return make_error("the cuts do not open the surface into a disk");
  std::unordered_map<EdgeKey, std::uint32_t> label_of;
  for (std::size_t i = 0; i < g; ++i) {
    for (const EdgeKey e : cycle_edges(d.meridian[i], true)) label_of[e] = std::uint32_t(3 * i);
    for (const EdgeKey e : cycle_edges(d.longitude[i], true)) label_of[e] = std::uint32_t(3 * i + 1);
    if (i + 1 < g)
      for (const EdgeKey e : cycle_edges(d.connector[i], false)) label_of[e] = std::uint32_t(3 * i + 2);
  }
  // From the corner of handle 0's meridian side.
  std::size_t start = SIZE_MAX, corners = 0;
  for (std::size_t k = 0; k < loops[0].size(); ++k)
    if (handle_of[d.cut.original[loops[0][k]]] >= 0) {
      ++corners;
      if (d.cut.original[loops[0][k]] == d.base[0] && meridian_side(d.cut, loops[0], k)) start = k;
    }
  if (start == SIZE_MAX || corners != 6 * g - 2)
    return make_error("the cut disk has " + str(corners) + " corners, not " + str(6 * g - 2));
  const std::size_t n = loops[0].size();
  for (std::size_t k = 0; k < n; ++k) d.loop.push_back(loops[0][(start + k) % n]);
  for (std::size_t k = 0; k < n; ++k)
    if (handle_of[d.cut.original[d.loop[k]]] >= 0) d.corner.push_back(k);
  for (std::size_t s = 0; s < d.corner.size(); ++s) {
    const auto it = label_of.find(edge_key(d.cut.original[d.loop[d.corner[s]]], d.cut.original[d.loop[(d.corner[s] + 1) % n]]));
    if (it == label_of.end()) return make_error("a side of the cut disk runs along no cut");
    d.label.push_back(it->second);
  }
  return {};
}

/// The template: polygon nodes (boundary b_j, ring r_j, centre) glued into
/// the quotient's control points; curves in tracing order.
struct Template {
  std::size_t sides = 0;
  std::vector<std::uint32_t> quotient;  // per polygon node: b_0.., r_0.., centre
  std::vector<std::uint32_t> partner;   // per side: the side glued to it
  std::size_t points = 0;
  LayoutGraph graph;
  std::vector<std::size_t> segment;  // per curve on the cut: the boundary segment b_j b_j+1 it was made from
};

Result<Template> make_template(const std::vector<std::uint32_t>& label, bool ring_first) {
  Template t;
  const std::size_t S = label.size(), B = S * kSegments;
  t.sides = S;
  t.partner.assign(S, kNone);
  for (std::size_t s = 0; s < S; ++s)
    for (std::size_t r = 0; r < S; ++r)
      if (r != s && label[r] == label[s]) t.partner[s] = std::uint32_t(r);
  if (std::count(t.partner.begin(), t.partner.end(), kNone)) return make_error("a cut disk side is glued to none");
  // Corners glued: side s (corners s -> s + 1) runs backwards along its partner.
  std::vector<std::uint32_t> parent(S);
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (std::size_t s = 0; s < S; ++s) {
    const std::size_t r = t.partner[s];
    parent[find(std::uint32_t(s))] = find(std::uint32_t((r + 1) % S));
    parent[find(std::uint32_t((s + 1) % S))] = find(std::uint32_t(r));
  }
  t.quotient.assign(2 * B + 1, kNone);
  std::map<std::uint32_t, std::uint32_t> corner_id;
  std::uint32_t next = 0;
  for (std::size_t s = 0; s < S; ++s) {
    const auto [it, fresh] = corner_id.emplace(find(std::uint32_t(s)), next);
    if (fresh) ++next;
    t.quotient[s * kSegments] = it->second;
  }
  for (std::size_t s = 0; s < S; ++s) {
    if (t.partner[s] < s) continue;
    const std::size_t r = t.partner[s];
    for (std::uint32_t k = 1; k < kSegments; ++k) {
      t.quotient[s * kSegments + k] = next;
      t.quotient[r * kSegments + (kSegments - k)] = next++;
    }
  }
  for (std::size_t j = 0; j <= B; ++j) t.quotient[B + j] = next++;
  t.points = next;
  const std::uint32_t centre = std::uint32_t(2 * B);
  auto b = [&](std::size_t j) { return std::uint32_t(j % B); };
  auto rr = [&](std::size_t j) { return std::uint32_t(B + j % B); };
  std::vector<Tri> tris;  // counter-clockwise in the polygon
  for (std::size_t j = 0; j < B; ++j) {
    tris.push_back({b(j), b(j + 1), rr(j + 1)});
    tris.push_back({b(j), rr(j + 1), rr(j)});
    tris.push_back({rr(j), rr(j + 1), centre});
  }
  // Curves in tracing order: the cut graph, then from the boundary inwards.
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> curve_of;
  auto add = [&](std::uint32_t x, std::uint32_t y) {
    const std::uint32_t a = t.quotient[x], c = t.quotient[y];
    if (curve_of.emplace(std::pair{std::min(a, c), std::max(a, c)}, std::uint32_t(t.graph.curves.size())).second)
      t.graph.curves.push_back({a, c});
  };
  for (std::size_t j = 0; j < B; ++j) {
    const std::size_t before = t.graph.curves.size();
    add(b(j), b(j + 1));
    if (t.graph.curves.size() > before) t.segment.push_back(j);
  }
  if (ring_first)
    for (std::size_t j = 0; j < B; ++j) add(rr(j), rr(j + 1));
  for (std::size_t j = 0; j < B; ++j) add(b(j), rr(j)), add(b(j), rr(j + 1));
  for (std::size_t j = 0; j < B; ++j) add(rr(j), rr(j + 1));
  for (std::size_t j = 0; j < B; ++j) add(rr(j), centre);
  t.graph.faces = tris.size();
  if (2 * t.graph.curves.size() != 3 * tris.size()) return make_error("the layout template is not a triangulation");
  // Cyclic orders: around a, the curve after (a, b) is (a, c) for each
  // counter-clockwise triangle (a, b, c).
  auto curve = [&](std::uint32_t x, std::uint32_t y) { return curve_of.at({std::min(x, y), std::max(x, y)}); };
  std::vector<std::map<std::uint32_t, std::uint32_t>> after(t.points);
  for (const Tri& tri : tris)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = t.quotient[tri[k]], bq = t.quotient[tri[(k + 1) % 3]], c = t.quotient[tri[(k + 2) % 3]];
      if (a == bq || a == c || bq == c) return make_error("the layout template has a degenerate triangle");
      after[a][curve(a, bq)] = curve(a, c);
    }
  t.graph.order.resize(t.points);
  for (std::uint32_t a = 0; a < t.points; ++a) {
    auto& ord = t.graph.order[a];
    std::uint32_t cur = after[a].begin()->first;
    do {
      ord.push_back(cur);
      cur = after[a].at(cur);
    } while (cur != ord[0] && ord.size() <= after[a].size());
    if (ord.size() != after[a].size()) return make_error("the layout template is not a manifold at a control point");
  }
  return t;
}

/// Step 4's placement: the control point of every template point on a mesh,
/// and the curves on the cut (its sides between them).
struct Placed {
  std::vector<std::uint32_t> control;
  std::vector<std::vector<std::uint32_t>> paths;  // per curve; empty off the cut
};
Result<Placed> place(const Disk& d, const Template& t, double ring) {
  const std::size_t S = t.sides, B = S * kSegments, n = d.loop.size();
  const Mesh& dm = d.cut.mesh;
  std::vector<Vec2> at(n);
  std::vector<Vec2> corner(S + 1);
  for (std::size_t s = 0; s <= S; ++s) {
    const double a = 2 * M_PI * double(s % S) / double(S);
    corner[s] = {std::cos(a), std::sin(a)};
  }
  std::vector<std::uint32_t> control(t.points, kNone);
  std::vector<std::uint8_t> used(dm.positions.size(), 0);
  for (std::size_t s = 0; s < S; ++s) {
    const std::size_t from = d.corner[s], to = s + 1 < S ? d.corner[s + 1] : n;
    std::vector<double> run{0};
    for (std::size_t k = from; k < to; ++k)
      run.push_back(run.back() + distance(dm.positions[d.loop[k]], dm.positions[d.loop[(k + 1) % n]]));
    for (std::size_t k = from; k < to; ++k) {
      const double f = run.back() > 0 ? run[k - from] / run.back() : double(k - from) / double(to - from);
      at[k] = {corner[s].x + f * (corner[s + 1].x - corner[s].x), corner[s].y + f * (corner[s + 1].y - corner[s].y)};
    }
    std::uint32_t& c = control[t.quotient[s * kSegments]];
    if (c != kNone && c != d.cut.original[d.loop[from]]) return make_error("the cut disk's corners are glued otherwise");
    c = d.cut.original[d.loop[from]];
    if (t.partner[s] < s) continue;  // its points were placed from its partner
    for (std::uint32_t k = 1; k < kSegments; ++k) {
      const double want = double(k) / kSegments;
      std::size_t best = SIZE_MAX;
      for (std::size_t q = from + 1; q < to; ++q)
        if (!used[d.loop[q]] && (best == SIZE_MAX || std::abs(run[q - from] / run.back() - want) <
                                                         std::abs(run[best - from] / run.back() - want)))
          best = q;
      if (best == SIZE_MAX) return make_error("a cut is too short for " + str(kSegments - 1) + " control points");
      used[d.loop[best]] = 1;
      control[t.quotient[s * kSegments + k]] = d.cut.original[d.loop[best]];
    }
  }
  auto map = tutte_disk_fixed(dm, d.loop, at, EdgeWeighting::uniform);
  if (!map) return map.error();
  double area = 0;
  for (const Tri& f : dm.triangles) {
    const Vec2 a = map->uv[f[0]], b = map->uv[f[1]], c = map->uv[f[2]];
    area += (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
  }
  if (!(area > 0)) return make_error("the cut disk maps onto the polygon inverted");
  for (std::uint32_t v : d.loop) used[v] = 1;
  for (std::size_t j = 0; j <= B; ++j) {
    Vec2 want{0, 0};
    if (j < B) {
      const std::size_t s = j / kSegments;
      const double f = double(j % kSegments) / kSegments;
      want = {ring * (corner[s].x + f * (corner[s + 1].x - corner[s].x)), ring * (corner[s].y + f * (corner[s + 1].y - corner[s].y))};
    }
    std::uint32_t best = kNone;
    double bd = kInf;
    for (std::uint32_t v = 0; v < map->uv.size(); ++v) {
      if (used[v]) continue;
      const double dx = map->uv[v].x - want.x, dy = map->uv[v].y - want.y;
      if (dx * dx + dy * dy < bd) bd = dx * dx + dy * dy, best = v;
    }
    if (best == kNone) return make_error("too few vertices inside the cut disk for the control points");
    used[best] = 1;
    control[t.quotient[B + j]] = d.cut.original[best];
  }
  // The curves on the cut: the disk's boundary between their points.
  Placed out;
  out.paths.resize(t.graph.curves.size());
  auto position = [&](std::size_t node) {  // loop position of boundary node b_node
    const std::size_t s = node / kSegments, from = d.corner[s], to = s + 1 < S ? d.corner[s + 1] : n;
    if (node % kSegments == 0) return from;
    for (std::size_t q = from + 1; q < to; ++q)
      if (d.cut.original[d.loop[q]] == control[t.quotient[node]]) return q;
    return SIZE_MAX;
  };
  for (std::size_t c = 0; c < t.segment.size(); ++c) {
    const std::size_t j = t.segment[c], a = position(j), b = (j + 1) % B == 0 ? n : position(j + 1);
    if (a == SIZE_MAX || b == SIZE_MAX || b <= a) return make_error("a cut's control points are out of order");
    for (std::size_t q = a; q <= b; ++q) out.paths[c].push_back(d.cut.original[d.loop[q % n]]);
  }
  out.control = std::move(control);
  return out;
}

}  // namespace

Result<GenusLayout> genus_layout(Mesh& source, Mesh& destination, std::size_t genus, const Similarity& pose,
                                 int variant) {
  auto ms = find_meridians(source, genus);
  if (!ms) return make_error("source: " + ms.error().message);
  auto md = find_meridians(destination, genus);
  if (!md) return make_error("destination: " + md.error().message);
  // Handles matched by their meridians' centres in the aligned pose (every
  // permutation up to genus 6, nearest first beyond), each turned the same way.
  std::vector<std::size_t> perm(genus), best_perm;
  std::iota(perm.begin(), perm.end(), 0u);
  double best = kInf;
  std::vector<double> apart(genus * genus);  // source handle i to destination handle j
  for (std::size_t i = 0; i < genus; ++i)
    for (std::size_t j = 0; j < genus; ++j)
      apart[i * genus + j] = distance(centroid(source, (*ms)[i], nullptr), centroid(destination, (*md)[j], &pose));
  auto cost = [&](const std::vector<std::size_t>& p) {
    double c = 0;
    for (std::size_t i = 0; i < genus; ++i) c += apart[i * genus + p[i]];
    return c;
  };
  if (genus <= 6) {
    do
      if (const double c = cost(perm); c < best) best = c, best_perm = perm;
    while (std::next_permutation(perm.begin(), perm.end()));
  } else {
    std::vector<std::uint8_t> taken(genus, 0);
    for (std::size_t i = 0; i < genus; ++i) {
      std::size_t pick = SIZE_MAX;
      for (std::size_t j = 0; j < genus; ++j)
        if (!taken[j] && (pick == SIZE_MAX || apart[i * genus + j] < apart[i * genus + pick])) pick = j;
      taken[pick] = 1, best_perm.push_back(pick);
    }
  }
  Loops matched;
  for (std::size_t i = 0; i < genus; ++i) {
    auto l = (*md)[best_perm[i]];
    if (dot(turning(source, (*ms)[i], nullptr), turning(destination, l, &pose)) < 0) std::reverse(l.begin(), l.end());
    matched.push_back(std::move(l));
  }
  Disk ds, dd;
  if (Status st = cut_open(source, std::move(*ms), ds); !st) return make_error("source: " + st.error().message);
  if (Status st = cut_open(destination, std::move(matched), dd); !st) return make_error("destination: " + st.error().message);
  if (ds.label != dd.label) return make_error("the two meshes are cut open differently");
  // Variants: the ring's curves before or after the ones out to the cut, the
  // ring at 0.9, 0.75, 0.6 or 0.45 of the way out.
  auto t = make_template(ds.label, variant % 2 == 0);
  if (!t) return t.error();
  const double ring = 0.9 - 0.15 * double(variant / 2 % 4);
  auto cs = place(ds, *t, ring);
  if (!cs) return make_error("source: " + cs.error().message);
  auto cd = place(dd, *t, ring);
  if (!cd) return make_error("destination: " + cd.error().message);
  GenusLayout out;
  out.source = std::move(cs->control), out.destination = std::move(cd->control);
  out.source_paths = std::move(cs->paths), out.destination_paths = std::move(cd->paths);
  out.graph = std::move(t->graph);
  out.refined = ds.refined + dd.refined;
  return out;
}

}  // namespace rtm::morph_detail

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
#include <map>
#include <numeric>
#include <optional>

#include "tracer.h"

namespace rtm::morph_detail {
namespace {

constexpr std::size_t kSplitFaces = 50000;  // a cap; charts whose weights fail are split on demand
constexpr int kMaxSteiner = 48;
constexpr int kMaxInsideSplits = 4;  // per Steiner point: each one splits every inner edge of its face

}  // namespace

bool trace_curve(Tracer& ts, Tracer& td, TracedLayout& out, std::uint32_t i, std::uint32_t j,
                 std::optional<std::uint32_t> end_after, bool ring_fallback, bool targeted) {
  // From control point i (through any sector there) to j, entering j after
  // curve *end_after, or through any sector of j when unset; the sectors the
  // source's path takes hold on the destination. `ring_fallback`: where it
  // finds no room otherwise, the path may pass through other control points'
  // rings. Where a curve finds no room, the edges between curves are split
  // and it is traced again (Kraevoy and Sheffer's Steiner vertices, in the
  // spirit).
  auto path = [&](const Tracer& t, std::uint32_t ai, std::uint32_t aj) {
    auto p = t.shortest(i, j, t.allowed(i, ai), t.allowed(j, aj));
    return p.empty() && ring_fallback ? t.shortest(i, j, t.allowed(i, ai), t.allowed(j, aj), false) : p;
  };
  for (int round = 0; round < (targeted ? 9 : 3); ++round) {
    const auto ps = path(ts, kNone, end_after.value_or(kNone));
    if (ps.empty()) {
      if (const std::size_t n = ts.make_room(i, kNone, j, end_after.value_or(kNone), round, targeted, ring_fallback);
          n > 0) {
        out.refined_source += n;
        continue;
      }
      return false;
    }
    if (out.guide) {
      // The destination's path follows the source's, mapped into its frame.
      // The pose is rigid; the residuals at the two ends (where the
      // destination's control points are) are blended in along the path by
      // arc length, so the guide starts and ends at the destination's points.
      const Similarity& pose = out.guide->to_destination;
      const Vec3 pi = pose.apply(ts.position(ps.front())), pj = pose.apply(ts.position(ps.back()));
      const Vec3 qi = td.position(td.control(i)), qj = td.position(td.control(j));
      const Vec3 ri{qi.x - pi.x, qi.y - pi.y, qi.z - pi.z}, rj{qj.x - pj.x, qj.y - pj.y, qj.z - pj.z};
      const double total = std::max(ts.length(ps), 1e-300);
      std::vector<Vec3> g;
      g.reserve(ps.size());
      double run = 0;
      for (std::size_t k = 0; k < ps.size(); ++k) {
        if (k > 0) run += distance(ts.position(ps[k - 1]), ts.position(ps[k]));
        const double f = run / total;
        const Vec3 p = pose.apply(ts.position(ps[k]));
        g.push_back({p.x + (1 - f) * ri.x + f * rj.x, p.y + (1 - f) * ri.y + f * rj.y, p.z + (1 - f) * ri.z + f * rj.z});
      }
      td.set_guide(g, out.guide->h * td.size(), out.guide->weight);
    }
    const std::uint32_t ai = ts.sector_of(i, ts.ring_pos(i, ps[1]));
    const std::uint32_t aj = end_after ? *end_after : ts.sector_of(j, ts.ring_pos(j, ps[ps.size() - 2]));
    const auto pd = path(td, ai, aj);
    if (pd.empty()) {
      if (const std::size_t n = td.make_room(i, ai, j, aj, round, targeted, ring_fallback); n > 0) {
        out.refined_destination += n;
        continue;
      }
      return false;
    }
    const std::uint32_t id = std::uint32_t(out.curves.size());
    ts.add(id, i, j, ps, ai, aj);
    td.add(id, i, j, pd, ai, aj);
    out.curves.push_back({i, j});
    return true;
  }
  return false;
}

Result<std::size_t> add_steiner_points(Tracer& ts, Tracer& td, TracedLayout& out,
                                       const std::vector<std::vector<std::uint32_t>>& split_faces,
                                       bool split_non_triangles, bool targeted) {
  // Kraevoy and Sheffer 2004: a face of the layout that is not a triangle
  // (with split_non_triangles), or that holds more than kSplitFaces faces on
  // either mesh, or that split_faces names, gets a new control point at its
  // centre on both meshes, joined to every corner of the face. The face is a
  // disk with the same corners on both meshes, so the new curves keep the
  // layouts equal.
  std::size_t added_faces = 0;
  int splits = 0;
  std::vector<std::uint8_t> used(split_faces.size(), 0);  // asked faces done
  for (int round = 0; round < kMaxSteiner; ++round) {
    std::vector<std::uint32_t> fs, fd;
    std::vector<std::vector<std::uint32_t>> rs, rd;
    ts.regions(fs, rs);
    td.regions(fd, rd);
    std::map<std::vector<std::uint32_t>, std::uint32_t> dest_by;
    for (std::uint32_t r = 0; r < rd.size(); ++r) dest_by.emplace(rd[r], r);
    if (rs.size() != rd.size() || dest_by.size() != rd.size())
      return make_error("traced layout: the curves cut the meshes differently (" + str(rs.size()) + " and " +
                        str(rd.size()) + " faces)");
    std::uint32_t pick = kNone, pick_d = kNone;
    bool asked = false;
    for (std::uint32_t r = 0; r < rs.size() && pick == kNone; ++r) {
      const auto it = dest_by.find(rs[r]);
      if (it == dest_by.end())
        return make_error("traced layout: the curves cut the meshes differently (source face " + str(r) + ")");
      if ((split_non_triangles && rs[r].size() != 3) || ts.faces_in(fs, r) > kSplitFaces ||
          td.faces_in(fd, it->second) > kSplitFaces)
        pick = r, pick_d = it->second;
    }
    // Then the faces asked for, in the order asked (so the rounds before
    // them, and the curve ids they name, are those of the earlier trace).
    std::size_t asked_at = 0;
    for (std::size_t k = 0; k < split_faces.size() && pick == kNone; ++k) {
      if (used[k]) continue;
      for (std::uint32_t r = 0; r < rs.size(); ++r)
        if (rs[r] == split_faces[k]) {
          pick = r, pick_d = dest_by.at(rs[r]), asked = true, asked_at = k;
          break;
        }
    }
    if (pick == kNone) break;
    std::uint32_t vs = ts.center_of(fs, pick), vd = td.center_of(fd, pick_d);
    if (asked) {
      used[asked_at] = 1;
      // A chart asked for with no vertex inside, off its curves' rings (a
      // strip between two curves: its map has only chords, near-cocircular
      // points): its inner edges are split first, no Steiner point; asked
      // again (a later pass), it gets one.
      if (vs == kNone || vd == kNone) {
        if (vs == kNone) out.refined_source += ts.split_inside(fs, pick);
        if (vd == kNone) out.refined_destination += td.split_inside(fd, pick_d);
        continue;
      }
    }
    auto sectors = ts.sectors_into(fs, pick);
    auto sectors_d = td.sectors_into(fd, pick_d);
    std::sort(sectors.begin(), sectors.end());
    std::sort(sectors_d.begin(), sectors_d.end());
    if (sectors != sectors_d || sectors.size() < 3)
      return make_error("traced layout: face " + str(pick) + " has different corners on the two meshes");
    // After the inner edges were split once, a vertex next to the face's
    // curves will do.
    if (vs == kNone && splits > 0) vs = ts.center_of(fs, pick, false);
    if (vd == kNone && splits > 0) vd = td.center_of(fd, pick_d, false);
    if (vs == kNone || vd == kNone) {
      // Every vertex of the face is on or next to its boundary: split the
      // face's inner edges (on the mesh that lacks room) and look again.
      const std::size_t n = vs == kNone ? ts.split_inside(fs, pick) : td.split_inside(fd, pick_d);
      (vs == kNone ? out.refined_source : out.refined_destination) += n;
      if (n == 0 || ++splits > kMaxInsideSplits)
        return make_error("traced layout: no room for a Steiner point in face " + str(pick));
      --round;
      continue;
    }
    const std::size_t valence = 2 * sectors.size() + 2;
    ts.set_zone(vs), td.set_zone(vd);
    const std::uint32_t s_idx = ts.add_control(vs, valence);
    td.add_control(vd, valence);
    out.steiner_source.push_back(vs), out.steiner_destination.push_back(vd);
    for (const auto& [c, after] : sectors)
      if (!trace_curve(ts, td, out, s_idx, c, after, true, targeted))
        return make_error("traced layout: Steiner point " + str(s_idx) + " could not be joined to control point " + str(c));
    ts.clear_zone(), td.clear_zone();
    splits = 0;
    added_faces += sectors.size() - 1;
  }
  return added_faces;
}

Result<TracedLayout> trace_layout(Mesh& source, Mesh& destination, const std::vector<std::uint32_t>& cs,
                                  const std::vector<std::uint32_t>& cd,
                                  const std::vector<std::vector<std::uint32_t>>& split_faces,
                                  const CurveGuide* guide) {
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
  out.guide = guide;
  std::vector<std::uint32_t> parent(K);
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  std::vector<std::uint8_t> used(cand.size(), 0);
  auto trace = [&](std::uint32_t i, std::uint32_t j, std::optional<std::uint32_t> end_after, bool ring_fallback) {
    return trace_curve(ts, td, out, i, j, end_after, ring_fallback, false);
  };
  auto try_add = [&](std::size_t ci) { return used[ci] = trace(cand[ci].i, cand[ci].j, std::nullopt, false); };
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
  // 3. Steiner points: faces that are not triangles (a diagonal found no
  // room), oversized ones, then those asked for.
  auto added = add_steiner_points(ts, td, out, split_faces, true, false);
  if (!added) return added.error();
  const std::size_t k_total = K + out.steiner_source.size();
  const std::size_t target_total = 3 * k_total - 6;
  if (out.curves.size() != target_total)
    return make_error("traced layout: " + str(out.curves.size()) + " of " + str(target_total) +
                      " curves traced on both meshes (a patch has no room for its diagonal)");
  // 4. The charts: faces between the curves, matched by their curves.
  if (Status st = cut_into_patches(ts, td, 2 * k_total - 4, out); !st) return st.error();
  return out;
}

}  // namespace rtm::morph_detail

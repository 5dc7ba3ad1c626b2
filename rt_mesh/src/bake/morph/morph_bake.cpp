// The morph bake (paper §V.A; bake/morph_bake.h).
//
// Bake: corresponding charts (region growing from control pairs, or curves
// traced between them in the same order on both meshes: morph/layout.cpp), corners
// matched chart by chart, each chart pair laid onto the unit disk with corners
// at common angles, weights per side (morph/sides.cpp), a mass-spring
// relaxation of the control points (a similarity applied to the destination,
// morph/align.cpp); here: vertex correspondence (corners, boundary curves by
// arc-length fraction, interior by nearest uv), invalid mappings and fade-ins,
// and the verification of both ends.
// The runtime side (threshold insertion on w_min, interpolated uv and
// weights, one regular triangulation per chart) is runtime/morph_eval.cpp.
#include "rt_mesh/bake/morph/morph_bake.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <limits>
#include <numbers>
#include <unordered_map>
#include <unordered_set>

#include "fades.h"
#include "tracer.h"
#include "rt_mesh/core/topology.h"
#include "rt_mesh/core/triangulation.h"
#include "rt_mesh/core/weights.h"
#include "rt_mesh/runtime/morph_eval.h"

namespace rtm {
namespace {

using namespace morph_detail;

constexpr double kTwoPi = 2 * std::numbers::pi;

// ---------------------------------------------------------------------------
// Nearest neighbour in the unit disk (uniform grid).

class Grid {
 public:
  Grid(std::vector<Vec2> pts, std::vector<std::uint32_t> ids) : pts_(std::move(pts)), ids_(std::move(ids)) {
    n_ = std::max(1, int(std::sqrt(double(pts_.size()) / 2.0)));
    cells_.assign(std::size_t(n_ * n_), {});
    for (std::uint32_t i = 0; i < pts_.size(); ++i) cells_[cell(pts_[i])].push_back(i);
  }
  bool empty() const { return pts_.empty(); }
  /// Id of the nearest point (ties: the smaller id).
  std::uint32_t nearest(Vec2 q) const {
    const int cx = coord(q.x), cy = coord(q.y);
    double best = std::numeric_limits<double>::infinity();
    std::uint32_t best_id = kNone;
    const double h = 2.2 / n_;
    for (int r = 0; r <= n_; ++r) {
      for (int y = cy - r; y <= cy + r; ++y)
        for (int x = cx - r; x <= cx + r; ++x) {
          if (std::max(std::abs(x - cx), std::abs(y - cy)) != r || x < 0 || y < 0 || x >= n_ || y >= n_) continue;
          for (std::uint32_t i : cells_[std::size_t(y * n_ + x)]) {
            const double d = (pts_[i].x - q.x) * (pts_[i].x - q.x) + (pts_[i].y - q.y) * (pts_[i].y - q.y);
            if (d < best || (d == best && ids_[i] < best_id)) best = d, best_id = ids_[i];
          }
        }
      if (best_id != kNone && double(r) * h > std::sqrt(best)) break;
    }
    return best_id;
  }

 private:
  int coord(double v) const { return std::clamp(int((v + 1.1) / 2.2 * n_), 0, n_ - 1); }
  std::size_t cell(Vec2 p) const { return std::size_t(coord(p.y) * n_ + coord(p.x)); }
  std::vector<Vec2> pts_;
  std::vector<std::uint32_t> ids_;
  std::vector<std::vector<std::uint32_t>> cells_;
  int n_ = 1;
};

// ---------------------------------------------------------------------------
// Assembly shared by the 3D and the 2D bake: both sides' charts are matched
// (corner_at aligned, uv and weights stored), every chart's loop is split at
// its corners into arcs, and arc_fraction is filled.

struct Mapping {
  std::vector<std::uint32_t> src_partner;   // per source vertex: destination vertex
  std::vector<std::uint8_t> src_valid;
  std::vector<std::uint32_t> dst_valid_src; // per destination vertex: its valid source, or kNone
  std::vector<std::uint32_t> dst_partner;   // per destination vertex: nearest source (fade-in start)
};

Status map_vertices(const Side& S, const Side& D, std::size_t ns, std::size_t nd, Mapping& mp) {
  mp.src_partner.assign(ns, kNone);
  mp.src_valid.assign(ns, 0);
  mp.dst_valid_src.assign(nd, kNone);
  mp.dst_partner.assign(nd, kNone);
  const std::uint32_t K = std::uint32_t(S.charts.size());
  // Corners.
  for (std::uint32_t c = 0; c < K; ++c) {
    const SideChart &a = S.charts[c], &b = D.charts[c];
    for (std::size_t k = 0; k < a.corner_at.size(); ++k) {
      const std::uint32_t s = a.global[a.loop[a.corner_at[k]]], d = b.global[b.loop[b.corner_at[k]]];
      if (mp.src_partner[s] != kNone && mp.src_partner[s] != d)
        return make_error("source vertex " + str(s) + ": a corner matched to destination vertices " +
                          str(mp.src_partner[s]) + " and " + str(d) + " by different charts");
      mp.src_partner[s] = d, mp.src_valid[s] = 1;
      mp.dst_valid_src[d] = s, mp.dst_partner[d] = s;
    }
  }
  // Boundary curves, each once (from the chart with the smaller id, or the
  // only chart on a mesh boundary): nearest by arc-length fraction.
  for (std::uint32_t c = 0; c < K; ++c) {
    const SideChart &a = S.charts[c], &b = D.charts[c];
    const std::size_t k = a.corner_at.size(), na = a.loop.size(), nb = b.loop.size();
    for (std::size_t i = 0; i < k; ++i) {
      const std::uint32_t label = a.label[a.corner_at[i]];
      if (label < c) continue;
      const std::size_t a0 = a.corner_at[i], a1 = a.corner_at[(i + 1) % k];
      const std::size_t b0 = b.corner_at[i], b1 = b.corner_at[(i + 1) % k];
      std::vector<std::uint32_t> sv, dv;
      std::vector<double> sf, df;
      for (std::size_t p = a0;; p = (p + 1) % na) {
        sv.push_back(a.global[a.loop[p]]), sf.push_back(a.arc_fraction[p]);
        if (p == a1 && sv.size() > 1) break;
      }
      for (std::size_t p = b0;; p = (p + 1) % nb) {
        dv.push_back(b.global[b.loop[p]]), df.push_back(b.arc_fraction[p]);
        if (p == b1 && dv.size() > 1) break;
      }
      sf.back() = 1.0, df.back() = 1.0;
      // Interior curve vertices of the source -> nearest destination curve vertex.
      std::vector<std::size_t> to(sv.size(), 0);
      std::size_t q = 0;
      for (std::size_t j = 1; j + 1 < sv.size(); ++j) {
        while (q + 1 < dv.size() && std::abs(df[q + 1] - sf[j]) < std::abs(df[q] - sf[j])) ++q;
        to[j] = q;
      }
      std::vector<std::size_t> best(dv.size(), SIZE_MAX);
      for (std::size_t j = 1; j + 1 < sv.size(); ++j) {
        const std::size_t t = to[j];
        mp.src_partner[sv[j]] = dv[t];
        if (t == 0 || t + 1 == dv.size()) continue;  // a corner: its source corner is nearer
        if (best[t] == SIZE_MAX || std::abs(sf[j] - df[t]) < std::abs(sf[best[t]] - df[t])) best[t] = j;
      }
      std::size_t p = 0;
      for (std::size_t t = 1; t + 1 < dv.size(); ++t) {
        if (best[t] != SIZE_MAX) {
          mp.src_valid[sv[best[t]]] = 1;
          mp.dst_valid_src[dv[t]] = sv[best[t]];
          mp.dst_partner[dv[t]] = sv[best[t]];
        } else {
          while (p + 1 < sv.size() && std::abs(sf[p + 1] - df[t]) < std::abs(sf[p] - df[t])) ++p;
          mp.dst_partner[dv[t]] = sv[p];
        }
      }
    }
  }
  // Interior vertices, per chart: nearest in the common parameter domain.
  for (std::uint32_t c = 0; c < K; ++c) {
    const SideChart &a = S.charts[c], &b = D.charts[c];
    std::vector<Vec2> dp, dall, sall;
    std::vector<std::uint32_t> di, dalli, salli;
    for (std::uint32_t l = 0; l < b.global.size(); ++l) {
      dall.push_back(uv_of(b, l)), dalli.push_back(b.global[l]);
      if (!b.on_loop[l]) dp.push_back(uv_of(b, l)), di.push_back(b.global[l]);
    }
    for (std::uint32_t l = 0; l < a.global.size(); ++l) sall.push_back(uv_of(a, l)), salli.push_back(a.global[l]);
    const Grid dgrid(dp, di), dallgrid(dall, dalli), sgrid(sall, salli);
    std::unordered_map<std::uint32_t, std::pair<double, std::uint32_t>> best;  // dst -> (distance, src)
    for (std::uint32_t l = 0; l < a.global.size(); ++l) {
      if (a.on_loop[l]) continue;
      const std::uint32_t s = a.global[l];
      const Vec2 p = uv_of(a, l);
      const std::uint32_t d = dgrid.empty() ? dallgrid.nearest(p) : dgrid.nearest(p);
      mp.src_partner[s] = d;
      if (dgrid.empty()) continue;  // no interior partner: the mapping is invalid
      const Vec2 q = uv_of(b, b.local.at(d));
      const double dd = std::hypot(p.x - q.x, p.y - q.y);
      auto it = best.find(d);
      if (it == best.end() || dd < it->second.first || (dd == it->second.first && s < it->second.second))
        best[d] = {dd, s};
    }
    for (const auto& [d, e] : best) {
      mp.src_valid[e.second] = 1;
      mp.dst_valid_src[d] = e.second;
      mp.dst_partner[d] = e.second;
    }
    for (std::uint32_t l = 0; l < b.global.size(); ++l) {
      const std::uint32_t d = b.global[l];
      if (b.on_loop[l] || mp.dst_valid_src[d] != kNone) continue;
      mp.dst_partner[d] = sgrid.nearest(uv_of(b, l));
    }
  }
  return {};
}

Result<MorphMesh> assemble(const Side& S, const Side& D, const Mesh& src, const Mesh& dst, const Similarity& align,
                           const MorphOptions& options, MorphBakeReport& report) {
  const std::size_t ns = src.positions.size(), nd = dst.positions.size();
  Mapping mp;
  if (auto s = map_vertices(S, D, ns, nd, mp); !s) return s.error();
  MorphMesh m;
  m.threshold = options.threshold;
  m.negative_weight = options.negative_weight;
  m.alignment = align;
  if (!options.aligned_end) m.end_pose = align.inverse();
  m.source_vertices = std::uint32_t(ns);
  m.source_triangles = src.triangles;
  m.destination_triangles = dst.triangles;
  m.destination_vertex.assign(nd, kNone);
  m.position0 = src.positions;
  m.position1.resize(ns);
  for (std::size_t s = 0; s < ns; ++s)
    m.position1[s] = mp.src_partner[s] != kNone ? align.apply(dst.positions[mp.src_partner[s]]) : src.positions[s];
  for (std::size_t d = 0; d < nd; ++d) {
    if (mp.dst_valid_src[d] != kNone) {
      m.destination_vertex[d] = mp.dst_valid_src[d];
    } else if (mp.dst_partner[d] != kNone) {
      m.destination_vertex[d] = std::uint32_t(m.position0.size());
      m.position0.push_back(src.positions[mp.dst_partner[d]]);
      m.position1.push_back(align.apply(dst.positions[d]));
      ++report.fade_ins;
    }
  }
  for (std::size_t s = 0; s < ns; ++s) report.invalid_mappings += mp.src_partner[s] != kNone && !mp.src_valid[s];
  const std::size_t nu = m.position0.size();
  const float inf = std::numeric_limits<float>::infinity();
  m.decide0.assign(nu, inf);
  m.decide1.assign(nu, inf);
  const double neg = options.negative_weight;
  for (std::uint32_t c = 0; c < S.charts.size(); ++c) {
    const SideChart &a = S.charts[c], &b = D.charts[c];
    // Decision values (the paper's w_min, per chart, the minimum over the
    // charts of a vertex is what decides): at an end where the vertex is
    // present, the rank of its weight in its chart, in (0, 1]; at the other
    // end the negative value. Removals and insertions therefore spread over
    // t (invalid mappings leave during the first half, fade-ins arrive
    // during the second) instead of happening at one instant.
    auto quantiles = [](const SideChart& sc) {
      std::vector<std::uint32_t> order(sc.w.size());
      for (std::uint32_t i = 0; i < order.size(); ++i) order[i] = i;
      std::sort(order.begin(), order.end(), [&](std::uint32_t x, std::uint32_t y) {
        return std::pair(sc.w[x], sc.global[x]) < std::pair(sc.w[y], sc.global[y]);
      });
      std::vector<double> q(order.size());
      for (std::size_t r = 0; r < order.size(); ++r) q[order[r]] = double(r + 1) / double(order.size());
      return q;
    };
    const std::vector<double> qa = quantiles(a), qb = quantiles(b);
    MorphChart mc;
    auto push = [&](std::uint32_t u, Vec2 p0, double w0, Vec2 p1, double w1, bool boundary, double n0, double n1) {
      if (boundary) mc.boundary.push_back(std::uint32_t(mc.vertices.size()));
      mc.vertices.push_back(u);
      mc.uv0.push_back(float(p0.x)), mc.uv0.push_back(float(p0.y));
      mc.uv1.push_back(float(p1.x)), mc.uv1.push_back(float(p1.y));
      mc.weight0.push_back(float(w0)), mc.weight1.push_back(float(w1));
      m.decide0[u] = std::min(m.decide0[u], float(n0));
      m.decide1[u] = std::min(m.decide1[u], float(n1));
    };
    // A valid vertex moves to its partner's uv and position. An invalid one
    // (it leaves before t = 1) and a fade-in (it is not there at t = 0) stay
    // at their own uv and move between the two surfaces' points there (on a
    // boundary curve, the other side's curve point at the same angle): they
    // follow the map instead of crowding onto a partner that a valid vertex
    // already stands for.
    const ChartSurface over_a(a), over_b(b);
    for (std::uint32_t l = 0; l < a.global.size(); ++l) {
      const std::uint32_t s = a.global[l], d = mp.src_partner[s];
      const auto it = d == kNone ? b.local.end() : b.local.find(d);
      if (it == b.local.end())
        return make_error("chart " + str(c) + ": source vertex " + str(s) + " has no partner in the chart");
      const std::uint32_t bl = it->second;
      const bool follow = !mp.src_valid[s];
      if (follow) m.position1[s] = align.apply(a.on_loop[l] ? over_b.on_loop(uv_of(a, l)) : over_b.at(uv_of(a, l)));
      push(s, uv_of(a, l), a.w[l], follow ? uv_of(a, l) : uv_of(b, bl), b.w[bl], a.on_loop[l], qa[l],
           mp.src_valid[s] ? qb[bl] : neg);
    }
    for (std::uint32_t l = 0; l < b.global.size(); ++l) {
      const std::uint32_t d = b.global[l];
      if (mp.dst_valid_src[d] != kNone) continue;
      const std::uint32_t p = mp.dst_partner[d];
      const auto it = p == kNone ? a.local.end() : a.local.find(p);
      if (it == a.local.end())
        return make_error("chart " + str(c) + ": destination vertex " + str(d) + " has no partner in the chart");
      m.position0[m.destination_vertex[d]] = b.on_loop[l] ? over_a.on_loop(uv_of(b, l)) : over_a.at(uv_of(b, l));
      push(m.destination_vertex[d], uv_of(b, l), a.w[it->second], uv_of(b, l), b.w[l], b.on_loop[l], neg, qb[l]);
    }
    m.charts.push_back(std::move(mc));
  }
  for (std::size_t u = 0; u < nu; ++u) {
    if (m.decide0[u] == inf) m.decide0[u] = 0;  // in no chart (an unused vertex)
    if (m.decide1[u] == inf) m.decide1[u] = 0;
  }
  if (options.schedule == MorphSchedule::geometric) schedule_fades(m);
  for (std::uint32_t v = 0; v < ns; ++v)
    if (S.corner[v]) m.corners.push_back(v);

  // Verification from the stored values: t = 0 is the source, t = 1 the
  // destination through destination_vertex.
  const TriangleComparison c0 = compare_triangles(m.source_triangles, morph_triangles(m, 0.0, nullptr, nullptr, MorphEndTriangles::regular));
  if (!c0.exact())
    return make_error("morph does not reproduce the source at t = 0: " + str(c0.missing) + " missing, " +
                      str(c0.extra) + " extra triangles");
  std::vector<Tri> dref;
  for (Tri t : m.destination_triangles) {
    for (auto& v : t) v = m.destination_vertex[v];
    dref.push_back(t);
  }
  const TriangleComparison c1 = compare_triangles(dref, morph_triangles(m, 1.0, nullptr, nullptr, MorphEndTriangles::regular));
  if (!c1.exact())
    return make_error("morph does not reproduce the destination at t = 1: " + str(c1.missing) + " missing, " +
                      str(c1.extra) + " extra triangles");
  return m;
}

/// Fills corner_at (aligned between the sides), arc_fraction, corner_fraction.

Status check_options(const MorphOptions& options) {
  if (!(options.negative_weight < options.threshold) || !(options.threshold <= 0))
    return make_error("morph options: need negative_weight < threshold <= 0");
  if (options.path_keys > kMaxMorphPathKeys)
    return make_error("morph options: path_keys " + str(options.path_keys) + " > " + str(kMaxMorphPathKeys));
  return {};
}

}  // namespace

Status check_morph_pair(const Mesh& src, const Mesh& dst) {
  for (const auto& [m, who] : {std::pair{&src, "source"}, std::pair{&dst, "destination"}})
    if (auto s = check_manifold(*m, false); !s) return make_error(std::string(who) + ": " + s.error().message);
  struct Topo {
    long long euler = 0, loops = 0, components = 0;
  };
  auto topo = [](const Mesh& m) {
    const EdgeTable edges(m.triangles);
    Topo t;
    t.euler = euler_characteristic(m.triangles, edges);
    t.loops = static_cast<long long>(boundary_loops(m.triangles, edges).size());
    // Components over the faces' vertices.
    std::vector<std::uint32_t> parent(m.positions.size());
    for (std::uint32_t v = 0; v < parent.size(); ++v) parent[v] = v;
    auto find = [&](std::uint32_t x) {
      while (parent[x] != x) x = parent[x] = parent[parent[x]];
      return x;
    };
    std::vector<std::uint8_t> used(m.positions.size(), 0);
    for (const Tri& tr : m.triangles) {
      parent[find(tr[0])] = find(tr[1]), parent[find(tr[1])] = find(tr[2]);
      used[tr[0]] = used[tr[1]] = used[tr[2]] = 1;
    }
    for (std::uint32_t v = 0; v < parent.size(); ++v) t.components += used[v] && find(v) == v;
    return t;
  };
  const Topo a = topo(src), b = topo(dst);
  // Per component: euler = 2 - 2 genus - loops; summed over the components.
  auto genus = [](const Topo& t) { return (2 * t.components - t.loops - t.euler) / 2; };
  auto desc = [&](const Topo& t) {
    return "genus " + std::to_string(genus(t)) + ", " + std::to_string(t.components) + " component(s), " +
           std::to_string(t.loops) + " boundary loop(s)";
  };
  if (a.euler != b.euler || a.loops != b.loops || a.components != b.components)
    return make_error("source (" + desc(a) + ") and destination (" + desc(b) + ") differ in topology: a morph needs "
                      "equal genus, components and boundary loops");
  return {};
}

namespace morph_detail {

std::uint32_t nearest_vertex(const Mesh& mesh, Vec3 p) {
  std::uint32_t best = 0;
  double bd = std::numeric_limits<double>::infinity();
  for (const Tri& t : mesh.triangles)
    for (std::uint32_t v : t)
      if (const double d = distance(mesh.positions[v], p); d < bd || (d == bd && v < best)) bd = d, best = v;
  return best;
}

}  // namespace morph_detail

constexpr int kChartSplits = 5;

Result<MorphMesh> morph_bake(const Mesh& source, const Mesh& destination, std::span<const MorphPair> pairs_in,
                             const MorphOptions& options, MorphBakeReport* report) {
  return morph_detail::morph_bake_posed(source, destination, pairs_in, options, report, nullptr);
}

Result<MorphMesh> morph_detail::morph_bake_posed(const Mesh& source, const Mesh& destination,
                                                 std::span<const MorphPair> pairs_in, const MorphOptions& options,
                                                 MorphBakeReport* report, const Similarity* pose_hint) {
  if (Status st = check_options(options); !st) return st.error();
  MorphBakeReport local;
  MorphBakeReport& rep = report ? (*report = {}) : local;
  if (auto s = check_morph_pair(source, destination); !s) return s.error();
  // Closed meshes with a handle: the control points and their layout come
  // from cutting both open along a meridian and a longitude
  // (morph/handles.cpp), not from pairs.
  const EdgeTable source_edges(source.triangles);
  const long long genus = (2 - euler_characteristic(source.triangles, source_edges)) / 2;
  const bool handles = genus > 0 && boundary_loops(source.triangles, source_edges).empty();
  if (handles && !pairs_in.empty())
    return make_error("morph: genus " + std::to_string(genus) + ": the control points come from the handle loops; give no pairs");
  if (handles && options.layout == MorphLayout::grown)
    return make_error("morph: genus " + std::to_string(genus) +
                      " needs the traced layout (region-grown charts do not cut a handle)");
  if (!handles && pairs_in.size() < 2) return make_error("morph: at least 2 control pairs are needed");
  std::vector<MorphPair> pairs(pairs_in.begin(), pairs_in.end());
  Side S, D;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> springs;  // control-point pairs the relaxation joins
  // The traced layout may split edges around the control points (room for
  // the curves that meet there): the morph is then between these refined
  // copies, the same surfaces with more vertices.
  Mesh src_refined, dst_refined;
  const Mesh* src_used = &source;
  const Mesh* dst_used = &destination;
  // Genus 2 and above: the template variant tried (morph/genus.cpp).
  int variant = 0;
  const Similarity pose = handles && genus > 1 ? align_pose(source, destination) : Similarity{};
  // What a traced layout starts from, the same on every pass of the chart
  // splits (so computed once per build): both meshes with the cuts and the
  // control points' rings refined, the control points and, for genus >= 1,
  // the prescribed graph and the curves given along the cuts.
  struct TraceStart {
    Mesh source, destination;
    std::vector<std::uint32_t> cs, cd;
    LayoutGraph graph;
    std::vector<std::vector<std::uint32_t>> given_s, given_d;
    std::vector<MorphPair> pairs;
    std::size_t refined = 0;
  };
  auto trace_start = [&]() -> Result<TraceStart> {
    TraceStart st;
    st.source = source, st.destination = destination;
    if (!handles) {
      st.pairs = pairs;
      for (const MorphPair& p : pairs)
        st.cs.push_back(nearest_vertex(source, p.source)), st.cd.push_back(nearest_vertex(destination, p.destination));
      const std::size_t valence = 2 * pairs.size();
      st.refined = refine_control_rings(st.source, st.cs, valence) + refine_control_rings(st.destination, st.cd, valence);
      return st;
    }
    if (genus == 1) {
      constexpr std::uint32_t nu = 3, nv = 4;  // around the meridian, along the longitude
      auto s = torus_grid_points(source, nu, nv);
      if (!s) return make_error("source: " + s.error().message);
      auto d = torus_grid_points(destination, nu, nv);
      if (!d) return make_error("destination: " + d.error().message);
      st.cs = std::move(*s), st.cd = std::move(*d), st.graph = torus_grid_graph(nu, nv);
    } else {
      auto g = genus_layout(st.source, st.destination, std::size_t(genus), pose, variant);
      if (!g) return make_error("morph: genus " + std::to_string(genus) + ": " + g.error().message);
      st.cs = std::move(g->source), st.cd = std::move(g->destination), st.graph = std::move(g->graph);
      st.refined = g->refined;
      st.given_s = std::move(g->source_paths), st.given_d = std::move(g->destination_paths);
    }
    for (std::size_t k = 0; k < st.cs.size(); ++k) st.pairs.push_back({st.source.positions[st.cs[k]], st.destination.positions[st.cd[k]]});
    // Room for twice a point's curves round it; the given curves keep their edges.
    auto edges_of = [](const std::vector<std::vector<std::uint32_t>>& paths) {
      std::unordered_set<EdgeKey> keep;
      for (const auto& p : paths)
        for (std::size_t k = 0; k + 1 < p.size(); ++k) keep.insert(edge_key(p[k], p[k + 1]));
      return keep;
    };
    const auto keep_s = edges_of(st.given_s), keep_d = edges_of(st.given_d);
    for (std::size_t k = 0; k < st.cs.size(); ++k) {
      const std::size_t v = std::max<std::size_t>(12, 2 * st.graph.order[k].size());
      st.refined += refine_ring(st.source, st.cs[k], v, [&](EdgeKey e) { return !keep_s.count(e); }) +
                    refine_ring(st.destination, st.cd[k], v, [&](EdgeKey e) { return !keep_d.count(e); });
    }
    return st;
  };
  // The destination's curves follow the source's (MorphOptions::guide_curves).
  std::optional<CurveGuide> guide;
  if (!handles && options.guide_curves) {
    guide.emplace();
    guide->to_destination = (pose_hint ? *pose_hint : align_pose(source, destination)).inverse();
  }
  auto build = [&](MorphLayout layout) -> Status {
    S = {}, D = {}, springs.clear();
    src_used = &source, dst_used = &destination;
    rep.refined_vertices = 0;
    if (layout == MorphLayout::grown) {
      if (auto s = build_side(source, pairs, true, S); !s) return s.error();
      if (auto s = build_side(destination, pairs, false, D); !s) return s.error();
      if (auto s = match_corners(S, D); !s) return s.error();
      for (std::uint32_t c = 0; c < S.charts.size(); ++c)
        if (auto s = parameterize_pair(S.charts[c], D.charts[c], c, options.parameterization); !s) return s.error();
      // chart c grew from pair c: pairs of adjacent charts
      for (std::uint32_t c = 0; c < S.charts.size(); ++c)
        for (std::uint32_t l : S.charts[c].label)
          if (l < S.charts.size() && l > c &&
              std::find(springs.begin(), springs.end(), std::pair{c, l}) == springs.end())
            springs.push_back({c, l});
      rep.layout = layout;
      return {};
    }
    // Traced: a chart whose float32 weights do not reproduce it (crowded: a
    // limb or a handle inside one chart) is split by one more Steiner point
    // and the layout traced again, up to kChartSplits times.
    auto start = trace_start();
    if (!start) return start.error();
    std::vector<std::vector<std::uint32_t>> split;
    WeightCache weights;  // the charts a split pass leaves as they were keep their weights
    for (int pass = 0;; ++pass) {
      S = {}, D = {}, springs.clear();
      src_refined = start->source, dst_refined = start->destination, pairs = start->pairs;
      src_used = &src_refined, dst_used = &dst_refined;
      auto layout_or = handles ? trace_graph(src_refined, dst_refined, start->cs, start->cd, start->graph, &start->given_s,
                                             &start->given_d, split)
                               : trace_layout(src_refined, dst_refined, start->cs, start->cd, split, guide ? &*guide : nullptr);
      if (!layout_or) return layout_or.error();
      rep.refined_vertices = start->refined + layout_or->refined_source + layout_or->refined_destination;
      rep.steiner_points = layout_or->steiner_source.size();
      for (std::size_t k = 0; k < layout_or->steiner_source.size(); ++k)
        pairs.push_back({src_refined.positions[layout_or->steiner_source[k]],
                         dst_refined.positions[layout_or->steiner_destination[k]]});
      if (auto s = build_side_from(src_refined, layout_or->source, true, S); !s) return s.error();
      if (auto s = build_side_from(dst_refined, layout_or->destination, false, D); !s) return s.error();
      if (genus > 1)
        for (Side* side : {&S, &D})
          for (SideChart& sc : side->charts) sc.even_arcs = true;
      for (const auto& c : layout_or->curves) springs.push_back({c[0], c[1]});
      if (auto s = match_corners(S, D); !s) return s.error();
      std::vector<std::uint32_t> bad;
      std::vector<PairMaps> maps(S.charts.size());
      for (std::uint32_t c = 0; c < S.charts.size(); ++c) {
        auto m = map_pair(S.charts[c], D.charts[c], c, options.parameterization);
        if (!m) return m.error();
        maps[c] = std::move(*m);
      }
      // Every chart is tried, so one more trace splits all that failed.
      std::string why;
      for (std::uint32_t c = 0; c < S.charts.size(); ++c)
        if (auto s = weigh_pair_or_uniform(S.charts[c], D.charts[c], c, maps[c], options.parameterization, &weights); !s) {
          if (bad.empty()) why = s.error().message;
          bad.push_back(c);
          if (pass >= kChartSplits) break;
        }
      if (bad.empty()) break;
      if (pass >= kChartSplits) return make_error(why);
      for (std::uint32_t c : bad) split.push_back(layout_or->chart_curves[c]);
    }
    rep.layout = layout;
    return {};
  };
  if (options.layout == MorphLayout::automatic && !handles) {
    if (Status grown = build(MorphLayout::grown); !grown) {
      if (Status traced = build(MorphLayout::traced); !traced)
        return make_error("grown charts: " + grown.error().message + "; traced curves: " + traced.error().message);
    }
  } else if (handles && genus > 1) {
    Status first;
    for (variant = 0; variant < kGenusVariants; ++variant) {
      const Status st = build(MorphLayout::traced);
      if (st) break;
      if (variant == 0) first = st;
      if (variant + 1 == kGenusVariants) return first.error();
    }
  } else if (Status st = build(handles ? MorphLayout::traced : options.layout); !st) {
    return st.error();
  }

  // Relaxation springs between control points.
  Similarity align;
  double residual = 0;
  if (options.align) {
    std::vector<Vec3> ps, pd;
    for (const MorphPair& p : pairs) ps.push_back(p.source), pd.push_back(p.destination);
    const Relaxed r = relax(ps, pd, springs);
    align = r.transform;
    residual = r.residual;
  }
  auto m = assemble(S, D, *src_used, *dst_used, align, options, rep);
  if (!m) return m.error();
  // The ends draw the inputs as given; the refined copies' extra vertices
  // (ids after the input's) exist only for 0 < t < 1.
  if (src_used->positions.size() != source.positions.size()) m->source_input_triangles = source.triangles;
  if (dst_used->positions.size() != destination.positions.size()) m->destination_input_triangles = destination.triangles;
  rep.relaxation_residual = residual;
  if (Status st = bake_morph_path(*m, options.path_keys, options.executor); !st) return st.error();
  return m;
}

Result<MorphMesh> morph_bake_2d(const Triangulation2& source, const Triangulation2& destination,
                                const MorphOptions& options, MorphBakeReport* report) {
  if (Status st = check_options(options); !st) return st.error();
  MorphBakeReport local;
  MorphBakeReport& rep = report ? (*report = {}) : local;
  Side S, D;
  Mesh ms, md;
  for (const auto& [t, side, mesh, who] : {std::tuple{&source, &S, &ms, "source"},
                                          std::tuple{&destination, &D, &md, "destination"}}) {
    auto info = analyze_triangulation(*t);
    if (!info) return make_error(std::string(who) + ": " + info.error().message);
    for (std::uint32_t v : info->boundary)
      if (std::abs(std::hypot(t->points[v].x, t->points[v].y) - 1.0) > 1e-6)
        return make_error(std::string(who) + ": boundary point " + str(v) + " is not on the unit circle");
    for (const Vec2& p : t->points) mesh->positions.push_back({p.x, p.y, 0});
    mesh->triangles = info->triangles;
    auto f32 = float32_weights(*t, WeightOptions{});
    if (!f32) return make_error(std::string(who) + ": " + f32.error().message);
    if (!f32->exact) return make_error(std::string(who) + ": not regular after rounding to float32");
    SideChart sc;
    for (std::uint32_t i = 0; i < t->points.size(); ++i) sc.global.push_back(i), sc.local[i] = i;
    sc.mesh = *mesh;
    sc.loop = info->boundary;
    sc.label.assign(sc.loop.size(), 1);  // outside
    sc.on_loop.assign(t->points.size(), 0);
    for (std::uint32_t v : sc.loop) sc.on_loop[v] = 1;
    sc.uv = std::move(f32->uv);
    sc.w = std::move(f32->weights);
    normalize_heights(sc);
    side->mesh = mesh;
    side->corner.assign(t->points.size(), 0);
    // Three corners: the boundary points nearest to the angles 0, 2pi/3, 4pi/3.
    for (int k = 0; k < 3; ++k) {
      const double target = kTwoPi * k / 3.0;
      std::uint32_t best = sc.loop[0];
      double bd = 1e9;
      for (std::uint32_t v : sc.loop) {
        double a = std::atan2(t->points[v].y, t->points[v].x);
        if (a < 0) a += kTwoPi;
        const double d = std::abs(std::remainder(a - target, kTwoPi));
        if (d < bd) bd = d, best = v;
      }
      if (side->corner[best]) return make_error(std::string(who) + ": too few boundary points for three corners");
      side->corner[best] = 1;
    }
    side->charts.push_back(std::move(sc));
  }
  // Corners in loop order, matched by their angle slot.
  for (Side* side : {&S, &D}) {
    SideChart& sc = side->charts[0];
    std::vector<std::size_t> at = corners_of(sc, *side);
    auto slot = [&](std::size_t i) {
      const Vec2 p = uv_of(sc, sc.loop[i]);
      double a = std::atan2(p.y, p.x);
      if (a < 0) a += kTwoPi;
      return int(std::lround(a / (kTwoPi / 3))) % 3;
    };
    std::rotate(at.begin(), std::find_if(at.begin(), at.end(), [&](std::size_t i) { return slot(i) == 0; }), at.end());
    sc.corner_at = at;
    const std::size_t nb = sc.loop.size(), k = at.size();
    sc.arc_fraction.assign(nb, 0.0);
    double total = 0;
    for (std::size_t i = 0; i < nb; ++i) total += loop_edge_length(sc, i);
    double run = 0;
    for (std::size_t i = 0; i < k; ++i) {
      sc.corner_fraction.push_back(run / total);
      const std::size_t s = at[i], e = at[(i + 1) % k];
      const auto f = arc_fractions(sc, s, e);
      std::size_t j = 0;
      for (std::size_t p = s;; p = (p + 1) % nb, ++j) {
        sc.arc_fraction[p] = f[j];
        run += loop_edge_length(sc, p);
        if ((p + 1) % nb == e) break;
      }
    }
  }
  // The 2D morph keeps each side's own points (no common re-layout): the
  // boundary points move along the circle between their own angles.
  return assemble(S, D, ms, md, Similarity{}, options, rep);
}

}  // namespace rtm

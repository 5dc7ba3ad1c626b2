// The bake of one mesh (paper §IV "Mesh operations using RTs"): charts, a
// Tutte parameterization per chart onto the unit disk, weights per chart, and
// verification of every chart from its float32 values as stored.
#include "rt_mesh/bake/bake.h"

#include "rt_mesh/core/topology.h"
#include "rt_mesh/core/triangulation.h"
#include "rt_mesh/runtime/executor.h"
#include "rt_mesh/runtime/verify.h"

#include <algorithm>
#include <set>
#include <map>
#include <chrono>
#include <cmath>
#include <numbers>

namespace rtm {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

/// Smallest uv triangle area over the disk's area (docs/DESIGN.md: crowding).
double crowding(const DiskMap& map, const Mesh& m) {
  double amin = std::numeric_limits<double>::infinity();
  for (const Tri& t : m.triangles) {
    const Vec2 a = map.uv[t[0]], b = map.uv[t[1]], c = map.uv[t[2]];
    amin = std::min(amin, 0.5 * std::abs((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x)));
  }
  return amin / std::numbers::pi;
}

/// Corner vertices (docs/DESIGN.md "Crack-free boundaries"). Deterministic:
/// edges in key order, loops from their smallest vertex.
std::vector<std::uint32_t> find_corners(const Mesh& mesh, const std::vector<std::uint32_t>& face_chart,
                                        const std::vector<BakedChart>& charts) {
  const std::size_t n = mesh.positions.size();
  const EdgeTable edges(mesh.triangles);
  // Boundary-type edges: between two charts, or on the mesh boundary. Label
  // each by its chart pair; a curve is a maximal chain with one label.
  std::vector<std::vector<std::pair<std::uint32_t, EdgeKey>>> vertex_edges(n);
  for (std::uint32_t e = 0; e < edges.edge_count(); ++e) {
    const auto sides = edges.sides(e);
    std::uint32_t ca = face_chart[sides[0] / 3], cb = sides.size() > 1 ? face_chart[sides[1] / 3] : UINT32_MAX;
    if (ca == cb) continue;
    if (ca > cb) std::swap(ca, cb);
    const EdgeKey label = directed_key(ca, cb);
    const std::uint32_t a = key_first(edges.key(e)), b = key_second(edges.key(e));
    vertex_edges[a].push_back({b, label});
    vertex_edges[b].push_back({a, label});
  }
  std::vector<std::uint8_t> corner(n, 0);
  for (std::uint32_t v = 0; v < n; ++v) {
    const auto& es = vertex_edges[v];
    if (!es.empty() && (es.size() != 2 || es[0].second != es[1].second)) corner[v] = 1;
  }
  auto fix_three = [&](std::span<const std::uint32_t> loop) {
    for (std::uint32_t v : evenly_spaced(loop, 3)) corner[v] = 1;
  };
  // Closed curves without a corner: fix three vertices, evenly spaced.
  std::vector<std::uint8_t> visited(n, 0);
  for (std::uint32_t v0 = 0; v0 < n; ++v0) {
    if (vertex_edges[v0].empty() || corner[v0] || visited[v0]) continue;
    std::vector<std::uint32_t> loop;
    std::uint32_t prev = UINT32_MAX, v = v0;
    bool closed = true;
    while (true) {
      loop.push_back(v);
      visited[v] = 1;
      const auto& es = vertex_edges[v];
      const std::uint32_t nxt = es[0].first != prev ? es[0].first : es[1].first;
      if (corner[nxt]) {
        closed = false;
        break;
      }
      if (nxt == v0) break;
      prev = v, v = nxt;
      if (loop.size() > n) break;
    }
    if (closed && loop.size() >= 3) fix_three(loop);
  }
  // Every boundary loop of the mesh (a hole, an open rim) keeps at least
  // three vertices, so no hole closes up at coarse levels: add evenly spaced
  // ones to loops with fewer corners.
  for (const auto& loop : boundary_loops(mesh.triangles, edges)) {
    std::size_t have = 0;
    for (std::uint32_t v : loop) have += corner[v];
    if (have < 3 && loop.size() >= 3) fix_three(loop);
  }
  // The chart graph (corners, curves between them) must have no two curves
  // between the same two corners and no curve from a corner back to itself:
  // at coarse levels every curve becomes the chord between its end corners,
  // and two such chords coincide (an edge in four faces; the charts between
  // them collapse). Uv seams make such pairs common; so does a mesh edge
  // between a curve's end corners. Each curve of such a
  // pair gets a corner at its middle (a loop: two, at its thirds); repeated
  // until none is left.
  for (int round = 0; round < 8; ++round) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::vector<std::uint32_t>>> curves;
    std::set<EdgeKey> walked;
    for (std::uint32_t v = 0; v < n; ++v) {
      if (!corner[v]) continue;
      for (const auto& [x0, label] : vertex_edges[v]) {
        if (walked.count(edge_key(v, x0))) continue;
        std::vector<std::uint32_t> chain{v};
        std::uint32_t prev = v, x = x0;
        walked.insert(edge_key(v, x));
        while (!corner[x] && chain.size() <= n) {
          chain.push_back(x);
          const auto& es = vertex_edges[x];
          const std::uint32_t nxt = es[0].first != prev ? es[0].first : es[1].first;
          prev = x, x = nxt;
          walked.insert(edge_key(prev, x));
        }
        chain.push_back(x);
        curves[{std::min(v, x), std::max(v, x)}].push_back(std::move(chain));
      }
    }
    bool added = false;
    for (const auto& [ends, list] : curves) {
      // One curve whose end corners a mesh edge off the curve joins (an
      // interior edge of some chart) is such a pair too: its chord would be
      // that edge, built by that chart as well (42400-IDGH, lod_error_test).
      const bool joined = ends.first != ends.second && edges.find(ends.first, ends.second) != UINT32_MAX;
      if (ends.first != ends.second && list.size() < 2 && !joined) continue;
      for (const auto& chain : list) {
        const std::size_t inner = chain.size() - 2;  // vertices between the end corners
        if (inner == 0) continue;
        if (ends.first == ends.second) {
          for (std::size_t k : {1 + inner / 3, 1 + (2 * inner) / 3})
            if (!corner[chain[k]]) corner[chain[k]] = 1, added = true;
        } else if (!corner[chain[1 + inner / 2]]) {
          corner[chain[1 + inner / 2]] = 1, added = true;
        }
      }
    }
    if (!added) break;
  }
  // Every chart keeps at least three boundary vertices: split its longest
  // run between corners until it has three. A curve is shared by both of its
  // charts, so the added corner is kept on both sides.
  for (const BakedChart& c : charts) {
    for (int guard = 0; guard < 3; ++guard) {
      std::vector<std::size_t> at;
      for (std::size_t i = 0; i < c.boundary.size(); ++i)
        if (corner[c.vertices[c.boundary[i]]]) at.push_back(i);
      if (at.size() >= 3) break;
      const std::size_t nb = c.boundary.size();
      std::size_t best_start = 0, best_len = nb;
      if (!at.empty()) {
        best_len = 0;
        for (std::size_t k = 0; k < at.size(); ++k) {
          const std::size_t len = (at[(k + 1) % at.size()] + nb - at[k]) % nb;
          const std::size_t l = len == 0 ? nb : len;
          if (l > best_len) best_len = l, best_start = at[k];
        }
      }
      if (at.empty()) {
        for (std::uint32_t i : evenly_spaced(c.boundary, 3)) corner[c.vertices[i]] = 1;
        break;
      }
      corner[c.vertices[c.boundary[(best_start + best_len / 2) % nb]]] = 1;
    }
  }
  std::vector<std::uint32_t> out;
  for (std::uint32_t v = 0; v < n; ++v)
    if (corner[v]) out.push_back(v);
  return out;
}

}  // namespace

Result<BakedMesh> bake_mesh(const Mesh& input, const BakeOptions& options, BakeReport* report, Executor* executor) {
  BakeReport local;
  BakeReport& rep = report ? *report : local;
  rep = {};
  if (auto s = check_manifold(input, /*allow_pinched_vertices=*/true); !s) return s.error();
  // Only referenced vertices take part (welded inputs leave the others unused).
  BakedMesh out;
  auto t0 = Clock::now();
  auto grown = grow_charts(input, options.charts);
  if (!grown) return grown.error();
  Charting charting = std::move(grown).value();
  rep.timings.charts = since(t0);

  // Charts are parameterized and weighted in waves, in parallel: a wave is
  // every chart waiting; a chart that must be split (serially, in wave
  // order) goes with its new pieces into the next wave, so the charts, their
  // ids and the errors are those of taking the charts one at a time.
  std::vector<std::uint32_t> work;
  for (std::uint32_t c = 0; c < charting.count; ++c) work.push_back(c);
  std::vector<BakedChart> charts(charting.count);
  std::size_t done = 0;
  struct Outcome {
    std::string error, split;  // a hard error; or why the chart is split
    std::uint32_t first_face = 0;
    std::size_t faces = 0;
    double margin = 0, param_seconds = 0, weight_seconds = 0;
  };
  while (!work.empty()) {
    const std::vector<std::uint32_t> wave = std::move(work);
    work.clear();
    // The faces of every chart of the wave, in one pass over the mesh.
    std::vector<std::uint32_t> slot(charting.count, UINT32_MAX);
    for (std::uint32_t i = 0; i < wave.size(); ++i) slot[wave[i]] = i;
    std::vector<std::vector<std::uint32_t>> faces(wave.size());
    for (std::uint32_t f = 0; f < input.triangles.size(); ++f)
      if (const std::uint32_t i = slot[charting.face_chart[f]]; i != UINT32_MAX) faces[i].push_back(f);
    std::vector<Outcome> outcome(wave.size());
    const auto t_wave = Clock::now();
    parallel_for(executor, wave.size(), [&](std::size_t i) {
      const std::uint32_t c = wave[i];
      Outcome& o = outcome[i];
      auto tp = Clock::now();
      ChartMesh cm = extract_faces(input, faces[i]);
      o.faces = cm.faces.size();
      o.first_face = cm.faces.empty() ? 0 : cm.faces[0];
      auto map = tutte_disk(cm.mesh, options.parameterization);
      o.param_seconds = since(tp);
      if (!map) {
        o.error = "chart " + std::to_string(c) + ": " + map.error().message;
        return;
      }
      if (crowding(*map, cm.mesh) < options.crowding_limit && cm.faces.size() > 1) {
        o.split = "crowded parameterization";
        return;
      }
      auto tw = Clock::now();
      Triangulation2 t{map->uv, cm.mesh.triangles};
      WeightOptions wo;
      wo.method = options.weights;
      wo.objective = options.objective;
      auto info = analyze_triangulation(t);
      if (!info) {
        o.error = "chart " + std::to_string(c) + ": parameterization is not an embedding: " + info.error().message;
        return;
      }
      wo.edge_stress = edge_stress(*map, *info);
      auto f32 = float32_weights(t, wo);
      o.weight_seconds = since(tw);
      if (!f32 || !f32->exact) {
        o.split = f32 ? "float32 weights do not verify" : f32.error().message;
        return;
      }
      BakedChart& bc = charts[c];
      bc.vertices = cm.global;
      bc.uv = std::move(f32->uv);
      bc.weights = std::move(f32->weights);
      bc.boundary = map->boundary;
      bc.method = f32->method;
      o.margin = f32->min_margin_over_float_resolution;
    }, 1);
    // The wave's wall time, shared between the two stages by their thread time.
    const double wall = since(t_wave);
    double param = 0, weight = 0;
    for (const Outcome& o : outcome) param += o.param_seconds, weight += o.weight_seconds;
    const double share = param + weight > 0 ? param / (param + weight) : 1.0;
    rep.timings.parameterization += wall * share;
    rep.timings.weights += wall * (1 - share);
    for (std::size_t i = 0; i < wave.size(); ++i) {
      const std::uint32_t c = wave[i];
      const Outcome& o = outcome[i];
      if (!o.error.empty()) return make_error(o.error);
      if (!o.split.empty()) {
        if (o.faces < 2)
          return make_error("chart " + std::to_string(c) + " (face " + std::to_string(o.first_face) + "): " + o.split +
                            ", and it cannot be split further");
        auto fresh = split_chart(input, charting, c);
        if (!fresh) return make_error("chart " + std::to_string(c) + ": " + o.split + "; " + fresh.error().message);
        charts.resize(charting.count);
        work.push_back(c);
        for (std::uint32_t f : *fresh) work.push_back(f);
        rep.splits += fresh->size();
        continue;
      }
      if (rep.margin_over_float.size() < charts.size()) rep.margin_over_float.resize(charts.size(), 0.0);
      rep.margin_over_float[c] = o.margin;
      ++done;
      if (options.progress) options.progress({"charts", done, done + work.size() + (wave.size() - i - 1)});
    }
  }
  out.face_chart = std::move(charting.face_chart);
  out.charts = std::move(charts);
  out.corners = find_corners(input, out.face_chart, out.charts);
  auto tv = Clock::now();
  const VerifyReport verified = verify_charts(out.charts, input.triangles);
  rep.timings.verification = since(tv);
  if (!verified.exact())
    return make_error("verification failed: " + std::to_string(verified.mismatched_triangles) +
                      " mismatched triangles in " + std::to_string(verified.bad_charts.size()) + " chart(s)");
  return out;
}

}  // namespace rtm

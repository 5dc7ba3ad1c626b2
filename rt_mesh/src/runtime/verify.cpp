// Verification of stored charts (runtime/verify.h).
#include "rt_mesh/runtime/verify.h"

#include <algorithm>
#include <unordered_map>

#include "rt_mesh/core/topology.h"

#include "rt_mesh/core/triangulation.h"
#include "rt_mesh/runtime/rebuilder.h"

namespace rtm {

VerifyReport verify_charts(std::span<const BakedChart> charts, std::span<const Tri> triangles,
                           std::span<const std::uint32_t> weld) {
  auto mapped = [&](Tri t) {
    if (!weld.empty())
      for (auto& v : t) v = weld[v];
    return t;
  };
  std::vector<Tri> ref;
  ref.reserve(triangles.size());
  for (const Tri& t : triangles) ref.push_back(mapped(t));
  ref = canonical_triangles(ref);
  std::vector<std::uint32_t> used(ref.size(), 0);
  VerifyReport r;
  r.charts = charts.size();
  for (std::uint32_t c = 0; c < charts.size(); ++c) {
    RegularTriangulation rt = rebuild_chart(charts[c]);
    for (Tri& t : rt.triangles) t = mapped(t);
    std::size_t extra = 0;
    for (const Tri& t : canonical_triangles(rt.triangles)) {
      auto it = std::lower_bound(ref.begin(), ref.end(), t);
      if (it == ref.end() || *it != t) {
        ++extra;
      } else {
        ++used[std::size_t(it - ref.begin())];
      }
    }
    r.mismatched_triangles += extra;
    r.hidden_vertices += rt.hidden;
    if (extra == 0 && rt.hidden == 0) {
      ++r.exact_charts;
    } else {
      r.bad_charts.push_back(c);
    }
  }
  for (std::uint32_t u : used)
    if (u != 1) r.mismatched_triangles += u == 0 ? 1 : u - 1;
  return r;
}

std::optional<std::string> chart_faces_problem(const AssetPrimitive& p) {
  const auto& charts = p.baked.charts;
  const auto& face_chart = p.baked.face_chart;
  const auto& tris = p.source.mesh.triangles;
  auto str = [](std::size_t v) { return std::to_string(v); };
  if (face_chart.size() != tris.size())
    return "face_chart has " + str(face_chart.size()) + " entries for " + str(tris.size()) + " triangles";
  std::vector<std::vector<std::uint32_t>> faces(charts.size());
  for (std::uint32_t f = 0; f < face_chart.size(); ++f) {
    if (face_chart[f] >= charts.size()) return "face_chart[" + str(f) + "] out of range";
    faces[face_chart[f]].push_back(f);
  }
  const auto& wv = p.source.weld;
  auto weld = [&](std::uint32_t v) { return v < wv.size() ? wv[v] : v; };
  for (std::size_t c = 0; c < charts.size(); ++c) {
    const BakedChart& ch = charts[c];
    const std::string W = "chart " + str(c) + ": ";
    const std::size_t nv = ch.vertices.size();
    if (faces[c].empty() || nv < 3) return W + "no faces in face_chart or fewer than 3 vertices";
    std::unordered_map<std::uint32_t, std::uint32_t> local, local_welded;
    local.reserve(nv);
    for (std::uint32_t k = 0; k < nv; ++k) {
      if (!local.emplace(ch.vertices[k], k).second)
        return W + "vertex " + str(ch.vertices[k]) + " listed twice in chart_vertices";
      local_welded.emplace(weld(ch.vertices[k]), k);
    }
    // The chart's faces in chart-local ids. Chart vertices are the bake's
    // ids: the attribute vertex of the chart's side of a seam (a face may use
    // an identical duplicate: it is found by position, one per chart), or the
    // vertex itself where the bake did not weld (an OBJ split by --repair,
    // whose copies weld again by position on load).
    std::vector<Tri> lt;
    std::vector<std::uint8_t> used(nv, 0);
    for (std::uint32_t f : faces[c]) {
      Tri l{};
      for (std::size_t e = 0; e < 3; ++e) {
        const std::uint32_t raw = tris[f][e];
        auto it = local.find(raw);
        if (it == local.end()) {
          it = local_welded.find(weld(raw));
          if (it == local_welded.end())
            return W + "face " + str(f) + " (face_chart) uses vertex " + str(weld(raw)) +
                   ", which is not a vertex of the chart";
        }
        l[e] = it->second;
        used[it->second] = 1;
      }
      if (l[0] == l[1] || l[1] == l[2] || l[0] == l[2]) return W + "face " + str(f) + " repeats a vertex";
      lt.push_back(l);
    }
    const EdgeTable edges(lt);
    for (std::uint32_t f = 0; f < lt.size(); ++f)
      for (int k = 0; k < 3; ++k) {
        const auto sides = edges.sides(edges.side_edge(f, k));
        if (std::find(sides.begin(), sides.end(), 3 * f + std::uint32_t(k)) - sides.begin() >= 2) {
          const EdgeKey key = edges.key(edges.side_edge(f, k));
          return W + "not a disk: edge (" + str(ch.vertices[key_first(key)]) + "," +
                 str(ch.vertices[key_second(key)]) + ") is in more than two of its faces";
        }
      }
    for (std::uint32_t k = 0; k < nv; ++k)
      if (!used[k]) return W + "not a disk: vertex " + str(ch.vertices[k]) + " is in none of its faces";
    // One connected piece: union of the faces' vertices.
    std::vector<std::uint32_t> parent(nv);
    for (std::uint32_t k = 0; k < nv; ++k) parent[k] = k;
    auto find = [&](std::uint32_t x) {
      while (parent[x] != x) x = parent[x] = parent[parent[x]];
      return x;
    };
    for (const Tri& t : lt) parent[find(t[0])] = find(t[1]), parent[find(t[1])] = find(t[2]);
    for (std::uint32_t k = 0; k < nv; ++k)
      if (find(k) != find(0)) return W + "not a disk: its faces (face_chart) are not connected";
    const long long euler = (long long)nv - (long long)edges.edge_count() + (long long)lt.size();
    if (euler != 1) return W + "not a disk: its faces (face_chart) have Euler characteristic " + std::to_string(euler);
    std::size_t boundary_edges = 0;
    for (std::uint32_t e = 0; e < edges.edge_count(); ++e) boundary_edges += edges.face_count(e) == 1;
    const std::size_t nb = ch.boundary.size();
    bool matches = nb == boundary_edges && nb >= 3;
    for (std::size_t k = 0; matches && k < nb; ++k) {
      const std::uint32_t e = edges.find(ch.boundary[k], ch.boundary[(k + 1) % nb]);
      matches = e != EdgeTable::npos && edges.face_count(e) == 1;
    }
    if (!matches)
      return W + "the stored boundary (" + str(nb) + " vertices) is not the boundary loop of its faces (" +
             str(boundary_edges) + " boundary edges)";
  }
  return std::nullopt;
}

}  // namespace rtm

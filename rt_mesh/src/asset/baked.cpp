// Consistency of a baked primitive (asset/baked.h).
#include "rt_mesh/asset/baked.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>
#include <limits>
#include <string>
#include <vector>
#include <utility>

namespace rtm {
namespace {
std::string str(std::size_t v) { return std::to_string(v); }
}  // namespace

Status check_baked(const BakedMesh& b, std::size_t vertex_count, std::size_t triangle_count, const std::string& where) {
  const std::size_t nv = vertex_count;
  if (b.face_chart.size() != triangle_count)
    return make_error(where + ": face_chart has " + str(b.face_chart.size()) + " entries for " +
                      str(triangle_count) + " triangles");
  if (b.charts.empty()) return make_error(where + ": no charts");
  if (b.charts.size() > std::size_t(std::numeric_limits<int>::max())) return make_error(where + ": too many charts");
  for (std::size_t c = 0; c < b.charts.size(); ++c) {
    const BakedChart& ch = b.charts[c];
    const std::string w = where + ": chart " + str(c);
    if (ch.uv.size() != 2 * ch.vertices.size())
      return make_error(w + ": " + str(ch.uv.size()) + " uv values for " + str(ch.vertices.size()) + " vertices");
    if (ch.weights.size() != ch.vertices.size())
      return make_error(w + ": " + str(ch.weights.size()) + " weights for " + str(ch.vertices.size()) + " vertices");
    for (std::uint32_t v : ch.vertices)
      if (v >= nv) return make_error(w + ": vertex " + std::to_string(v) + " out of range (" + str(nv) + " vertices)");
    for (std::uint32_t k : ch.boundary)
      if (k >= ch.vertices.size())
        return make_error(w + ": boundary index " + std::to_string(k) + " out of range (" + str(ch.vertices.size()) +
                          " chart vertices)");
    for (float f : ch.uv)
      if (!std::isfinite(f)) return make_error(w + ": uv not finite");
    for (float f : ch.weights)
      if (!std::isfinite(f)) return make_error(w + ": weight not finite");
  }
  for (std::uint32_t v : b.corners)
    if (v >= nv) return make_error(where + ": corner " + std::to_string(v) + " out of range (" + str(nv) + " vertices)");
  // What the bake guarantees and a rebuild relies on, cheap to check (issue
  // 17): distinct chart vertices; a boundary loop of at least three distinct
  // chart vertices, counter-clockwise on the unit circle; every uv in the
  // disk; every corner on some chart's boundary.
  std::vector<std::uint32_t> seen(nv, UINT32_MAX);
  std::vector<std::uint8_t> on_boundary(nv, 0);
  for (std::size_t c = 0; c < b.charts.size(); ++c) {
    const BakedChart& ch = b.charts[c];
    const std::string w = where + ": chart " + str(c);
    for (std::uint32_t v : ch.vertices) {
      if (seen[v] == c) return make_error(w + ": vertex " + std::to_string(v) + " listed twice");
      seen[v] = std::uint32_t(c);
    }
    const std::size_t n = ch.vertices.size();
    if (ch.boundary.size() < 3) return make_error(w + ": boundary loop of " + str(ch.boundary.size()) + " vertices");
    std::vector<std::uint8_t> in_loop(n, 0);
    double area = 0;
    for (std::size_t k = 0; k < ch.boundary.size(); ++k) {
      const std::uint32_t i = ch.boundary[k], j = ch.boundary[(k + 1) % ch.boundary.size()];
      if (in_loop[i]++) return make_error(w + ": boundary loop visits vertex " + std::to_string(ch.vertices[i]) + " twice");
      const double x = ch.uv[2 * i], y = ch.uv[2 * i + 1];
      if (std::abs(std::sqrt(x * x + y * y) - 1.0) > 1e-4)
        return make_error(w + ": boundary vertex " + std::to_string(ch.vertices[i]) + " is not on the unit circle (uv " +
                          std::to_string(x) + ", " + std::to_string(y) + ")");
      area += x * ch.uv[2 * j + 1] - ch.uv[2 * j] * y;
      on_boundary[ch.vertices[i]] = 1;
    }
    if (!(area > 0)) return make_error(w + ": boundary loop is not counter-clockwise");
    for (std::size_t i = 0; i < n; ++i) {
      const double x = ch.uv[2 * i], y = ch.uv[2 * i + 1];
      if (x * x + y * y > 1.0 + 1e-4)
        return make_error(w + ": vertex " + std::to_string(ch.vertices[i]) + " lies outside the unit disk");
    }
  }
  for (std::uint32_t v : b.corners)
    if (!on_boundary[v]) return make_error(where + ": corner " + std::to_string(v) + " is on no chart's boundary");
  for (const auto& [key, values] : {std::pair{"lod_curvature", &b.lod_curvature}, std::pair{"lod_roi", &b.lod_roi},
                                    std::pair{"lod_subdiv", &b.lod_subdiv},
                                    std::pair{"lod_greedy", &b.lod_greedy}}) {
    if (values->empty()) continue;
    if (values->size() != nv)
      return make_error(where + ": " + key + " has " + str(values->size()) + " keys for " + str(nv) + " vertices");
    for (std::size_t v = 0; v < nv; ++v)
      if (!((*values)[v] >= 0.0f && (*values)[v] <= 1.0f))
        return make_error(where + ": " + key + "[" + str(v) + "] not in [0, 1]");
  }
  if (!b.lod_error.empty()) {
    if (b.lod_error.size() != nv)
      return make_error(where + ": lod_error has " + str(b.lod_error.size()) + " values for " + str(nv) + " vertices");
    for (std::size_t v = 0; v < nv; ++v)
      if (!(std::isfinite(b.lod_error[v]) && b.lod_error[v] >= 0.0f))
        return make_error(where + ": lod_error[" + str(v) + "] not finite and >= 0");
  }
  for (std::size_t f = 0; f < b.face_chart.size(); ++f)
    if (b.face_chart[f] >= b.charts.size())
      return make_error(where + ": face_chart[" + str(f) + "] = " + std::to_string(b.face_chart[f]) + " out of range (" +
                        str(b.charts.size()) + " charts)");
  return {};
}

Status check_chart_faces(const BakedMesh& b, std::span<const Tri> triangles, std::span<const std::uint32_t> weld,
                         const std::string& where) {
  const std::size_t K = b.charts.size();
  std::vector<std::vector<std::uint32_t>> faces(K);
  for (std::uint32_t f = 0; f < b.face_chart.size() && f < triangles.size(); ++f)
    if (b.face_chart[f] < K) faces[b.face_chart[f]].push_back(f);
  auto W = [&](std::uint32_t v) { return v < weld.size() ? weld[v] : v; };
  std::unordered_map<std::uint32_t, std::uint32_t> local, local_welded;
  std::vector<std::uint64_t> directed;
  for (std::size_t c = 0; c < K; ++c) {
    const BakedChart& ch = b.charts[c];
    const std::string w = where + ": chart " + str(c);
    if (faces[c].empty()) return make_error(w + ": no faces (face_chart)");
    local.clear(), local_welded.clear();
    for (std::uint32_t k = 0; k < ch.vertices.size(); ++k) {
      local.emplace(ch.vertices[k], k);
      local_welded.emplace(W(ch.vertices[k]), k);
    }
    std::vector<std::uint8_t> used(ch.vertices.size(), 0);
    directed.clear();
    for (std::uint32_t f : faces[c]) {
      std::uint32_t l[3];
      for (std::size_t e = 0; e < 3; ++e) {
        const std::uint32_t raw = triangles[f][e];
        auto it = local.find(raw);
        if (it == local.end()) {
          it = local_welded.find(W(raw));
          if (it == local_welded.end())
            return make_error(w + ": face " + str(f) + " uses vertex " + std::to_string(raw) +
                              ", which is not a vertex of the chart");
        }
        l[e] = it->second;
        used[it->second] = 1;
      }
      for (std::size_t e = 0; e < 3; ++e) directed.push_back((std::uint64_t(l[e]) << 32) | l[(e + 1) % 3]);
    }
    for (std::size_t k = 0; k < used.size(); ++k)
      if (!used[k]) return make_error(w + ": vertex " + std::to_string(ch.vertices[k]) + " is in none of its faces");
    std::sort(directed.begin(), directed.end());
    std::vector<std::uint64_t> open;
    for (std::uint64_t e : directed)
      if (!std::binary_search(directed.begin(), directed.end(), (e << 32) | (e >> 32))) open.push_back(e);
    std::vector<std::uint64_t> loop;
    for (std::size_t k = 0; k < ch.boundary.size(); ++k)
      loop.push_back((std::uint64_t(ch.boundary[k]) << 32) | ch.boundary[(k + 1) % ch.boundary.size()]);
    std::sort(loop.begin(), loop.end());
    if (open != loop) {
      for (std::uint64_t e : loop)
        if (!std::binary_search(open.begin(), open.end(), e))
          return make_error(w + ": boundary edge (" + std::to_string(ch.vertices[e >> 32]) + "," +
                            std::to_string(ch.vertices[e & 0xffffffffu]) + ") is not an open edge of its faces");
      return make_error(w + ": its faces have " + str(open.size()) + " open edges, its boundary loop " +
                        str(loop.size()));
    }
  }
  return {};
}

}  // namespace rtm

// Consistency of a baked primitive (asset/baked.h).
#include "rt_mesh/asset/baked.h"

#include <algorithm>
#include <cmath>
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

}  // namespace rtm

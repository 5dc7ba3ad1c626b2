// The regular triangulation of a polygon's vertices (regular_fill: vertex
// removal in the kernel and in the bake's greedy removal order), and the
// one-shot regular_triangulation on top of DynamicRegular (core/regular.h).
#include <cassert>

#include "rt_mesh/core/predicates.h"
#include "rt_mesh/core/regular.h"

namespace rtm {

bool regular_fill(std::span<const std::uint32_t> polygon, std::span<const Vec2> P, std::span<const double> W,
                  std::vector<Tri>& out, std::vector<std::uint32_t>& p) {
  const std::size_t k = polygon.size();
  if (k < 3) return false;
  p.assign(polygon.begin(), polygon.end());
  while (p.size() > 3) {
    const std::size_t m = p.size();
    std::size_t pick = SIZE_MAX;
    for (std::size_t i = 0; i < m && pick == SIZE_MAX; ++i) {
      const std::uint32_t a = p[(i + m - 1) % m], b = p[i], c = p[(i + 1) % m];
      if (orientation(P[a], P[b], P[c]) <= 0) continue;
      // Empty against every vertex of the original polygon (clipped ones too:
      // a triangle of the fill is empty against all of them).
      bool empty = true;
      for (std::size_t j = 0; j < k && empty; ++j) {
        const std::uint32_t q = polygon[j];
        if (q == a || q == b || q == c) continue;
        empty = power_test_perturbed(P[a], W[a], P[b], W[b], P[c], W[c], P[q], W[q]) > 0;
      }
      if (empty) pick = i;
    }
    if (pick == SIZE_MAX) return false;
    out.push_back({p[(pick + m - 1) % m], p[pick], p[(pick + 1) % m]});
    p.erase(p.begin() + std::ptrdiff_t(pick));
  }
  if (orientation(P[p[0]], P[p[1]], P[p[2]]) <= 0) return false;
  out.push_back({p[0], p[1], p[2]});
  return true;
}

namespace {
RegularTriangulation one_shot(DynamicRegular& rt, std::size_t n, std::span<const std::uint32_t> ids) {
  std::vector<std::uint8_t> all(n, 1);
  rt.assign(all);
  RegularTriangulation out;
  out.hidden = rt.hidden();
  out.vertices = rt.size() - out.hidden;
  if (ids.empty()) {
    std::vector<std::uint32_t> identity(n);
    for (std::uint32_t i = 0; i < n; ++i) identity[i] = i;
    rt.triangles(identity, out.triangles);
  } else {
    rt.triangles(ids, out.triangles);
  }
  return out;
}
}  // namespace

RegularTriangulation regular_triangulation(std::span<const Vec2> points, std::span<const double> weights,
                                           std::span<const std::uint32_t> ids) {
  assert(points.size() == weights.size());
  assert(ids.empty() || ids.size() == points.size());
  DynamicRegular rt(points, weights);
  return one_shot(rt, points.size(), ids);
}

RegularTriangulation regular_triangulation(std::span<const float> uv_xy, std::span<const float> weights,
                                           std::span<const std::uint32_t> ids) {
  assert(uv_xy.size() == 2 * weights.size());
  assert(ids.empty() || ids.size() == weights.size());
  DynamicRegular rt(uv_xy, weights);
  return one_shot(rt, weights.size(), ids);
}

}  // namespace rtm

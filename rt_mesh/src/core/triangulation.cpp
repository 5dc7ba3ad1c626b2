// Validation and edge structure of a planar triangulation (input of paper §III.C).
#include "rt_mesh/core/triangulation.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "rt_mesh/core/predicates.h"
#include "rt_mesh/core/topology.h"

namespace rtm {
namespace {

std::string tri_name(std::size_t t) { return "triangles[" + std::to_string(t) + "]"; }

}  // namespace

Result<TriangulationInfo> analyze_triangulation(const Triangulation2& t) {
  const std::size_t n = t.points.size();
  if (n < 3) return make_error("points: need at least 3 points, got " + std::to_string(n));
  if (t.triangles.empty()) return make_error("triangles: empty");
  if (n > 0xFFFFFFF0u) return make_error("points: too many points");
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(t.points[i].x) || !std::isfinite(t.points[i].y))
      return make_error("points[" + std::to_string(i) + "]: not finite");
    // The lift squares coordinates and the weights scale back by the extent
    // squared: beyond 1e150 that overflows a double.
    if (std::abs(t.points[i].x) > 1e150 || std::abs(t.points[i].y) > 1e150)
      return make_error("points[" + std::to_string(i) + "]: coordinate magnitude above 1e150 (the lift would overflow)");
  }

  TriangulationInfo info;
  info.triangles.reserve(t.triangles.size());
  std::vector<std::uint32_t> uses(n, 0);
  for (std::size_t f = 0; f < t.triangles.size(); ++f) {
    Tri tri = t.triangles[f];
    for (std::uint32_t v : tri) {
      if (v >= n)
        return make_error(tri_name(f) + ": vertex index " + std::to_string(v) + " out of range (" +
                          std::to_string(n) + " points)");
    }
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2])
      return make_error(tri_name(f) + ": repeated vertex");
    const int o = orientation(t.points[tri[0]], t.points[tri[1]], t.points[tri[2]]);
    if (o == 0) return make_error(tri_name(f) + ": degenerate (zero area)");
    if (o < 0) std::swap(tri[1], tri[2]);
    for (std::uint32_t v : tri) ++uses[v];
    info.triangles.push_back(tri);
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (uses[i] == 0) return make_error("points[" + std::to_string(i) + "]: not used by any triangle");
  }

  // Directed edges of counter-clockwise triangles. Two triangles holding the
  // same directed edge lie on the same side of it: they overlap.
  const EdgeTable edges(info.triangles);
  for (std::uint32_t f = 0; f < info.triangles.size(); ++f) {
    const Tri& tri = info.triangles[f];
    for (int e = 0; e < 3; ++e) {
      const std::uint32_t a = tri[std::size_t(e)], b = tri[std::size_t((e + 1) % 3)];
      const std::uint32_t g = edges.face_with_side(info.triangles, a, b);
      if (g != f)
        return make_error(tri_name(f) + " and " + tri_name(g) + " overlap at edge (" + std::to_string(a) + "," +
                          std::to_string(b) + ")" +
                          (canonical_triangles(std::span<const Tri>(&tri, 1)) ==
                                   canonical_triangles(std::span<const Tri>(&info.triangles[g], 1))
                               ? " (duplicate triangle)"
                               : ""));
    }
  }
  auto face_with = [&](std::uint32_t a, std::uint32_t b) { return edges.face_with_side(info.triangles, a, b); };

  // Interior edges and boundary edges.
  std::size_t undirected = 0;
  std::vector<std::uint32_t> boundary_next(n, UINT32_MAX);
  info.on_boundary.assign(n, false);
  std::size_t boundary_edges = 0;
  for (std::uint32_t f = 0; f < info.triangles.size(); ++f) {
    const Tri& tri = info.triangles[f];
    for (int e = 0; e < 3; ++e) {
      const std::uint32_t j = tri[e], k = tri[(e + 1) % 3], i = tri[(e + 2) % 3];
      const std::uint32_t twin = face_with(k, j);
      if (twin == EdgeTable::npos) {
        ++undirected;
        ++boundary_edges;
        if (boundary_next[j] != UINT32_MAX)
          return make_error("points[" + std::to_string(j) +
                            "]: not manifold (two boundary fans meet at this vertex)");
        boundary_next[j] = k;
        info.on_boundary[j] = true;
      } else if (j < k) {
        ++undirected;
        const Tri& other = info.triangles[twin];
        std::uint32_t l = other[0] + other[1] + other[2] - j - k;
        info.interior_edges.push_back({i, j, k, l, f, twin});
      }
    }
  }
  if (boundary_edges < 3) return make_error("triangles: no boundary loop (the triangles do not form a disk)");

  const std::int64_t euler = static_cast<std::int64_t>(n) - static_cast<std::int64_t>(undirected) +
                             static_cast<std::int64_t>(info.triangles.size());

  // The boundary: a single closed loop, counter-clockwise, in convex position.
  std::uint32_t start = 0;
  while (!info.on_boundary[start]) ++start;
  std::uint32_t v = start;
  do {
    info.boundary.push_back(v);
    v = boundary_next[v];
    if (info.boundary.size() > boundary_edges) break;
  } while (v != start);
  if (info.boundary.size() != boundary_edges)
    return make_error("triangles: the boundary has more than one loop (" + std::to_string(boundary_edges) +
                      " boundary edges, the loop through points[" + std::to_string(start) + "] has " +
                      std::to_string(info.boundary.size()) + ")");

  double turning = 0;
  const std::size_t nb = info.boundary.size();
  for (std::size_t b = 0; b < nb; ++b) {
    const std::uint32_t pa = info.boundary[(b + nb - 1) % nb], pb = info.boundary[b],
                        pc = info.boundary[(b + 1) % nb];
    const Vec2 A = t.points[pa], B = t.points[pb], C = t.points[pc];
    const int o = orientation(A, B, C);
    const double ux = B.x - A.x, uy = B.y - A.y, vx = C.x - B.x, vy = C.y - B.y;
    if (o < 0)
      return make_error("points[" + std::to_string(pb) +
                        "]: reflex boundary vertex (the triangles do not cover the convex hull)");
    if (o == 0) {
      if (ux * vx + uy * vy <= 0)
        return make_error("points[" + std::to_string(pb) + "]: boundary folds back on itself");
      info.collinear_boundary.push_back({pa, pb, pc});
    }
    turning += std::atan2(ux * vy - uy * vx, ux * vx + uy * vy);
  }
  if (std::lround(turning / (2 * std::numbers::pi)) != 1)
    return make_error("triangles: the boundary winds " + std::to_string(turning / (2 * std::numbers::pi)) +
                      " times around the hull (overlapping triangles)");
  if (euler != 1)
    return make_error("triangles: Euler characteristic " + std::to_string(euler) +
                      ", expected 1 for a triangulated disk");

  // Vertex manifoldness: walk each vertex's fan. With all triangles counter-
  // clockwise, from (v,a,b) the next triangle counter-clockwise around v holds
  // the directed edge v->b.
  {
    std::vector<std::uint32_t> first_tri(n, UINT32_MAX);
    for (std::uint32_t f = 0; f < info.triangles.size(); ++f)
      for (std::uint32_t c : info.triangles[f])
        if (first_tri[c] == UINT32_MAX) first_tri[c] = f;
    for (std::uint32_t c = 0; c < n; ++c) {
      std::uint32_t f = info.on_boundary[c] ? face_with(c, boundary_next[c]) : first_tri[c];
      const std::uint32_t f0 = f;
      std::uint32_t count = 0;
      while (true) {
        ++count;
        const Tri& tri = info.triangles[f];
        const int at = tri[0] == c ? 0 : (tri[1] == c ? 1 : 2);
        const std::uint32_t b = tri[(at + 2) % 3];
        const std::uint32_t next = face_with(c, b);
        if (next == EdgeTable::npos || next == f0 || count > uses[c]) break;
        f = next;
      }
      if (count != uses[c])
        return make_error("points[" + std::to_string(c) + "]: not manifold (its triangles form " +
                          "more than one fan)");
    }
  }
  return info;
}

std::vector<Tri> canonical_triangles(std::span<const Tri> triangles) {
  std::vector<Tri> out(triangles.begin(), triangles.end());
  for (Tri& t : out) {
    const int m = (t[0] < t[1]) ? (t[0] < t[2] ? 0 : 2) : (t[1] < t[2] ? 1 : 2);
    std::rotate(t.begin(), t.begin() + m, t.end());
  }
  std::sort(out.begin(), out.end());
  return out;
}

TriangleComparison compare_triangles(std::span<const Tri> reference, std::span<const Tri> rebuilt) {
  const std::vector<Tri> a = canonical_triangles(reference), b = canonical_triangles(rebuilt);
  TriangleComparison c;
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (a[i] == b[j]) {
      ++c.matched, ++i, ++j;
    } else if (a[i] < b[j]) {
      ++c.missing, ++i;
    } else {
      ++c.extra, ++j;
    }
  }
  c.missing += a.size() - i;
  c.extra += b.size() - j;
  return c;
}

}  // namespace rtm

// Self-intersecting faces without CGAL (core/self_intersection.h): a grid
// broad phase and Moller's triangle-triangle test ("A fast triangle-triangle
// intersection test", 1997), written here in double precision.
#include "rt_mesh/core/self_intersection.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

namespace rtm {
namespace {

using Triangle = std::array<Vec3, 3>;

double component(const Vec3& v, int axis) { return axis == 0 ? v.x : (axis == 1 ? v.y : v.z); }

/// Signed distances (times |n|) of a's corners from b's plane, with values
/// within rounding of the plane set to 0.
std::array<double, 3> plane_distances(const Triangle& a, const Vec3& n, const Vec3& on_plane) {
  double scale = 0;
  std::array<double, 3> d{};
  for (int k = 0; k < 3; ++k) {
    const Vec3 r = a[std::size_t(k)] - on_plane;
    d[std::size_t(k)] = dot(n, r);
    scale = std::max(scale, norm(n) * norm(r));
  }
  for (double& x : d)
    if (std::abs(x) <= 1e-12 * scale) x = 0;
  return d;
}

bool same_side(const std::array<double, 3>& d) {
  return (d[0] > 0 && d[1] > 0 && d[2] > 0) || (d[0] < 0 && d[1] < 0 && d[2] < 0);
}

/// The interval a triangle's plane crossing covers on the line of the two
/// planes, in the projection `p` of its corners onto that line; false when
/// the triangle lies in the other plane (all distances 0).
bool line_interval(const std::array<double, 3>& p, const std::array<double, 3>& d, double& lo, double& hi) {
  int alone;  // the corner on its own side of the other plane
  if (d[0] * d[1] > 0) alone = 2;
  else if (d[0] * d[2] > 0) alone = 1;
  else if (d[1] * d[2] > 0 || d[0] != 0) alone = 0;
  else if (d[1] != 0) alone = 1;
  else if (d[2] != 0) alone = 2;
  else return false;
  const int b = (alone + 1) % 3, c = (alone + 2) % 3;
  const double pa = p[std::size_t(alone)], da = d[std::size_t(alone)];
  const double t1 = pa + (p[std::size_t(b)] - pa) * da / (da - d[std::size_t(b)]);
  const double t2 = pa + (p[std::size_t(c)] - pa) * da / (da - d[std::size_t(c)]);
  lo = std::min(t1, t2), hi = std::max(t1, t2);
  return true;
}

double orient(Vec2 a, Vec2 b, Vec2 c) { return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x); }

bool segments_meet(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
  const double o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
  return ((o1 >= 0 && o2 <= 0) || (o1 <= 0 && o2 >= 0)) && ((o3 >= 0 && o4 <= 0) || (o3 <= 0 && o4 >= 0)) &&
         !(o1 == 0 && o2 == 0);  // collinear segments: left to the containment tests
}

bool inside(const std::array<Vec2, 3>& t, Vec2 p) {
  const double a = orient(t[0], t[1], p), b = orient(t[1], t[2], p), c = orient(t[2], t[0], p);
  return (a >= 0 && b >= 0 && c >= 0) || (a <= 0 && b <= 0 && c <= 0);
}

/// Two triangles in one plane (normal n): edges crossing or one inside the other.
bool coplanar_overlap(const Triangle& a, const Triangle& b, const Vec3& n) {
  const double ax = std::abs(n.x), ay = std::abs(n.y), az = std::abs(n.z);
  const int drop = ax >= ay && ax >= az ? 0 : (ay >= az ? 1 : 2);  // the axis the projection drops
  auto flat = [&](const Triangle& t) {
    std::array<Vec2, 3> out;
    for (std::size_t k = 0; k < 3; ++k)
      out[k] = {component(t[k], drop == 0 ? 1 : 0), component(t[k], drop == 2 ? 1 : 2)};
    return out;
  };
  const auto p = flat(a), q = flat(b);
  for (std::size_t i = 0; i < 3; ++i)
    for (std::size_t j = 0; j < 3; ++j)
      if (segments_meet(p[i], p[(i + 1) % 3], q[j], q[(j + 1) % 3])) return true;
  return inside(q, p[0]) || inside(p, q[0]);
}

/// Whether the segment pq meets the triangle (inclusive); a segment in the
/// triangle's plane does not count.
bool segment_meets_triangle(const Vec3& p, const Vec3& q, const Triangle& t) {
  const Vec3 n = cross(t[1] - t[0], t[2] - t[0]);
  if (dot(n, n) == 0) return false;
  const Triangle seg{p, q, q};
  const auto d = plane_distances(seg, n, t[0]);
  if ((d[0] > 0 && d[1] > 0) || (d[0] < 0 && d[1] < 0) || (d[0] == 0 && d[1] == 0)) return false;
  const Vec3 x = p + (q - p) * (d[0] / (d[0] - d[1]));
  const double a = dot(n, cross(t[1] - t[0], x - t[0])), b = dot(n, cross(t[2] - t[1], x - t[1])),
               c = dot(n, cross(t[0] - t[2], x - t[2]));
  return a >= 0 && b >= 0 && c >= 0;
}

}  // namespace

bool triangles_intersect(const Triangle& a, const Triangle& b) {
  const Vec3 nb = cross(b[1] - b[0], b[2] - b[0]);
  const Vec3 na = cross(a[1] - a[0], a[2] - a[0]);
  if (dot(na, na) == 0 || dot(nb, nb) == 0) return false;
  const auto da = plane_distances(a, nb, b[0]);
  if (same_side(da)) return false;
  const auto db = plane_distances(b, na, a[0]);
  if (same_side(db)) return false;
  if (da[0] == 0 && da[1] == 0 && da[2] == 0) return coplanar_overlap(a, b, na);
  // Project onto the line's largest axis (the ordering along it is kept).
  const Vec3 line = cross(na, nb);
  const double lx = std::abs(line.x), ly = std::abs(line.y), lz = std::abs(line.z);
  const int axis = lx >= ly && lx >= lz ? 0 : (ly >= lz ? 1 : 2);
  std::array<double, 3> pa{}, pb{};
  for (std::size_t k = 0; k < 3; ++k) pa[k] = component(a[k], axis), pb[k] = component(b[k], axis);
  double a0, a1, b0, b1;
  if (!line_interval(pa, da, a0, a1) || !line_interval(pb, db, b0, b1)) return coplanar_overlap(a, b, na);
  return a1 >= b0 && b1 >= a0;
}

std::size_t self_intersecting_faces(std::span<const Vec3> positions, std::span<const Tri> triangles) {
  const std::size_t n = positions.size();
  std::vector<std::uint32_t> faces;  // the faces with ids in range and finite corners
  faces.reserve(triangles.size());
  Vec3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
  double extent = 0;
  for (std::size_t f = 0; f < triangles.size(); ++f) {
    const Tri& t = triangles[f];
    if (t[0] >= n || t[1] >= n || t[2] >= n) continue;
    bool finite = true;
    double e = 0;
    for (std::size_t k = 0; k < 3; ++k) {
      const Vec3& p = positions[t[k]];
      finite = finite && std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
      e = std::max(e, distance(p, positions[t[(k + 1) % 3]]));
    }
    if (!finite) continue;
    for (std::uint32_t v : t)
      lo = {std::min(lo.x, positions[v].x), std::min(lo.y, positions[v].y), std::min(lo.z, positions[v].z)},
      hi = {std::max(hi.x, positions[v].x), std::max(hi.y, positions[v].y), std::max(hi.z, positions[v].z)};
    extent += e;
    faces.push_back(std::uint32_t(f));
  }
  if (faces.size() < 2) return 0;
  // Cells about the mean longest edge, at most 1024 a side.
  double h = extent / double(faces.size());
  const Vec3 size = hi - lo;
  h = std::max({h, size.x / 1024, size.y / 1024, size.z / 1024, 1e-300});
  const std::uint64_t nx = std::uint64_t(size.x / h) + 1, ny = std::uint64_t(size.y / h) + 1;
  auto cell = [&](double v, double origin) { return std::uint64_t(std::max(0.0, (v - origin) / h)); };
  struct Box {
    std::uint64_t c0[3], c1[3];
  };
  std::vector<Box> boxes(triangles.size());
  std::vector<std::pair<std::uint64_t, std::uint32_t>> entries;  // (cell key, face)
  for (std::uint32_t f : faces) {
    const Tri& t = triangles[f];
    Box& b = boxes[f];
    for (int axis = 0; axis < 3; ++axis) {
      double a0 = INFINITY, a1 = -INFINITY;
      for (std::uint32_t v : t) a0 = std::min(a0, component(positions[v], axis)), a1 = std::max(a1, component(positions[v], axis));
      b.c0[axis] = cell(a0, component(lo, axis)), b.c1[axis] = cell(a1, component(lo, axis));
    }
    for (std::uint64_t z = b.c0[2]; z <= b.c1[2]; ++z)
      for (std::uint64_t y = b.c0[1]; y <= b.c1[1]; ++y)
        for (std::uint64_t x = b.c0[0]; x <= b.c1[0]; ++x) entries.emplace_back(x + nx * (y + ny * z), f);
  }
  std::sort(entries.begin(), entries.end());
  std::vector<std::uint8_t> hit(triangles.size(), 0);
  auto corners = [&](std::uint32_t f) {
    return Triangle{positions[triangles[f][0]], positions[triangles[f][1]], positions[triangles[f][2]]};
  };
  for (std::size_t s = 0; s < entries.size();) {
    std::size_t e = s;
    while (e < entries.size() && entries[e].first == entries[s].first) ++e;
    const std::uint64_t key = entries[s].first;
    for (std::size_t i = s; i < e; ++i)
      for (std::size_t j = i + 1; j < e; ++j) {
        const std::uint32_t f = entries[i].second, g = entries[j].second;
        if (hit[f] && hit[g]) continue;
        const Box &bf = boxes[f], &bg = boxes[g];
        bool overlap = true;
        std::uint64_t first[3];  // the first cell both boxes share: the pair is tested there only
        for (int axis = 0; axis < 3; ++axis) {
          overlap = overlap && bf.c0[axis] <= bg.c1[axis] && bg.c0[axis] <= bf.c1[axis];
          first[axis] = std::max(bf.c0[axis], bg.c0[axis]);
        }
        if (!overlap || first[0] + nx * (first[1] + ny * first[2]) != key) continue;
        const Tri &a = triangles[f], &b = triangles[g];
        int shared = 0, ka = 0, kb = 0;  // shared corners; the last one's place in a and in b
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j)
            if (a[std::size_t(i)] == b[std::size_t(j)]) ++shared, ka = i, kb = j;
        bool meet = false;
        if (shared == 0) {
          meet = triangles_intersect(corners(f), corners(g));
        } else if (shared == 1) {
          // Beyond the shared corner: then the edge of one opposite that
          // corner passes through the other (general position).
          const Triangle tf = corners(f), tg = corners(g);
          meet = segment_meets_triangle(tg[std::size_t((kb + 1) % 3)], tg[std::size_t((kb + 2) % 3)], tf) ||
                 segment_meets_triangle(tf[std::size_t((ka + 1) % 3)], tf[std::size_t((ka + 2) % 3)], tg);
        }
        if (meet) hit[f] = hit[g] = 1;
      }
    s = e;
  }
  return std::size_t(std::count(hit.begin(), hit.end(), std::uint8_t(1)));
}

}  // namespace rtm

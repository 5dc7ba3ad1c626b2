// rt_mesh/core/math.h — the small vector types every part uses, their
// operations (nearest points on segments and triangles among them), and edge keys.
//
// Plain aggregates in double precision (positions, uv); a triangle is three
// vertex ids. All functions are inline, O(1), and safe from any thread.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <utility>

namespace rtm {

struct Vec2 {
  double x = 0, y = 0;
  friend bool operator==(const Vec2&, const Vec2&) = default;
};

struct Vec3 {
  double x = 0, y = 0, z = 0;
  friend bool operator==(const Vec3&, const Vec3&) = default;
};

/// Three vertex ids; counter-clockwise wherever an orientation is implied.
using Tri = std::array<std::uint32_t, 3>;

inline Vec3 operator+(const Vec3& a, const Vec3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec3 operator-(const Vec3& a, const Vec3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3 operator*(const Vec3& a, double s) { return {a.x * s, a.y * s, a.z * s}; }
inline double dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }
/// Euclidean distance, sqrt of the summed squared differences.
inline double distance(const Vec3& a, const Vec3& b) { return norm(a - b); }
/// (1 - t) a + t b, component by component.
inline Vec3 lerp(const Vec3& a, const Vec3& b, double t) {
  return {(1 - t) * a.x + t * b.x, (1 - t) * a.y + t * b.y, (1 - t) * a.z + t * b.z};
}

/// The point of segment ab nearest to p.
inline Vec3 closest_on_segment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double l2 = dot(ab, ab);
  if (!(l2 > 0)) return a;
  const double t = std::clamp(dot(p - a, ab) / l2, 0.0, 1.0);
  return a + ab * t;
}

/// The point of triangle abc nearest to p, by the triangle's Voronoi regions
/// (vertex, edge, face). Degenerate triangles fall back to their edges.
inline Vec3 closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = p - b;
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  const Vec3 cp = p - c;
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const double sum = va + vb + vc;
  if (!(std::abs(sum) > 0)) {  // collinear corners: the nearest of the three edges
    const Vec3 e[3] = {closest_on_segment(p, a, b), closest_on_segment(p, b, c), closest_on_segment(p, c, a)};
    const Vec3* best = &e[0];
    for (const Vec3& x : e)
      if (dot(x - p, x - p) < dot(*best - p, *best - p)) best = &x;
    return *best;
  }
  return a + ab * (vb / sum) + ac * (vc / sum);
}

/// Twice the signed area of the 2D triangle (a, b, c): > 0 counter-clockwise.
/// Inexact (double); the exact sign is orientation() in core/predicates.h.
inline double area2(const Vec2& a, const Vec2& b, const Vec2& c) {
  return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

/// An edge as one 64-bit key: (a << 32) | b.
using EdgeKey = std::uint64_t;
/// The undirected edge {a, b} (the smaller id in the high half).
inline EdgeKey edge_key(std::uint32_t a, std::uint32_t b) {
  if (a > b) std::swap(a, b);
  return (EdgeKey(a) << 32) | b;
}
/// The directed edge a -> b.
inline EdgeKey directed_key(std::uint32_t a, std::uint32_t b) { return (EdgeKey(a) << 32) | b; }
inline std::uint32_t key_first(EdgeKey k) { return std::uint32_t(k >> 32); }
inline std::uint32_t key_second(EdgeKey k) { return std::uint32_t(k); }

}  // namespace rtm

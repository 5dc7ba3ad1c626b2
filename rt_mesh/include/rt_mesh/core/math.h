// rt_mesh/core/math.h — the small vector types every part uses, their
// operations, and edge keys.
//
// Plain aggregates in double precision (positions, uv); a triangle is three
// vertex ids. All functions are inline, O(1), and safe from any thread.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <utility>

namespace rtm {

struct Vec2 {
  double x = 0, y = 0;
};

struct Vec3 {
  double x = 0, y = 0, z = 0;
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

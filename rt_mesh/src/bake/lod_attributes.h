// Internal to the bake part: the attribute term of the removal order's price
// (bake/lod_error.h RemovalAttributes): a removed sample's attributes against
// the ones interpolated at its uv in the new triangulation.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>

#include "rt_mesh/core/math.h"

namespace rtm {

/// The squared longest side: the length over which an interpolated
/// attribute's difference counts as a distance (RemovalAttributes).
inline double longest_sq(const Vec3& a, const Vec3& b, const Vec3& c) {
  return std::max({dot(b - a, b - a), dot(c - b, c - b), dot(a - c, a - c)});
}

/// The squared difference between point q's attributes (`S` floats per
/// point in `attr`) and the ones interpolated at its uv in triangle t.
inline double attribute_sq(std::span<const Vec2> uv, std::span<const float> attr, std::size_t S, std::uint32_t q,
                           const Tri& t) {
  // Barycentric coordinates of q's uv in t's uv triangle, clamped to it (a
  // point at the rim of the hole may lie a rounding error outside).
  const Vec2 &A = uv[t[0]], &B = uv[t[1]], &C = uv[t[2]], &Q = uv[q];
  auto area = [](const Vec2& x, const Vec2& y, const Vec2& z) { return (y.x - x.x) * (z.y - x.y) - (y.y - x.y) * (z.x - x.x); };
  const double whole = area(A, B, C);
  double l[3] = {area(Q, B, C), area(A, Q, C), area(A, B, Q)};
  double sum = 0;
  for (double& x : l) x = std::max(x, 0.0), sum += x;
  if (!(whole > 0) || !(sum > 0)) {  // degenerate: the mean
    l[0] = l[1] = l[2] = 1.0 / 3;
    sum = 1;
  }
  double sq = 0;
  for (std::size_t j = 0; j < S; ++j) {
    double v = 0;
    for (int k = 0; k < 3; ++k) v += l[k] * double(attr[t[std::size_t(k)] * S + j]);
    const double d = v / sum - double(attr[q * S + j]);
    sq += d * d;
  }
  return sq;
}

/// The same on the chord a-b (a boundary run), at q's projection onto it.
inline double attribute_sq(std::span<const Vec2> uv, std::span<const float> attr, std::size_t S, std::uint32_t q,
                           std::uint32_t a, std::uint32_t b) {
  const Vec2 ab{uv[b].x - uv[a].x, uv[b].y - uv[a].y}, aq{uv[q].x - uv[a].x, uv[q].y - uv[a].y};
  const double len = ab.x * ab.x + ab.y * ab.y;
  const double s = len > 0 ? std::clamp((aq.x * ab.x + aq.y * ab.y) / len, 0.0, 1.0) : 0.5;
  double sq = 0;
  for (std::size_t j = 0; j < S; ++j) {
    const double v = (1 - s) * double(attr[a * S + j]) + s * double(attr[b * S + j]);
    const double d = v - double(attr[q * S + j]);
    sq += d * d;
  }
  return sq;
}

}  // namespace rtm

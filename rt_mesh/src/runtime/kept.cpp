// Kept-vertex sets for a level (runtime/kept.h; docs/DESIGN.md "Crack-free
// boundaries").
#include "rt_mesh/runtime/kept.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "rt_mesh/core/predicates.h"

namespace rtm {
namespace {

std::vector<std::uint8_t> held_vertices(const BakedMesh& baked, std::size_t n) {
  std::vector<std::uint8_t> held(n, 0);
  for (const BakedChart& c : baked.charts)
    for (auto v : c.vertices) {
      if (v >= held.size()) held.resize(v + 1, 0);
      held[v] = 1;
    }
  return held;
}

}  // namespace

std::vector<std::uint8_t> kept_vertices(const BakedMesh& baked, std::span<const float> keys, float level) {
  level = std::clamp(level, 0.0f, 1.0f);
  const float threshold = 1.0f - level;
  std::vector<std::uint8_t> kept(keys.size(), 0);
  for (std::size_t v = 0; v < keys.size(); ++v) kept[v] = level >= 1.0f || keys[v] >= threshold;
  for (std::uint32_t c : baked.corners)
    if (c < kept.size()) kept[c] = 1;
  drop_outside_hull(baked, kept);
  return kept;
}

float level_for_vertex_count(const BakedMesh& baked, std::span<const float> keys, std::size_t target) {
  const auto held = held_vertices(baked, keys.size());
  // Candidate levels: 1 - k for each distinct key k of a held vertex, plus 0.
  std::vector<float> k;
  for (std::size_t v = 0; v < keys.size(); ++v)
    if (held[v]) k.push_back(std::clamp(keys[v], 0.0f, 1.0f));
  std::sort(k.begin(), k.end(), std::greater<>());
  k.erase(std::unique(k.begin(), k.end()), k.end());
  auto level_of = [&](std::size_t i) {  // the smallest level that keeps every key >= k[i]
    float level = std::clamp(1.0f - k[i], 0.0f, 1.0f);
    while (level < 1.0f && 1.0f - level > k[i]) level = std::nextafter(level, 2.0f);
    return level;
  };
  auto count = [&](float level) { return kept_count(baked, kept_vertices(baked, keys, level)); };
  if (count(0.0f) >= target || k.empty()) return 0.0f;
  // The count grows with i (kept sets are nested): binary search the first i reaching the target.
  std::size_t lo = 0, hi = k.size() - 1;
  if (count(level_of(hi)) < target) return 1.0f;
  while (lo < hi) {
    const std::size_t mid = (lo + hi) / 2;
    if (count(level_of(mid)) >= target) hi = mid;
    else lo = mid + 1;
  }
  return level_of(lo);
}

std::size_t drop_outside_hull(const BakedMesh& baked, std::vector<std::uint8_t>& kept) {
  std::size_t dropped = 0;
  std::vector<std::uint8_t> on_boundary;
  std::vector<std::uint32_t> kb;
  std::vector<double> ang;
  for (const BakedChart& c : baked.charts) {
    const std::size_t nv = c.vertices.size();
    on_boundary.assign(nv, 0);
    for (auto i : c.boundary) on_boundary[i] = 1;
    auto is_kept = [&](std::uint32_t i) { return c.vertices[i] < kept.size() && kept[c.vertices[i]]; };
    kb.clear();
    for (auto i : c.boundary)
      if (is_kept(i)) kb.push_back(i);
    auto uv = [&](std::uint32_t i) { return Vec2{double(c.uv[2 * i]), double(c.uv[2 * i + 1])}; };
    if (kb.size() < 3) {
      for (std::size_t i = 0; i < nv; ++i)
        if (!on_boundary[i] && is_kept(std::uint32_t(i))) kept[c.vertices[i]] = 0, ++dropped;
      continue;
    }
    if (kb.size() == c.boundary.size()) continue;  // the full boundary: the bake verified it
    // Angles of the kept boundary vertices, made increasing from the first.
    const double two_pi = 2 * std::numbers::pi;
    ang.resize(kb.size());
    const Vec2 p0 = uv(kb[0]);
    const double a0 = std::atan2(p0.y, p0.x);
    for (std::size_t k = 0; k < kb.size(); ++k) {
      const Vec2 p = uv(kb[k]);
      double a = std::atan2(p.y, p.x) - a0;
      while (a < 0) a += two_pi;
      while (a >= two_pi) a -= two_pi;
      ang[k] = a;
    }
    const std::size_t m = kb.size();
    for (std::size_t i = 0; i < nv; ++i) {
      if (on_boundary[i] || !is_kept(std::uint32_t(i))) continue;
      const Vec2 q = uv(std::uint32_t(i));
      double a = std::atan2(q.y, q.x) - a0;
      while (a < 0) a += two_pi;
      while (a >= two_pi) a -= two_pi;
      // Gap g runs from kb[g] to kb[g+1]; test it and both neighbours (a
      // point inside the polygon is inside every edge's half-plane).
      const std::size_t g = std::size_t(std::upper_bound(ang.begin(), ang.end(), a) - ang.begin() + m - 1) % m;
      bool inside = true;
      for (std::size_t d : {m - 1, std::size_t(0), std::size_t(1)}) {
        const std::size_t e = (g + d) % m;
        if (orientation(uv(kb[e]), uv(kb[(e + 1) % m]), q) <= 0) inside = false;
      }
      if (!inside) kept[c.vertices[i]] = 0, ++dropped;
    }
  }
  return dropped;
}


std::size_t kept_count(const BakedMesh& baked, std::span<const std::uint8_t> kept) {
  const auto held = held_vertices(baked, kept.size());
  std::size_t n = 0;
  for (std::size_t v = 0; v < kept.size(); ++v) n += held[v] && kept[v];
  return n;
}

}  // namespace rtm

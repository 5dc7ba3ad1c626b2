// Kept-vertex sets for a level (runtime/kept.h; docs/DESIGN.md "Crack-free
// boundaries").
#include "rt_mesh/runtime/kept.h"

#include <algorithm>
#include <cmath>
#include <cstring>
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

std::vector<std::uint8_t> wanted_vertices(const BakedMesh& baked, std::span<const float> keys, float level) {
  level = std::clamp(level, 0.0f, 1.0f);
  const float threshold = 1.0f - level;
  std::vector<std::uint8_t> kept(keys.size(), 0);
  for (std::size_t v = 0; v < keys.size(); ++v) kept[v] = level >= 1.0f || keys[v] >= threshold;
  for (std::uint32_t c : baked.corners)
    if (c < kept.size()) kept[c] = 1;
  return kept;
}

std::vector<std::uint8_t> kept_vertices(const BakedMesh& baked, std::span<const float> keys, float level) {
  std::vector<std::uint8_t> kept = wanted_vertices(baked, keys, level);
  drop_outside_hull(baked, kept);
  return kept;
}

LevelIndex::LevelIndex(const BakedMesh& baked, std::span<const float> keys) {
  std::vector<std::uint8_t> corner(keys.size(), 0);
  for (std::uint32_t c : baked.corners)
    if (c < corner.size()) corner[c] = 1;
  // Largest key first; NaN keys (never kept below level 1) last. An LSD
  // radix sort of the keys' bits made order-preserving (O(V); rank keys
  // make every key distinct).
  std::vector<std::pair<std::uint32_t, std::uint32_t>> a, b;
  a.reserve(keys.size());
  for (std::uint32_t v = 0; v < keys.size(); ++v) {
    if (corner[v]) continue;
    std::uint32_t bits;
    const float k = keys[v];
    std::memcpy(&bits, &k, 4);
    // Ascending unsigned order of `bits` = descending key order; NaN last.
    bits = std::isnan(k) ? 0xffffffffu : ((bits & 0x80000000u) ? bits : (~bits & 0x7fffffffu));
    a.emplace_back(bits, v);
  }
  b.resize(a.size());
  std::uint32_t count[2049];
  for (int shift = 0; shift < 32; shift += 11) {  // 11-bit digits: the counts stay in L1
    std::fill(count, count + 2049, 0u);
    for (const auto& e : a) ++count[((e.first >> shift) & 0x7ffu) + 1];
    for (std::size_t i = 0; i < 2048; ++i) count[i + 1] += count[i];
    for (const auto& e : a) b[count[(e.first >> shift) & 0x7ffu]++] = e;
    a.swap(b);
  }
  key_.reserve(a.size()), vertex_.reserve(a.size());
  for (const auto& [bits, v] : a) key_.push_back(keys[v]), vertex_.push_back(v);
  order_.reserve(keys.size());
  for (std::uint32_t c : baked.corners)
    if (c < corner.size() && corner[c] == 1) order_.push_back(c), corner[c] = 2;  // once each
  order_.insert(order_.end(), vertex_.begin(), vertex_.end());
}

std::size_t LevelIndex::kept_count(float level) const {
  level = std::clamp(level, 0.0f, 1.0f);
  if (level >= 1.0f) return key_.size();
  const float threshold = 1.0f - level;
  // The prefix with key >= threshold (NaN compares false: never in it).
  std::size_t lo = 0, hi = key_.size();
  while (lo < hi) {
    const std::size_t mid = (lo + hi) / 2;
    if (key_[mid] >= threshold) lo = mid + 1;
    else hi = mid;
  }
  return lo;
}

void LevelIndex::changes(float from, float to, std::vector<std::uint32_t>& came,
                         std::vector<std::uint32_t>& went) const {
  const std::size_t a = kept_count(from), b = kept_count(to);
  if (b > a) came.insert(came.end(), vertex_.begin() + std::ptrdiff_t(a), vertex_.begin() + std::ptrdiff_t(b));
  if (a > b) went.insert(went.end(), vertex_.begin() + std::ptrdiff_t(b), vertex_.begin() + std::ptrdiff_t(a));
}

std::vector<std::uint8_t> kept_for_view(const BakedMesh& baked, std::span<const float> errors,
                                        std::span<const Vec3> positions, const Selection& view) {
  std::vector<std::uint8_t> kept = wanted_for_view(baked, errors, positions, view);
  drop_outside_hull(baked, kept);
  return kept;
}

std::vector<std::uint8_t> wanted_for_view(const BakedMesh& baked, std::span<const float> errors,
                                          std::span<const Vec3> positions, const Selection& view) {
  const std::size_t n = std::min(errors.size(), positions.size());
  std::vector<std::uint8_t> kept(n, 0);
  // Pixels per model unit at distance 1.
  const double fov = std::clamp(double(view.fov_y), 1e-4, std::numbers::pi - 1e-4);
  const double scale = double(view.viewport_height) / (2.0 * std::tan(fov / 2));
  const double tolerance = double(view.pixel_error);
  for (std::size_t v = 0; v < n; ++v) {
    const double d = distance(positions[v], view.eye);
    kept[v] = double(errors[v]) * scale > tolerance * d;
  }
  for (std::uint32_t c : baked.corners)
    if (c < kept.size()) kept[c] = 1;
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
  std::vector<Vec2> rim;
  CirclePolygon polygon;
  for (const BakedChart& c : baked.charts) {
    const std::size_t nv = c.vertices.size();
    on_boundary.assign(nv, 0);
    for (auto i : c.boundary) on_boundary[i] = 1;
    auto is_kept = [&](std::uint32_t i) { return c.vertices[i] < kept.size() && kept[c.vertices[i]]; };
    auto uv = [&](std::uint32_t i) { return Vec2{double(c.uv[2 * i]), double(c.uv[2 * i + 1])}; };
    rim.clear();
    for (auto i : c.boundary)
      if (is_kept(i)) rim.push_back(uv(i));
    if (rim.size() == c.boundary.size() && rim.size() >= 3) continue;  // the full boundary: the bake verified it
    polygon.assign(rim);  // fewer than 3: contains nothing, every interior vertex goes
    for (std::size_t i = 0; i < nv; ++i)
      if (!on_boundary[i] && is_kept(std::uint32_t(i)) && !polygon.contains(uv(std::uint32_t(i))))
        kept[c.vertices[i]] = 0, ++dropped;
  }
  return dropped;
}

std::size_t kept_count(const BakedMesh& baked, std::span<const std::uint8_t> kept) {
  const auto held = held_vertices(baked, kept.size());
  std::size_t n = 0;
  for (std::size_t v = 0; v < kept.size(); ++v) n += held[v] && kept[v];
  return n;
}

float level_for_position_count(const BakedMesh& baked, std::span<const float> keys,
                               std::span<const std::uint32_t> weld, std::size_t target) {
  std::vector<std::uint8_t> seen;
  auto positions = [&](float level) {
    const auto kept = kept_vertices(baked, keys, level);
    seen.assign(kept.size(), 0);
    std::size_t n = 0;
    for (std::size_t v = 0; v < kept.size(); ++v) {
      if (!kept[v]) continue;
      const std::size_t r = v < weld.size() ? weld[v] : v;
      if (r < seen.size() && !seen[r]) seen[r] = 1, ++n;
    }
    return n;
  };
  float lo = 0, hi = 1;
  for (int it = 0; it < 30; ++it) {
    const float mid = 0.5f * (lo + hi);
    if (positions(mid) >= target) hi = mid;
    else lo = mid;
  }
  return hi;
}

}  // namespace rtm

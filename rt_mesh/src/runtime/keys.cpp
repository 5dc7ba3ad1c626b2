// Per-vertex LOD keys (runtime/keys.h): ranks of an importance, discrete
// curvature (paper §V.B, second variant), the view key, and key protection.
#include "rt_mesh/runtime/keys.h"

#include "rt_mesh/runtime/executor.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "diagonal_guard.h"
#include "rt_mesh/core/topology.h"
#include "rt_mesh/runtime/kept.h"

namespace rtm {
namespace {


std::vector<float> default_grid() {
  std::vector<float> g = {1.0f, 0.75f, 0.35f, 0.02f, 0.01f, 0.0f};
  for (int k = 1; k < 20; ++k) g.push_back(float(k) / 20.0f);
  for (int i = 1; i <= 16; ++i) g.push_back(float(std::pow(2.0, -0.5 * i)));
  std::sort(g.begin(), g.end(), std::greater<>());
  g.erase(std::unique(g.begin(), g.end()), g.end());
  return g;
}


}  // namespace

LodKeys rank_keys(std::span<const double> importance, std::span<const std::uint8_t> used) {
  const std::size_t n = importance.size();
  std::vector<std::uint32_t> order;
  order.reserve(n);
  for (std::size_t v = 0; v < n; ++v)
    if (used.empty() || (v < used.size() && used[v])) order.push_back(std::uint32_t(v));
  auto value = [&](std::uint32_t v) {
    const double x = importance[v];
    return std::isnan(x) ? -std::numeric_limits<double>::infinity() : x;
  };
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return value(a) > value(b); });
  LodKeys keys(n, 0.0f);
  const double m = double(order.size());
  constexpr double grid = 16777216.0;  // 2^24: every multiple of 2^-24 in [0,1] is a float, so is 1 - it
  for (std::size_t i = 0; i < order.size(); ++i)
    keys[order[i]] = float(std::floor((m - 1 - double(i)) / m * grid) / grid);
  return keys;
}

std::vector<double> curvature_magnitude(const Mesh& mesh) {
  const std::size_t n = mesh.positions.size();
  std::vector<double> area(n, 0.0), angle(n, 0.0);
  std::vector<Vec3> lap(n);  // sum (cot a + cot b)(p_i - p_j)
  // Boundary: an edge used once (in one direction only).
  std::vector<std::pair<std::uint32_t, std::uint32_t>> directed;
  directed.reserve(mesh.triangles.size() * 3);
  for (const Tri& t : mesh.triangles) {
    if (t[0] >= n || t[1] >= n || t[2] >= n) continue;
    const Vec3 p[3] = {mesh.positions[t[0]], mesh.positions[t[1]], mesh.positions[t[2]]};
    const double a2 = 2 * 0.5 * norm(cross(p[1] - p[0], p[2] - p[0]));  // twice the area
    if (!(a2 > 0)) continue;
    double cot[3], ang[3];
    for (int k = 0; k < 3; ++k) {
      const Vec3 u = p[(k + 1) % 3] - p[k], v = p[(k + 2) % 3] - p[k];
      cot[k] = dot(u, v) / a2;
      ang[k] = std::atan2(a2, dot(u, v));
    }
    const bool obtuse = ang[0] > std::numbers::pi / 2 || ang[1] > std::numbers::pi / 2 || ang[2] > std::numbers::pi / 2;
    const double tri_area = a2 / 2;
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t i = t[k];
      angle[i] += ang[k];
      // Edge (i,j) is opposite corner l; edge (i,l) opposite corner j.
      const Vec3 eij = p[k] - p[(k + 1) % 3], eil = p[k] - p[(k + 2) % 3];
      const double cj = cot[(k + 1) % 3], cl = cot[(k + 2) % 3];
      lap[i].x += cl * eij.x + cj * eil.x, lap[i].y += cl * eij.y + cj * eil.y, lap[i].z += cl * eij.z + cj * eil.z;
      if (!obtuse) {
        area[i] += (dot(eij, eij) * cl + dot(eil, eil) * cj) / 8;
      } else {
        area[i] += ang[k] > std::numbers::pi / 2 ? tri_area / 2 : tri_area / 4;
      }
      directed.emplace_back(t[k], t[(k + 1) % 3]);
    }
  }
  std::sort(directed.begin(), directed.end());
  std::vector<std::uint8_t> boundary(n, 0);
  for (auto [a, b] : directed)
    if (!std::binary_search(directed.begin(), directed.end(), std::pair{b, a})) boundary[a] = boundary[b] = 1;
  std::vector<double> out(n, 0.0);
  for (std::size_t v = 0; v < n; ++v) {
    if (!(area[v] > 0)) continue;
    if (boundary[v]) {
      out[v] = std::sqrt(std::abs(std::numbers::pi - angle[v]) / area[v]);
      continue;
    }
    const double h = norm(lap[v]) / (4 * area[v]);  // |2Hn| = |lap| / (2A)
    const double k = (2 * std::numbers::pi - angle[v]) / area[v];
    out[v] = std::sqrt(std::max(0.0, 4 * h * h - 2 * k));
  }
  return out;
}

LodKeys curvature_keys(const Mesh& mesh) { return rank_keys(curvature_magnitude(mesh), used_vertices(mesh)); }

LodKeys view_keys(const Vec3& camera, std::span<const Vec3> positions, std::span<const double> base,
                  std::span<const std::uint8_t> used) {
  std::vector<double> imp(positions.size());
  for (std::size_t v = 0; v < positions.size(); ++v) {
    const double d = std::max(norm(positions[v] - camera), 1e-12);
    const double b = v < base.size() ? base[v] : 1.0;
    imp[v] = b / d;
  }
  return rank_keys(imp, used);
}

std::vector<std::uint8_t> always_kept(const BakedMesh& baked, std::size_t vertex_count) {
  std::vector<std::uint8_t> always(vertex_count, 0);
  for (auto c : baked.corners)
    if (c < always.size()) always[c] = 1;
  // Mesh boundary loops: chart boundary edges whose reverse no chart has.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> directed;
  for (const BakedChart& c : baked.charts)
    for (std::size_t i = 0; i < c.boundary.size(); ++i)
      directed.emplace_back(c.vertices[c.boundary[i]], c.vertices[c.boundary[(i + 1) % c.boundary.size()]]);
  std::sort(directed.begin(), directed.end());
  std::vector<std::pair<std::uint32_t, std::uint32_t>> rim;
  for (auto [a, b] : directed)
    if (!std::binary_search(directed.begin(), directed.end(), std::pair{b, a})) rim.emplace_back(a, b);
  for (const auto& loop : chain_edges(rim)) {
    std::size_t fixed = 0;
    for (auto v : loop) fixed += v < always.size() && always[v];
    if (fixed >= 3 || loop.size() < 3) continue;
    for (const std::uint32_t v : evenly_spaced(loop, 3))
      if (v < always.size()) always[v] = 1;
  }
  return always;
}

ProtectReport protect_keys(const BakedMesh& baked, LodKeys& keys, std::span<const float> levels,
                           std::span<const Tri> mesh_triangles, Executor* executor) {
  ProtectReport rep;
  // 1. What every level keeps beyond the corners.
  const std::vector<std::uint8_t> always = always_kept(baked, keys.size());
  std::vector<std::uint8_t> corner(keys.size(), 0);
  for (auto c : baked.corners)
    if (c < corner.size()) corner[c] = 1;
  for (std::size_t v = 0; v < keys.size(); ++v)
    if (always[v] && !corner[v]) keys[v] = 1.0f, ++rep.loop_vertices;

  // 2. Diagonals between linked boundary vertices, level by level.
  const std::vector<float> grid = levels.empty() ? default_grid() : std::vector<float>(levels.begin(), levels.end());
  // Each chart's triangulation stays alive from level to level (the kept
  // sets shrink: a few removals each), and charts run in parallel: the
  // vertices the guard adds are interior, so each belongs to one chart.
  const DiagonalGuard guard(baked, mesh_triangles);
  const std::size_t K = baked.charts.size();
  std::vector<DynamicRegular> rt;
  rt.reserve(K);
  for (const BakedChart& ch : baked.charts) rt.emplace_back(ch.uv, ch.weights);
  std::vector<std::size_t> raised(K, 0), unresolved(K, 0), left(K, 0);
  for (float level : grid) {
    std::vector<std::uint8_t> kept = kept_vertices(baked, keys, level);
    const float raised_key = std::clamp(1.0f - std::clamp(level, 0.0f, 1.0f), 0.0f, 1.0f);
    parallel_for(executor, K, [&](std::size_t c) {
      const BakedChart& ch = baked.charts[c];
      std::vector<std::uint8_t> keep(ch.vertices.size(), 0);
      for (std::size_t i = 0; i < ch.vertices.size(); ++i) keep[i] = ch.vertices[i] < kept.size() && kept[ch.vertices[i]];
      std::size_t count = 0;
      for (auto k : keep) count += k;
      if (count < 3) return;
      rt[c].assign(keep);
      std::vector<std::uint32_t> added;
      // A diagonal left unresolved at the level before is an old edge now:
      // check every face while one is left (points only go, so a guard
      // vertex may be free now).
      const bool check_all = left[c] > 0;
      left[c] = 0;
      guard.repair(std::uint32_t(c), rt[c], added, &left[c], check_all);
      unresolved[c] += left[c];
      rt[c].clear_log();
      for (std::uint32_t i : added) {
        const std::uint32_t v = ch.vertices[i];
        if (keys[v] < raised_key) keys[v] = raised_key, ++raised[c];
      }
    }, 1);
  }
  for (std::size_t c = 0; c < K; ++c) rep.raised += raised[c], rep.unresolved += unresolved[c];
  return rep;
}

LodKeys primitive_keys(const AssetPrimitive& primitive) {
  if (primitive.morph) return {};
  const std::size_t n = primitive.source.mesh.positions.size();
  if (primitive.baked.lod_greedy.size() == n) return primitive.baked.lod_greedy;
  if (primitive.baked.lod_curvature.size() == n) return primitive.baked.lod_curvature;
  LodKeys keys = curvature_keys(welded_mesh(primitive.source));
  protect_keys(primitive.baked, keys);
  return keys;
}

}  // namespace rtm

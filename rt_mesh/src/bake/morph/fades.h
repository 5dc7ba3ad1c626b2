// What the morph bake does for the vertices that exist at one end only
// (morph/fades.cpp): when they fade (schedule_fades) and where they move
// (ChartSurface: the other side's surface point at their own uv).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <utility>
#include <vector>

#include "internal.h"
#include "rt_mesh/core/face_grid.h"
#include "rt_mesh/asset/morph.h"

namespace rtm::morph_detail {

/// The fade schedule (MorphSchedule::geometric): the vertices that leave
/// (present at t = 0 only) and those that arrive (t = 1 only) keep the order
/// in which the paper's w_min interpolation would cross the threshold, but
/// their crossing times are spread so that the number of inserted vertices
/// follows N0^(1 - t) N1^t: detail is traded at the same rate at every t
/// (2.9 % per 0.01 for 100k -> 5.6k vertices), never at once. The decision
/// values are rewritten as threshold + (tau - t) (leaving) or + (t - tau)
/// (arriving) in w_min's linear interpolation. O(V log V).
void schedule_fades(MorphMesh& m);

/// A side's chart as a surface over its disk: the point of the mesh whose
/// chart uv is x (the face containing x, barycentric), found by a uniform grid
/// over the faces' boxes; beyond every face (outside the polygon of its
/// boundary, near the circle) the nearest face's closest point. O(F) to build.
class ChartSurface {
  static constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

 public:
  explicit ChartSurface(const SideChart& sc) : sc_(sc) {
    std::vector<Vec2> uv(sc.mesh.positions.size());
    for (std::uint32_t v = 0; v < uv.size(); ++v) uv[v] = uv_of(sc, v);
    grid_.build(uv, sc.mesh.triangles);
    for (std::uint32_t l : sc.loop) {
      const Vec2 q = uv_of(sc, l);
      double a = std::atan2(q.y, q.x);
      if (a < 0) a += 2 * std::numbers::pi;
      rim_.emplace_back(a, l);
    }
    std::sort(rim_.begin(), rim_.end());
  }

  /// The point of the chart's boundary loop at this angle on the unit circle:
  /// between the two loop vertices around it, by angle.
  Vec3 on_loop(Vec2 x) const {
    const auto& P = sc_.mesh.positions;
    if (rim_.empty()) return {};
    const double two_pi = 2 * std::numbers::pi;
    double a = std::atan2(x.y, x.x);
    if (a < 0) a += two_pi;
    std::size_t hi = std::size_t(std::lower_bound(rim_.begin(), rim_.end(), std::pair(a, 0u)) - rim_.begin());
    const std::size_t lo = (hi + rim_.size() - 1) % rim_.size();
    hi %= rim_.size();
    double span = rim_[hi].first - rim_[lo].first, off = a - rim_[lo].first;
    if (span <= 0) span += two_pi;
    if (off < 0) off += two_pi;
    const double f = span > 0 ? std::clamp(off / span, 0.0, 1.0) : 0.0;
    return lerp(P[rim_[lo].second], P[rim_[hi].second], f);
  }

  Vec3 at(Vec2 x) const {
    const auto& tris = sc_.mesh.triangles;
    double best = -std::numeric_limits<double>::infinity();
    std::uint32_t face = kNone;
    std::array<double, 3> bary{};
    auto test = [&](std::uint32_t k) {
      const Tri& f = tris[k];
      const Vec2 a = uv_of(sc_, f[0]), b = uv_of(sc_, f[1]), cc = uv_of(sc_, f[2]);
      const double d = (b.x - a.x) * (cc.y - a.y) - (b.y - a.y) * (cc.x - a.x);
      if (!(std::abs(d) > 0)) return false;
      const double l1 = ((x.x - a.x) * (cc.y - a.y) - (x.y - a.y) * (cc.x - a.x)) / d;
      const double l2 = ((b.x - a.x) * (x.y - a.y) - (b.y - a.y) * (x.x - a.x)) / d;
      const double m = std::min({1 - l1 - l2, l1, l2});
      if (m > best) best = m, face = k, bary = {1 - l1 - l2, l1, l2};
      return m >= 0;
    };
    bool inside = false;
    for (const std::uint32_t k : grid_.candidates(x))
      if ((inside = test(k))) break;
    if (!inside)
      for (std::uint32_t k = 0; k < tris.size() && !inside; ++k) inside = test(k);  // rare: near the circle
    if (face == kNone) return {};
    if (!inside) {  // clamp onto the face: barycentrics below 0 to 0, renormalised
      double s = 0;
      for (double& l : bary) s += (l = std::max(l, 0.0));
      for (double& l : bary) l /= s;
    }
    const Tri& f = tris[face];
    const auto& P = sc_.mesh.positions;
    return {bary[0] * P[f[0]].x + bary[1] * P[f[1]].x + bary[2] * P[f[2]].x,
            bary[0] * P[f[0]].y + bary[1] * P[f[1]].y + bary[2] * P[f[2]].y,
            bary[0] * P[f[0]].z + bary[1] * P[f[1]].z + bary[2] * P[f[2]].z};
  }

 private:
  const SideChart& sc_;
  std::vector<std::pair<double, std::uint32_t>> rim_;  // loop vertices by angle
  FaceGrid grid_;
};

}  // namespace rtm::morph_detail

// Internal to the bake part: the other side of the removal order's error
// (bake/lod_error.h), the new surface against the original. Samples of the
// original measured to the new triangles miss a triangle bent across a
// crease: its corners and edges lie on both faces of the crease, its middle
// in the air, and no sample of the original is near that middle (issue 26,
// lod_error_test RemovalOrderReverse). So each new triangle's centroid and
// edge midpoints are measured too, to the original faces around the
// triangle's anchors (its vertices and the original vertices whose uv it now
// holds): an upper bound of their distance to the original surface, exact
// where the nearest original point is on one of those faces.
//
// Measured against two cheaper bounds (lod_bench, Hausdorff distance in %
// of the diagonal): the planes of the nearest anchor's faces (a
// lower bound: steep faces' planes pass near a probe that the faces do not)
// left the PR2 wheel at 2.72 % at 25 %; the faces of the nearest anchor only
// (an upper bound too coarse in flat regions, where the nearest point is
// past that fan) cost panda_link1 0.055 -> 0.117 % at 50 %. Every anchor's
// faces: wheel 1.36 % at 25 %, 0.43 % at 50 %, panda unchanged. Cost: the
// nearest anchor's faces first, the others only where that bound could raise
// the price, a bounding sphere per face, and only new edges probed: the
// removal order takes about 1.2x its time without this term.
#pragma once

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "rt_mesh/core/math.h"

namespace rtm {

class OriginalFaces {
 public:
  /// `tris`: a chart's original faces in local ids; `p3`: local 3D positions
  /// (the first `vertices` are the chart's vertices); `vtris`: per local
  /// vertex its faces. O(faces).
  void build(std::span<const Tri> tris, std::span<const Vec3> p3, std::size_t vertices,
             const std::vector<std::vector<std::uint32_t>>& vtris) {
    tris_.assign(tris.begin(), tris.end());
    radius_.resize(tris.size());
    for (std::size_t t = 0; t < tris.size(); ++t)  // a sphere about the first corner holds the face
      radius_[t] = float(std::max(distance(p3[tris[t][1]], p3[tris[t][0]]), distance(p3[tris[t][2]], p3[tris[t][0]])) *
                         (1 + 1e-6));
    fan_off_.assign(vertices + 1, 0);
    for (std::size_t i = 0; i < vertices; ++i) fan_off_[i + 1] = fan_off_[i] + std::uint32_t(vtris[i].size());
    fan_.clear();
    fan_.reserve(fan_off_[vertices]);
    for (std::size_t i = 0; i < vertices; ++i) fan_.insert(fan_.end(), vtris[i].begin(), vtris[i].end());
  }

  /// The error of new triangle (a, b, c) (3D corners): the largest distance
  /// of its centroid and edge midpoints (`probes`: bit 0 the centroid, bits
  /// 1-3 the midpoints of a-b, b-c, c-a) to the original faces around the
  /// anchors that `anchors(visit)` visits (local ids; ids past the chart's
  /// vertices, edge midpoints, are skipped: their faces are their ends').
  /// DBL_MAX: no anchor. Where the nearest anchor's faces alone already
  /// bound the error by `enough` (the price's largest distance so far), that
  /// bound is returned without the other anchors' faces: it cannot raise the
  /// largest distance, and its square adds at most what a sample does.
  template <class Anchors>
  double triangle_error(const Vec3& a, const Vec3& b, const Vec3& c, std::span<const Vec3> p3,
                        const Anchors& anchors, double enough, unsigned probes = 15) const {
    const Vec3 probe[4] = {(a + b + c) * (1 / 3.0), (a + b) * 0.5, (b + c) * 0.5, (c + a) * 0.5};
    double best[4], near[4] = {DBL_MAX, DBL_MAX, DBL_MAX, DBL_MAX};
    for (int i = 0; i < 4; ++i) best[i] = probes >> i & 1 ? DBL_MAX : 0;
    std::uint32_t at[4] = {UINT32_MAX, UINT32_MAX, UINT32_MAX, UINT32_MAX};
    auto face = [&](std::uint32_t f, int i) {
      const Tri& t = tris_[f];
      if (best[i] == 0 || distance(probe[i], p3[t[0]]) - radius_[f] >= best[i]) return;
      best[i] = std::min(best[i], distance(probe[i], closest_on_triangle(probe[i], p3[t[0]], p3[t[1]], p3[t[2]])));
    };
    // The nearest anchor's faces first (a small bound early skips most of the rest).
    anchors([&](std::uint32_t q) {
      if (q + 1 >= fan_off_.size()) return;
      for (int i = 0; i < 4; ++i)
        if (const double r = dot(probe[i] - p3[q], probe[i] - p3[q]); r < near[i]) near[i] = r, at[i] = q;
    });
    if (at[0] == UINT32_MAX) return DBL_MAX;
    for (int i = 0; i < 4; ++i)
      if (probes >> i & 1)
        for (std::uint32_t k = fan_off_[at[i]]; k < fan_off_[at[i] + 1]; ++k) face(fan_[k], i);
    if (const double bound = std::max(std::max(best[0], best[1]), std::max(best[2], best[3])); bound <= enough)
      return bound;
    anchors([&](std::uint32_t q) {
      if (q + 1 >= fan_off_.size()) return;
      for (std::uint32_t k = fan_off_[q]; k < fan_off_[q + 1]; ++k)
        for (int i = 0; i < 4; ++i)
          if (q != at[i]) face(fan_[k], i);
    });
    return std::max(std::max(best[0], best[1]), std::max(best[2], best[3]));
  }

  /// Prices a removal's fresh triangles (`placed`: the removed points and the
  /// fresh triangle whose uv holds each, UINT32_MAX for a chord) into its
  /// largest distance, sum of squares and largest price term: each at its
  /// centroid and the midpoints of the edges the removal makes:
  /// `edge_kind(x, y)` is 0 for an edge of the hole's polygon (there before,
  /// probed then), 1 for a diagonal (in two fresh triangles: probed once), 2
  /// for a boundary removal's chord.
  template <class EdgeKind>
  void price_fresh(std::span<const Tri> fresh, std::span<const std::pair<std::uint32_t, std::uint32_t>> placed,
                   std::span<const Vec3> p3, const EdgeKind& edge_kind, double& cost, double& sq_sum,
                   double& worst) const {
    thread_local std::vector<std::uint32_t> off, covered;  // per fresh triangle the original vertices it holds
    const std::size_t vertices = fan_off_.size() - 1;
    off.assign(fresh.size() + 1, 0);
    for (const auto& [q, at] : placed)
      if (at < fresh.size() && q < vertices) ++off[at + 1];
    for (std::size_t f = 0; f < fresh.size(); ++f) off[f + 1] += off[f];
    covered.resize(off.back());
    for (const auto& [q, at] : placed)
      if (at < fresh.size() && q < vertices) covered[off[at]++] = q;
    for (std::size_t f = fresh.size(); f > 0; --f) off[f] = off[f - 1];
    off[0] = 0;
    for (std::uint32_t f = 0; f < fresh.size(); ++f) {
      const Tri& t = fresh[f];
      unsigned probes = 1;
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t x = t[std::size_t(k)], y = t[std::size_t((k + 1) % 3)];
        if (const int kind = edge_kind(x, y); kind == 2 || (kind == 1 && x < y)) probes |= 2u << k;
      }
      const double e = triangle_error(p3[t[0]], p3[t[1]], p3[t[2]], p3, [&](auto&& anchor) {
        for (std::uint32_t q : t) anchor(q);
        for (std::uint32_t i = off[f]; i < off[f + 1]; ++i) anchor(covered[i]);
      }, cost, probes);
      if (!(e < DBL_MAX)) continue;
      cost = std::max(cost, e), sq_sum += e * e, worst = std::max(worst, e);
    }
  }

 private:
  std::vector<Tri> tris_;         // the chart's original faces, local ids
  std::vector<float> radius_;     // per face: a sphere about its first corner that holds it
  std::vector<std::uint32_t> fan_off_, fan_;  // per chart vertex its original faces (CSR)
};

}  // namespace rtm

// Internal to the bake part: the other side of the removal order's error
// (bake/lod_error.h), the new surface against the original. Samples of the
// original measured to the new triangles miss a triangle bent across a
// crease: its corners and edges lie on both faces of the crease, its middle
// in the air, and no sample of the original is near that middle (issue 26,
// lod_error_test RemovalOrderReverse). So each new triangle's centroid and
// edge midpoints are measured too, each to the planes of the original faces
// around the nearest of the triangle's anchors (its vertices and the
// original vertices whose uv it now holds), the nearest plane counting: a
// lower bound of the distance to those faces, so a flat or smoothly curved
// region costs what it did, while the bent triangle is priced.
#pragma once

#include <algorithm>
#include <array>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "rt_mesh/core/math.h"

namespace rtm {

class OriginalPlanes {
 public:
  /// `tris`: a chart's original faces in local ids; `p3`: local 3D positions
  /// (the first `vertices` are the chart's vertices); `vtris`: per local
  /// vertex its faces. O(faces).
  void build(std::span<const Tri> tris, std::span<const Vec3> p3, std::size_t vertices,
             const std::vector<std::vector<std::uint32_t>>& vtris) {
    normal_.resize(tris.size());
    for (std::size_t t = 0; t < tris.size(); ++t) {
      Vec3 n = cross(p3[tris[t][1]] - p3[tris[t][0]], p3[tris[t][2]] - p3[tris[t][0]]);
      const double len = std::sqrt(dot(n, n));
      n = len > 0 ? n * (1 / len) : Vec3{0, 0, 0};  // a degenerate face bounds nothing
      normal_[t] = {float(n.x), float(n.y), float(n.z)};
    }
    fan_off_.assign(vertices + 1, 0);
    for (std::size_t i = 0; i < vertices; ++i) fan_off_[i + 1] = fan_off_[i] + std::uint32_t(vtris[i].size());
    fan_.clear();
    fan_.reserve(fan_off_[vertices]);
    for (std::size_t i = 0; i < vertices; ++i) fan_.insert(fan_.end(), vtris[i].begin(), vtris[i].end());
  }

  /// The error of new triangle (a, b, c) (3D corners) over the anchors
  /// `anchors` (local ids; ids past the chart's vertices, edge midpoints,
  /// are skipped: their faces are their ends' faces). DBL_MAX: no anchor.
  template <class Anchors>
  double triangle_error(const Vec3& a, const Vec3& b, const Vec3& c, std::span<const Vec3> p3,
                        const Anchors& anchors) const {
    const Vec3 probe[4] = {(a + b + c) * (1 / 3.0), (a + b) * 0.5, (b + c) * 0.5, (c + a) * 0.5};
    double far[4] = {DBL_MAX, DBL_MAX, DBL_MAX, DBL_MAX}, near[4] = {DBL_MAX, DBL_MAX, DBL_MAX, DBL_MAX};
    anchors([&](std::uint32_t q) {
      if (q + 1 >= fan_off_.size()) return;
      for (int i = 0; i < 4; ++i) {
        const Vec3 d = probe[i] - p3[q];
        const double r = dot(d, d);
        if (r >= near[i]) continue;
        near[i] = r, far[i] = DBL_MAX;
        for (std::uint32_t k = fan_off_[q]; k < fan_off_[q + 1]; ++k) {
          const auto& n = normal_[fan_[k]];
          far[i] = std::min(far[i], std::abs(double(n[0]) * d.x + double(n[1]) * d.y + double(n[2]) * d.z));
        }
      }
    });
    return std::max(std::max(far[0], far[1]), std::max(far[2], far[3]));
  }

 private:
  std::vector<std::array<float, 3>> normal_;  // per original face, unit (float: an error estimate)
  std::vector<std::uint32_t> fan_off_, fan_;  // per chart vertex its original faces (CSR)
};

}  // namespace rtm

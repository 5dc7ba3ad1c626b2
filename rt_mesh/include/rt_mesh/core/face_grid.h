// rt_mesh/core/face_grid.h — point location in a planar triangulation over
// the unit disk's square [-1, 1]^2: a uniform grid of face lists (CSR), each
// face listed in every cell its bounding box touches. What the morph's end
// liftings (runtime/morph_eval.cpp) and the morph bake's chart surfaces
// (bake/morph/fades.h) look points up in.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "rt_mesh/core/math.h"

namespace rtm {

class FaceGrid {
 public:
  FaceGrid() = default;
  /// Buckets `faces` (ids into `points`) into about F / 2 cells. O(F + cells).
  void build(std::span<const Vec2> points, std::span<const Tri> faces);
  /// The faces whose boxes touch x's cell (x clamped into the square).
  std::span<const std::uint32_t> candidates(Vec2 x) const {
    const std::size_t c = cell_of(x);
    return {list_.data() + start_[c], list_.data() + start_[c + 1]};
  }
  std::size_t cells() const { return g_ * g_; }
  std::size_t cell_of(Vec2 x) const { return cell(x.y) * g_ + cell(x.x); }

 private:
  std::size_t cell(double v) const {
    const double c = (v + 1.0) * 0.5 * double(g_);  // clamped below: floor of a non-negative value
    return c <= 0 ? 0 : (c >= double(g_ - 1) ? g_ - 1 : std::size_t(c));
  }
  std::size_t g_ = 1;
  std::vector<std::uint32_t> start_{0, 0}, list_;
};

}  // namespace rtm

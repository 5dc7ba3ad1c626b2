// The uniform face grid (core/face_grid.h).
#include "rt_mesh/core/face_grid.h"

#include <algorithm>
#include <cmath>

namespace rtm {

void FaceGrid::build(std::span<const Vec2> p, std::span<const Tri> faces) {
  g_ = std::max<std::size_t>(1, std::size_t(std::sqrt(double(faces.size()) / 2.0)));
  start_.assign(g_ * g_ + 1, 0);
  auto cells = [&](const Tri& f, auto&& visit) {
    double x0 = 2, y0 = 2, x1 = -2, y1 = -2;
    for (std::uint32_t v : f)
      x0 = std::min(x0, p[v].x), y0 = std::min(y0, p[v].y), x1 = std::max(x1, p[v].x), y1 = std::max(y1, p[v].y);
    const std::size_t i0 = cell(x0), i1 = cell(x1), j0 = cell(y0), j1 = cell(y1);
    for (std::size_t j = j0; j <= j1; ++j)
      for (std::size_t i = i0; i <= i1; ++i) visit(j * g_ + i);
  };
  for (const Tri& f : faces) cells(f, [&](std::size_t c) { ++start_[c + 1]; });
  for (std::size_t c = 0; c < g_ * g_; ++c) start_[c + 1] += start_[c];
  std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
  list_.resize(start_.back());
  for (std::uint32_t k = 0; k < faces.size(); ++k) cells(faces[k], [&](std::size_t c) { list_[fill[c]++] = k; });
}

}  // namespace rtm

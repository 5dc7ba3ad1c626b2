// Triangle-for-triangle comparison of a rebuilt triangulation with its reference.
#include <algorithm>

#include "rt_mesh/regular.h"

namespace rtm {

TriangleComparison compare_triangles(std::span<const Tri> reference, std::span<const Tri> rebuilt) {
  const std::vector<Tri> a = canonical_triangles(reference), b = canonical_triangles(rebuilt);
  TriangleComparison c;
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (a[i] == b[j]) {
      ++c.matched, ++i, ++j;
    } else if (a[i] < b[j]) {
      ++c.missing, ++i;
    } else {
      ++c.extra, ++j;
    }
  }
  c.missing += a.size() - i;
  c.extra += b.size() - j;
  return c;
}

double power_distance(Vec2 p, double w, Vec2 x) {
  const double dx = p.x - x.x, dy = p.y - x.y;
  return dx * dx + dy * dy - w;
}

}  // namespace rtm

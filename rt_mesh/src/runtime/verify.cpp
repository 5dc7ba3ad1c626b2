// Verification of stored charts (runtime/verify.h).
#include "rt_mesh/runtime/verify.h"

#include <algorithm>

#include "rt_mesh/core/triangulation.h"
#include "rt_mesh/runtime/rebuilder.h"

namespace rtm {

VerifyReport verify_charts(std::span<const BakedChart> charts, std::span<const Tri> triangles,
                           std::span<const std::uint32_t> weld) {
  auto mapped = [&](Tri t) {
    if (!weld.empty())
      for (auto& v : t) v = weld[v];
    return t;
  };
  std::vector<Tri> ref;
  ref.reserve(triangles.size());
  for (const Tri& t : triangles) ref.push_back(mapped(t));
  ref = canonical_triangles(ref);
  std::vector<std::uint32_t> used(ref.size(), 0);
  VerifyReport r;
  r.charts = charts.size();
  for (std::uint32_t c = 0; c < charts.size(); ++c) {
    RegularTriangulation rt = rebuild_chart(charts[c]);
    for (Tri& t : rt.triangles) t = mapped(t);
    std::size_t extra = 0;
    for (const Tri& t : canonical_triangles(rt.triangles)) {
      auto it = std::lower_bound(ref.begin(), ref.end(), t);
      if (it == ref.end() || *it != t) {
        ++extra;
      } else {
        ++used[std::size_t(it - ref.begin())];
      }
    }
    r.mismatched_triangles += extra;
    r.hidden_vertices += rt.hidden;
    if (extra == 0 && rt.hidden == 0) {
      ++r.exact_charts;
    } else {
      r.bad_charts.push_back(c);
    }
  }
  for (std::uint32_t u : used)
    if (u != 1) r.mismatched_triangles += u == 0 ? 1 : u - 1;
  return r;
}

}  // namespace rtm

// Kept-vertex selection and incremental per-chart rebuild.
#include "rt_mesh/select.h"

#include "rt_mesh/lod.h"

#include <algorithm>

namespace rtm {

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

ChartRebuilder::ChartRebuilder(const BakedMesh& baked)
    : baked_(baked), guard_(baked), last_keep_(baked.charts.size()), per_chart_(baked.charts.size()) {}

const std::vector<Tri>& ChartRebuilder::rebuild(std::span<const std::uint8_t> kept) {
  last_rebuilt_ = 0;
  std::vector<std::uint8_t> keep;
  for (std::size_t c = 0; c < baked_.charts.size(); ++c) {
    const BakedChart& chart = baked_.charts[c];
    keep.resize(chart.vertices.size());
    for (std::size_t i = 0; i < chart.vertices.size(); ++i) {
      const std::uint32_t v = chart.vertices[i];
      keep[i] = v < kept.size() && kept[v];
    }
    // Boundary vertices that are corners are kept regardless (kept_vertices
    // already does it; a caller-made kept set may not).
    if (!first_ && keep == last_keep_[c]) continue;
    std::size_t count = 0;
    for (auto k : keep) count += k;
    if (count < 3) {
      per_chart_[c].clear();
    } else {
      // The kept set as asked, plus the interior vertices DiagonalGuard adds
      // so no diagonal between linked boundary vertices can double an edge.
      std::vector<std::uint8_t> guarded = keep;
      guard_.repair(static_cast<std::uint32_t>(c), guarded, nullptr, &per_chart_[c]);
    }
    last_keep_[c] = keep;
    ++last_rebuilt_;
  }
  first_ = false;
  all_.clear();
  for (const auto& tris : per_chart_) all_.insert(all_.end(), tris.begin(), tris.end());
  return all_;
}

}  // namespace rtm

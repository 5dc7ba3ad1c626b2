// Index buffer bounds and assembly (runtime/indices.h).
#include "rt_mesh/runtime/indices.h"

#include "rt_mesh/runtime/executor.h"

#include <algorithm>

namespace rtm {

namespace {

template <class Charts>
std::size_t capacity_of(const Charts& charts) {
  std::size_t tris = 0;
  for (const auto& c : charts)
    if (c.vertices.size() >= 3) tris += 2 * c.vertices.size() - 5;
  return std::max<std::size_t>(3, 3 * tris);
}

}  // namespace

std::size_t index_capacity(const BakedMesh& baked) { return capacity_of(baked.charts); }

std::size_t index_capacity(const AssetPrimitive& primitive) {
  return primitive.morph ? capacity_of(primitive.morph->charts) : capacity_of(primitive.baked.charts);
}

std::vector<std::uint32_t> vertex_charts(const AssetPrimitive& primitive) {
  const std::size_t n = primitive.source.mesh.positions.size();
  std::vector<std::uint32_t> chart(n, UINT32_MAX);
  if (primitive.morph)  // the union vertices of both ends: their first morph chart
    for (std::size_t c = 0; c < primitive.morph->charts.size(); ++c)
      for (std::uint32_t v : primitive.morph->charts[c].vertices)
        if (v < n && chart[v] == UINT32_MAX) chart[v] = static_cast<std::uint32_t>(c);
  for (std::size_t c = 0; c < primitive.baked.charts.size(); ++c)
    for (std::uint32_t v : primitive.baked.charts[c].vertices)
      if (v < n && chart[v] == UINT32_MAX) chart[v] = static_cast<std::uint32_t>(c);
  const auto& weld = primitive.source.weld;
  for (std::size_t v = 0; v < n; ++v) {
    if (chart[v] == UINT32_MAX && weld.size() == n && weld[v] < n) chart[v] = chart[weld[v]];
    if (chart[v] == UINT32_MAX) chart[v] = 0;
  }
  return chart;
}

std::size_t assemble_indices(std::span<const std::vector<Tri>> per_chart, std::span<const std::uint32_t> vertex_chart,
                             std::span<std::uint32_t> out, Executor* executor) {
  std::vector<std::size_t> offset(per_chart.size() + 1, 0);
  for (std::size_t c = 0; c < per_chart.size(); ++c) offset[c + 1] = offset[c] + 3 * per_chart[c].size();
  parallel_for(executor, per_chart.size(), [&](std::size_t c) {
    std::size_t k = offset[c];
    for (const Tri& t : per_chart[c]) {
      int first = 0;
      for (int i = 0; i < 3; ++i)
        if (t[std::size_t(i)] < vertex_chart.size() && vertex_chart[t[std::size_t(i)]] == c) {
          first = i;
          break;
        }
      out[k++] = t[std::size_t(first)];
      out[k++] = t[std::size_t((first + 1) % 3)];
      out[k++] = t[std::size_t((first + 2) % 3)];
    }
  });
  return offset.back();
}

}  // namespace rtm

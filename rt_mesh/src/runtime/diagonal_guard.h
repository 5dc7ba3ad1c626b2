// Internal to the runtime part: the linked-diagonal guard that ChartRebuilder
// runs on every chart it rebuilds and protect_keys() runs over a grid of
// levels (docs/DESIGN.md "Crack-free boundaries").
#pragma once

#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "rt_mesh/asset/baked.h"
#include "rt_mesh/core/math.h"

namespace rtm {

/// At coarse levels a chart's regular triangulation can hold a diagonal
/// between two of its boundary vertices that also share another chart, and
/// that chart may build the same edge: an edge in four faces. repair() adds
/// interior vertices (strictly inside the kept boundary polygon, nearest to
/// the diagonal's midpoint) to `keep` (chart-local flags) until the chart's
/// regular triangulation has no such diagonal that is not an edge of the
/// chart's full triangulation. Returns the added chart-local vertices;
/// `unresolved` counts diagonals no vertex removed; `triangles` receives the
/// final triangulation. One per thread (it caches per-chart data); the
/// BakedMesh must outlive it.
class DiagonalGuard {
 public:
  explicit DiagonalGuard(const BakedMesh& baked);
  std::vector<std::uint32_t> repair(std::uint32_t chart, std::vector<std::uint8_t>& keep,
                                    std::size_t* unresolved = nullptr, std::vector<Tri>* triangles = nullptr);

 private:
  const BakedMesh& baked_;
  std::unordered_map<std::uint32_t, std::vector<std::uint32_t>> charts_of_;  // boundary vertex -> charts
  std::vector<std::vector<std::uint64_t>> full_edges_;
  std::vector<std::uint8_t> full_done_;
};

}  // namespace rtm

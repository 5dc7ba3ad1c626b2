// rt_mesh/runtime/indices.h — index buffers from rebuilt charts: their size
// bound (so a caller sizes its buffer once, meshoptimizer style) and their
// assembly into the caller's span.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "rt_mesh/asset/baked.h"
#include "rt_mesh/asset/scene.h"
#include "rt_mesh/core/math.h"

namespace rtm {

class Executor;  // runtime/executor.h

/// Upper bound of the index count of any rebuild: a regular triangulation of
/// n' <= n points with h' >= 3 hull vertices has 2n' - h' - 2 <= 2n - 5
/// triangles, summed over charts, times 3. At least 3. O(charts).
std::size_t index_capacity(const BakedMesh& baked);
/// The same for an asset primitive: a morph asset's bound comes from its
/// morph charts (the union of both ends' vertices).
std::size_t index_capacity(const AssetPrimitive& primitive);

/// Per attribute vertex of the primitive: the first chart that holds it (a
/// morph asset: its first morph chart; welded duplicates take their
/// representative's; 0 when none does). O(V + chart sizes).
std::vector<std::uint32_t> vertex_charts(const AssetPrimitive& primitive);

/// Writes the index list for per-chart triangles: chart by chart, each
/// triangle rotated (winding kept) so that its first vertex — the provoking
/// vertex that gives a flat chart id — belongs to that chart where one does.
/// Returns the number of indices written. Precondition: `out` holds them all
/// (index_capacity() is enough). O(indices); charts in parallel on
/// `executor` (null: this thread).
std::size_t assemble_indices(std::span<const std::vector<Tri>> per_chart, std::span<const std::uint32_t> vertex_chart,
                             std::span<std::uint32_t> out, Executor* executor = nullptr);

}  // namespace rtm

// rt_mesh/runtime/verify.h — does every chart rebuild its faces exactly from
// the stored values? (docs/DESIGN.md "Verification is mandatory".)
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <span>
#include <vector>

#include "rt_mesh/asset/baked.h"
#include "rt_mesh/asset/scene.h"
#include "rt_mesh/core/math.h"

namespace rtm {

struct VerifyReport {
  std::size_t charts = 0, exact_charts = 0;
  std::size_t mismatched_triangles = 0;  ///< rebuilt but not in the mesh, or in the mesh but not rebuilt
  std::size_t hidden_vertices = 0;
  std::vector<std::uint32_t> bad_charts;
  bool exact() const { return exact_charts == charts && mismatched_triangles == 0 && hidden_vertices == 0; }
};

/// Rebuilds every chart from its stored values and checks that together they
/// give exactly `triangles` (compared in the ids of `weld`, which maps each
/// vertex to its topological representative; empty = identity), each mesh
/// triangle once. O(n log n) over all charts; any thread.
VerifyReport verify_charts(std::span<const BakedChart> charts, std::span<const Tri> triangles,
                           std::span<const std::uint32_t> weld = {});

/// Every chart's faces (by face_chart) must form a disk over exactly the
/// chart's vertices, bounded by its stored boundary loop: one connected
/// piece, every edge in at most two of its faces, Euler characteristic 1, and
/// the boundary edges exactly the stored loop's. (The rebuild never reads
/// face_chart, so verify_charts cannot see this.) The first problem, or
/// nullopt. O(F log F).
std::optional<std::string> chart_faces_problem(const AssetPrimitive& primitive);

}  // namespace rtm

// rt_mesh/cgal/regular_cgal.h — CGAL's Regular_triangulation_2 and exact
// kernel behind a plain interface: the tests' oracle for the runtime's own
// kernel (core/regular.h, core/predicates.h) and the benchmarks' baseline.
//
// License boundary: CGAL's 2D triangulation packages are GPL-3.0-or-later.
// This folder is the only place rtmesh includes them; its target
// rtmesh::cgal is linked by the tests, the benchmarks and the CLI (for
// `rtmesh bench`'s baseline), never by core, asset, runtime, bake or the
// engine — what a game links (ctest include_rules, install_and_embed).
#pragma once

#include <cstdint>
#include <span>

#include "rt_mesh/core/math.h"
#include "rt_mesh/core/regular.h"

namespace rtm::cgal {

/// CGAL Regular_triangulation_2 (exact predicates, spatially sorted range
/// insertion) of the weighted points; triangles in `ids` (empty: indices).
RegularTriangulation regular_triangulation(std::span<const Vec2> points, std::span<const double> weights,
                                           std::span<const std::uint32_t> ids = {});
/// Same for float32 values as stored.
RegularTriangulation regular_triangulation(std::span<const float> uv_xy, std::span<const float> weights,
                                           std::span<const std::uint32_t> ids = {});

/// CGAL's exact orientation: +1 counter-clockwise, -1 clockwise, 0 collinear.
int orientation(Vec2 a, Vec2 b, Vec2 c);
/// CGAL's power_side_of_oriented_power_circle_2 for a counter-clockwise
/// triangle, negated to rtm::power_test's convention (+1: q does not conflict).
int power_test(Vec2 p0, double w0, Vec2 p1, double w1, Vec2 p2, double w2, Vec2 q, double wq);
/// The three-point (collinear) version, negated likewise.
int power_test_collinear(Vec2 p0, double w0, Vec2 p1, double w1, Vec2 q, double wq);

}  // namespace rtm::cgal

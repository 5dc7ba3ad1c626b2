// Internal: the linear local-convexity rows of paper eq. (5), in scale-free form.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "rt_mesh/core/triangulation.h"

namespace rtm::detail {

/// Similarity that maps the points into the unit box around the origin.
/// Power distances are translation invariant and scale by s^2, so weights
/// computed on unit points are multiplied by scale^2 to return.
struct UnitFrame {
  Vec2 center;
  double scale = 1;
  Vec2 to_unit(Vec2 p) const { return {(p.x - center.x) / scale, (p.y - center.y) / scale}; }
};

UnitFrame unit_frame(std::span<const Vec2> points);

/// value(w) = sum_m c[m] * (|q_m|^2 - w_m) over up to four vertices (unused
/// slots have c = 0). For an interior edge (j,k) between counter-clockwise
/// triangles (i,j,k) and (l,k,j) it is the lifted orientation determinant
/// divided by both doubled areas — the edge's stress in the lift, > 0 iff the
/// edge is locally convex. For a collinear boundary vertex it is the 1D second
/// difference along its hull side.
struct Row {
  std::array<std::uint32_t, 4> v{};
  std::array<double, 4> c{};
  double lifted_constant = 0;  ///< sum_m c[m] |q_m|^2

  double value(std::span<const double> unit_w) const {
    double s = lifted_constant;
    for (int m = 0; m < 4; ++m) s -= c[m] * unit_w[v[m]];
    return s;
  }
};

std::vector<Row> convexity_rows(std::span<const Vec2> unit_points, const TriangulationInfo& info);

std::vector<Vec2> to_unit(std::span<const Vec2> points, const UnitFrame& frame);

}  // namespace rtm::detail

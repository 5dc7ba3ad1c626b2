// Closed-form weights by Maxwell–Cremona lifting (beyond the paper; docs/DESIGN.md
// "Weights in closed form"). A planar framework in equilibrium under positive
// edge stresses lifts to a convex polyhedral surface: crossing an interior
// edge (j,k) from the triangle on its left to the one on its right changes the
// gradient by -stress * J(p_k - p_j), J the rotation by +90 degrees. The
// heights h give the weights w = |p|^2 - h, so the regular triangulation of
// the weighted points is exactly the lifted triangulation.
#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>

#include <cmath>
#include <array>
#include <limits>
#include <unordered_map>

#include "rows.h"
#include "rt_mesh/core/weights.h"

namespace rtm {
namespace {

// Equilibrium residual of every interior vertex: sum_u stress_vu (q_u - q_v),
// and the scale it is relative to: sum_u stress_vu |q_u - q_v|.
struct Residual {
  std::vector<Vec2> r;
  std::vector<double> scale;
};

Residual residuals(std::span<const Vec2> q, const TriangulationInfo& info, std::span<const double> stress) {
  Residual res{std::vector<Vec2>(q.size()), std::vector<double>(q.size(), 0.0)};
  for (std::size_t e = 0; e < info.interior_edges.size(); ++e) {
    const auto& ed = info.interior_edges[e];
    const double dx = q[ed.k].x - q[ed.j].x, dy = q[ed.k].y - q[ed.j].y;
    const double s = stress[e];
    res.r[ed.j].x += s * dx, res.r[ed.j].y += s * dy;
    res.r[ed.k].x -= s * dx, res.r[ed.k].y -= s * dy;
    const double len = std::hypot(dx, dy) * std::abs(s);
    res.scale[ed.j] += len, res.scale[ed.k] += len;
  }
  return res;
}

}  // namespace

Result<std::vector<double>> lift_weights(const Triangulation2& t, const TriangulationInfo& info,
                                         std::span<const double> stress) {
  const std::size_t n = t.points.size();
  if (stress.size() != info.interior_edges.size())
    return make_error("edge_stress: " + std::to_string(stress.size()) + " values for " +
                      std::to_string(info.interior_edges.size()) + " interior edges");
  for (std::size_t e = 0; e < stress.size(); ++e) {
    if (!(stress[e] > 0) || !std::isfinite(stress[e]))
      return make_error("edge_stress[" + std::to_string(e) + "]: must be positive and finite");
  }
  const detail::UnitFrame frame = detail::unit_frame(t.points);
  const std::vector<Vec2> q = detail::to_unit(t.points, frame);

  const Residual res = residuals(q, info, stress);
  double worst = 0;
  std::size_t worst_v = 0;
  for (std::size_t v = 0; v < n; ++v) {
    if (info.on_boundary[v] || res.scale[v] == 0) continue;
    const double rel = std::hypot(res.r[v].x, res.r[v].y) / res.scale[v];
    if (rel > worst) worst = rel, worst_v = v;
  }
  if (worst > 1e-9)
    return make_error("points[" + std::to_string(worst_v) +
                      "]: not in equilibrium under the edge stresses (relative residual " +
                      std::to_string(worst) + "), so the lifting does not apply");

  // Interior edges of each triangle (at most three), as edge indices.
  std::vector<std::array<std::uint32_t, 3>> tri_edges(info.triangles.size(), {UINT32_MAX, UINT32_MAX, UINT32_MAX});
  auto attach = [&](std::uint32_t f, std::uint32_t e) {
    for (auto& slot : tri_edges[f])
      if (slot == UINT32_MAX) return void(slot = e);
  };
  for (std::uint32_t e = 0; e < info.interior_edges.size(); ++e) {
    attach(info.interior_edges[e].tri_left, e);
    attach(info.interior_edges[e].tri_right, e);
  }

  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<Vec2> grad(info.triangles.size(), Vec2{nan, nan});
  std::vector<double> h(n, nan);
  grad[0] = {0, 0};
  for (std::uint32_t v : info.triangles[0]) h[v] = 0;
  std::vector<std::uint32_t> queue{0};
  queue.reserve(info.triangles.size());
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const std::uint32_t f = queue[head];
    for (std::uint32_t e : tri_edges[f]) {
      if (e == UINT32_MAX) continue;
      const InteriorEdge& ed = info.interior_edges[e];
      const bool from_left = ed.tri_left == f;
      const std::uint32_t to = from_left ? ed.tri_right : ed.tri_left;
      if (!std::isnan(grad[to].x)) continue;
      const double ex = q[ed.k].x - q[ed.j].x, ey = q[ed.k].y - q[ed.j].y;
      const double sign = from_left ? -1.0 : 1.0;  // J(e) = (-ey, ex)
      grad[to] = {grad[f].x + sign * stress[e] * -ey, grad[f].y + sign * stress[e] * ex};
      const std::uint32_t base = ed.j;
      for (std::uint32_t v : info.triangles[to]) {
        if (std::isnan(h[v]))
          h[v] = h[base] + grad[to].x * (q[v].x - q[base].x) + grad[to].y * (q[v].y - q[base].y);
      }
      queue.push_back(to);
    }
  }
  std::vector<double> w(n);
  const double s2 = frame.scale * frame.scale;
  for (std::size_t v = 0; v < n; ++v) {
    if (std::isnan(h[v])) return make_error("points[" + std::to_string(v) + "]: not reached by the lifting walk");
    w[v] = (q[v].x * q[v].x + q[v].y * q[v].y - h[v]);
  }
  subtract_affine_fit(q, w);
  for (double& x : w) x *= s2;
  return w;
}

Result<std::vector<double>> rebalance_stress(const Triangulation2& t, const TriangulationInfo& info,
                                             std::span<const double> stress) {
  const std::size_t n = t.points.size();
  const std::size_t m = info.interior_edges.size();
  if (stress.size() != m) return make_error("edge_stress: wrong count");
  const detail::UnitFrame frame = detail::unit_frame(t.points);
  const std::vector<Vec2> q = detail::to_unit(t.points, frame);

  // Unknowns: a stress change per interior edge. Equations: 2 per interior
  // vertex, A d = -r. Minimum-norm solution d = A^T (A A^T)^{-1} (-r).
  std::vector<int> eq_of(n, -1);
  int eqs = 0;
  for (std::size_t v = 0; v < n; ++v)
    if (!info.on_boundary[v]) eq_of[v] = eqs, eqs += 2;
  if (eqs == 0) return std::vector<double>(stress.begin(), stress.end());

  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(8 * m);
  for (std::size_t e = 0; e < m; ++e) {
    const auto& ed = info.interior_edges[e];
    const double dx = q[ed.k].x - q[ed.j].x, dy = q[ed.k].y - q[ed.j].y;
    if (eq_of[ed.j] >= 0) {
      trip.emplace_back(eq_of[ed.j], int(e), dx), trip.emplace_back(eq_of[ed.j] + 1, int(e), dy);
    }
    if (eq_of[ed.k] >= 0) {
      trip.emplace_back(eq_of[ed.k], int(e), -dx), trip.emplace_back(eq_of[ed.k] + 1, int(e), -dy);
    }
  }
  Eigen::SparseMatrix<double> A(eqs, static_cast<int>(m));
  A.setFromTriplets(trip.begin(), trip.end());
  const Residual res = residuals(q, info, stress);
  Eigen::VectorXd rhs(eqs);
  for (std::size_t v = 0; v < n; ++v)
    if (eq_of[v] >= 0) rhs[eq_of[v]] = -res.r[v].x, rhs[eq_of[v] + 1] = -res.r[v].y;

  Eigen::SparseMatrix<double> AAt = A * A.transpose();
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(AAt);
  if (solver.info() != Eigen::Success) return make_error("rebalance_stress: factorization failed");
  std::vector<double> out(stress.begin(), stress.end());
  // Two rounds of refinement: the normal equations lose some digits.
  for (int round = 0; round < 3; ++round) {
    const Eigen::VectorXd y = solver.solve(rhs);
    const Eigen::VectorXd d = A.transpose() * y;
    for (std::size_t e = 0; e < m; ++e) out[e] += d[static_cast<Eigen::Index>(e)];
    const Residual r2 = residuals(q, info, out);
    for (std::size_t v = 0; v < n; ++v)
      if (eq_of[v] >= 0) rhs[eq_of[v]] = -r2.r[v].x, rhs[eq_of[v] + 1] = -r2.r[v].y;
  }
  for (std::size_t e = 0; e < m; ++e) {
    if (!(out[e] > 0))
      return make_error("rebalance_stress: edge (" + std::to_string(info.interior_edges[e].j) + "," +
                        std::to_string(info.interior_edges[e].k) + ") needs a non-positive stress");
  }
  return out;
}

}  // namespace rtm

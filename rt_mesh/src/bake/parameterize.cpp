// Tutte embeddings of disk-like meshes onto the unit disk (paper §IV).
#include "rt_mesh/bake/parameterize.h"

#include "rt_mesh/core/topology.h"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace rtm {
namespace {

double len(Vec3 a, Vec3 b) { return std::sqrt((a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) + (a.z - b.z) * (a.z - b.z)); }
double cot_at(Vec3 o, Vec3 a, Vec3 b) {
  const double ux = a.x - o.x, uy = a.y - o.y, uz = a.z - o.z, vx = b.x - o.x, vy = b.y - o.y, vz = b.z - o.z;
  const double dot = ux * vx + uy * vy + uz * vz;
  const double cx = uy * vz - uz * vy, cy = uz * vx - ux * vz, cz = ux * vy - uy * vx;
  const double cr = std::sqrt(cx * cx + cy * cy + cz * cz);
  return cr > 0 ? dot / cr : 0.0;
}

}  // namespace

Result<DiskMap> tutte_disk(const Mesh& mesh, EdgeWeighting weighting) {
  auto loop = disk_boundary_loop(mesh);
  if (!loop) return loop.error();
  // Boundary on the unit circle by 3D arc length, counter-clockwise.
  const std::size_t nb = loop->size();
  std::vector<double> cum(nb + 1, 0.0);
  for (std::size_t i = 0; i < nb; ++i)
    cum[i + 1] = cum[i] + len(mesh.positions[(*loop)[i]], mesh.positions[(*loop)[(i + 1) % nb]]);
  std::vector<Vec2> at(nb);
  for (std::size_t i = 0; i < nb; ++i) {
    const double a = 2 * std::numbers::pi * (cum[i] / cum[nb]);
    at[i] = {std::cos(a), std::sin(a)};
  }
  return tutte_disk_fixed(mesh, *loop, at, weighting);
}

Result<DiskMap> tutte_disk_fixed(const Mesh& mesh, std::span<const std::uint32_t> loop,
                                 std::span<const Vec2> loop_uv, EdgeWeighting weighting) {
  const std::size_t n = mesh.positions.size();
  if (loop.size() != loop_uv.size() || loop.size() < 3)
    return make_error("mesh: boundary loop and its uv differ in size or have fewer than 3 vertices");
  DiskMap map;
  map.boundary.assign(loop.begin(), loop.end());
  // Edge weights, one per edge of the table (in key order: deterministic sums).
  const EdgeTable edges(mesh.triangles);
  std::vector<double> weight(edges.edge_count(), 0.0);
  for (std::uint32_t e = 0; e < edges.edge_count(); ++e) {
    for (std::uint32_t side : edges.sides(e)) {
      const Tri& t = mesh.triangles[side / 3];
      const std::uint32_t a = t[side % 3], b = t[(side % 3 + 1) % 3], o = t[(side % 3 + 2) % 3];
      weight[e] += weighting == EdgeWeighting::uniform
                       ? 0.5
                       : 0.5 * cot_at(mesh.positions[o], mesh.positions[a], mesh.positions[b]);
    }
  }
  if (weighting == EdgeWeighting::uniform) {
    for (double& w : weight) w = 1.0;
  } else {
    double mean = 0;
    for (double w : weight) mean += std::abs(w);
    mean /= double(weight.size());
    for (double& w : weight) w = std::max(w, 1e-2 * mean);  // clamp: symmetric, positive
  }

  map.uv.assign(n, Vec2{});
  std::vector<bool> fixed(n, false);
  for (std::size_t i = 0; i < loop.size(); ++i) {
    if (loop[i] >= n) return make_error("boundary loop: vertex " + std::to_string(loop[i]) + " out of range");
    map.uv[loop[i]] = loop_uv[i];
    fixed[loop[i]] = true;
  }
  std::vector<int> col(n, -1);
  int m = 0;
  for (std::size_t v = 0; v < n; ++v)
    if (!fixed[v]) col[v] = m++;
  if (m > 0) {
    std::vector<Eigen::Triplet<double>> trip;
    Eigen::VectorXd bx = Eigen::VectorXd::Zero(m), by = Eigen::VectorXd::Zero(m);
    std::vector<double> diag(m, 0.0);
    for (std::uint32_t e = 0; e < edges.edge_count(); ++e) {
      const double w = weight[e];
      const std::uint32_t a = key_first(edges.key(e)), b = key_second(edges.key(e));
      for (auto [p, q] : {std::pair{a, b}, std::pair{b, a}}) {
        if (col[p] < 0) continue;
        diag[col[p]] += w;
        if (col[q] >= 0) {
          trip.emplace_back(col[p], col[q], -w);
        } else {
          bx[col[p]] += w * map.uv[q].x, by[col[p]] += w * map.uv[q].y;
        }
      }
    }
    for (int i = 0; i < m; ++i) trip.emplace_back(i, i, diag[i]);
    Eigen::SparseMatrix<double> L(m, m);
    L.setFromTriplets(trip.begin(), trip.end());
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(L);
    if (solver.info() != Eigen::Success)
      return make_error("mesh: Tutte system is singular (a vertex not connected to the boundary?)");
    const Eigen::VectorXd x = solver.solve(bx), y = solver.solve(by);
    for (std::size_t v = 0; v < n; ++v)
      if (col[v] >= 0) map.uv[v] = {x[col[v]], y[col[v]]};
  }
  map.edge_weights.reserve(weight.size());  // sorted by (a, b): the table's key order
  for (std::uint32_t e = 0; e < edges.edge_count(); ++e)
    map.edge_weights.push_back({key_first(edges.key(e)), key_second(edges.key(e)), weight[e]});
  return map;
}

std::vector<double> edge_stress(const DiskMap& map, const TriangulationInfo& info) {
  std::vector<double> out;
  out.reserve(info.interior_edges.size());
  for (const InteriorEdge& e : info.interior_edges) {
    const std::uint32_t a = std::min(e.j, e.k), b = std::max(e.j, e.k);
    auto it = std::lower_bound(map.edge_weights.begin(), map.edge_weights.end(), std::pair(a, b),
                               [](const DiskMap::EdgeWeight& w, std::pair<std::uint32_t, std::uint32_t> k) {
                                 return std::pair(w.a, w.b) < k;
                               });
    out.push_back(it != map.edge_weights.end() && it->a == a && it->b == b ? it->weight : 0.0);
  }
  return out;
}

}  // namespace rtm

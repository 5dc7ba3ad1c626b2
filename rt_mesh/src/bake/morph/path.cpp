// The morph's path between its ends (bake/morph_bake.h bake_morph_path;
// docs/DESIGN.md "Morph path"): at each key t the shape whose edges follow
// their triangles' own rotation and stretch from t = 0 to t = 1, stored as
// offsets from the straight blend.
//
// Per triangle (its vertices' positions at both ends, in the aligned frame
// the blend runs in), the linear map A from its t = 0 shape to its t = 1
// shape (edges plus a normal scaled by the square root of the area, the
// deformation gradient of Sumner and Popovic's deformation transfer), split
// by the polar decomposition A = R S; at t the triangle's edges want
// slerp(I, R, t) ((1 - t) I + t S) times their t = 0 vectors (rotation-aware
// shape interpolation as in Alexa et al. 2000 and Xu et al. 2005), where the
// straight blend gives (1 - t) I + t A, which shrinks whatever turns. The
// positions at t are the least-squares fit of every edge of the triangles
// drawn at t to those vectors (each edge weighted by 1 / its squared length,
// so small triangles count as much as large ones), plus the ends'
// triangulations at a hundredth of the weight, so that a vertex not drawn at
// t follows its neighbours, plus a weak pull to the straight blend (it fixes
// the translation: the mean position equals the blend's). Each key then keeps
// all, half or none of its offsets, whichever folds fewest faces at t_k
// (core/self_intersection.h): between very different shapes the turns of
// neighbouring triangles disagree and the fit can fold more than the blend
// (lucy_100k -> spot at t = 0.5: 4.2 % of the faces against 2.3 %).
#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <Eigen/Sparse>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "rt_mesh/bake/morph/morph_bake.h"
#include "rt_mesh/core/self_intersection.h"
#include "rt_mesh/runtime/executor.h"
#include "rt_mesh/runtime/morph_eval.h"

namespace rtm {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

Vector3d eig(Vec3 p) { return {p.x, p.y, p.z}; }

/// A triangle's change from t = 0 to t = 1: the rotation (as a rotation
/// vector, angle times axis) and the symmetric stretch of the polar
/// decomposition A = R S. ok = false where either end is degenerate (its
/// edges then want the straight blend's).
struct Turn {
  bool ok = false;
  Vector3d omega = Vector3d::Zero();
  Matrix3d stretch = Matrix3d::Identity();
};

Turn turn_of(const Vector3d a[3], const Vector3d b[3]) {
  Turn out;
  const Vector3d ca = (a[1] - a[0]).cross(a[2] - a[0]), cb = (b[1] - b[0]).cross(b[2] - b[0]);
  auto size2 = [](const Vector3d p[3]) {
    return (p[1] - p[0]).squaredNorm() + (p[2] - p[0]).squaredNorm() + (p[2] - p[1]).squaredNorm();
  };
  if (!(ca.norm() > 1e-6 * size2(a)) || !(cb.norm() > 1e-6 * size2(b))) return out;
  Matrix3d V, W;
  V << a[1] - a[0], a[2] - a[0], ca / std::sqrt(ca.norm());
  W << b[1] - b[0], b[2] - b[0], cb / std::sqrt(cb.norm());
  const Matrix3d A = W * V.inverse();
  if (!A.allFinite()) return out;
  // Polar decomposition from the eigenvectors of A^T A: A = R S, S = V diag(s) V^T.
  Eigen::SelfAdjointEigenSolver<Matrix3d> eigen;
  eigen.computeDirect(A.transpose() * A);
  if (eigen.info() != Eigen::Success) return out;
  const Matrix3d Vv = eigen.eigenvectors();  // eigenvalues ascending
  Vector3d s = eigen.eigenvalues().cwiseMax(0).cwiseSqrt();
  if (!(s(0) > 1e-9 * s(2))) return out;
  if (A.determinant() < 0) s(0) = -s(0);  // a flipped triangle: a rotation times a reflection in S
  const Matrix3d R = A * (Vv * s.cwiseInverse().asDiagonal() * Vv.transpose());
  const Eigen::AngleAxisd aa(Eigen::Quaterniond(R).normalized());
  out.omega = aa.angle() * aa.axis();
  out.stretch = Vv * s.asDiagonal() * Vv.transpose();
  out.ok = out.omega.allFinite() && out.stretch.allFinite();
  return out;
}

struct EdgeFit {
  std::vector<Eigen::Triplet<double>> triplets;
  Eigen::MatrixXd rhs;
  std::vector<char> used;
  double weight_sum = 0;
  std::size_t edges = 0;
};

void add_triangles(const MorphMesh& m, const std::vector<Tri>& tris, double t, double scale,
                   const std::vector<Vector3d>& blend, EdgeFit& fit) {
  std::vector<Turn> turns(tris.size());
  for (std::size_t f = 0; f < tris.size(); ++f) {
    Vector3d a[3], b[3];
    for (std::size_t k = 0; k < 3; ++k) a[k] = eig(m.position0[tris[f][k]]), b[k] = eig(m.position1[tris[f][k]]);
    turns[f] = turn_of(a, b);
  }
  for (std::size_t f = 0; f < tris.size(); ++f) {
    const Tri& tri = tris[f];
    const Turn& turn = turns[f];
    Matrix3d At = Matrix3d::Identity();
    if (turn.ok) {
      const double angle = turn.omega.norm();
      const Matrix3d R = angle > 1e-12 ? Eigen::AngleAxisd(t * angle, turn.omega / angle).toRotationMatrix()
                                       : Matrix3d::Identity();
      At = R * ((1 - t) * Matrix3d::Identity() + t * turn.stretch);
    }
    for (std::size_t k = 0; k < 3; ++k) {
      const std::size_t k1 = (k + 1) % 3;
      const std::uint32_t i = tri[k], j = tri[k1];
      const Vector3d a0 = eig(m.position0[i]), a1 = eig(m.position0[j]);
      const Vector3d b0 = eig(m.position1[i]), b1 = eig(m.position1[j]);
      const Vector3d want = turn.ok ? Vector3d(At * (a1 - a0)) : Vector3d(blend[j] - blend[i]);
      const double len2 = (a1 - a0).squaredNorm() + (b1 - b0).squaredNorm();
      if (!(len2 > 0)) continue;
      const double w = scale / len2;
      fit.used[i] = fit.used[j] = 1;
      fit.triplets.emplace_back(i, i, w), fit.triplets.emplace_back(j, j, w);
      fit.triplets.emplace_back(i, j, -w), fit.triplets.emplace_back(j, i, -w);
      fit.rhs.row(j) += w * want.transpose();
      fit.rhs.row(i) -= w * want.transpose();
      fit.weight_sum += w, ++fit.edges;
    }
  }
}

}  // namespace

Status bake_morph_path(MorphMesh& m, std::uint32_t keys, Executor* executor) {
  m.path_keys = 0, m.path_offsets.clear();
  if (keys == 0) return {};
  if (keys > kMaxMorphPathKeys) return make_error("morph path: at most " + std::to_string(kMaxMorphPathKeys) + " keys");
  const std::size_t n = m.position0.size();
  if (n == 0 || m.position1.size() != n) return make_error("morph path: no vertices");
  const MorphEnds ends(m, executor);
  std::vector<Tri> end_tris = morph_triangles(m, 0, nullptr, &ends, MorphEndTriangles::regular);
  const std::vector<Tri> end1 = morph_triangles(m, 1, nullptr, &ends, MorphEndTriangles::regular);
  end_tris.insert(end_tris.end(), end1.begin(), end1.end());
  std::vector<Vec3> offsets(std::size_t(keys) * n, Vec3{0, 0, 0});
  std::vector<std::string> errors(keys);
  parallel_for(executor, keys, [&](std::size_t k) {
    const double t = double(k + 1) / double(keys + 1);
    std::vector<Vector3d> blend(n);
    for (std::size_t v = 0; v < n; ++v) blend[v] = (1 - t) * eig(m.position0[v]) + t * eig(m.position1[v]);
    EdgeFit fit;
    fit.rhs = Eigen::MatrixXd::Zero(Eigen::Index(n), 3);
    fit.used.assign(n, 0);
    const std::vector<Tri> drawn = morph_triangles(m, t, nullptr, &ends);
    add_triangles(m, drawn, t, 1.0, blend, fit);
    add_triangles(m, end_tris, t, 0.01, blend, fit);
    const double pull = 1e-6 * fit.weight_sum / double(std::max<std::size_t>(fit.edges, 1));
    for (std::size_t v = 0; v < n; ++v) {
      const double w = fit.used[v] ? pull : 1.0;
      fit.triplets.emplace_back(Eigen::Index(v), Eigen::Index(v), w);
      fit.rhs.row(Eigen::Index(v)) += w * blend[v].transpose();
    }
    const Eigen::Index N = Eigen::Index(n);
    Eigen::SparseMatrix<double> L(N, N);
    L.setFromTriplets(fit.triplets.begin(), fit.triplets.end());
    const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(L);
    if (solver.info() != Eigen::Success) {
      errors[k] = "morph path: the fit at t = " + std::to_string(t) + " did not factor";
      return;
    }
    const Eigen::MatrixXd x = solver.solve(fit.rhs);
    if (solver.info() != Eigen::Success || !x.allFinite()) {
      errors[k] = "morph path: the fit at t = " + std::to_string(t) + " did not solve";
      return;
    }
    std::vector<Vec3> o(n, Vec3{0, 0, 0});
    for (std::size_t v = 0; v < n; ++v)
      if (fit.used[v]) {
        const Vector3d d = x.row(Eigen::Index(v)).transpose() - blend[v];
        o[v] = {d.x(), d.y(), d.z()};
      }
    // Where the triangles' turns disagree (two very different shapes) the
    // fit can fold more than the straight blend: the key keeps the share of
    // its offsets (all, half, none) whose shape at t_k has the fewest faces
    // in a self-intersection (all on a tie).
    std::vector<Vec3> at(n);
    std::size_t best = SIZE_MAX;
    double share = 1;
    for (const double a : {1.0, 0.5, 0.0}) {
      for (std::size_t v = 0; v < n; ++v)
        at[v] = {blend[v].x() + a * o[v].x, blend[v].y() + a * o[v].y, blend[v].z() + a * o[v].z};
      const std::size_t folded = self_intersecting_faces(at, drawn);
      if (folded < best) best = folded, share = a;
    }
    for (std::size_t v = 0; v < n; ++v) offsets[k * n + v] = {share * o[v].x, share * o[v].y, share * o[v].z};
  });
  for (const std::string& e : errors)
    if (!e.empty()) return make_error(e);
  m.path_keys = keys;
  m.path_offsets = std::move(offsets);
  return {};
}

}  // namespace rtm

// Aligning the destination of a morph with its source: the mass-spring
// relaxation of the control points (paper §V.A.1), and spread control pairs.
#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

#include "morph_internal.h"

namespace rtm {
namespace morph_detail {
namespace {

// ---------------------------------------------------------------------------
// Mass-spring relaxation (paper §V.A.1): masses at the control points of
// both meshes; springs between control points of adjacent charts inside each
// mesh (rest length = their distance) and between the two points of each
// pair (rest length 0). The source is the fixed frame; the destination's
// masses move under the spring forces and are projected after every step
// onto the nearest similar copy of their original configuration (shape
// matching), so the destination moves as one rigid body with a uniform
// scale. The transform at rest is what is applied to the destination.

Similarity fit_similarity(const std::vector<Vec3>& from, const std::vector<Vec3>& to) {
  // Umeyama: the similarity minimizing sum |s R from_i + T - to_i|^2.
  const std::size_t n = from.size();
  Eigen::Vector3d mf = Eigen::Vector3d::Zero(), mt = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    mf += Eigen::Vector3d(from[i].x, from[i].y, from[i].z);
    mt += Eigen::Vector3d(to[i].x, to[i].y, to[i].z);
  }
  mf /= double(n), mt /= double(n);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  double var = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d f = Eigen::Vector3d(from[i].x, from[i].y, from[i].z) - mf;
    const Eigen::Vector3d t = Eigen::Vector3d(to[i].x, to[i].y, to[i].z) - mt;
    cov += t * f.transpose();
    var += f.squaredNorm();
  }
  Similarity s;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  double scale = 1;
  if (n >= 3 && var > 0) {
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
    if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) S(2, 2) = -1;
    R = svd.matrixU() * S * svd.matrixV().transpose();
    scale = (svd.singularValues().asDiagonal() * S).trace() / var;
    if (!(scale > 0)) scale = 1;
  } else if (n >= 2 && var > 0) {
    double vt = 0;
    for (std::size_t i = 0; i < n; ++i) vt += (Eigen::Vector3d(to[i].x, to[i].y, to[i].z) - mt).squaredNorm();
    scale = std::sqrt(vt / var);
  }
  const Eigen::Vector3d T = mt - scale * R * mf;
  s.scale = scale;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) s.rotation[std::size_t(3 * r + c)] = R(r, c);
  s.translation = {T.x(), T.y(), T.z()};
  return s;
}

}  // namespace

Relaxed relax(const std::vector<Vec3>& src, const std::vector<Vec3>& dst,
              const std::vector<std::pair<std::uint32_t, std::uint32_t>>& springs) {
  const std::size_t n = src.size();
  // Start from the centroid/size match so the spring forces are well scaled.
  std::vector<Vec3> x = dst, v(n, Vec3{});
  Similarity current;
  {
    Vec3 cs{}, cd{};
    for (std::size_t i = 0; i < n; ++i)
      cs = {cs.x + src[i].x / n, cs.y + src[i].y / n, cs.z + src[i].z / n},
      cd = {cd.x + dst[i].x / n, cd.y + dst[i].y / n, cd.z + dst[i].z / n};
    double rs = 0, rd = 0;
    for (std::size_t i = 0; i < n; ++i) rs += distance(src[i], cs), rd += distance(dst[i], cd);
    current.scale = rd > 0 ? rs / rd : 1;
    current.translation = {cs.x - current.scale * cd.x, cs.y - current.scale * cd.y, cs.z - current.scale * cd.z};
    for (std::size_t i = 0; i < n; ++i) x[i] = current.apply(dst[i]);
  }
  std::vector<double> rest(springs.size());
  for (std::size_t k = 0; k < springs.size(); ++k) rest[k] = distance(x[springs[k].first], x[springs[k].second]);
  const double k_pair = 0.2, k_mesh = 0.2, damping = 0.6;
  for (int it = 0; it < 500; ++it) {
    std::vector<Vec3> f(n, Vec3{});
    for (std::size_t i = 0; i < n; ++i)
      f[i] = {k_pair * (src[i].x - x[i].x), k_pair * (src[i].y - x[i].y), k_pair * (src[i].z - x[i].z)};
    for (std::size_t k = 0; k < springs.size(); ++k) {
      const auto [a, b] = springs[k];
      const double l = distance(x[a], x[b]);
      if (l <= 0) continue;
      const double s = k_mesh * (l - rest[k]) / l;
      const Vec3 d{(x[b].x - x[a].x) * s, (x[b].y - x[a].y) * s, (x[b].z - x[a].z) * s};
      f[a] = {f[a].x + d.x, f[a].y + d.y, f[a].z + d.z};
      f[b] = {f[b].x - d.x, f[b].y - d.y, f[b].z - d.z};
    }
    double moved = 0;
    std::vector<Vec3> goal(n);
    for (std::size_t i = 0; i < n; ++i) {
      v[i] = {damping * (v[i].x + f[i].x), damping * (v[i].y + f[i].y), damping * (v[i].z + f[i].z)};
      goal[i] = {x[i].x + v[i].x, x[i].y + v[i].y, x[i].z + v[i].z};
    }
    current = fit_similarity(dst, goal);  // shape matching: stay a similar copy
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 p = current.apply(dst[i]);
      moved = std::max(moved, distance(p, x[i]));
      v[i] = {p.x - x[i].x, p.y - x[i].y, p.z - x[i].z};
      x[i] = p;
    }
    if (it > 10 && moved < 1e-12 * (1 + current.scale)) break;
  }
  Relaxed r;
  r.transform = current;
  double sum = 0;
  for (std::size_t i = 0; i < n; ++i) sum += std::pow(distance(current.apply(dst[i]), src[i]), 2);
  r.residual = std::sqrt(sum / double(std::max<std::size_t>(n, 1)));
  return r;
}

}  // namespace morph_detail

std::vector<MorphPair> spread_pairs(const Mesh& source, const Mesh& destination, std::size_t count,
                                    std::uint32_t attempt) {
  // Directions: octahedron (<= 6), cube corners (7..8) or icosahedron (more);
  // attempt > 0 turns them by a pseudo-random rotation (same for both meshes).
  std::vector<Eigen::Vector3d> dirs;
  if (count <= 6) {
    for (int a = 0; a < 3; ++a)
      for (int s : {1, -1}) dirs.push_back(Eigen::Vector3d::Unit(a) * s);
  } else if (count <= 8) {
    for (int x : {1, -1})
      for (int y : {1, -1})
        for (int z : {1, -1}) dirs.push_back(Eigen::Vector3d(x, y, z).normalized());
  } else {
    const double g = (1 + std::sqrt(5.0)) / 2;
    for (int s1 : {1, -1})
      for (int s2 : {1, -1}) {
        dirs.push_back(Eigen::Vector3d(0, s1, s2 * g).normalized());
        dirs.push_back(Eigen::Vector3d(s1, s2 * g, 0).normalized());
        dirs.push_back(Eigen::Vector3d(s2 * g, 0, s1).normalized());
      }
  }
  dirs.resize(std::min(dirs.size(), std::max<std::size_t>(count, 2)));
  if (attempt > 0) {
    std::uint64_t state = 0x9E3779B97F4A7C15ull * (attempt + 1);
    auto next = [&] {
      state ^= state << 13, state ^= state >> 7, state ^= state << 17;
      return double(state >> 11) / double(1ull << 53);
    };
    const Eigen::Quaterniond q = Eigen::Quaterniond(next() - 0.5, next() - 0.5, next() - 0.5, next() - 0.5).normalized();
    for (auto& d : dirs) d = q * d;
  }
  auto extremes = [&](const Mesh& m) {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
    for (const Tri& t : m.triangles)
      for (std::uint32_t v : t) {
        const Eigen::Vector3d p(m.positions[v].x, m.positions[v].y, m.positions[v].z);
        lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
      }
    const Eigen::Vector3d c = (lo + hi) / 2, h = ((hi - lo) / 2).cwiseMax(Eigen::Vector3d::Constant(1e-300));
    std::vector<Vec3> out;
    for (const auto& d : dirs) {
      double best = -1e300;
      Vec3 bp{};
      for (const Tri& t : m.triangles)
        for (std::uint32_t v : t) {
          const Eigen::Vector3d p(m.positions[v].x, m.positions[v].y, m.positions[v].z);
          const double s = ((p - c).cwiseQuotient(h)).dot(d);
          if (s > best) best = s, bp = m.positions[v];
        }
      out.push_back(bp);
    }
    return out;
  };
  const auto a = extremes(source), b = extremes(destination);
  std::vector<MorphPair> out;
  for (std::size_t i = 0; i < a.size(); ++i) out.push_back({a[i], b[i]});
  return out;
}

}  // namespace rtm

// Aligning the destination of a morph with its source: the mass-spring
// relaxation of the control points (paper §V.A.1), and spread control pairs.
#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>

#include "cuts.h"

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

namespace {

/// Up to 400 vertices of a mesh, evenly strided (align_pose's fit measure).
std::vector<Eigen::Vector3d> fit_sample(const Mesh& m) {
  std::vector<Eigen::Vector3d> out;
  const std::size_t step = std::max<std::size_t>(1, m.positions.size() / 400);
  for (std::size_t v = 0; v < m.positions.size(); v += step)
    out.emplace_back(m.positions[v].x, m.positions[v].y, m.positions[v].z);
  return out;
}

/// Symmetric mean closest-point distance between two point sets.
double chamfer_distance(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b) {
  auto one_way = [](const std::vector<Eigen::Vector3d>& x, const std::vector<Eigen::Vector3d>& y) {
    double sum = 0;
    for (const auto& p : x) {
      double best = std::numeric_limits<double>::infinity();
      for (const auto& q : y) best = std::min(best, (p - q).squaredNorm());
      sum += std::sqrt(best);
    }
    return sum / double(std::max<std::size_t>(x.size(), 1));
  };
  return one_way(a, b) + one_way(b, a);
}

struct Moments {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  // columns: principal axes, largest variance first
  double size = 1;                                     // RMS distance from the centre
};

/// Area-weighted centre and covariance of the surface (triangle centroids).
Moments moments(const Mesh& m) {
  Moments out;
  double area = 0;
  auto p = [&](std::uint32_t v) { return Eigen::Vector3d(m.positions[v].x, m.positions[v].y, m.positions[v].z); };
  for (const Tri& t : m.triangles) {
    const double a = 0.5 * (p(t[1]) - p(t[0])).cross(p(t[2]) - p(t[0])).norm();
    out.centre += a * (p(t[0]) + p(t[1]) + p(t[2])) / 3.0;
    area += a;
  }
  if (!(area > 0)) return out;
  out.centre /= area;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Tri& t : m.triangles) {
    const double a = 0.5 * (p(t[1]) - p(t[0])).cross(p(t[2]) - p(t[0])).norm();
    const Eigen::Vector3d c = (p(t[0]) + p(t[1]) + p(t[2])) / 3.0 - out.centre;
    cov += a * c * c.transpose();
  }
  cov /= area;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  for (int k = 0; k < 3; ++k) out.axes.col(k) = eig.eigenvectors().col(2 - k);
  out.size = std::sqrt(std::max(cov.trace(), 1e-300));
  return out;
}

}  // namespace

Similarity align_pose(const Mesh& source, const Mesh& destination) {
  const Moments ms = moments(source), md = moments(destination);
  const double scale = ms.size / md.size;
  const auto ps = fit_sample(source), pd = fit_sample(destination);
  auto chamfer = [&](const Eigen::Matrix3d& R) {
    std::vector<Eigen::Vector3d> q;
    for (const auto& d : pd) q.push_back(ms.centre + scale * R * (d - md.centre));
    return chamfer_distance(ps, q);
  };
  // Candidates: the destination as it stands (same pose), and every proper
  // rotation taking its principal axes onto the source's (signs and order:
  // the sign of an eigenvector is arbitrary, and near-equal variances swap).
  // A principal-axes candidate must fit clearly better than the pose as it
  // stands (by 15 %): meshes given in one pose keep it.
  Eigen::Matrix3d best_R = Eigen::Matrix3d::Identity();
  double best = 0.85 * chamfer(best_R);
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (const auto& perm : perms)
    for (int signs = 0; signs < 8; ++signs) {
      Eigen::Matrix3d P = Eigen::Matrix3d::Zero();
      for (int k = 0; k < 3; ++k) P(k, perm[k]) = (signs >> k & 1) ? -1.0 : 1.0;
      const Eigen::Matrix3d R = ms.axes * P * md.axes.transpose();
      if (R.determinant() < 0) continue;
      if (const double c = chamfer(R); c < best) best = c, best_R = R;
    }
  Similarity out;
  out.scale = scale;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out.rotation[std::size_t(3 * r + c)] = best_R(r, c);
  const Eigen::Vector3d T = ms.centre - scale * best_R * md.centre;
  out.translation = {T.x(), T.y(), T.z()};
  return out;
}

double pose_misfit(const Mesh& source, const Mesh& destination, const Similarity& destination_pose) {
  if (source.positions.empty() || destination.positions.empty()) return 0;
  const auto ps = fit_sample(source);
  std::vector<Eigen::Vector3d> q;
  for (const auto& d : fit_sample(destination)) {
    const Vec3 p = destination_pose.apply({d.x(), d.y(), d.z()});
    q.emplace_back(p.x, p.y, p.z);
  }
  const double diagonal = morph_detail::bounding_diagonal(source);
  return diagonal > 0 ? chamfer_distance(ps, q) / diagonal : 0;
}

std::vector<MorphPair> spread_pairs(const Mesh& source, const Mesh& destination, std::size_t count,
                                    std::uint32_t attempt, const Similarity& destination_pose) {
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
  // The destination is searched in `destination_pose` (the source's frame),
  // its pairs keep its own coordinates.
  auto extremes = [&](const Mesh& m, const Similarity& pose) {
    auto at = [&](std::uint32_t v) {
      const Vec3 q = pose.apply(m.positions[v]);
      return Eigen::Vector3d(q.x, q.y, q.z);
    };
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
    for (const Tri& t : m.triangles)
      for (std::uint32_t v : t) {
        const Eigen::Vector3d p = at(v);
        lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
      }
    const Eigen::Vector3d c = (lo + hi) / 2, h = ((hi - lo) / 2).cwiseMax(Eigen::Vector3d::Constant(1e-300));
    std::vector<Vec3> out;
    // Each direction takes its most extreme vertex not taken yet (a coarse
    // mesh would otherwise give two pairs one vertex).
    std::vector<std::uint8_t> taken(m.positions.size(), 0);
    for (const auto& d : dirs) {
      double best = -1e300;
      std::uint32_t bv = 0;
      for (const Tri& t : m.triangles)
        for (std::uint32_t v : t) {
          if (taken[v]) continue;
          const Eigen::Vector3d p = at(v);
          const double s = ((p - c).cwiseQuotient(h)).dot(d);
          if (s > best) best = s, bv = v;
        }
      taken[bv] = 1;
      out.push_back(m.positions[bv]);
    }
    return out;
  };
  const auto a = extremes(source, Similarity{}), b = extremes(destination, destination_pose);
  std::vector<MorphPair> out;
  for (std::size_t i = 0; i < a.size(); ++i) out.push_back({a[i], b[i]});
  return out;
}

namespace {

/// Tips of one mesh (as positions): vertices of high geodesic eccentricity,
/// the average of their graph distances to 12 far-apart samples (Hilaga et
/// al.'s integrated geodesic distance), in the top 15 %, each farther than
/// `spacing` from the tips before it, highest first; at most `count`.
std::vector<std::uint32_t> tips(const Mesh& m, double spacing, std::size_t count) {
  const std::size_t n = m.positions.size();
  const morph_detail::Graph graph(m);
  std::vector<double> agd(n, 0.0), nearest(n, morph_detail::kInf), dist;
  std::vector<std::uint32_t> prev;
  std::uint32_t from = m.triangles.empty() ? 0 : m.triangles[0][0];
  for (int s = 0; s < 12; ++s) {
    morph_detail::dijkstra(m, graph, from, nullptr, morph_detail::kNone, dist, prev);
    std::uint32_t far = from;
    for (std::uint32_t v = 0; v < n; ++v) {
      if (dist[v] == morph_detail::kInf) continue;
      agd[v] += dist[v];
      nearest[v] = std::min(nearest[v], dist[v]);
      if (nearest[v] > nearest[far]) far = v;
    }
    from = far;
  }
  std::vector<std::uint32_t> order;
  for (std::uint32_t v = 0; v < n; ++v)
    if (!graph.nb[v].empty()) order.push_back(v);
  std::sort(order.begin(), order.end(), [&](std::uint32_t x, std::uint32_t y) { return agd[x] > agd[y] || (agd[x] == agd[y] && x < y); });
  std::vector<std::uint32_t> out;
  for (std::size_t k = 0; k < order.size() * 15 / 100 && out.size() < count; ++k) {
    const std::uint32_t v = order[k];
    if (std::all_of(out.begin(), out.end(), [&](std::uint32_t t) { return distance(m.positions[t], m.positions[v]) > spacing; }))
      out.push_back(v);
  }
  return out;
}

double rms_size(const Mesh& m) {
  Vec3 c{};
  for (const Vec3& p : m.positions) c = c + p;
  c = c * (1.0 / double(std::max<std::size_t>(m.positions.size(), 1)));
  double s = 0;
  for (const Vec3& p : m.positions) s += dot(p - c, p - c);
  return std::sqrt(s / double(std::max<std::size_t>(m.positions.size(), 1)));
}

}  // namespace

std::vector<MorphPair> feature_pairs(const Mesh& source, const Mesh& destination, std::size_t count,
                                     const Similarity& destination_pose, std::size_t* matched) {
  // Tips spaced by half the source's RMS radius, matched as mutual nearest
  // neighbours in the aligned pose closer than that radius.
  const double size = rms_size(source), spacing = 0.5 * size;
  const auto ts = tips(source, spacing, 12), td = tips(destination, spacing / destination_pose.scale, 12);
  std::vector<MorphPair> out;
  auto posed = [&](std::uint32_t v) { return destination_pose.apply(destination.positions[v]); };
  for (std::uint32_t s : ts) {
    std::uint32_t best = UINT32_MAX;
    for (std::uint32_t d : td)
      if (best == UINT32_MAX || distance(source.positions[s], posed(d)) < distance(source.positions[s], posed(best))) best = d;
    if (best == UINT32_MAX || distance(source.positions[s], posed(best)) > size) continue;
    std::uint32_t back = ts[0];
    for (std::uint32_t s2 : ts)
      if (distance(source.positions[s2], posed(best)) < distance(source.positions[back], posed(best))) back = s2;
    if (back == s && out.size() < 12) out.push_back({source.positions[s], destination.positions[best]});
  }
  if (matched) *matched = out.size();
  // Filled up to `count` with spread extremes away from the pairs so far
  // (half as far, then a quarter, where too few are that far).
  const auto spread = spread_pairs(source, destination, 12, 0, destination_pose);
  for (const double away : {spacing, spacing / 2, spacing / 4})
    for (const MorphPair& p : spread) {
      if (out.size() >= count) break;
      if (std::all_of(out.begin(), out.end(), [&](const MorphPair& q) {
            return distance(q.source, p.source) > away &&
                   distance(destination_pose.apply(q.destination), destination_pose.apply(p.destination)) > away;
          }))
        out.push_back(p);
    }
  return out;
}

}  // namespace rtm

// The morph bake (paper §V.A; bake/morph_bake.h).
//
// Bake: corresponding charts (region growing from control pairs), a
// mass-spring relaxation of the control points (a similarity applied to the
// destination), corners matched chart by chart, each chart pair laid onto the
// unit disk with corners at common angles (DESIGN.md "Morph boundaries"),
// weights per side, vertex correspondence (corners, boundary curves by
// arc-length fraction, interior by nearest uv), invalid mappings and fade-ins.
// The runtime side (threshold insertion on w_min, interpolated uv and
// weights, one regular triangulation per chart) is runtime/morph_eval.cpp.
#include "rt_mesh/bake/morph_bake.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <unordered_map>

#include "rt_mesh/bake/charts.h"
#include "rt_mesh/core/regular.h"
#include "rt_mesh/core/topology.h"
#include "rt_mesh/core/weights.h"
#include "rt_mesh/runtime/morph_eval.h"

namespace rtm {
namespace {

constexpr std::uint32_t kNone = UINT32_MAX;
constexpr double kTwoPi = 2 * std::numbers::pi;

std::string str(std::size_t v) { return std::to_string(v); }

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

struct Relaxed {
  Similarity transform;
  double residual = 0;
};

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

// ---------------------------------------------------------------------------
// One side (source or destination) of the chart graph.

struct SideChart {
  std::vector<std::uint32_t> global;     // local -> side vertex
  std::unordered_map<std::uint32_t, std::uint32_t> local;  // side vertex -> local
  Mesh mesh;                             // local positions / triangles
  std::vector<std::uint32_t> loop;       // local, counter-clockwise
  std::vector<std::uint32_t> label;      // per loop edge (loop[i], loop[i+1]): chart across it (K = outside)
  std::vector<std::size_t> corner_at;    // loop positions of corners; corner_at[0] matches the other side's
  std::vector<double> arc_fraction;      // per loop position: arc-length fraction within its arc
  std::vector<double> corner_fraction;   // per corner: loop-length fraction from corner 0
  std::vector<std::uint8_t> on_loop;     // per local vertex
  std::vector<float> uv, w;              // stored values (float32, verified)
};

struct Side {
  const Mesh* mesh = nullptr;
  std::vector<SideChart> charts;
  std::vector<std::uint8_t> corner;  // per vertex
};

Status build_side(const Mesh& mesh, const std::vector<MorphPair>& pairs, bool source, Side& side) {
  const char* who = source ? "source" : "destination";
  ChartOptions co;
  co.exact_seeds = true;
  for (const MorphPair& p : pairs) co.seeds.push_back(source ? p.source : p.destination);
  auto charting = grow_charts(mesh, co);
  if (!charting) return make_error(std::string(who) + ": " + charting.error().message);
  const std::uint32_t K = charting->count;
  side.mesh = &mesh;
  side.charts.resize(K);
  side.corner.assign(mesh.positions.size(), 0);
  const EdgeTable edges(mesh.triangles);
  for (std::uint32_t c = 0; c < K; ++c) {
    ChartMesh cm = extract_chart(mesh, *charting, c);
    SideChart& sc = side.charts[c];
    auto loop = disk_boundary_loop(cm.mesh);
    if (!loop) return make_error(std::string(who) + ": chart " + str(c) + ": " + loop.error().message);
    sc.loop = std::move(loop.value());
    sc.global = cm.global;
    for (std::uint32_t i = 0; i < sc.global.size(); ++i) sc.local[sc.global[i]] = i;
    sc.mesh = std::move(cm.mesh);
    sc.on_loop.assign(sc.global.size(), 0);
    for (std::uint32_t v : sc.loop) sc.on_loop[v] = 1;
    const std::size_t nb = sc.loop.size();
    sc.label.resize(nb);
    for (std::size_t i = 0; i < nb; ++i) {
      const std::uint32_t a = sc.global[sc.loop[i]], b = sc.global[sc.loop[(i + 1) % nb]];
      std::uint32_t other = K;
      for (std::uint32_t side_id : edges.sides(edges.find(a, b)))
        if (charting->face_chart[side_id / 3] != c) other = charting->face_chart[side_id / 3];
      sc.label[i] = other;
    }
    for (std::size_t i = 0; i < nb; ++i)
      if (sc.label[(i + nb - 1) % nb] != sc.label[i]) side.corner[sc.global[sc.loop[i]]] = 1;
  }
  return {};
}

/// Loop positions of the corners of a chart (label changes or marked corners).
std::vector<std::size_t> corners_of(const SideChart& sc, const Side& side) {
  std::vector<std::size_t> at;
  for (std::size_t i = 0; i < sc.loop.size(); ++i)
    if (side.corner[sc.global[sc.loop[i]]]) at.push_back(i);
  return at;
}

double loop_edge_length(const SideChart& sc, std::size_t i) {
  const std::size_t nb = sc.loop.size();
  return distance(sc.mesh.positions[sc.loop[i]], sc.mesh.positions[sc.loop[(i + 1) % nb]]);
}

/// Arc-length fractions of the loop positions start..end (cyclic, inclusive).
std::vector<double> arc_fractions(const SideChart& sc, std::size_t start, std::size_t end) {
  const std::size_t nb = sc.loop.size();
  std::vector<double> cum{0.0};
  for (std::size_t i = start; i != end; i = (i + 1) % nb) cum.push_back(cum.back() + loop_edge_length(sc, i));
  const double total = cum.back();
  for (double& c : cum) c = total > 0 ? c / total : 0.0;
  cum.back() = 1.0;
  return cum;
}

// ---------------------------------------------------------------------------
// Nearest neighbour in the unit disk (uniform grid).

class Grid {
 public:
  Grid(std::vector<Vec2> pts, std::vector<std::uint32_t> ids) : pts_(std::move(pts)), ids_(std::move(ids)) {
    n_ = std::max(1, int(std::sqrt(double(pts_.size()) / 2.0)));
    cells_.assign(std::size_t(n_ * n_), {});
    for (std::uint32_t i = 0; i < pts_.size(); ++i) cells_[cell(pts_[i])].push_back(i);
  }
  bool empty() const { return pts_.empty(); }
  /// Id of the nearest point (ties: the smaller id).
  std::uint32_t nearest(Vec2 q) const {
    const int cx = coord(q.x), cy = coord(q.y);
    double best = std::numeric_limits<double>::infinity();
    std::uint32_t best_id = kNone;
    const double h = 2.2 / n_;
    for (int r = 0; r <= n_; ++r) {
      for (int y = cy - r; y <= cy + r; ++y)
        for (int x = cx - r; x <= cx + r; ++x) {
          if (std::max(std::abs(x - cx), std::abs(y - cy)) != r || x < 0 || y < 0 || x >= n_ || y >= n_) continue;
          for (std::uint32_t i : cells_[std::size_t(y * n_ + x)]) {
            const double d = (pts_[i].x - q.x) * (pts_[i].x - q.x) + (pts_[i].y - q.y) * (pts_[i].y - q.y);
            if (d < best || (d == best && ids_[i] < best_id)) best = d, best_id = ids_[i];
          }
        }
      if (best_id != kNone && double(r) * h > std::sqrt(best)) break;
    }
    return best_id;
  }

 private:
  int coord(double v) const { return std::clamp(int((v + 1.1) / 2.2 * n_), 0, n_ - 1); }
  std::size_t cell(Vec2 p) const { return std::size_t(coord(p.y) * n_ + coord(p.x)); }
  std::vector<Vec2> pts_;
  std::vector<std::uint32_t> ids_;
  std::vector<std::vector<std::uint32_t>> cells_;
  int n_ = 1;
};

Vec2 uv_of(const SideChart& sc, std::uint32_t local) { return {sc.uv[2 * local], sc.uv[2 * local + 1]}; }

// ---------------------------------------------------------------------------
// Assembly shared by the 3D and the 2D bake: both sides' charts are matched
// (corner_at aligned, uv and weights stored), every chart's loop is split at
// its corners into arcs, and arc_fraction is filled.

struct Mapping {
  std::vector<std::uint32_t> src_partner;   // per source vertex: destination vertex
  std::vector<std::uint8_t> src_valid;
  std::vector<std::uint32_t> dst_valid_src; // per destination vertex: its valid source, or kNone
  std::vector<std::uint32_t> dst_partner;   // per destination vertex: nearest source (fade-in start)
};

Status map_vertices(const Side& S, const Side& D, std::size_t ns, std::size_t nd, Mapping& mp) {
  mp.src_partner.assign(ns, kNone);
  mp.src_valid.assign(ns, 0);
  mp.dst_valid_src.assign(nd, kNone);
  mp.dst_partner.assign(nd, kNone);
  const std::uint32_t K = std::uint32_t(S.charts.size());
  // Corners.
  for (std::uint32_t c = 0; c < K; ++c) {
    const SideChart &a = S.charts[c], &b = D.charts[c];
    for (std::size_t k = 0; k < a.corner_at.size(); ++k) {
      const std::uint32_t s = a.global[a.loop[a.corner_at[k]]], d = b.global[b.loop[b.corner_at[k]]];
      if (mp.src_partner[s] != kNone && mp.src_partner[s] != d)
        return make_error("source vertex " + str(s) + ": a corner matched to destination vertices " +
                          str(mp.src_partner[s]) + " and " + str(d) + " by different charts");
      mp.src_partner[s] = d, mp.src_valid[s] = 1;
      mp.dst_valid_src[d] = s, mp.dst_partner[d] = s;
    }
  }
  // Boundary curves, each once (from the chart with the smaller id, or the
  // only chart on a mesh boundary): nearest by arc-length fraction.
  for (std::uint32_t c = 0; c < K; ++c) {
    const SideChart &a = S.charts[c], &b = D.charts[c];
    const std::size_t k = a.corner_at.size(), na = a.loop.size(), nb = b.loop.size();
    for (std::size_t i = 0; i < k; ++i) {
      const std::uint32_t label = a.label[a.corner_at[i]];
      if (label < c) continue;
      const std::size_t a0 = a.corner_at[i], a1 = a.corner_at[(i + 1) % k];
      const std::size_t b0 = b.corner_at[i], b1 = b.corner_at[(i + 1) % k];
      std::vector<std::uint32_t> sv, dv;
      std::vector<double> sf, df;
      for (std::size_t p = a0;; p = (p + 1) % na) {
        sv.push_back(a.global[a.loop[p]]), sf.push_back(a.arc_fraction[p]);
        if (p == a1 && sv.size() > 1) break;
      }
      for (std::size_t p = b0;; p = (p + 1) % nb) {
        dv.push_back(b.global[b.loop[p]]), df.push_back(b.arc_fraction[p]);
        if (p == b1 && dv.size() > 1) break;
      }
      sf.back() = 1.0, df.back() = 1.0;
      // Interior curve vertices of the source -> nearest destination curve vertex.
      std::vector<std::size_t> to(sv.size(), 0);
      std::size_t q = 0;
      for (std::size_t j = 1; j + 1 < sv.size(); ++j) {
        while (q + 1 < dv.size() && std::abs(df[q + 1] - sf[j]) < std::abs(df[q] - sf[j])) ++q;
        to[j] = q;
      }
      std::vector<std::size_t> best(dv.size(), SIZE_MAX);
      for (std::size_t j = 1; j + 1 < sv.size(); ++j) {
        const std::size_t t = to[j];
        mp.src_partner[sv[j]] = dv[t];
        if (t == 0 || t + 1 == dv.size()) continue;  // a corner: its source corner is nearer
        if (best[t] == SIZE_MAX || std::abs(sf[j] - df[t]) < std::abs(sf[best[t]] - df[t])) best[t] = j;
      }
      std::size_t p = 0;
      for (std::size_t t = 1; t + 1 < dv.size(); ++t) {
        if (best[t] != SIZE_MAX) {
          mp.src_valid[sv[best[t]]] = 1;
          mp.dst_valid_src[dv[t]] = sv[best[t]];
          mp.dst_partner[dv[t]] = sv[best[t]];
        } else {
          while (p + 1 < sv.size() && std::abs(sf[p + 1] - df[t]) < std::abs(sf[p] - df[t])) ++p;
          mp.dst_partner[dv[t]] = sv[p];
        }
      }
    }
  }
  // Interior vertices, per chart: nearest in the common parameter domain.
  for (std::uint32_t c = 0; c < K; ++c) {
    const SideChart &a = S.charts[c], &b = D.charts[c];
    std::vector<Vec2> dp, dall, sall;
    std::vector<std::uint32_t> di, dalli, salli;
    for (std::uint32_t l = 0; l < b.global.size(); ++l) {
      dall.push_back(uv_of(b, l)), dalli.push_back(b.global[l]);
      if (!b.on_loop[l]) dp.push_back(uv_of(b, l)), di.push_back(b.global[l]);
    }
    for (std::uint32_t l = 0; l < a.global.size(); ++l) sall.push_back(uv_of(a, l)), salli.push_back(a.global[l]);
    const Grid dgrid(dp, di), dallgrid(dall, dalli), sgrid(sall, salli);
    std::unordered_map<std::uint32_t, std::pair<double, std::uint32_t>> best;  // dst -> (distance, src)
    for (std::uint32_t l = 0; l < a.global.size(); ++l) {
      if (a.on_loop[l]) continue;
      const std::uint32_t s = a.global[l];
      const Vec2 p = uv_of(a, l);
      const std::uint32_t d = dgrid.empty() ? dallgrid.nearest(p) : dgrid.nearest(p);
      mp.src_partner[s] = d;
      if (dgrid.empty()) continue;  // no interior partner: the mapping is invalid
      const Vec2 q = uv_of(b, b.local.at(d));
      const double dd = std::hypot(p.x - q.x, p.y - q.y);
      auto it = best.find(d);
      if (it == best.end() || dd < it->second.first || (dd == it->second.first && s < it->second.second))
        best[d] = {dd, s};
    }
    for (const auto& [d, e] : best) {
      mp.src_valid[e.second] = 1;
      mp.dst_valid_src[d] = e.second;
      mp.dst_partner[d] = e.second;
    }
    for (std::uint32_t l = 0; l < b.global.size(); ++l) {
      const std::uint32_t d = b.global[l];
      if (b.on_loop[l] || mp.dst_valid_src[d] != kNone) continue;
      mp.dst_partner[d] = sgrid.nearest(uv_of(b, l));
    }
  }
  return {};
}

Result<MorphMesh> assemble(const Side& S, const Side& D, const Mesh& src, const Mesh& dst, const Similarity& align,
                           const MorphOptions& options, MorphBakeReport& report) {
  const std::size_t ns = src.positions.size(), nd = dst.positions.size();
  Mapping mp;
  if (auto s = map_vertices(S, D, ns, nd, mp); !s) return s.error();
  MorphMesh m;
  m.threshold = options.threshold;
  m.negative_weight = options.negative_weight;
  m.alignment = align;
  m.source_vertices = std::uint32_t(ns);
  m.source_triangles = src.triangles;
  m.destination_triangles = dst.triangles;
  m.destination_vertex.assign(nd, kNone);
  m.position0 = src.positions;
  m.position1.resize(ns);
  for (std::size_t s = 0; s < ns; ++s)
    m.position1[s] = mp.src_partner[s] != kNone ? align.apply(dst.positions[mp.src_partner[s]]) : src.positions[s];
  for (std::size_t d = 0; d < nd; ++d) {
    if (mp.dst_valid_src[d] != kNone) {
      m.destination_vertex[d] = mp.dst_valid_src[d];
    } else if (mp.dst_partner[d] != kNone) {
      m.destination_vertex[d] = std::uint32_t(m.position0.size());
      m.position0.push_back(src.positions[mp.dst_partner[d]]);
      m.position1.push_back(align.apply(dst.positions[d]));
      ++report.fade_ins;
    }
  }
  for (std::size_t s = 0; s < ns; ++s) report.invalid_mappings += mp.src_partner[s] != kNone && !mp.src_valid[s];
  const std::size_t nu = m.position0.size();
  const float inf = std::numeric_limits<float>::infinity();
  m.decide0.assign(nu, inf);
  m.decide1.assign(nu, inf);
  const double neg = options.negative_weight;
  for (std::uint32_t c = 0; c < S.charts.size(); ++c) {
    const SideChart &a = S.charts[c], &b = D.charts[c];
    // Decision values (the paper's w_min, per chart, the minimum over the
    // charts of a vertex is what decides): at an end where the vertex is
    // present, the rank of its weight in its chart, in (0, 1]; at the other
    // end the negative value. Removals and insertions therefore spread over
    // t (invalid mappings leave during the first half, fade-ins arrive
    // during the second) instead of happening at one instant.
    auto quantiles = [](const SideChart& sc) {
      std::vector<std::uint32_t> order(sc.w.size());
      for (std::uint32_t i = 0; i < order.size(); ++i) order[i] = i;
      std::sort(order.begin(), order.end(), [&](std::uint32_t x, std::uint32_t y) {
        return std::pair(sc.w[x], sc.global[x]) < std::pair(sc.w[y], sc.global[y]);
      });
      std::vector<double> q(order.size());
      for (std::size_t r = 0; r < order.size(); ++r) q[order[r]] = double(r + 1) / double(order.size());
      return q;
    };
    const std::vector<double> qa = quantiles(a), qb = quantiles(b);
    MorphChart mc;
    auto push = [&](std::uint32_t u, Vec2 p0, double w0, Vec2 p1, double w1, bool boundary, double n0, double n1) {
      if (boundary) mc.boundary.push_back(std::uint32_t(mc.vertices.size()));
      mc.vertices.push_back(u);
      mc.uv0.push_back(float(p0.x)), mc.uv0.push_back(float(p0.y));
      mc.uv1.push_back(float(p1.x)), mc.uv1.push_back(float(p1.y));
      mc.weight0.push_back(float(w0)), mc.weight1.push_back(float(w1));
      m.decide0[u] = std::min(m.decide0[u], float(n0));
      m.decide1[u] = std::min(m.decide1[u], float(n1));
    };
    // A vertex moves to its partner's uv and weight, valid or not; an
    // invalid one leaves by threshold insertion before it gets there.
    for (std::uint32_t l = 0; l < a.global.size(); ++l) {
      const std::uint32_t s = a.global[l], d = mp.src_partner[s];
      const auto it = d == kNone ? b.local.end() : b.local.find(d);
      if (it == b.local.end())
        return make_error("chart " + str(c) + ": source vertex " + str(s) + " has no partner in the chart");
      const std::uint32_t bl = it->second;
      push(s, uv_of(a, l), a.w[l], uv_of(b, bl), b.w[bl], a.on_loop[l], qa[l], mp.src_valid[s] ? qb[bl] : neg);
    }
    for (std::uint32_t l = 0; l < b.global.size(); ++l) {
      const std::uint32_t d = b.global[l];
      if (mp.dst_valid_src[d] != kNone) continue;
      const std::uint32_t p = mp.dst_partner[d];
      const auto it = p == kNone ? a.local.end() : a.local.find(p);
      if (it == a.local.end())
        return make_error("chart " + str(c) + ": destination vertex " + str(d) + " has no partner in the chart");
      push(m.destination_vertex[d], uv_of(a, it->second), a.w[it->second], uv_of(b, l), b.w[l], b.on_loop[l], neg,
           qb[l]);
    }
    m.charts.push_back(std::move(mc));
  }
  for (std::size_t u = 0; u < nu; ++u) {
    if (m.decide0[u] == inf) m.decide0[u] = 0;  // in no chart (an unused vertex)
    if (m.decide1[u] == inf) m.decide1[u] = 0;
  }
  for (std::uint32_t v = 0; v < ns; ++v)
    if (S.corner[v]) m.corners.push_back(v);

  // Verification from the stored values: t = 0 is the source, t = 1 the
  // destination through destination_vertex.
  const TriangleComparison c0 = compare_triangles(m.source_triangles, morph_triangles(m, 0.0));
  if (!c0.exact())
    return make_error("morph does not reproduce the source at t = 0: " + str(c0.missing) + " missing, " +
                      str(c0.extra) + " extra triangles");
  std::vector<Tri> dref;
  for (Tri t : m.destination_triangles) {
    for (auto& v : t) v = m.destination_vertex[v];
    dref.push_back(t);
  }
  const TriangleComparison c1 = compare_triangles(dref, morph_triangles(m, 1.0));
  if (!c1.exact())
    return make_error("morph does not reproduce the destination at t = 1: " + str(c1.missing) + " missing, " +
                      str(c1.extra) + " extra triangles");
  return m;
}

/// Fills corner_at (aligned between the sides), arc_fraction, corner_fraction.
Status match_corners(Side& S, Side& D) {
  const std::uint32_t K = std::uint32_t(S.charts.size());
  // Corners where the neighbour changes, matched by (label before, label after).
  std::unordered_map<std::uint32_t, std::uint32_t> s2d;
  auto signature = [](const SideChart& sc, std::size_t i) {
    const std::size_t nb = sc.loop.size();
    return std::pair{sc.label[(i + nb - 1) % nb], sc.label[i]};
  };
  for (std::uint32_t c = 0; c < K; ++c) {
    SideChart &a = S.charts[c], &b = D.charts[c];
    const auto ca = corners_of(a, S), cb = corners_of(b, D);
    if (ca.size() != cb.size())
      return make_error("chart " + str(c) + ": " + str(ca.size()) + " corners on the source, " + str(cb.size()) +
                        " on the destination (the chart graphs differ; move or add control pairs)");
    if (ca.empty()) continue;
    std::vector<std::pair<std::uint32_t, std::uint32_t>> sa, sb;
    for (std::size_t i : ca) sa.push_back(signature(a, i));
    for (std::size_t i : cb) sb.push_back(signature(b, i));
    std::size_t rotation = SIZE_MAX, matches = 0;
    for (std::size_t r = 0; r < sb.size(); ++r) {
      bool ok = true;
      for (std::size_t i = 0; i < sa.size() && ok; ++i) ok = sa[i] == sb[(i + r) % sb.size()];
      if (ok) rotation = r, ++matches;
    }
    if (matches == 0)
      return make_error("chart " + str(c) + ": its neighbours differ between source and destination "
                        "(the chart graphs differ; move or add control pairs)");
    if (matches > 1)
      return make_error("chart " + str(c) + ": meets the same neighbours in a repeating pattern; "
                        "the corner correspondence is ambiguous (add control pairs)");
    for (std::size_t i = 0; i < ca.size(); ++i) {
      const std::uint32_t s = a.global[a.loop[ca[i]]], d = b.global[b.loop[cb[(i + rotation) % cb.size()]]];
      if (auto [it, fresh] = s2d.emplace(s, d); !fresh && it->second != d)
        return make_error("source vertex " + str(s) + ": corner matched to destination vertices " +
                          str(it->second) + " and " + str(d) + " (the chart graphs differ)");
    }
  }
  // Charts with fewer than three corners get extra ones in the middle of
  // their longest arc, on both sides (the curve's other chart sees them too).
  for (int guard = 0; guard < 64; ++guard) {
    bool changed = false;
    for (std::uint32_t c = 0; c < K; ++c) {
      SideChart &a = S.charts[c], &b = D.charts[c];
      const auto ca = corners_of(a, S);
      if (ca.size() >= 3) continue;
      if (ca.empty())
        return make_error("chart " + str(c) + ": its boundary is one closed curve without corners "
                          "(add a control pair next to it)");
      // Matched positions in b.
      std::vector<std::size_t> cb;
      for (std::size_t i : ca) {
        const std::uint32_t d = s2d.at(a.global[a.loop[i]]);
        cb.push_back(std::find(b.loop.begin(), b.loop.end(), b.local.at(d)) - b.loop.begin());
      }
      std::size_t best = 0;
      double best_len = -1;
      for (std::size_t i = 0; i < ca.size(); ++i) {
        const std::size_t e = ca[(i + 1) % ca.size()];
        double l = 0;
        for (std::size_t p = ca[i];; p = (p + 1) % a.loop.size()) {
          l += loop_edge_length(a, p);
          if ((p + 1) % a.loop.size() == e) break;
        }
        if (l > best_len) best_len = l, best = i;
      }
      auto midpoint = [](const SideChart& sc, std::size_t s, std::size_t e) -> std::size_t {
        const std::size_t nb = sc.loop.size();
        const std::vector<double> f = arc_fractions(sc, s, e == s ? s : e);
        std::size_t pick = SIZE_MAX;
        double bd = 2;
        std::size_t k = 0;
        for (std::size_t p = s;; p = (p + 1) % nb, ++k) {
          if (k > 0 && p != e && std::abs(f[k] - 0.5) < bd) bd = std::abs(f[k] - 0.5), pick = p;
          if (k > 0 && p == e) break;
        }
        return pick;
      };
      const std::size_t pa = midpoint(a, ca[best], ca[(best + 1) % ca.size()]);
      const std::size_t pb = midpoint(b, cb[best], cb[(best + 1) % cb.size()]);
      if (pa == SIZE_MAX || pb == SIZE_MAX)
        return make_error("chart " + str(c) + ": fewer than three corners and no vertex to add one");
      const std::uint32_t s = a.global[a.loop[pa]], d = b.global[b.loop[pb]];
      S.corner[s] = 1, D.corner[d] = 1;
      s2d[s] = d;
      changed = true;
    }
    if (!changed) break;
  }
  // Align every chart's corner list with the other side's; fractions.
  for (std::uint32_t c = 0; c < K; ++c) {
    SideChart &a = S.charts[c], &b = D.charts[c];
    a.corner_at = corners_of(a, S);
    const auto cb = corners_of(b, D);
    if (a.corner_at.size() != cb.size() || a.corner_at.size() < 3)
      return make_error("chart " + str(c) + ": corners do not match between source and destination");
    b.corner_at.clear();
    for (std::size_t i : a.corner_at) {
      const auto it = s2d.find(a.global[a.loop[i]]);
      if (it == s2d.end()) return make_error("chart " + str(c) + ": a corner without partner");
      const auto lb = b.local.find(it->second);
      const auto pos = lb == b.local.end() ? b.loop.end() : std::find(b.loop.begin(), b.loop.end(), lb->second);
      if (pos == b.loop.end())
        return make_error("chart " + str(c) + ": corner partner " + str(it->second) + " is not on the chart's boundary");
      b.corner_at.push_back(std::size_t(pos - b.loop.begin()));
    }
    // The destination corners must come in the same cyclic order.
    const std::size_t k = b.corner_at.size();
    for (std::size_t i = 0; i < k; ++i) {
      const std::size_t nb = b.loop.size();
      const std::size_t p = b.corner_at[i], q = b.corner_at[(i + 1) % k], r = b.corner_at[(i + 2) % k];
      if ((q + nb - p) % nb + (r + nb - q) % nb > nb && k > 2)
        return make_error("chart " + str(c) + ": corners in a different cyclic order on the destination");
    }
    for (SideChart* sc : {&a, &b}) {
      const std::size_t nb = sc->loop.size();
      sc->arc_fraction.assign(nb, 0.0);
      sc->corner_fraction.clear();
      double total = 0;
      for (std::size_t i = 0; i < nb; ++i) total += loop_edge_length(*sc, i);
      double run = 0;
      for (std::size_t i = 0; i < k; ++i) {
        const std::size_t s = sc->corner_at[i], e = sc->corner_at[(i + 1) % k];
        sc->corner_fraction.push_back(total > 0 ? run / total : double(i) / double(k));
        const auto f = arc_fractions(*sc, s, e);
        std::size_t j = 0;
        for (std::size_t p = s; p != e || j == 0; p = (p + 1) % nb, ++j) {
          sc->arc_fraction[p] = f[j];
          run += loop_edge_length(*sc, p);
          if ((p + 1) % nb == e) break;
        }
      }
    }
  }
  return {};
}

/// The lifted heights h = |uv|^2 - w of a regular triangulation can be
/// scaled by any positive factor and shifted by any affine function without
/// changing it. Source and destination weights are interpolated against each
/// other, so both sides are brought to the same scale: heights with their
/// affine part removed and a range of 1. Kept only if the float32 values
/// still rebuild the chart exactly.
void normalize_heights(SideChart& sc) {
  const std::size_t n = sc.w.size();
  std::vector<Vec2> pts(n);
  std::vector<double> h(n);
  for (std::size_t i = 0; i < n; ++i) {
    pts[i] = uv_of(sc, std::uint32_t(i));
    h[i] = pts[i].x * pts[i].x + pts[i].y * pts[i].y - double(sc.w[i]);
  }
  subtract_affine_fit(pts, h);
  const auto [lo, hi] = std::minmax_element(h.begin(), h.end());
  if (!(*hi > *lo)) return;
  const double scale = 1.0 / (*hi - *lo), base = *lo;
  std::vector<float> w(n);
  for (std::size_t i = 0; i < n; ++i)
    w[i] = float(pts[i].x * pts[i].x + pts[i].y * pts[i].y - scale * (h[i] - base));
  const RegularTriangulation rt = regular_triangulation(sc.uv, w);
  if (rt.hidden == 0 && compare_triangles(sc.mesh.triangles, rt.triangles).exact()) sc.w = std::move(w);
}

Status parameterize_pair(SideChart& a, SideChart& b, std::uint32_t c, EdgeWeighting weighting) {
  const std::size_t k = a.corner_at.size();
  std::vector<double> theta(k + 1);
  for (std::size_t i = 0; i < k; ++i) theta[i] = std::numbers::pi * (a.corner_fraction[i] + b.corner_fraction[i]);
  theta[k] = kTwoPi;
  for (SideChart* sc : {&a, &b}) {
    const char* who = sc == &a ? "source" : "destination";
    const std::size_t nb = sc->loop.size();
    std::vector<Vec2> at(nb);
    for (std::size_t i = 0; i < k; ++i) {
      const std::size_t s = sc->corner_at[i], e = sc->corner_at[(i + 1) % k];
      for (std::size_t p = s;; p = (p + 1) % nb) {
        const double ang = theta[i] + (theta[i + 1] - theta[i]) * (p == s ? 0.0 : sc->arc_fraction[p]);
        at[p] = {std::cos(ang), std::sin(ang)};
        if ((p + 1) % nb == e) break;
      }
    }
    auto map = tutte_disk_fixed(sc->mesh, sc->loop, at, weighting);
    if (!map) return make_error(std::string(who) + " chart " + str(c) + ": " + map.error().message);
    Triangulation2 t{map->uv, sc->mesh.triangles};
    auto info = analyze_triangulation(t);
    if (!info) return make_error(std::string(who) + " chart " + str(c) + ": parameterization is not an embedding: " +
                                 info.error().message);
    // The paper LP (smallest weights, w >= 0) keeps the weights close to
    // Delaunay's, so interpolating them between two different meshes hides
    // few vertices; the lift is the fallback.
    WeightOptions wo;
    wo.method = WeightMethod::lp;
    wo.objective = LpObjective::paper;
    wo.edge_stress = edge_stress(*map, *info);
    auto f32 = float32_weights(t, wo);
    if (!f32 || !f32->exact) {
      wo.method = WeightMethod::automatic;
      f32 = float32_weights(t, wo);
    }
    if (!f32) return make_error(std::string(who) + " chart " + str(c) + ": " + f32.error().message);
    if (!f32->exact)
      return make_error(std::string(who) + " chart " + str(c) + ": float32 weights do not reproduce the chart (" +
                        str(f32->mismatched_triangles) + " triangles differ); add control pairs to make charts smaller");
    sc->uv = std::move(f32->uv);
    sc->w = std::move(f32->weights);
    normalize_heights(*sc);
  }
  return {};
}

Status check_meshes(const Mesh& src, const Mesh& dst) {
  for (const auto& [m, who] : {std::pair{&src, "source"}, std::pair{&dst, "destination"}})
    if (auto s = check_manifold(*m, false); !s) return make_error(std::string(who) + ": " + s.error().message);
  auto euler = [](const Mesh& m) {
    const EdgeTable edges(m.triangles);
    long long b = 0;
    for (std::uint32_t e = 0; e < edges.edge_count(); ++e) b += edges.face_count(e) == 1;
    return std::pair{euler_characteristic(m.triangles, edges), b};
  };
  const auto [es, bs] = euler(src);
  const auto [ed, bd] = euler(dst);
  if (es != ed)
    return make_error("source and destination differ in topology (Euler characteristic " + std::to_string(es) +
                      " vs " + std::to_string(ed) + ")");
  if ((bs == 0) != (bd == 0)) return make_error("one mesh is closed, the other has a boundary");
  return {};
}

}  // namespace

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

Result<MorphMesh> morph_bake(const Mesh& source, const Mesh& destination, std::span<const MorphPair> pairs_in,
                             const MorphOptions& options, MorphBakeReport* report) {
  MorphBakeReport local;
  MorphBakeReport& rep = report ? *report : local;
  rep = {};
  if (!(options.negative_weight < options.threshold) || !(options.threshold <= 0))
    return make_error("morph options: need negative_weight < threshold <= 0");
  if (pairs_in.size() < 2) return make_error("morph: at least 2 control pairs are needed");
  if (auto s = check_meshes(source, destination); !s) return s.error();
  const std::vector<MorphPair> pairs(pairs_in.begin(), pairs_in.end());
  Side S, D;
  if (auto s = build_side(source, pairs, true, S); !s) return s.error();
  if (auto s = build_side(destination, pairs, false, D); !s) return s.error();
  if (auto s = match_corners(S, D); !s) return s.error();
  for (std::uint32_t c = 0; c < S.charts.size(); ++c)
    if (auto s = parameterize_pair(S.charts[c], D.charts[c], c, options.parameterization); !s) return s.error();

  // Relaxation springs: control points of adjacent charts.
  Similarity align;
  double residual = 0;
  if (options.align) {
    std::vector<std::pair<std::uint32_t, std::uint32_t>> springs;
    for (std::uint32_t c = 0; c < S.charts.size(); ++c)
      for (std::uint32_t l : S.charts[c].label)
        if (l < S.charts.size() && l > c &&
            std::find(springs.begin(), springs.end(), std::pair{c, l}) == springs.end())
          springs.push_back({c, l});
    std::vector<Vec3> ps, pd;
    for (const MorphPair& p : pairs) ps.push_back(p.source), pd.push_back(p.destination);
    const Relaxed r = relax(ps, pd, springs);
    align = r.transform;
    residual = r.residual;
  }
  auto m = assemble(S, D, source, destination, align, options, rep);
  if (!m) return m.error();
  rep.relaxation_residual = residual;
  return m;
}

Result<MorphMesh> morph_bake_2d(const Triangulation2& source, const Triangulation2& destination,
                                const MorphOptions& options, MorphBakeReport* report) {
  MorphBakeReport local;
  MorphBakeReport& rep = report ? *report : local;
  rep = {};
  if (!(options.negative_weight < options.threshold) || !(options.threshold <= 0))
    return make_error("morph options: need negative_weight < threshold <= 0");
  Side S, D;
  Mesh ms, md;
  for (const auto& [t, side, mesh, who] : {std::tuple{&source, &S, &ms, "source"},
                                          std::tuple{&destination, &D, &md, "destination"}}) {
    auto info = analyze_triangulation(*t);
    if (!info) return make_error(std::string(who) + ": " + info.error().message);
    for (std::uint32_t v : info->boundary)
      if (std::abs(std::hypot(t->points[v].x, t->points[v].y) - 1.0) > 1e-6)
        return make_error(std::string(who) + ": boundary point " + str(v) + " is not on the unit circle");
    for (const Vec2& p : t->points) mesh->positions.push_back({p.x, p.y, 0});
    mesh->triangles = info->triangles;
    auto f32 = float32_weights(*t, WeightOptions{});
    if (!f32) return make_error(std::string(who) + ": " + f32.error().message);
    if (!f32->exact) return make_error(std::string(who) + ": not regular after rounding to float32");
    SideChart sc;
    for (std::uint32_t i = 0; i < t->points.size(); ++i) sc.global.push_back(i), sc.local[i] = i;
    sc.mesh = *mesh;
    sc.loop = info->boundary;
    sc.label.assign(sc.loop.size(), 1);  // outside
    sc.on_loop.assign(t->points.size(), 0);
    for (std::uint32_t v : sc.loop) sc.on_loop[v] = 1;
    sc.uv = std::move(f32->uv);
    sc.w = std::move(f32->weights);
    normalize_heights(sc);
    side->mesh = mesh;
    side->corner.assign(t->points.size(), 0);
    // Three corners: the boundary points nearest to the angles 0, 2pi/3, 4pi/3.
    for (int k = 0; k < 3; ++k) {
      const double target = kTwoPi * k / 3.0;
      std::uint32_t best = sc.loop[0];
      double bd = 1e9;
      for (std::uint32_t v : sc.loop) {
        double a = std::atan2(t->points[v].y, t->points[v].x);
        if (a < 0) a += kTwoPi;
        const double d = std::abs(std::remainder(a - target, kTwoPi));
        if (d < bd) bd = d, best = v;
      }
      if (side->corner[best]) return make_error(std::string(who) + ": too few boundary points for three corners");
      side->corner[best] = 1;
    }
    side->charts.push_back(std::move(sc));
  }
  // Corners in loop order, matched by their angle slot.
  for (Side* side : {&S, &D}) {
    SideChart& sc = side->charts[0];
    std::vector<std::size_t> at = corners_of(sc, *side);
    auto slot = [&](std::size_t i) {
      const Vec2 p = uv_of(sc, sc.loop[i]);
      double a = std::atan2(p.y, p.x);
      if (a < 0) a += kTwoPi;
      return int(std::lround(a / (kTwoPi / 3))) % 3;
    };
    std::rotate(at.begin(), std::find_if(at.begin(), at.end(), [&](std::size_t i) { return slot(i) == 0; }), at.end());
    sc.corner_at = at;
    const std::size_t nb = sc.loop.size(), k = at.size();
    sc.arc_fraction.assign(nb, 0.0);
    double total = 0;
    for (std::size_t i = 0; i < nb; ++i) total += loop_edge_length(sc, i);
    double run = 0;
    for (std::size_t i = 0; i < k; ++i) {
      sc.corner_fraction.push_back(run / total);
      const std::size_t s = at[i], e = at[(i + 1) % k];
      const auto f = arc_fractions(sc, s, e);
      std::size_t j = 0;
      for (std::size_t p = s;; p = (p + 1) % nb, ++j) {
        sc.arc_fraction[p] = f[j];
        run += loop_edge_length(sc, p);
        if ((p + 1) % nb == e) break;
      }
    }
  }
  // The 2D morph keeps each side's own points (no common re-layout): the
  // boundary points move along the circle between their own angles.
  return assemble(S, D, ms, md, Similarity{}, options, rep);
}

}  // namespace rtm

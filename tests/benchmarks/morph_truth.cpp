// morph_truth: the morph's correspondence against a ground truth (issue 25).
//
//   morph_truth MESH [--twist DEG] [--bend DEG] [--edge F] [--cotan] [--guide] [--pose-pairs] [--plain] [--oracle-pairs] [--json]
//
// The destination is MESH remeshed to other connectivity (CGAL
// isotropic_remeshing at F x the mean edge length, default 1.3), then
// deformed non-rigidly — a twist of DEG degrees (default 60) about its
// longest principal axis, growing linearly along it, and/or a bend of DEG
// degrees about the middle axis — and moved rigidly (a turn of 30 degrees and
// a shift of half the diagonal). MESH is morphed onto it with the default
// options (no pairs: morph_bake_auto). Per source vertex, the error is the
// distance between where t = 1 puts it and the deformed image of its own
// position, over the destination's bounding-box diagonal: mean and 95th
// percentile. Beside it, the map's distortion: per source face, the singular
// values s1 >= s2 of the affine map from the face to the triangle of its
// vertices' t = 1 images; area-weighted mean of s1 / s2 (1 = conformal).
// And the control pairs the bake chose, each against its true image (mean,
// max); --oracle-pairs bakes again with each pair's destination replaced by
// its true image: what the layout and the maps give with perfect pairs.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rt_mesh/asset/gltf.h"
#include "rt_mesh/asset/scene.h"
#include "rt_mesh/bake/morph/morph_bake.h"
#include "rt_mesh/runtime/executor.h"
#include "bench_mesh.h"
#include "rt_mesh/cgal/mesh_metrics.h"
#include "rt_mesh/core/mesh.h"

namespace {

using rtm::Vec3;

using rtm::cross;
using rtm::dot;
using rtm::norm;
Vec3 sub(Vec3 a, Vec3 b) { return a - b; }
Vec3 add(Vec3 a, Vec3 b) { return a + b; }
Vec3 mul(Vec3 a, double s) { return a * s; }


/// Principal axes of the vertex cloud (power iteration on the covariance),
/// longest first, and the centre.
struct Frame {
  Vec3 centre, axis[3];
  double extent = 1;  // half the spread along axis[0]
};

Frame principal_frame(const std::vector<Vec3>& p) {
  Frame f;
  Vec3 c{0, 0, 0};
  for (const Vec3& q : p) c = add(c, q);
  f.centre = mul(c, 1.0 / double(p.size()));
  double C[3][3] = {};
  for (const Vec3& q : p) {
    const Vec3 d = sub(q, f.centre);
    const double v[3] = {d.x, d.y, d.z};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) C[i][j] += v[i] * v[j];
  }
  for (int k = 0; k < 3; ++k) {
    Vec3 x{1.0 + k, 0.5 - k, 0.25 + 0.5 * k};
    for (int it = 0; it < 200; ++it) {
      for (int j = 0; j < k; ++j) x = sub(x, mul(f.axis[j], dot(x, f.axis[j])));
      const Vec3 y{C[0][0] * x.x + C[0][1] * x.y + C[0][2] * x.z, C[1][0] * x.x + C[1][1] * x.y + C[1][2] * x.z,
                   C[2][0] * x.x + C[2][1] * x.y + C[2][2] * x.z};
      x = mul(y, 1.0 / std::max(norm(y), 1e-300));
    }
    for (int j = 0; j < k; ++j) x = sub(x, mul(f.axis[j], dot(x, f.axis[j])));
    f.axis[k] = mul(x, 1.0 / norm(x));
  }
  double lo = 1e300, hi = -1e300;
  for (const Vec3& q : p) {
    const double s = dot(sub(q, f.centre), f.axis[0]);
    lo = std::min(lo, s), hi = std::max(hi, s);
  }
  f.extent = std::max(0.5 * (hi - lo), 1e-12);
  return f;
}

Vec3 rotate(Vec3 v, Vec3 axis, double angle) {  // Rodrigues
  const double c = std::cos(angle), s = std::sin(angle);
  return add(add(mul(v, c), mul(cross(axis, v), s)), mul(axis, dot(axis, v) * (1 - c)));
}

/// The ground-truth deformation: twist about axis 0 growing along it, bend
/// about axis 1 by the position along axis 0, then a rigid turn and shift.
struct Deformation {
  Frame f;
  double twist = 0, bend = 0, shift = 0;
  Vec3 apply(Vec3 p) const {
    Vec3 d = sub(p, f.centre);
    const double s = dot(d, f.axis[0]) / f.extent;  // in [-1, 1]
    if (twist != 0) d = rotate(d, f.axis[0], 0.5 * twist * s);
    if (bend != 0) d = rotate(d, f.axis[1], 0.5 * bend * s * std::abs(s));
    d = rotate(d, rtm::Vec3{0.6, 0.0, 0.8}, 30.0 * M_PI / 180.0);
    return add(add(d, f.centre), mul(Vec3{1, 0.5, 0.25}, shift));
  }
};

/// s1 / s2 of the affine map taking triangle (a, b, c) to (A, B, C) (both 3D).
double conformal_distortion(Vec3 a, Vec3 b, Vec3 c, Vec3 A, Vec3 B, Vec3 C) {
  // Local 2D frames.
  auto frame = [](Vec3 p, Vec3 q, Vec3 r, double out[2][2]) {
    const Vec3 e1 = sub(q, p), e2 = sub(r, p);
    const double l = norm(e1);
    if (l <= 0) return false;
    const Vec3 x = mul(e1, 1 / l);
    const Vec3 n = cross(e1, e2);
    if (norm(n) <= 0) return false;
    const Vec3 y = mul(cross(n, x), 1 / norm(n));
    out[0][0] = l, out[1][0] = 0;  // columns: e1, e2 in (x, y)
    out[0][1] = dot(e2, x), out[1][1] = dot(e2, y);
    return true;
  };
  double S[2][2], T[2][2];
  if (!frame(a, b, c, S) || !frame(A, B, C, T)) return 1e9;  // degenerate: count as very distorted
  // J = T S^-1.
  const double det = S[0][0] * S[1][1] - S[0][1] * S[1][0];
  const double Si[2][2] = {{S[1][1] / det, -S[0][1] / det}, {-S[1][0] / det, S[0][0] / det}};
  double J[2][2];
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) J[i][j] = T[i][0] * Si[0][j] + T[i][1] * Si[1][j];
  const double p = J[0][0] * J[0][0] + J[0][1] * J[0][1] + J[1][0] * J[1][0] + J[1][1] * J[1][1];
  const double q = std::abs(J[0][0] * J[1][1] - J[0][1] * J[1][0]);
  const double disc = std::sqrt(std::max(p * p - 4 * q * q, 0.0));
  const double s1 = std::sqrt(0.5 * (p + disc)), s2 = std::sqrt(std::max(0.5 * (p - disc), 0.0));
  return s2 > 0 ? s1 / s2 : 1e9;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  std::string path;
  double twist = 60, bend = 0, edge = 1.3;
  bool json = false, twist_set = false, oracle = false;
  rtm::MorphOptions options;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--json") json = true;
    else if (args[i] == "--oracle-pairs") oracle = true;
    else if (args[i] == "--cotan") options.parameterization = rtm::EdgeWeighting::cotan_clamped;
    else if (args[i] == "--guide") options.guide_curves = true;
    else if (args[i] == "--pose-pairs") options.pose_pairs = true;
    else if (args[i] == "--plain") options.choose_correspondence = false;
    else if (args[i] == "--twist" && i + 1 < args.size()) twist = std::stod(args[++i]), twist_set = true;
    else if (args[i] == "--bend" && i + 1 < args.size()) bend = std::stod(args[++i]);
    else if (args[i] == "--edge" && i + 1 < args.size()) edge = std::stod(args[++i]);
    else if (path.empty()) path = args[i];
    else {
      std::fprintf(stderr, "morph_truth: unexpected argument %s\n", args[i].c_str());
      return 2;
    }
  }
  if (path.empty()) {
    std::fprintf(stderr, "usage: morph_truth MESH [--twist DEG] [--bend DEG] [--edge F] [--cotan] [--guide] [--pose-pairs] [--plain] [--oracle-pairs] [--json]\n");
    return 2;
  }
  if (bend != 0 && !twist_set) twist = 0;
  try {
    auto loaded = rtm::load_single_mesh(path);
    if (!loaded) throw std::runtime_error(loaded.error().message);
    const rtm::Mesh a = std::move(loaded.value());
    double mean_edge = 0;
    for (const rtm::Tri& t : a.triangles)
      for (int k = 0; k < 3; ++k) mean_edge += rtm::distance(a.positions[t[std::size_t(k)]], a.positions[t[std::size_t((k + 1) % 3)]]);
    mean_edge /= double(3 * a.triangles.size());
    rtm::Mesh b;
    rtm::cgal::isotropic_remesh(a.positions, a.triangles, edge * mean_edge, 3, b.positions, b.triangles);
    Deformation D;
    D.f = principal_frame(a.positions);
    D.twist = twist * M_PI / 180.0, D.bend = bend * M_PI / 180.0, D.shift = 0.5 * bench::bounding_diagonal(a.positions);
    for (Vec3& p : b.positions) p = D.apply(p);
    const auto t0 = std::chrono::steady_clock::now();
    rtm::MorphBakeReport report;
    rtm::AutoPairsReport used;
    rtm::ThreadPool bake_pool(2);  // as rtmesh morph-bake: the two correspondences bake at once
    options.executor = &bake_pool;
    auto m = rtm::morph_bake_auto(a, b, 6, options, &report, &used);
    // The control pairs the bake chose, against their true images: where the
    // pairs are off, the layout and everything inside it are.
    double pair_mean = 0, pair_max = 0;
    for (const auto& pr : used.pairs) {
      const double e = norm(sub(pr.destination, D.apply(pr.source))) / bench::bounding_diagonal(b.positions);
      pair_mean += e / double(used.pairs.size()), pair_max = std::max(pair_max, e);
    }
    if (m && oracle) {  // the same pairs' sources, each onto its true image
      auto pairs = used.pairs;
      for (auto& pr : pairs) pr.destination = D.apply(pr.source);
      m = rtm::morph_bake(a, b, pairs, options, &report);
    }
    if (!m) throw std::runtime_error(path + " -> its deformed remesh: " + m.error().message);
    const double bake_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const std::vector<Vec3> p1 = rtm::morph_positions(*m, 1.0);
    const double diag = bench::bounding_diagonal(b.positions);
    std::vector<double> err(a.positions.size());
    for (std::size_t v = 0; v < a.positions.size(); ++v) err[v] = norm(sub(p1[v], D.apply(a.positions[v]))) / diag;
    std::vector<double> sorted = err;
    std::sort(sorted.begin(), sorted.end());
    double mean = 0;
    for (double e : err) mean += e;
    mean /= double(err.size());
    const double p95 = sorted[std::min(sorted.size() - 1, std::size_t(0.95 * double(sorted.size())))];
    double dist = 0, area = 0;
    std::size_t degenerate = 0;
    for (const rtm::Tri& t : a.triangles) {
      const Vec3 A = a.positions[t[0]], B = a.positions[t[1]], C = a.positions[t[2]];
      const double ar = 0.5 * norm(cross(sub(B, A), sub(C, A)));
      const double d = conformal_distortion(A, B, C, p1[t[0]], p1[t[1]], p1[t[2]]);
      if (d >= 1e8) {
        ++degenerate;
        continue;
      }
      dist += ar * d, area += ar;
    }
    dist = area > 0 ? dist / area : 0;
    if (json) {
      nlohmann::json j{{"mesh", path},
                       {"source_vertices", a.positions.size()},
                       {"destination_vertices", b.positions.size()},
                       {"twist_degrees", twist},
                       {"bend_degrees", bend},
                       {"bake_seconds", bake_s},
                       {"error_mean", mean},
                       {"error_p95", p95},
                       {"distortion_mean", dist},
                       {"pair_error_mean", pair_mean},
                       {"pair_error_max", pair_max},
                       {"oracle_pairs", oracle},
                       {"pose_misfit", rtm::pose_misfit(a, b, used.pose)},
                       {"guided", used.guided},
                       {"crumpling", {used.crumpling_plain, used.crumpling_guided}},
                       {"crumpling_result", rtm::morph_crumpling(*m)},
                       {"degenerate_faces", degenerate}};
      std::printf("%s\n", j.dump().c_str());
    } else {
      std::printf("%s (%zu vertices) -> remeshed (%zu), twist %g, bend %g deg: bake %.1f s; error / diagonal mean %.4f, "
                  "p95 %.4f; distortion s1/s2 mean %.2f (%zu degenerate faces); control pairs off by mean %.4f, max %.4f%s\n",
                  path.c_str(), a.positions.size(), b.positions.size(), twist, bend, bake_s, mean, p95, dist, degenerate,
                  pair_mean, pair_max, oracle ? " (then replaced by their true images)" : "");
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "morph_truth: %s\n", e.what());
    return 1;
  }
  return 0;
}

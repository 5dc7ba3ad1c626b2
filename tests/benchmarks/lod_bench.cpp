// lod_bench: LOD by regular-triangulation rebuild (curvature and roi keys) vs
// meshoptimizer's meshopt_simplify at equal triangle counts (issue 4).
//
// First a table: per mesh and level, the triangle count of each key's level,
// meshopt_simplify asked for the same count, the symmetric Hausdorff and RMS
// distance of each result to the input (in % of the bounding-box diagonal;
// points sampled uniformly on both surfaces, nearest point on the other mesh
// through a small triangle BVH), and the time to produce the level (a full
// rebuild of every chart from the stored uv and weights vs one
// meshopt_simplify call; median of 5). Then Google-benchmark timings of the
// same operations (pass --benchmark_filter=... as usual; --table-only skips them).
#include <benchmark/benchmark.h>
#include <meshoptimizer.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "rt_mesh/asset/gltf.h"
#include "rt_mesh/bake/bake.h"
#include "rt_mesh/bake/lod_keys.h"
#include "rt_mesh/runtime/kept.h"
#include "rt_mesh/runtime/keys.h"
#include "rt_mesh/runtime/rebuilder.h"

namespace {

using rtm::Tri;
using rtm::Vec3;

Vec3 operator*(double s, Vec3 a) { return {s * a.x, s * a.y, s * a.z}; }

/// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection 5.1.5).
Vec3 closest_on_triangle(Vec3 p, Vec3 a, Vec3 b, Vec3 c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = p - b;
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + (d1 / (d1 - d3)) * ab;
  const Vec3 cp = p - c;
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  const double denom = 1 / (va + vb + vc);
  return a + (vb * denom) * ab + (vc * denom) * ac;
}

/// A median-split BVH over triangles, for nearest-point queries.
class Bvh {
 public:
  Bvh(const std::vector<Vec3>& p, const std::vector<Tri>& t) : p_(p), t_(t) {
    order_.resize(t.size());
    for (std::size_t i = 0; i < t.size(); ++i) order_[i] = std::uint32_t(i);
    if (!t.empty()) build(0, t.size());
  }
  double distance(Vec3 q) const {
    double best = 1e300;
    if (!nodes_.empty()) query(0, q, best);
    return std::sqrt(best);
  }

 private:
  struct Node {
    Vec3 lo, hi;
    std::uint32_t begin, end, left = 0, right = 0;
  };
  Vec3 centroid(std::uint32_t f) const { return (1.0 / 3) * (p_[t_[f][0]] + p_[t_[f][1]] + p_[t_[f][2]]); }
  std::uint32_t build(std::size_t b, std::size_t e) {
    Node n{{1e300, 1e300, 1e300}, {-1e300, -1e300, -1e300}, std::uint32_t(b), std::uint32_t(e)};
    for (std::size_t i = b; i < e; ++i)
      for (auto v : t_[order_[i]]) {
        const Vec3& x = p_[v];
        n.lo = {std::min(n.lo.x, x.x), std::min(n.lo.y, x.y), std::min(n.lo.z, x.z)};
        n.hi = {std::max(n.hi.x, x.x), std::max(n.hi.y, x.y), std::max(n.hi.z, x.z)};
      }
    const std::uint32_t id = std::uint32_t(nodes_.size());
    nodes_.push_back(n);
    if (e - b > 4) {
      const Vec3 d = n.hi - n.lo;
      const int axis = d.x > d.y && d.x > d.z ? 0 : (d.y > d.z ? 1 : 2);
      auto key = [&](std::uint32_t f) {
        const Vec3 c = centroid(f);
        return axis == 0 ? c.x : axis == 1 ? c.y : c.z;
      };
      const std::size_t m = (b + e) / 2;
      std::nth_element(order_.begin() + std::ptrdiff_t(b), order_.begin() + std::ptrdiff_t(m),
                       order_.begin() + std::ptrdiff_t(e), [&](auto x, auto y) { return key(x) < key(y); });
      const std::uint32_t l = build(b, m), r = build(m, e);
      nodes_[id].left = l, nodes_[id].right = r;
    }
    return id;
  }
  static double box_d2(const Node& n, Vec3 q) {
    auto axis = [](double v, double lo, double hi) { return v < lo ? lo - v : (v > hi ? v - hi : 0.0); };
    const double dx = axis(q.x, n.lo.x, n.hi.x), dy = axis(q.y, n.lo.y, n.hi.y), dz = axis(q.z, n.lo.z, n.hi.z);
    return dx * dx + dy * dy + dz * dz;
  }
  void query(std::uint32_t id, Vec3 q, double& best) const {
    const Node& n = nodes_[id];
    if (box_d2(n, q) >= best) return;
    if (n.left == 0) {
      for (std::uint32_t i = n.begin; i < n.end; ++i) {
        const Tri& f = t_[order_[i]];
        const Vec3 d = q - closest_on_triangle(q, p_[f[0]], p_[f[1]], p_[f[2]]);
        best = std::min(best, dot(d, d));
      }
      return;
    }
    const double dl = box_d2(nodes_[n.left], q), dr = box_d2(nodes_[n.right], q);
    if (dl < dr) {
      query(n.left, q, best), query(n.right, q, best);
    } else {
      query(n.right, q, best), query(n.left, q, best);
    }
  }
  const std::vector<Vec3>& p_;
  const std::vector<Tri>& t_;
  std::vector<std::uint32_t> order_;
  std::vector<Node> nodes_;
};

/// Uniform samples on the surface (by area), plus every referenced vertex.
std::vector<Vec3> samples(const std::vector<Vec3>& p, const std::vector<Tri>& t, std::size_t n) {
  std::vector<double> cum;
  double total = 0;
  for (const Tri& f : t) cum.push_back(total += std::sqrt(dot(cross(p[f[1]] - p[f[0]], p[f[2]] - p[f[0]]),
                                                             cross(p[f[1]] - p[f[0]], p[f[2]] - p[f[0]]))));
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Vec3> out;
  for (std::size_t i = 0; i < n && total > 0; ++i) {
    const std::size_t f = std::size_t(std::lower_bound(cum.begin(), cum.end(), u(rng) * total) - cum.begin());
    const Tri& tri = t[std::min(f, t.size() - 1)];
    double a = u(rng), b = u(rng);
    if (a + b > 1) a = 1 - a, b = 1 - b;
    out.push_back(p[tri[0]] + a * (p[tri[1]] - p[tri[0]]) + b * (p[tri[2]] - p[tri[0]]));
  }
  std::vector<std::uint8_t> used(p.size(), 0);
  for (const Tri& f : t)
    for (auto v : f)
      if (!used[v]) used[v] = 1, out.push_back(p[v]);
  return out;
}

struct Distance {
  double hausdorff = 0, rms = 0;
};
Distance distance(const std::vector<Vec3>& p, const std::vector<Tri>& input, const std::vector<Tri>& simplified,
                  const Bvh& input_bvh, const std::vector<Vec3>& input_samples) {
  Distance d;
  double sum = 0;
  std::size_t count = 0;
  const Bvh s_bvh(p, simplified);
  for (const Vec3& q : input_samples) {
    const double x = s_bvh.distance(q);
    d.hausdorff = std::max(d.hausdorff, x), sum += x * x, ++count;
  }
  for (const Vec3& q : samples(p, simplified, input_samples.size())) {
    const double x = input_bvh.distance(q);
    d.hausdorff = std::max(d.hausdorff, x), sum += x * x, ++count;
  }
  (void)input;
  d.rms = std::sqrt(sum / double(std::max<std::size_t>(count, 1)));
  return d;
}

template <class F>
double median_seconds(F&& f, int runs = 5) {
  std::vector<double> t;
  for (int i = 0; i < runs; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

struct Prepared {
  std::string name;
  rtm::Mesh mesh;
  rtm::BakedMesh baked;
  rtm::LodKeys curvature, roi;
  std::vector<float> positions;  // float xyz for meshoptimizer
  std::vector<unsigned> indices;
  double diagonal = 1;
};

Prepared prepare(const std::string& file) {
  Prepared p;
  p.name = file;
  auto s = rtm::load_source(std::string(RTMESH_DATA_DIR) + "/" + file);
  if (!s) {
    std::fprintf(stderr, "%s\n", s.error().message.c_str());
    std::exit(1);
  }
  p.mesh = rtm::welded_mesh(s->primitives[0]);
  auto b = rtm::bake_mesh(p.mesh, {});
  if (!b) {
    std::fprintf(stderr, "%s: %s\n", file.c_str(), b.error().message.c_str());
    std::exit(1);
  }
  p.baked = std::move(b.value());
  p.curvature = rtm::curvature_keys(p.mesh);
  rtm::protect_keys(p.baked, p.curvature);
  // roi: one control point, the vertex with the largest x (an extremity).
  std::size_t far = p.mesh.triangles[0][0];
  for (const Tri& t : p.mesh.triangles)
    for (auto v : t)
      if (p.mesh.positions[v].x > p.mesh.positions[far].x) far = v;
  p.roi = *rtm::roi_keys(p.mesh, std::vector<Vec3>{p.mesh.positions[far]});
  rtm::protect_keys(p.baked, p.roi);
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (const Vec3& x : p.mesh.positions) {
    p.positions.insert(p.positions.end(), {float(x.x), float(x.y), float(x.z)});
    lo = {std::min(lo.x, x.x), std::min(lo.y, x.y), std::min(lo.z, x.z)};
    hi = {std::max(hi.x, x.x), std::max(hi.y, x.y), std::max(hi.z, x.z)};
  }
  p.diagonal = std::sqrt(dot(hi - lo, hi - lo));
  for (const Tri& t : p.mesh.triangles) p.indices.insert(p.indices.end(), {t[0], t[1], t[2]});
  return p;
}

std::vector<Tri> rebuild_level(const Prepared& p, const rtm::LodKeys& keys, float level) {
  rtm::ChartRebuilder r(p.baked);
  return r.rebuild(rtm::kept_vertices(p.baked, keys, level));
}

std::vector<Tri> simplify(const Prepared& p, std::size_t triangles) {
  std::vector<unsigned> out(p.indices.size());
  const std::size_t n = meshopt_simplify(out.data(), p.indices.data(), p.indices.size(), p.positions.data(),
                                         p.mesh.positions.size(), 12, triangles * 3, 1.0f, 0, nullptr);
  std::vector<Tri> t;
  for (std::size_t i = 0; i + 2 < n; i += 3) t.push_back({out[i], out[i + 1], out[i + 2]});
  return t;
}

const std::vector<std::string> kMeshes = {"bunny.obj", "spot.obj", "armadillo.obj"};
const std::vector<float> kLevels = {0.05f, 0.1f, 0.2f, 0.5f};
std::vector<Prepared>* g_prepared = nullptr;

void table() {
  std::printf("%-14s %5s %-9s %8s %9s %9s %10s | %8s %9s %9s %10s\n", "mesh", "L", "key", "tris", "haus%", "rms%",
              "rebuild_ms", "mo_tris", "mo_haus%", "mo_rms%", "simplif_ms");
  for (const Prepared& p : *g_prepared) {
    const Bvh input_bvh(p.mesh.positions, p.mesh.triangles);
    const auto input_samples = samples(p.mesh.positions, p.mesh.triangles, 20000);
    for (float level : kLevels) {
      for (const auto& [name, keys] : {std::pair{"curvature", &p.curvature}, std::pair{"roi", &p.roi}}) {
        const std::vector<Tri> lod = rebuild_level(p, *keys, level);
        const double t_rebuild = median_seconds([&] { benchmark::DoNotOptimize(rebuild_level(p, *keys, level)); });
        const std::vector<Tri> mo = simplify(p, lod.size());
        const double t_mo = median_seconds([&] { benchmark::DoNotOptimize(simplify(p, lod.size())); });
        const Distance a = distance(p.mesh.positions, p.mesh.triangles, lod, input_bvh, input_samples);
        const Distance b = distance(p.mesh.positions, p.mesh.triangles, mo, input_bvh, input_samples);
        std::printf("%-14s %5.2f %-9s %8zu %9.3f %9.4f %10.2f | %8zu %9.3f %9.4f %10.2f\n", p.name.c_str(),
                    double(level), name, lod.size(), 100 * a.hausdorff / p.diagonal, 100 * a.rms / p.diagonal,
                    1e3 * t_rebuild, mo.size(), 100 * b.hausdorff / p.diagonal, 100 * b.rms / p.diagonal, 1e3 * t_mo);
      }
    }
  }
  std::fflush(stdout);
}

void BM_Rebuild(benchmark::State& state, std::size_t mesh, float level) {
  const Prepared& p = (*g_prepared)[mesh];
  std::size_t tris = 0;
  for (auto _ : state) tris = rebuild_level(p, p.curvature, level).size();
  state.counters["triangles"] = double(tris);
}
void BM_RebuildIncremental(benchmark::State& state, std::size_t mesh, float level) {
  // Alternating between `level` and level + 0.01: only changed charts rebuild.
  const Prepared& p = (*g_prepared)[mesh];
  rtm::ChartRebuilder r(p.baked);
  const auto a = rtm::kept_vertices(p.baked, p.curvature, level);
  const auto b = rtm::kept_vertices(p.baked, p.curvature, level + 0.01f);
  bool flip = false;
  for (auto _ : state) benchmark::DoNotOptimize(r.rebuild((flip = !flip) ? a : b).size());
}
void BM_Select(benchmark::State& state, std::size_t mesh, float level) {
  const Prepared& p = (*g_prepared)[mesh];
  for (auto _ : state) benchmark::DoNotOptimize(rtm::kept_vertices(p.baked, p.curvature, level));
}
void BM_MeshoptSimplify(benchmark::State& state, std::size_t mesh, float level) {
  const Prepared& p = (*g_prepared)[mesh];
  const std::size_t target = rebuild_level(p, p.curvature, level).size();
  std::size_t tris = 0;
  for (auto _ : state) tris = simplify(p, target).size();
  state.counters["triangles"] = double(tris);
}

}  // namespace

int main(int argc, char** argv) {
  bool table_only = false;
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    if (std::strcmp(argv[i], "--table-only") == 0) table_only = true;
    else args.push_back(argv[i]);
  }
  std::vector<Prepared> prepared;
  for (const auto& m : kMeshes) prepared.push_back(prepare(m));
  g_prepared = &prepared;
  table();
  if (table_only) return 0;
  for (std::size_t m = 0; m < prepared.size(); ++m)
    for (float level : {0.1f, 0.5f}) {
      const std::string suffix = "/" + prepared[m].name + "/L" + std::to_string(level).substr(0, 4);
      benchmark::RegisterBenchmark(("rebuild" + suffix).c_str(), BM_Rebuild, m, level)->Unit(benchmark::kMillisecond);
      benchmark::RegisterBenchmark(("rebuild_incremental" + suffix).c_str(), BM_RebuildIncremental, m, level)
          ->Unit(benchmark::kMillisecond);
      benchmark::RegisterBenchmark(("select" + suffix).c_str(), BM_Select, m, level)->Unit(benchmark::kMillisecond);
      benchmark::RegisterBenchmark(("meshopt_simplify" + suffix).c_str(), BM_MeshoptSimplify, m, level)
          ->Unit(benchmark::kMillisecond);
    }
  int n = int(args.size());
  benchmark::Initialize(&n, args.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

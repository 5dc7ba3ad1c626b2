// lod_bench: LOD by regular-triangulation rebuild vs meshoptimizer's
// meshopt_simplify at equal triangle counts (issues 4 and 13).
//
// Per mesh, per vertex fraction (default 10, 25, 50 %) and per key (the
// error-driven removal order `greedy` that `rtmesh bake` stores, and the
// paper's curvature key): the level that keeps that fraction of the vertices
// (level_for_vertex_count), its triangles rebuilt from the stored uv and
// weights, and meshopt_simplify on the welded input (target_error 1, no
// options) asked for the same triangle count. Both are measured against the
// input: symmetric Hausdorff distance (CGAL bounded_error_symmetric_Hausdorff_distance,
// error bound 1e-4 of the bounding-box diagonal) and RMS distance (samples
// on both surfaces), in % of the diagonal, with RT / meshopt ratios. A
// summary gives each key's worst ratio per fraction. Then Google-benchmark
// timings of a level rebuild and of meshopt_simplify (--table-only skips them).
//
// With --meshopt-js DIR (meshoptimizer 1.3.0 from npm, WASM under node,
// installed into DIR by tests/benchmarks/meshopt_js/install.sh), each level is
// also simplified by 1.3.0 and the anchor is the better of the two meshopt
// results per mesh, level and measure: the last two columns and the summary
// give RT / that anchor.
//
// usage: lod_bench [--table-only] [--repair] [--chart-faces F] [--cotan] [--crease DEG] [--meshopt-js DIR]
//                  [--uv-weight W] [--normal-weight W] [--fractions 0.1,0.25,0.5] [MESH...]
//   --param-auto: per-chart parameterization by measured error (PrimitiveBakeOptions::choose_parameterization)
//   --uv-weight, --normal-weight: the removal order's attribute weights (PrimitiveBakeOptions; 0: positions only)
//   --repair: bake with rtmesh bake --repair (non-manifold input, OBJ only)
//   --chart-faces F, --cotan: bake options (rtmesh bake --chart-faces, --param cotan)
//   MESH: a path, or a file name in the test data folder; default: the
//   closed shared meshes (bunny, spot, blub_lowres, armadillo, skull_lowres,
//   torusknot, hammer).
#include <benchmark/benchmark.h>
#include <meshoptimizer.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <unistd.h>

#include "rt_mesh/cgal/mesh_metrics.h"
#include "bench_mesh.h"
#include "rt_mesh/asset/gltf.h"
#include "rt_mesh/bake/lod_error.h"
#include "rt_mesh/bake/primitive.h"
#include "rt_mesh/core/topology.h"
#include "rt_mesh/runtime/kept.h"
#include "rt_mesh/runtime/rebuilder.h"

namespace {

using rtm::Tri;
using rtm::Vec3;

struct Prepared {
  std::string name;
  rtm::Mesh mesh;
  rtm::BakedMesh baked;
  std::vector<float> positions;  // float xyz for meshoptimizer
  std::vector<unsigned> indices;
  std::size_t vertices = 0;      // referenced vertices (welded positions)
  // meshoptimizer's input: the referenced positions only, and back to mesh ids.
  std::vector<float> compact_positions;
  std::vector<unsigned> compact_indices;
  std::vector<std::uint32_t> compact_original;
  std::vector<std::uint32_t> weld;  // attribute vertex -> welded representative
  std::vector<float> cost;          // --where: each vertex's own removal cost (RemovalOrder::cost, positions only)
  double diagonal = 1, bake_seconds = 0, greedy_seconds = 0;
};

bool g_repair = false;
std::uint32_t g_chart_faces = 0;  // 0: the bake's default
bool g_cotan = false, g_param_auto = false;
double g_crease = 0;  // --crease DEG
double g_uv_weight = -1, g_normal_weight = -1;  // --uv-weight, --normal-weight; < 0: the bake's defaults
std::string g_meshopt_js;  // install.sh's DIR; empty: 0.18 only
std::size_t g_where = 0;   // --where N: the N input vertices farthest from each greedy level

Prepared prepare(const std::string& arg) {
  Prepared p;
  std::filesystem::path path = arg;
  if (!std::filesystem::exists(path)) path = std::filesystem::path(RTMESH_DATA_DIR) / arg;
  p.name = path.filename().string();
  auto s = rtm::load_source(path);
  if (!s || s->primitives.empty()) {
    std::fprintf(stderr, "lod_bench: %s: %s\n", path.c_str(), s ? "no primitive" : s.error().message.c_str());
    std::exit(1);
  }
  rtm::SourcePrimitive prim = s->primitives[0];
  const auto t0 = std::chrono::steady_clock::now();
  rtm::PrimitiveBakeOptions options;
  options.repair = g_repair;
  if (g_chart_faces) options.bake.charts.target_faces = g_chart_faces;
  if (g_cotan) options.bake.parameterization = rtm::EdgeWeighting::cotan_clamped;
  options.choose_parameterization = g_param_auto;
  options.crease_degrees = g_crease;
  if (g_uv_weight >= 0) options.uv_weight = g_uv_weight;
  if (g_normal_weight >= 0) options.normal_weight = g_normal_weight;
  rtm::PrimitiveBakeReport report;
  auto b = rtm::bake_primitive(prim, options, &report);
  p.greedy_seconds = report.lod_greedy_seconds;
  if (g_param_auto)
    std::fprintf(stderr, "lod_bench: %s: %zu of %zu charts chose cotangent weights (%.2f s)\n", arg.c_str(),
                 report.cotan_charts, b ? b->charts.size() : 0, report.choice_seconds);
  p.bake_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!b) {
    std::fprintf(stderr, "lod_bench: %s: %s\n", path.c_str(), b.error().message.c_str());
    std::exit(1);
  }
  p.baked = std::move(b.value());
  p.mesh = rtm::welded_mesh(prim);
  for (std::uint8_t u : rtm::used_vertices(p.mesh)) p.vertices += u;
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (const Vec3& x : p.mesh.positions) {
    p.positions.insert(p.positions.end(), {float(x.x), float(x.y), float(x.z)});
    lo = {std::min(lo.x, x.x), std::min(lo.y, x.y), std::min(lo.z, x.z)};
    hi = {std::max(hi.x, x.x), std::max(hi.y, x.y), std::max(hi.z, x.z)};
  }
  p.diagonal = rtm::distance(hi, lo);
  for (const Tri& t : p.mesh.triangles) p.indices.insert(p.indices.end(), {t[0], t[1], t[2]});
  std::vector<std::uint32_t> compact(p.mesh.positions.size(), UINT32_MAX);
  for (const unsigned v : p.indices) {
    if (compact[v] == UINT32_MAX) {
      compact[v] = std::uint32_t(p.compact_original.size());
      p.compact_original.push_back(v);
      p.compact_positions.insert(p.compact_positions.end(), {p.positions[3 * v], p.positions[3 * v + 1], p.positions[3 * v + 2]});
    }
    p.compact_indices.push_back(compact[v]);
  }
  p.weld = prim.weld;
  if (g_where) {
    auto order = rtm::removal_order(p.mesh, p.baked);
    if (order) p.cost = order->cost;
    if (p.cost.size() != p.mesh.positions.size()) p.cost.assign(p.mesh.positions.size(), 0.f);
  }
  return p;
}

double point_triangle_distance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  return rtm::distance(p, rtm::closest_on_triangle(p, a, b, c));
}

/// --where: the input vertices farthest from a level (brute force: a
/// diagnostic for small meshes), with what the bake says of them.
void print_where(const Prepared& p, const std::vector<Tri>& lod, const std::vector<std::uint8_t>& kept) {
  std::vector<std::uint8_t> boundary(p.mesh.positions.size(), 0), corner(p.mesh.positions.size(), 0);
  for (const rtm::BakedChart& c : p.baked.charts)
    for (std::uint32_t i : c.boundary) boundary[c.vertices[i]] = 1;
  for (std::uint32_t v : p.baked.corners) corner[v] = 1;
  std::vector<std::pair<double, std::uint32_t>> far;
  for (std::uint32_t v = 0; v < p.mesh.positions.size(); ++v) {
    double best = 1e300;
    for (const Tri& t : lod)
      best = std::min(best, point_triangle_distance(p.mesh.positions[v], p.mesh.positions[t[0]], p.mesh.positions[t[1]],
                                                    p.mesh.positions[t[2]]));
    if (best < 1e300) far.push_back({best, v});
  }
  std::sort(far.rbegin(), far.rend());
  for (std::size_t i = 0; i < std::min(g_where, far.size()); ++i) {
    const std::uint32_t v = far[i].second;
    const Vec3& x = p.mesh.positions[v];
    std::printf("    where: vertex %u (%.4g %.4g %.4g) %.4f %% from the level; %s%s%s; error %.4f %%, cost %.4f %%, key %.4f\n",
                v, x.x, x.y, x.z, 100 * far[i].first / p.diagonal, kept[v] ? "kept" : "removed",
                boundary[v] ? ", chart boundary" : "", corner[v] ? ", corner" : "",
                100 * double(p.baked.lod_error[v]) / p.diagonal, 100 * double(p.cost[v]) / p.diagonal,
                double(p.baked.lod_greedy[v]));
  }
  // The other side: points of the level's triangles (centroid, edge
  // midpoints) farthest from the input.
  std::vector<std::pair<double, std::size_t>> off;
  for (std::size_t f = 0; f < lod.size(); ++f) {
    const Vec3 &a = p.mesh.positions[lod[f][0]], &b = p.mesh.positions[lod[f][1]], &c = p.mesh.positions[lod[f][2]];
    double worst = 0;
    for (const Vec3& q : {(a + b + c) * (1 / 3.0), (a + b) * 0.5, (b + c) * 0.5, (c + a) * 0.5}) {
      double best = 1e300;
      for (const Tri& t : p.mesh.triangles)
        best = std::min(best, point_triangle_distance(q, p.mesh.positions[t[0]], p.mesh.positions[t[1]], p.mesh.positions[t[2]]));
      worst = std::max(worst, best);
    }
    off.push_back({worst, f});
  }
  std::sort(off.rbegin(), off.rend());
  for (std::size_t i = 0; i < std::min(g_where, off.size()); ++i) {
    const Tri& t = lod[off[i].second];
    std::printf("    where: level face (%u %u %u) %.4f %% from the input; charts", t[0], t[1], t[2],
                100 * off[i].first / p.diagonal);
    for (std::size_t c = 0; c < p.baked.charts.size(); ++c) {
      const auto& cv = p.baked.charts[c].vertices;
      if (std::find(cv.begin(), cv.end(), t[0]) != cv.end() && std::find(cv.begin(), cv.end(), t[1]) != cv.end() &&
          std::find(cv.begin(), cv.end(), t[2]) != cv.end())
        std::printf(" %zu", c);
    }
    std::printf("; keys %.3f %.3f %.3f; boundary %d%d%d\n", double(p.baked.lod_greedy[t[0]]), double(p.baked.lod_greedy[t[1]]),
                double(p.baked.lod_greedy[t[2]]), int(boundary[t[0]]), int(boundary[t[1]]), int(boundary[t[2]]));
  }
}

const rtm::LodKeys& keys_of(const Prepared& p, const std::string& key) {
  return key == "greedy" ? p.baked.lod_greedy : p.baked.lod_curvature;
}

std::vector<Tri> rebuild_level(const Prepared& p, const rtm::LodKeys& keys, float level) {
  rtm::ChartRebuilder r(p.baked);
  std::vector<Tri> tris = r.rebuild(rtm::kept_vertices(p.baked, keys, level));
  // The checks a renderer's rebuild makes (rtmesh lod falls back to full detail on them).
  if (!r.overlap().empty() || r.first_bad_chart() != SIZE_MAX)
    std::fprintf(stderr, "lod_bench: %s at level %.4f: %s\n", p.name.c_str(), double(level),
                 !r.overlap().empty() ? r.overlap().c_str() : r.chart_problem(r.first_bad_chart()).c_str());
  return tris;
}

/// meshopt_simplify of the welded input, in its vertex ids. meshopt is given
/// only the referenced positions (p.compact_*): the unreferenced seam copies
/// a welded mesh keeps (same position, another id) made it take every seam
/// vertex for a seam with a missing side, and on spot at 10 % it stopped at
/// 560 triangles for 402 asked, crumpled (14 % Hausdorff; the table's ratio
/// 0.15x was meshopt's handicap, not RT's quality).
std::vector<Tri> simplify(const Prepared& p, std::size_t triangles) {
  std::vector<unsigned> out(p.compact_indices.size());
  const std::size_t n = meshopt_simplify(out.data(), p.compact_indices.data(), p.compact_indices.size(),
                                         p.compact_positions.data(), p.compact_original.size(), 12, triangles * 3, 1.0f,
                                         0, nullptr);
  std::vector<Tri> t;
  for (std::size_t i = 0; i + 2 < n; i += 3)
    t.push_back({p.compact_original[out[i]], p.compact_original[out[i + 1]], p.compact_original[out[i + 2]]});
  return t;
}

/// meshopt_simplify of meshoptimizer 1.3.0 (meshopt_js/simplify.mjs under
/// node) for every triangle count in `targets`, in one run; the same input
/// and options as simplify().
std::vector<std::vector<Tri>> simplify_js(const Prepared& p, const std::vector<std::size_t>& targets) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("lod_bench_js_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::filesystem::path in = dir / "in.bin", out = dir / "out.bin";
  {
    std::FILE* f = std::fopen(in.c_str(), "wb");
    if (!f) std::fprintf(stderr, "lod_bench: cannot write %s\n", in.c_str()), std::exit(1);
    const std::uint32_t head[3] = {std::uint32_t(p.compact_original.size()), std::uint32_t(p.compact_indices.size()),
                                   std::uint32_t(targets.size())};
    std::fwrite(head, 4, 3, f);
    std::fwrite(p.compact_positions.data(), 4, p.compact_positions.size(), f);
    std::fwrite(p.compact_indices.data(), 4, p.compact_indices.size(), f);
    for (std::size_t t : targets) {
      const std::uint32_t n = std::uint32_t(3 * t);
      std::fwrite(&n, 4, 1, f);
    }
    std::fclose(f);
  }
  const std::string cmd = "node '" + std::string(RTMESH_MESHOPT_JS) + "' '" + g_meshopt_js + "' '" + in.string() + "' '" +
                          out.string() + "'";
  if (std::system(cmd.c_str()) != 0) {
    std::fprintf(stderr, "lod_bench: meshoptimizer 1.3.0 failed (%s); install it with tests/benchmarks/meshopt_js/install.sh %s\n",
                 cmd.c_str(), g_meshopt_js.c_str());
    std::exit(1);
  }
  std::vector<std::vector<Tri>> result;
  std::FILE* f = std::fopen(out.c_str(), "rb");
  for (std::size_t r = 0; f && r < targets.size(); ++r) {
    std::uint32_t n = 0;
    if (std::fread(&n, 4, 1, f) != 1) break;
    std::vector<std::uint32_t> idx(n);
    if (std::fread(idx.data(), 4, n, f) != n) break;
    std::vector<Tri>& t = result.emplace_back();
    for (std::size_t i = 0; i + 2 < n; i += 3)
      t.push_back({p.compact_original[idx[i]], p.compact_original[idx[i + 1]], p.compact_original[idx[i + 2]]});
  }
  if (f) std::fclose(f);
  std::filesystem::remove_all(dir);
  if (result.size() != targets.size()) std::fprintf(stderr, "lod_bench: short output from %s\n", cmd.c_str()), std::exit(1);
  return result;
}

const std::vector<std::string> kDefaultMeshes = {"bunny.obj",        "spot.obj",       "blub_lowres.obj", "armadillo.obj",
                                                 "skull_lowres.obj", "torusknot.gltf", "hammer.obj"};
const std::vector<std::string> kKeys = {"greedy", "curvature"};
std::vector<Prepared>* g_prepared = nullptr;

void table(const std::vector<double>& fractions) {
  const bool js = !g_meshopt_js.empty();
  std::printf("%-16s %5s %-9s %7s %7s %9s %9s | %7s %9s %9s | %7s %7s", "mesh", "frac", "key", "verts", "tris",
              "haus%", "rms%", "mo_tris", "mo_haus%", "mo_rms%", "haus_x", "rms_x");
  if (js) std::printf(" | %7s %9s %9s | %7s %7s", "m13_tri", "m13_haus%", "m13_rms%", "best_hx", "best_rx");
  std::printf("\n");
  // (key, fraction) -> ratios to 0.18; to the better of 0.18 and 1.3.0
  std::map<std::pair<std::string, double>, std::pair<double, double>> worst, worst_best;
  for (const Prepared& p : *g_prepared) {
    const double bound = 1e-4 * p.diagonal;
    struct Row {
      double f;
      std::string key;
      std::size_t kept;
      std::vector<Tri> lod;
    };
    std::vector<Row> rows;
    std::vector<float> levels;
    for (double f : fractions)
      for (const std::string& key : kKeys) {
        const rtm::LodKeys& keys = keys_of(p, key);
        if (keys.size() != p.mesh.positions.size()) continue;
        const std::size_t target = std::size_t(std::llround(f * double(p.vertices)));
        const float level = rtm::level_for_position_count(p.baked, keys, p.weld, target);
        levels.push_back(level);
        rows.push_back({f, key, rtm::kept_count(p.baked, rtm::kept_vertices(p.baked, keys, level)), rebuild_level(p, keys, level)});
      }
    std::vector<std::vector<Tri>> mo13;
    if (js) {
      std::vector<std::size_t> targets;
      for (const Row& r : rows) targets.push_back(r.lod.size());
      mo13 = simplify_js(p, targets);
    }
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const Row& r = rows[i];
      const std::vector<Tri> mo = simplify(p, r.lod.size());
      const rtm::cgal::SurfaceDistance a = rtm::cgal::surface_distance(p.mesh.positions, p.mesh.triangles, r.lod, bound);
      const rtm::cgal::SurfaceDistance b = rtm::cgal::surface_distance(p.mesh.positions, p.mesh.triangles, mo, bound);
      const double hx = a.hausdorff / b.hausdorff, rx = a.rms / b.rms;
      auto& w = worst[{r.key, r.f}];
      w.first = std::max(w.first, hx), w.second = std::max(w.second, rx);
      std::printf("%-16s %5.2f %-9s %7zu %7zu %9.4f %9.4f | %7zu %9.4f %9.4f | %7.2f %7.2f", p.name.c_str(), r.f,
                  r.key.c_str(), r.kept, r.lod.size(), 100 * a.hausdorff / p.diagonal, 100 * a.rms / p.diagonal,
                  mo.size(), 100 * b.hausdorff / p.diagonal, 100 * b.rms / p.diagonal, hx, rx);
      if (js) {
        const rtm::cgal::SurfaceDistance c =
            rtm::cgal::surface_distance(p.mesh.positions, p.mesh.triangles, mo13[i], bound);
        const double bhx = a.hausdorff / std::min(b.hausdorff, c.hausdorff), brx = a.rms / std::min(b.rms, c.rms);
        auto& wb = worst_best[{r.key, r.f}];
        wb.first = std::max(wb.first, bhx), wb.second = std::max(wb.second, brx);
        std::printf(" | %7zu %9.4f %9.4f | %7.2f %7.2f", mo13[i].size(), 100 * c.hausdorff / p.diagonal,
                    100 * c.rms / p.diagonal, bhx, brx);
      }
      std::printf("\n");
      if (g_where && r.key == "greedy") print_where(p, r.lod, rtm::kept_vertices(p.baked, keys_of(p, r.key), levels[i]));
      std::fflush(stdout);
    }
  }
  std::printf("\nworst RT/meshopt ratio over the meshes (Hausdorff, RMS):\n");
  for (const auto& [kf, r] : worst)
    std::printf("  %-9s %5.2f  %6.2fx  %6.2fx\n", kf.first.c_str(), kf.second, r.first, r.second);
  if (js) {
    std::printf("\nworst RT/(better of meshopt 0.18 and 1.3.0) ratio over the meshes (Hausdorff, RMS):\n");
    for (const auto& [kf, r] : worst_best)
      std::printf("  %-9s %5.2f  %6.2fx  %6.2fx\n", kf.first.c_str(), kf.second, r.first, r.second);
  }
  std::printf("\nbake time (bake_primitive, everything) and the greedy removal order's share, per 100k vertices:\n");
  for (const Prepared& p : *g_prepared) {
    const double per = 1e5 / double(std::max<std::size_t>(p.vertices, 1));
    std::printf("  %-16s %7zu vertices  bake %7.2f s (%6.2f s / 100k)  greedy %6.2f s (%6.2f s / 100k)\n",
                p.name.c_str(), p.vertices, p.bake_seconds, p.bake_seconds * per, p.greedy_seconds,
                p.greedy_seconds * per);
  }
  std::fflush(stdout);
}

void BM_Rebuild(benchmark::State& state, std::size_t mesh, double fraction) {
  const Prepared& p = (*g_prepared)[mesh];
  const auto& keys = p.baked.lod_greedy;
  const float level = rtm::level_for_position_count(p.baked, keys, p.weld, std::size_t(fraction * double(p.vertices)));
  std::size_t tris = 0;
  for (auto _ : state) tris = rebuild_level(p, keys, level).size();
  state.counters["triangles"] = double(tris);
}
void BM_MeshoptSimplify(benchmark::State& state, std::size_t mesh, double fraction) {
  const Prepared& p = (*g_prepared)[mesh];
  const auto& keys = p.baked.lod_greedy;
  const float level = rtm::level_for_position_count(p.baked, keys, p.weld, std::size_t(fraction * double(p.vertices)));
  const std::size_t target = rebuild_level(p, keys, level).size();
  std::size_t tris = 0;
  for (auto _ : state) tris = simplify(p, target).size();
  state.counters["triangles"] = double(tris);
}

}  // namespace

int main(int argc, char** argv) {
  bool table_only = false;
  std::vector<double> fractions = {0.1, 0.25, 0.5};
  std::vector<std::string> meshes;
  std::vector<char*> args{argv[0]};
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--table-only") == 0) table_only = true;
    else if (std::strcmp(argv[i], "--repair") == 0) g_repair = true;
    else if (std::strcmp(argv[i], "--cotan") == 0) g_cotan = true;
    else if (std::strcmp(argv[i], "--param-auto") == 0) g_param_auto = true;
    else if (std::strcmp(argv[i], "--crease") == 0 && i + 1 < argc) g_crease = std::atof(argv[++i]);
    else if (std::strcmp(argv[i], "--uv-weight") == 0 && i + 1 < argc) g_uv_weight = std::atof(argv[++i]);
    else if (std::strcmp(argv[i], "--normal-weight") == 0 && i + 1 < argc) g_normal_weight = std::atof(argv[++i]);
    else if (std::strcmp(argv[i], "--meshopt-js") == 0 && i + 1 < argc) g_meshopt_js = std::filesystem::absolute(argv[++i]).string();
    else if (std::strcmp(argv[i], "--chart-faces") == 0 && i + 1 < argc) g_chart_faces = std::uint32_t(std::atoi(argv[++i]));
    else if (std::strcmp(argv[i], "--where") == 0 && i + 1 < argc) g_where = std::size_t(std::atoi(argv[++i]));
    else if (std::strcmp(argv[i], "--fractions") == 0 && i + 1 < argc) fractions = bench::parse_list(argv[++i]);
    else if (std::strncmp(argv[i], "--benchmark", 11) == 0) args.push_back(argv[i]);
    else meshes.push_back(argv[i]);
  }
  if (meshes.empty()) meshes = kDefaultMeshes;
  std::vector<Prepared> prepared;
  for (const auto& m : meshes) {
    std::fprintf(stderr, "lod_bench: baking %s\n", m.c_str());
    prepared.push_back(prepare(m));
  }
  g_prepared = &prepared;
  table(fractions);
  if (table_only) return 0;
  for (std::size_t m = 0; m < prepared.size(); ++m)
    for (double f : {0.1, 0.5}) {
      const std::string suffix = "/" + prepared[m].name + "/" + std::to_string(int(f * 100)) + "%";
      benchmark::RegisterBenchmark(("rebuild" + suffix).c_str(), BM_Rebuild, m, f)->Unit(benchmark::kMillisecond);
      benchmark::RegisterBenchmark(("meshopt_simplify" + suffix).c_str(), BM_MeshoptSimplify, m, f)
          ->Unit(benchmark::kMillisecond);
    }
  int n = int(args.size());
  benchmark::Initialize(&n, args.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

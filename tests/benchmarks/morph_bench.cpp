// morph_bench: rebuild time per t for each committed morph pair (issue 5).
//
// Per pair (tests/data/morph/*.pairs.json), baked once: the time of one
// connectivity rebuild at t (rtm::morph_chart_triangles: threshold
// insertion, interpolated uv and weights, one regular triangulation per
// chart, the pocket rule), and as a baseline in the same run, one CGAL
// regular triangulation of as many random weighted points as the rebuild
// inserted (what a single-chart rebuild of that size costs). Counters:
// inserted vertices, triangles, ratio to the baseline.
#include <benchmark/benchmark.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <random>
#include <string>

#include "rt_mesh/cgal/regular_cgal.h"
#include "rt_mesh/asset/obj.h"
#include "rt_mesh/bake/morph/morph_bake.h"
#include "rt_mesh/core/mesh.h"
#include "rt_mesh/core/regular.h"
#include "rt_mesh/runtime/morph_eval.h"

namespace {

struct Pair {
  const char* name;
  const char* source;
  const char* destination;
};
constexpr Pair kPairs[] = {{"spot_bunny", "spot.obj", "bunny.obj"},
                           {"blub_lowres_spot", "blub_lowres.obj", "spot.obj"},
                           {"bunny_blub_lowres", "bunny.obj", "blub_lowres.obj"}};

const rtm::MorphMesh& morph(const Pair& p) {
  static std::map<std::string, rtm::MorphMesh> cache;
  if (auto it = cache.find(p.name); it != cache.end()) return it->second;
  const std::filesystem::path data = RTMESH_DATA_DIR;
  auto a = rtm::load_obj(data / p.source);
  auto b = rtm::load_obj(data / p.destination);
  auto pairs = rtm::load_pairs(std::filesystem::path(RTMESH_TEST_DATA_DIR) / "morph" / (std::string(p.name) + ".pairs.json"));
  if (!a || !b || !pairs) throw std::runtime_error(std::string(p.name) + ": inputs missing");
  auto m = rtm::morph_bake(rtm::drop_unused_vertices(*a), rtm::drop_unused_vertices(*b), *pairs);
  if (!m) throw std::runtime_error(std::string(p.name) + ": " + m.error().message);
  return cache.emplace(p.name, std::move(m).value()).first->second;
}

void BM_MorphRebuild(benchmark::State& state, const Pair* pair) {
  const rtm::MorphMesh& m = morph(*pair);
  const rtm::MorphEnds ends(m);  // what a rebuilder keeps per morph
  const double t = double(state.range(0)) / 100.0;
  rtm::MorphFrameStats stats;
  std::size_t tris = 0;
  for (auto _ : state) {
    stats = {};
    const auto per = rtm::morph_chart_triangles(m, t, &stats, nullptr, &ends);
    tris = 0;
    for (const auto& c : per) tris += c.size();
    benchmark::DoNotOptimize(tris);
  }
  // Baseline in the same run: one regular triangulation of `inserted` points.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1), w(0, 1e-3);
  std::vector<rtm::Vec2> pts(stats.inserted);
  std::vector<double> ws(stats.inserted);
  for (std::size_t i = 0; i < pts.size(); ++i) pts[i] = {u(rng), u(rng)}, ws[i] = w(rng);
  double base = 1e30;
  for (int k = 0; k < 5; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(rtm::cgal::regular_triangulation(pts, ws).triangles.size());
    base = std::min(base, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  state.counters["inserted"] = double(stats.inserted);
  state.counters["hidden"] = double(stats.hidden);
  state.counters["triangles"] = double(tris);
  state.counters["cgal_same_n_ms"] = base * 1e3;
}

const bool registered = [] {
  for (const Pair& p : kPairs)
    benchmark::RegisterBenchmark((std::string("BM_MorphRebuild/") + p.name).c_str(), BM_MorphRebuild, &p)
        ->DenseRange(0, 100, 25)
        ->Unit(benchmark::kMillisecond);
  return true;
}();

}  // namespace

BENCHMARK_MAIN();

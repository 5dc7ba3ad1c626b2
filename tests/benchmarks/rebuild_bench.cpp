// rebuild_bench — LOD connectivity rebuild of one baked primitive (issue 14).
//
// Input: --rtm_asset=FILE (a baked .gltf/.glb, first non-morph primitive), or
// else armadillo.obj of tests/data/meshes baked in-process with the default
// options (a few seconds, once).
//
// Benchmarks, all on the same primitive and in the same run:
//   BM_CgalOneShot      one CGAL Regular_triangulation_2 of as many random
//                       weighted points as the primitive's chart vertices
//                       (the baseline the ratios divide by);
//   BM_Full/threads:T   a fresh ChartRebuilder's first update at full
//                       detail (every chart built), on a pool of T threads
//                       (T = 1: the calling thread only);
//   BM_Level/L          a fresh rebuild at level L (pool);
//   BM_Step/P           an incremental step on one rebuilder, alternating
//                       between L = 0.5 and 0.5 - P/1000 (P = 10: 1 % of the
//                       vertices), pool; counter `changed` = vertices
//                       inserted or removed per step.
// Compare ratios between rows (Step/Full, Full threads:2 / threads:1,
// Full / CgalOneShot): machines are shared and noisy.
//
// Not a test; never run by ctest.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstring>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "rt_mesh/cgal/regular_cgal.h"
#include "rt_mesh/asset/gltf.h"
#include "rt_mesh/bake/primitive.h"
#include "rt_mesh/core/regular.h"
#include "rt_mesh/runtime/executor.h"
#include "rt_mesh/runtime/kept.h"
#include "rt_mesh/runtime/keys.h"
#include "rt_mesh/runtime/rebuilder.h"

namespace {

std::string g_asset;  // --rtm_asset=FILE

struct Input {
  rtm::Asset asset;
  const rtm::AssetPrimitive* primitive = nullptr;
  std::vector<rtm::Tri> welded;
  rtm::LodKeys keys;
  std::size_t points = 0;
};

const Input& input() {
  static std::unique_ptr<Input> in = [] {
    auto p = std::make_unique<Input>();
    if (!g_asset.empty()) {
      auto a = rtm::load_asset(g_asset);
      if (!a) throw std::runtime_error(a.error().message);
      p->asset = std::move(*a);
    } else {
      auto scene = rtm::load_source(std::string(RTMESH_DATA_DIR) + "/armadillo.obj");
      if (!scene) throw std::runtime_error(scene.error().message);
      if (scene->primitives.empty()) throw std::runtime_error("armadillo.obj: no primitive");
      rtm::AssetPrimitive prim;
      prim.source = scene->primitives.front();
      auto baked = rtm::bake_primitive(prim.source, {});
      if (!baked) throw std::runtime_error(baked.error().message);
      prim.baked = std::move(*baked);
      p->asset.primitives.push_back(std::move(prim));
    }
    for (const auto& prim : p->asset.primitives)
      if (!prim.morph) {
        p->primitive = &prim;
        break;
      }
    if (!p->primitive) throw std::runtime_error("no LOD primitive in the asset");
    p->welded = rtm::chart_id_triangles(*p->primitive);
    p->keys = rtm::primitive_keys(*p->primitive);
    for (const auto& c : p->primitive->baked.charts) p->points += c.vertices.size();
    return p;
  }();
  return *in;
}

rtm::ThreadPool& pool() {
  static rtm::ThreadPool p;
  return p;
}

void BM_CgalOneShot(benchmark::State& state) {
  const Input& in = input();
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1, 1), w(0, 1e-3);
  std::vector<rtm::Vec2> pts(in.points);
  std::vector<double> ws(in.points);
  for (std::size_t i = 0; i < in.points; ++i) pts[i] = {u(rng), u(rng)}, ws[i] = w(rng);
  for (auto _ : state) benchmark::DoNotOptimize(rtm::cgal::regular_triangulation(pts, ws).triangles.size());
  state.counters["points"] = double(in.points);
  std::size_t largest = 0;
  for (const auto& c : in.primitive->baked.charts) largest = std::max(largest, c.vertices.size());
  state.counters["charts"] = double(in.primitive->baked.charts.size());
  state.counters["largest_chart"] = double(largest);
}

void fresh(benchmark::State& state, std::span<const std::uint8_t> kept, rtm::Executor* ex) {
  const Input& in = input();
  std::size_t tris = 0, changes = 0, kept_n = 0;
  const auto& b = in.primitive->baked;
  for (const auto& c : b.charts)
    for (auto v : c.vertices) kept_n += v < kept.size() && kept[v];
  for (auto _ : state) {
    state.PauseTiming();
    auto r = std::make_unique<rtm::ChartRebuilder>(in.primitive->baked, in.welded);
    state.ResumeTiming();
    r->update(kept, ex);
    state.PauseTiming();
    tris = 0;
    for (const auto& t : r->chart_triangles()) tris += t.size();
    changes = r->last_changes();
    r.reset();
    state.ResumeTiming();
  }
  state.counters["triangles"] = double(tris);
  state.counters["guard_vertices"] = double(changes) - double(kept_n);
  state.counters["threads"] = ex ? double(ex->concurrency()) : 1.0;
}

void BM_Full(benchmark::State& state) {
  const std::vector<std::uint8_t> all(input().primitive->source.mesh.positions.size(), 1);
  rtm::ThreadPool local{std::size_t(state.range(0))};
  fresh(state, all, state.range(0) == 1 ? nullptr : &local);
}

void BM_Level(benchmark::State& state) {
  const Input& in = input();
  const auto kept = rtm::kept_vertices(in.primitive->baked, in.keys, float(state.range(0)) / 100.0f);
  fresh(state, kept, &pool());
}

void BM_Step(benchmark::State& state) {
  const Input& in = input();
  const auto a = rtm::kept_vertices(in.primitive->baked, in.keys, 0.5f);
  const auto b = rtm::kept_vertices(in.primitive->baked, in.keys, 0.5f - float(state.range(0)) / 1000.0f);
  rtm::ChartRebuilder r(in.primitive->baked, in.welded);
  r.update(a, &pool());
  bool flip = false;
  std::size_t changed = 0;
  for (auto _ : state) {
    r.update((flip = !flip) ? b : a, &pool());
    changed = r.last_changes();
  }
  std::size_t diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i) diff += a[i] != b[i];
  state.counters["changed"] = double(changed);
  state.counters["kept_diff"] = double(diff);
  state.counters["charts_rebuilt"] = double(r.last_rebuilt_charts());
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    if (std::strncmp(argv[i], "--rtm_asset=", 12) == 0)
      g_asset = argv[i] + 12;
    else
      rest.push_back(argv[i]);
  }
  int n = int(rest.size());
  benchmark::Initialize(&n, rest.data());
  const long hw = long(pool().concurrency());
  benchmark::RegisterBenchmark("BM_CgalOneShot", BM_CgalOneShot)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("BM_Full", BM_Full)->ArgName("threads")->Arg(1)->Arg(hw)->Unit(benchmark::kMillisecond)
      ->UseRealTime();
  benchmark::RegisterBenchmark("BM_Level", BM_Level)->Arg(50)->Arg(10)->Unit(benchmark::kMillisecond)->UseRealTime();
  benchmark::RegisterBenchmark("BM_Step", BM_Step)->Arg(10)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
  try {
    (void)input();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rebuild_bench: %s\n", e.what());
    return 1;
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

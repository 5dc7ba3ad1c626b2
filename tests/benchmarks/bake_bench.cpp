// Bake pipeline benchmark (issue: bake pipeline): time per stage — charts,
// parameterization, weights, verification, writing — and vertices per second,
// on armadillo and dragon_res2 (repaired: it is not manifold).
#include <benchmark/benchmark.h>

#include <chrono>
#include <filesystem>
#include <string>

#include "rt_mesh/asset/gltf.h"
#include "rt_mesh/bake/bake.h"
#include "rt_mesh/core/topology.h"

namespace {

struct Input {
  rtm::SourceScene scene;
  rtm::Mesh mesh;  // welded (and repaired) topology of the single primitive
};

Input load(const std::string& name) {
  Input in;
  auto scene = rtm::load_source(std::string(RTMESH_DATA_DIR) + "/" + name);
  if (!scene) throw std::runtime_error(scene.error().message);
  in.scene = std::move(scene).value();
  rtm::SourcePrimitive& prim = in.scene.primitives.at(0);
  in.mesh = rtm::welded_mesh(prim);
  if (!rtm::check_manifold(in.mesh)) {
    auto r = rtm::repair_manifold(in.mesh);
    if (!r) throw std::runtime_error(r.error().message);
    in.mesh = r->mesh;
    prim.mesh = r->mesh;
    prim.weld.resize(r->mesh.positions.size());
    for (std::size_t v = 0; v < prim.weld.size(); ++v) prim.weld[v] = std::uint32_t(v);
  }
  return in;
}

void bake(benchmark::State& state, const std::string& name) {
  const Input in = load(name);
  const auto out = std::filesystem::temp_directory_path() / ("rtmesh_bake_bench_" + name + ".gltf");
  rtm::BakeTimings sum;
  double write = 0;
  std::size_t charts = 0;
  for (auto _ : state) {
    rtm::BakeReport report;
    auto b = rtm::bake_mesh(in.mesh, {}, &report);
    if (!b) {
      state.SkipWithError(b.error().message.c_str());
      return;
    }
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<rtm::BakedMesh> baked{*b};
    if (auto s = rtm::write_asset(in.scene, baked, out); !s) {
      state.SkipWithError(s.error().message.c_str());
      return;
    }
    write += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const rtm::BakeTimings& t = report.timings;
    sum.charts += t.charts, sum.parameterization += t.parameterization;
    sum.weights += t.weights, sum.verification += t.verification;
    charts = b->charts.size();
  }
  std::filesystem::remove(out);
  const double it = double(state.iterations());
  state.counters["charts_s"] = sum.charts / it;
  state.counters["param_s"] = sum.parameterization / it;
  state.counters["weights_s"] = sum.weights / it;
  state.counters["verify_s"] = sum.verification / it;
  state.counters["write_s"] = write / it;
  state.counters["charts"] = double(charts);
  state.counters["vertices"] = double(in.mesh.positions.size());
  state.counters["vertices_per_s"] =
      benchmark::Counter(double(in.mesh.positions.size()) * it, benchmark::Counter::kIsRate);
}

BENCHMARK_CAPTURE(bake, armadillo, std::string("armadillo.obj"))->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK_CAPTURE(bake, dragon_res2, std::string("dragon_res2.obj"))->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();

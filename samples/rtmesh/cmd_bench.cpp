// rtmesh bench ASSET — connectivity rebuild timings of a baked asset, with
// ratios to a CGAL baseline measured in the same run (machines are noisy:
// compare ratios, not seconds).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>

#include "cli.h"
#include "commands.h"
#include "rt_mesh/asset/gltf.h"
#include "rt_mesh/cgal/regular_cgal.h"
#include "rt_mesh/runtime/executor.h"
#include "rt_mesh/runtime/kept.h"
#include "rt_mesh/runtime/keys.h"
#include "rt_mesh/runtime/rebuilder.h"

namespace {

template <class F>
double best_of(int repeats, F&& f) {
  double best = 1e300;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return best;
}

}  // namespace

int cmd_bench(const std::vector<std::string>& argv) {
  cli::Args args("bench", "rtmesh bench ASSET [--repeats N] [--threads N] [--json]",
                 R"(Times connectivity rebuilds of a baked asset against a CGAL baseline measured in the same run
(one Regular_triangulation_2 of as many random weighted points as the asset's chart vertices):
the full-detail rebuild on one thread and on a pool of N threads, a fresh rebuild at L = 0.5
and L = 0.1 (pool), and an incremental 1 % step (L = 0.5 -> 0.49, pool; the renderer's keys).
Prints a table; --json the figures. Compare ratios, not milliseconds: machines are noisy.)");
  args.positional("ASSET", "a baked .gltf/.glb")
      .option("--repeats", "N", "best of N runs", "5")
      .option("--threads", "N", "pool threads (0: the hardware's)", "0")
      .flag("--json", "print one JSON object on stdout");
  if (!args.parse(argv)) return 0;
  const int repeats = std::max(1, int(args.number("--repeats")));
  const double threads_arg = args.number("--threads");
  if (!(threads_arg >= 0 && threads_arg <= 256)) throw cli::UsageError{"bench: --threads must be in [0, 256]"};
  auto asset = rtm::load_asset(args.get("ASSET"));
  if (!asset) throw cli::Failure{asset.error().message};
  rtm::ThreadPool pool{std::size_t(threads_arg)};

  nlohmann::json rows = nlohmann::json::array();
  const bool json = args.flag_set("--json");
  if (!json)
    std::printf("%-32s %7s %8s %9s | %9s %9s %6s | %9s %6s | %8s %6s %8s %6s | %8s %6s\n", "primitive", "charts",
                "points", "triangles", "full 1t", "full Nt", "x", "CGAL ms", "Nt/CGAL", "L=.5 ms", "/full", "L=.1 ms",
                "/full", "1% ms", "/full");
  for (const auto& p : asset->primitives) {
    if (p.morph) continue;  // morph assets: rtmesh morph / morph_bench
    std::size_t points = 0, triangles = 0;
    for (const auto& c : p.baked.charts) points += c.vertices.size();
    const std::vector<rtm::Tri> welded = rtm::chart_id_triangles(p);
    const rtm::LodKeys keys = rtm::primitive_keys(p);
    const std::vector<std::uint8_t> all(p.source.mesh.positions.size(), 1);
    // A fresh rebuilder per run (its first update builds every chart); only update() is timed.
    auto fresh = [&](std::span<const std::uint8_t> kept, rtm::Executor* ex) {
      double best = 1e300;
      for (int r = 0; r < repeats; ++r) {
        rtm::ChartRebuilder rebuilder(p.baked, welded);
        const auto t0 = std::chrono::steady_clock::now();
        rebuilder.update(kept, ex);
        best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        triangles = 0;
        for (const auto& t : rebuilder.chart_triangles()) triangles += t.size();
      }
      return best;
    };
    const double full1 = fresh(all, nullptr);
    const std::size_t full_triangles = triangles;
    const double fullN = fresh(all, &pool);
    const auto half = rtm::kept_vertices(p.baked, keys, 0.5f), tenth = rtm::kept_vertices(p.baked, keys, 0.1f);
    const double l05 = fresh(half, &pool), l01 = fresh(tenth, &pool);
    // Incremental: alternate between L = 0.5 and 0.49 on one rebuilder.
    const auto step = rtm::kept_vertices(p.baked, keys, 0.49f);
    rtm::ChartRebuilder inc(p.baked, welded);
    inc.update(half, &pool);
    bool flip = false;
    const double step_s = best_of(std::max(4 * repeats, 20), [&] { inc.update((flip = !flip) ? step : half, &pool); });
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> u(-1, 1), w(0, 1e-3);
    std::vector<rtm::Vec2> pts(points);
    std::vector<double> ws(points);
    for (std::size_t i = 0; i < points; ++i) pts[i] = {u(rng), u(rng)}, ws[i] = w(rng);
    const double baseline = best_of(repeats, [&] { (void)rtm::cgal::regular_triangulation(pts, ws); });
    rows.push_back({{"primitive", p.source.name}, {"charts", p.baked.charts.size()}, {"points", points},
                    {"triangles", full_triangles}, {"threads", pool.concurrency()},
                    {"full_seconds_1_thread", full1}, {"full_seconds", fullN}, {"parallel_speedup", full1 / fullN},
                    {"baseline_seconds", baseline}, {"ratio", fullN / baseline},
                    {"level_0.5_seconds", l05}, {"level_0.1_seconds", l01}, {"step_1pct_seconds", step_s},
                    {"step_vertices_changed", inc.last_changes()}});
    if (!json)
      std::printf("%-32s %7zu %8zu %9zu | %9.2f %9.2f %6.2f | %9.2f %6.2f | %8.2f %6.2f %8.2f %6.2f | %8.2f %6.3f\n",
                  p.source.name.substr(0, 32).c_str(), p.baked.charts.size(), points, full_triangles, full1 * 1e3,
                  fullN * 1e3, full1 / fullN, baseline * 1e3, fullN / baseline, l05 * 1e3, l05 / fullN, l01 * 1e3,
                  l01 / fullN, step_s * 1e3, step_s / fullN);
  }
  if (!json)
    std::printf("(ms, best of %d; %zu pool threads; 1%%: L = 0.5 <-> 0.49 on one rebuilder, %s keys)\n", repeats,
                pool.concurrency(), "the renderer's");
  if (json) cli::print_json({{"asset", args.get("ASSET")}, {"primitives", rows}});
  return 0;
}

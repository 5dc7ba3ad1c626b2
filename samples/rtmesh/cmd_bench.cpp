// rtmesh bench ASSET — connectivity rebuild timings of a baked asset, with
// ratios to a CGAL baseline measured in the same run (machines are noisy:
// compare ratios, not seconds). The baseline is CGAL's Regular_triangulation_2
// (GPL-3: the CLI links it for this command only; the runtime's kernel is
// rtmesh's own) built one-shot from the same chart points, chart by chart, on
// one thread.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include "cli.h"
#include "commands.h"
#include "rt_mesh/asset/gltf.h"
#ifdef RTMESH_CGAL_BASELINE
#include "rt_mesh/cgal/regular_cgal.h"
#endif
#include "rt_mesh/runtime/executor.h"
#include "rt_mesh/runtime/kept.h"
#include "rt_mesh/runtime/keys.h"
#include "rt_mesh/runtime/rebuilder.h"

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

template <class F>
double best_of(int repeats, F&& f) {
  double best = 1e300;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = Clock::now();
    f();
    best = std::min(best, since(t0));
  }
  return best;
}

/// CGAL one-shot of every chart's points that `kept` keeps (all when empty),
/// chart by chart, on this thread: the baseline.
double cgal_charts(const rtm::BakedMesh& b, std::span<const std::uint8_t> kept, std::size_t& triangles) {
#ifndef RTMESH_CGAL_BASELINE
  (void)b, (void)kept, triangles = 0;
  return 0;  // built without the CGAL baseline (RTMESH_CLI_CGAL_BASELINE=OFF)
#else
  std::vector<float> uv, w;
  const auto t0 = Clock::now();
  triangles = 0;
  for (const rtm::BakedChart& c : b.charts) {
    if (kept.empty()) {
      triangles += rtm::cgal::regular_triangulation(std::span<const float>(c.uv), std::span<const float>(c.weights))
                       .triangles.size();
      continue;
    }
    uv.clear(), w.clear();
    for (std::size_t i = 0; i < c.vertices.size(); ++i)
      if (c.vertices[i] < kept.size() && kept[c.vertices[i]])
        uv.push_back(c.uv[2 * i]), uv.push_back(c.uv[2 * i + 1]), w.push_back(c.weights[i]);
    triangles += rtm::cgal::regular_triangulation(std::span<const float>(uv), std::span<const float>(w)).triangles.size();
  }
  return since(t0);
#endif
}

/// The level below `from` at which `changes` fewer non-corner vertices are
/// kept (binary search on the level; rank keys make it exact up to ties).
float level_with_changes(const rtm::LevelIndex& li, float from, std::size_t changes) {
  const std::size_t at = li.kept_count(from);
  const std::size_t want = at > changes ? at - changes : 0;
  float lo = 0.0f, hi = from;
  for (int it = 0; it < 60; ++it) {
    const float mid = 0.5f * (lo + hi);
    if (li.kept_count(mid) > want) hi = mid;
    else lo = mid;
  }
  return li.kept_count(lo) >= want ? lo : hi;
}

}  // namespace

int cmd_bench(const std::vector<std::string>& argv) {
  cli::Args args("bench", "rtmesh bench ASSET [--repeats N] [--threads N] [--curve] [--json]",
                 R"(Times connectivity rebuilds of a baked asset with rtmesh's own kernel against a CGAL baseline
measured in the same run: CGAL's Regular_triangulation_2 built one-shot from the same chart points,
chart by chart, on one thread (baseline_seconds: every point; baseline_0.5_seconds: the points
kept at L = 0.5). Timed: a cold full-detail build (the rebuilder made from nothing but the asset:
its kernels seeded from the stored triangles and verified, then the index list) on one thread and
on a pool of N threads; a cold build at L = 0.5 on one thread and at L = 0.5 and 0.1 on the pool;
an incremental 1 % step (L = 0.5 <-> 0.49, pool: the change list, the kernels, the index list).
--curve adds step time against the number of vertices changed, from 10 to 10 % of them.
Prints a table; --json the figures. Compare ratios, not milliseconds: machines are noisy.)");
  args.positional("ASSET", "a baked .gltf/.glb")
      .option("--repeats", "N", "best of N runs", "5")
      .option("--threads", "N", "pool threads (0: the hardware's)", "0")
      .flag("--curve", "also time steps of 10, 30, 100, ... changed vertices up to 10 %")
      .flag("--json", "print one JSON object on stdout");
  if (!args.parse(argv)) return 0;
  const int repeats = std::max(1, int(args.number("--repeats")));
  const double threads_arg = args.number("--threads");
  if (!(threads_arg >= 0 && threads_arg <= 256)) throw cli::UsageError{"bench: --threads must be in [0, 256]"};
  auto asset = rtm::load_asset(args.get("ASSET"));
  if (!asset) throw cli::Failure{asset.error().message};
  rtm::ThreadPool pool{std::size_t(threads_arg)};
  const bool json = args.flag_set("--json"), curve = args.flag_set("--curve");

  nlohmann::json rows = nlohmann::json::array();
  if (!json)
    std::printf("%-28s %6s %8s | %8s %8s %7s | %8s %6s | %8s %8s %6s | %7s %7s %6s | %8s %6s\n", "primitive", "charts",
                "points", "full 1t", "full Nt", "CGAL", "1t/CGAL", "", "L.5 1t", "CGAL.5", "/CGAL", "L.5 Nt", "L.1 Nt",
                "", "1% ms", "/CGAL");
  for (const auto& p : asset->primitives) {
    if (p.morph) continue;  // morph assets: rtmesh morph / morph_bench
    std::size_t points = 0;
    for (const auto& c : p.baked.charts) points += c.vertices.size();
    const rtm::LodKeys keys = rtm::primitive_keys(p);
    // A cold build: the rebuilder from the asset alone (seeds verified), then
    // the selection; both timed.
    std::size_t triangles = 0;
    auto cold = [&](float level, rtm::Executor* ex) {
      return best_of(repeats, [&] {
        rtm::PrimitiveRebuilder r(p, keys);
        r.rebuild(rtm::Selection{level, 0.0f}, ex);
        triangles = r.index_count() / 3;
        if (!r.fallback().empty()) throw cli::Failure{p.source.name + ": falls back: " + r.fallback()};
      });
    };
    const double full1 = cold(1.0f, nullptr);
    const std::size_t full_triangles = triangles;
    const double fullN = cold(1.0f, &pool);
    const double l05_1 = cold(0.5f, nullptr);
    const double l05 = cold(0.5f, &pool), l01 = cold(0.1f, &pool);
    std::size_t cgal_tris = 0, cgal_tris_05 = 0;
    const double baseline = best_of(repeats, [&] { (void)cgal_charts(p.baked, {}, cgal_tris); });
    const auto half = rtm::kept_vertices(p.baked, keys, 0.5f);
    const double baseline05 = best_of(repeats, [&] { (void)cgal_charts(p.baked, half, cgal_tris_05); });
    // Incremental: alternate between L = 0.5 and 0.49 on one rebuilder.
    rtm::PrimitiveRebuilder inc(p, keys);
    inc.rebuild(rtm::Selection{0.5f, 0.0f}, &pool);
    bool flip = false;
    std::size_t step_changed = 0;
    const double step_s = best_of(std::max(4 * repeats, 20), [&] {
      inc.rebuild(rtm::Selection{(flip = !flip) ? 0.49f : 0.5f, 0.0f}, &pool);
      step_changed = inc.last_changed_vertices();
      inc.trim(inc.publish());
    });
    nlohmann::json steps = nlohmann::json::array();
    if (curve) {
      const rtm::LevelIndex li(p.baked, keys);
      const std::size_t top = std::max<std::size_t>(10, points / 10);
      std::vector<std::size_t> counts;
      for (double k = 10; k < double(top) * 0.999; k *= std::sqrt(10.0)) counts.push_back(std::size_t(std::llround(k)));
      counts.push_back(top);  // 10 % of the points
      for (const std::size_t k : counts) {
        const float to = level_with_changes(li, 0.5f, k);
        rtm::PrimitiveRebuilder r(p, keys);
        r.rebuild(rtm::Selection{0.5f, 0.0f}, &pool);
        bool f = false;
        std::size_t changed = 0;
        double total = 0;
        int runs = 0;
        const double best = best_of(std::max(2 * repeats, 10), [&] {
          const auto t0 = Clock::now();
          r.rebuild(rtm::Selection{(f = !f) ? to : 0.5f, 0.0f}, &pool);
          r.trim(r.publish());
          total += since(t0), ++runs;
          changed = r.last_changed_vertices();
        });
        steps.push_back({{"vertices_changed", changed}, {"best_seconds", best}, {"mean_seconds", total / runs}});
      }
    }
    // Without the CGAL baseline (RTMESH_CLI_CGAL_BASELINE=OFF) its fields are null.
    const bool have = baseline > 0;
    auto or_null = [&](double v) { return have ? nlohmann::json(v) : nlohmann::json(nullptr); };
    nlohmann::json row = {{"primitive", p.source.name}, {"charts", p.baked.charts.size()}, {"points", points},
                          {"triangles", full_triangles}, {"threads", pool.concurrency()},
                          {"full_seconds_1_thread", full1}, {"full_seconds", fullN}, {"parallel_speedup", full1 / fullN},
                          {"baseline_seconds", or_null(baseline)}, {"baseline_triangles", cgal_tris},
                          {"full_1_thread_over_baseline", or_null(full1 / baseline)},
                          {"level_0.5_seconds_1_thread", l05_1}, {"baseline_0.5_seconds", or_null(baseline05)},
                          {"level_0.5_1_thread_over_baseline", or_null(l05_1 / baseline05)},
                          {"level_0.5_seconds", l05}, {"level_0.1_seconds", l01}, {"step_1pct_seconds", step_s},
                          {"step_1pct_over_baseline", or_null(step_s / baseline)}, {"step_vertices_changed", step_changed},
                          {"ratio", or_null(fullN / baseline)}};
    if (curve) row["steps"] = steps;
    rows.push_back(row);
    if (!json) {
      std::printf("%-28s %6zu %8zu | %8.2f %8.2f %7.2f | %8.3f %6s | %8.2f %8.2f %6.3f | %7.2f %7.2f %6s | %8.3f %6.4f\n",
                  p.source.name.substr(0, 28).c_str(), p.baked.charts.size(), points, full1 * 1e3, fullN * 1e3,
                  baseline * 1e3, full1 / baseline, "", l05_1 * 1e3, baseline05 * 1e3, l05_1 / baseline05, l05 * 1e3,
                  l01 * 1e3, "", step_s * 1e3, step_s / baseline);
      for (const auto& s : steps)
        std::printf("    step: %8zu vertices changed: best %8.3f ms, mean %8.3f ms\n", s["vertices_changed"].get<std::size_t>(),
                    s["best_seconds"].get<double>() * 1e3, s["mean_seconds"].get<double>() * 1e3);
    }
  }
  if (!json)
    std::printf("(ms, best of %d; %zu pool threads; CGAL: one-shot per chart, one thread; 1%%: L = 0.5 <-> 0.49)\n",
                repeats, pool.concurrency());
  if (json) cli::print_json({{"asset", args.get("ASSET")}, {"primitives", rows}});
  return 0;
}

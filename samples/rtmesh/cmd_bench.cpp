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
  cli::Args args("bench", "rtmesh bench ASSET [--repeats N] [--json]",
                 R"(Times the full connectivity rebuild of every chart of a baked asset (all vertices kept),
against a CGAL baseline measured in the same run: one Regular_triangulation_2 of as many
random weighted points as the asset's chart vertices. Prints a table; --json the figures.)");
  args.positional("ASSET", "a baked .gltf/.glb")
      .option("--repeats", "N", "best of N runs", "5")
      .flag("--json", "print one JSON object on stdout");
  if (!args.parse(argv)) return 0;
  const int repeats = std::max(1, int(args.number("--repeats")));
  auto asset = rtm::load_asset(args.get("ASSET"));
  if (!asset) throw cli::Failure{asset.error().message};

  nlohmann::json rows = nlohmann::json::array();
  if (!args.flag_set("--json"))
    std::printf("%-40s %8s %8s %10s %12s %12s %8s\n", "primitive", "charts", "points", "triangles", "rebuild ms",
                "baseline ms", "ratio");
  for (const auto& p : asset->primitives) {
    std::size_t points = 0, triangles = 0;
    for (const auto& c : p.baked.charts) points += c.vertices.size();
    const std::vector<std::uint8_t> all(p.source.mesh.positions.size(), 1);
    const double rebuild = best_of(repeats, [&] {
      rtm::ChartRebuilder rebuilder(p.baked);  // fresh: every chart is rebuilt
      triangles = rebuilder.rebuild(all).size();
    });
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> u(-1, 1), w(0, 1e-3);
    std::vector<rtm::Vec2> pts(points);
    std::vector<double> ws(points);
    for (std::size_t i = 0; i < points; ++i) pts[i] = {u(rng), u(rng)}, ws[i] = w(rng);
    const double baseline = best_of(repeats, [&] { (void)rtm::regular_triangulation(pts, ws); });
    rows.push_back({{"primitive", p.source.name}, {"charts", p.baked.charts.size()}, {"points", points},
                    {"triangles", triangles}, {"rebuild_seconds", rebuild}, {"baseline_seconds", baseline},
                    {"ratio", rebuild / baseline}});
    if (!args.flag_set("--json"))
      std::printf("%-40s %8zu %8zu %10zu %12.3f %12.3f %8.2f\n", p.source.name.c_str(), p.baked.charts.size(),
                  points, triangles, rebuild * 1e3, baseline * 1e3, rebuild / baseline);
  }
  if (args.flag_set("--json")) cli::print_json({{"asset", args.get("ASSET")}, {"primitives", rows}});
  return 0;
}

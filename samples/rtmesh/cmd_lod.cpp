// rtmesh lod — one level of detail of a baked asset (paper §V.B, issue 4).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <sstream>

#include "cli.h"
#include "commands.h"
#include "rt_mesh/asset/gltf.h"
#include "rt_mesh/asset/obj.h"
#include "rt_mesh/bake/lod_keys.h"
#include "rt_mesh/runtime/executor.h"
#include "rt_mesh/runtime/kept.h"
#include "rt_mesh/runtime/keys.h"
#include "rt_mesh/runtime/rebuilder.h"
#include "rt_mesh/runtime/selection.h"


std::vector<rtm::Vec3> parse_roi_points(const std::vector<std::string>& values, const std::string& command) {
  std::vector<rtm::Vec3> points;
  for (const std::string& v : values) {
    const auto p = cli::parse_vec3(v, command + ": --roi");
    points.push_back({p[0], p[1], p[2]});
  }
  return points;
}

int cmd_lod(const std::vector<std::string>& argv) {
  cli::Args args("lod",
                 "rtmesh lod ASSET (--level L | --target-vertices N | --eye x,y,z --pixel-error P [--fov F] [--height H])\n"
                 "           [--key default|greedy|curvature|roi|subdiv] [--roi x,y,z ...] -o OUT.obj [--json]",
                 R"(Selects the kept vertices of a baked asset for a level of detail (per-vertex keys: kept iff
key >= 1 - L; chart corners always kept), rebuilds each chart's regular triangulation from its
stored uv and weights, and writes the mesh as OBJ with every vertex in asset order. An asset whose
charts fail the runtime's checks (stored faces that are not the regular triangulation of the
stored values, a chart hull other than its kept boundary, two charts building one edge: data
altered after the bake) gives its stored full-detail triangles instead, with one line on stderr
(json: fallbacks).

With --eye and --pixel-error the selection is view-dependent instead: a vertex is kept while the
geometric error at which the bake's greedy removed it (lod_error), projected at its distance from
the eye (model coordinates) with the vertical field of view F and a viewport H pixels high,
exceeds P pixels.)");
  args.positional("ASSET", "a baked .gltf/.glb")
      .option("--level", "L", "level in [0,1]: 1 = full detail, about a fraction L of the vertices kept")
      .option("--target-vertices", "N", "choose the smallest level that keeps at least N vertices")
      .option("--eye", "x,y,z", "view-dependent LOD: the camera position in model coordinates")
      .option("--pixel-error", "P", "view-dependent LOD: the screen-space tolerance in pixels (> 0)")
      .option("--fov", "DEG", "vertical field of view in degrees", "60")
      .option("--height", "H", "viewport height in pixels", "1080")
      .option("--key", "default|greedy|curvature|roi|subdiv",
              "which per-vertex keys: default is the renderer's choice (greedy when stored), the others as "
              "stored in the asset, or roi from --roi",
              "default")
      .option("--roi", "x,y,z", "control points of the region of interest (geodesic distance keys)", std::nullopt,
              true)
      .option("-o", "OUT.obj", "output mesh")
      .flag("--force", "overwrite OUT if it exists")
      .flag("--json", "print one JSON object on stdout");
  if (!args.parse(argv)) return 0;
  const std::filesystem::path out = args.get("-o");
  if (out.empty()) throw cli::UsageError{"lod: -o OUT.obj is required"};
  const bool view = args.has("--eye") || args.has("--pixel-error");
  if (view && !(args.has("--eye") && args.has("--pixel-error")))
    throw cli::UsageError{"lod: --eye and --pixel-error go together"};
  if (int(args.has("--level")) + int(args.has("--target-vertices")) + int(view) != 1)
    throw cli::UsageError{"lod: give exactly one of --level L, --target-vertices N and --eye/--pixel-error"};
  rtm::Selection view_sel;
  if (view) {
    const auto e = cli::parse_vec3(args.get("--eye"), "lod: --eye");
    view_sel.eye = {e[0], e[1], e[2]};
    const double p = args.number("--pixel-error"), fov = args.number("--fov"), h = args.number("--height");
    if (!(p > 0) || !std::isfinite(p)) throw cli::UsageError{"lod: --pixel-error must be > 0"};
    if (!(fov > 0 && fov < 180)) throw cli::UsageError{"lod: --fov must be in (0, 180) degrees"};
    if (!(h >= 1) || !std::isfinite(h)) throw cli::UsageError{"lod: --height must be >= 1"};
    view_sel.pixel_error = float(p);
    view_sel.fov_y = float(fov * std::numbers::pi / 180);
    view_sel.viewport_height = float(h);
  }
  double level_arg = 1;
  if (args.has("--level")) {
    level_arg = args.number("--level");
    if (!(level_arg >= 0 && level_arg <= 1)) throw cli::UsageError{"lod: --level must be in [0, 1]"};
  }
  double target_arg = 0;
  if (args.has("--target-vertices")) {
    target_arg = args.number("--target-vertices");
    if (!(target_arg >= 0) || target_arg != std::floor(target_arg))
      throw cli::UsageError{"lod: --target-vertices must be a non-negative integer"};
  }
  const std::string key = args.get("--key");
  if (key != "default" && key != "greedy" && key != "curvature" && key != "roi" && key != "subdiv")
    throw cli::UsageError{"lod: --key must be default, greedy, curvature, roi or subdiv"};
  if (view && key != "default" && key != "greedy")
    throw cli::UsageError{"lod: --eye/--pixel-error select by the greedy's errors (no --key " + key + ")"};
  std::vector<rtm::Vec3> roi;
  if (args.has("--roi")) {
    roi = parse_roi_points(args.all("--roi"), "lod");
    if (key != "roi") throw cli::UsageError{"lod: --roi needs --key roi"};
  }
  cli::check_output(out, args.flag_set("--force"));

  const auto t0 = std::chrono::steady_clock::now();
  auto asset = rtm::load_asset(args.get("ASSET"));
  if (!asset) throw cli::Failure{asset.error().message};
  const double load_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  rtm::Mesh all;
  std::vector<std::string> fallbacks;
  std::size_t kept_total = 0, rebuilt = 0, charts = 0;
  double select_s = 0, setup_s = 0, rebuild_s = 0;
  rtm::ThreadPool pool;  // charts rebuild in parallel
  float level_used = float(level_arg);
  for (const rtm::AssetPrimitive& p : asset->primitives) {
    const rtm::BakedMesh& b = p.baked;
    rtm::LodKeys keys;
    if (view) {
      if (b.lod_error.empty())
        throw cli::Failure{args.get("ASSET") + ": " + p.source.name +
                           ": no lod_error stored (bake it again with this version of rtmesh bake)"};
    } else if (key == "default") {
      keys = rtm::primitive_keys(p);
    } else if (key == "greedy") {
      if (b.lod_greedy.empty())
        throw cli::Failure{args.get("ASSET") + ": " + p.source.name +
                           ": no greedy keys stored (bake it again with this version of rtmesh bake)"};
      keys = b.lod_greedy;
    } else if (key == "curvature") {
      keys = b.lod_curvature;
    } else if (key == "subdiv") {
      if (b.lod_subdiv.empty())
        throw cli::Failure{args.get("ASSET") + ": " + p.source.name +
                           ": no subdiv keys (bake a coarse cage with rtmesh bake --subdiv K)"};
      keys = b.lod_subdiv;
    } else if (!roi.empty()) {
      auto k = rtm::roi_keys(rtm::welded_mesh(p.source), roi);
      if (!k) throw cli::Failure{k.error().message};
      keys = std::move(k.value());
      rtm::protect_keys(b, keys);
    } else {
      if (b.lod_roi.empty())
        throw cli::Failure{args.get("ASSET") + ": " + p.source.name +
                           ": no roi keys stored (give --roi x,y,z or bake with --roi)"};
      keys = b.lod_roi;
    }
    const auto ts = std::chrono::steady_clock::now();
    float level = float(level_arg);
    if (args.has("--target-vertices") && !keys.empty()) {
      // Split a total target over primitives by their vertex share.
      const double share = asset->primitives.size() == 1
                               ? 1.0
                               : double(p.source.mesh.positions.size()) / double([&] {
                                   std::size_t n = 0;
                                   for (const auto& q : asset->primitives) n += q.source.mesh.positions.size();
                                   return n;
                                 }());
      level = rtm::level_for_vertex_count(b, keys, std::size_t(std::llround(target_arg * share)));
    }
    level_used = level;
    const auto kept = view ? rtm::kept_for_view(b, b.lod_error, p.source.mesh.positions, view_sel)
                           : rtm::kept_vertices(b, keys, level);
    const auto tk = std::chrono::steady_clock::now();
    // What an engine instance runs: the charts seeded from the stored faces
    // (verified), and checked at every rebuild; an asset altered after the
    // bake gives its stored full-detail triangles (and says so), never a
    // broken surface.
    rtm::PrimitiveRebuilder rebuilder(p, keys);
    const auto tr = std::chrono::steady_clock::now();
    rtm::Selection sel = view ? view_sel : rtm::Selection{level, 0.0f};
    rebuilder.rebuild(sel, &pool);
    std::vector<std::uint32_t> idx(rebuilder.index_count());
    idx.resize(rebuilder.write_indices(idx));
    const auto te = std::chrono::steady_clock::now();
    select_s += std::chrono::duration<double>(tk - ts).count();
    setup_s += std::chrono::duration<double>(tr - tk).count();
    rebuild_s += std::chrono::duration<double>(te - tr).count();
    if (!rebuilder.fallback().empty()) {
      std::fprintf(stderr, "rtmesh lod: %s: %s: its connectivity data failed a check (%s): wrote its stored full-detail triangles\n",
                   args.get("ASSET").c_str(), p.source.name.c_str(), rebuilder.fallback().c_str());
      fallbacks.push_back(p.source.name + ": " + rebuilder.fallback());
      kept_total += p.source.mesh.positions.size();
    } else {
      kept_total += rtm::kept_count(b, kept);
    }
    rebuilt += rebuilder.last_rebuilt_charts();
    charts += b.charts.size();
    const auto offset = std::uint32_t(all.positions.size());
    all.positions.insert(all.positions.end(), p.source.mesh.positions.begin(), p.source.mesh.positions.end());
    for (std::size_t i = 0; i + 2 < idx.size(); i += 3) all.triangles.push_back({idx[i] + offset, idx[i + 1] + offset, idx[i + 2] + offset});
  }
  if (auto s = rtm::save_obj(out, all); !s) throw cli::Failure{s.error().message};
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (args.flag_set("--json")) {
    cli::print_json({{"vertices", kept_total}, {"triangles", all.triangles.size()}, {"charts", charts},
                     {"charts_rebuilt", rebuilt}, {"level", view ? -1.0f : level_used},
                     {"key", view ? std::string("view") : key}, {"seconds", seconds},
                     {"stages", {{"load", load_s}, {"select", select_s}, {"setup", setup_s}, {"rebuild", rebuild_s}}},
                     {"fallbacks", fallbacks}, {"output", out.string()}});
  } else if (view) {
    std::printf("%s: view-dependent (%.3g px at eye %g,%g,%g): %zu vertices kept, %zu triangles, %zu charts rebuilt "
                "(%.3f s)\n",
                out.string().c_str(), double(view_sel.pixel_error), view_sel.eye.x, view_sel.eye.y, view_sel.eye.z,
                kept_total, all.triangles.size(), rebuilt, seconds);
  } else {
    std::printf("%s: level %.6g (%s keys): %zu vertices kept, %zu triangles, %zu charts rebuilt (%.3f s)\n",
                out.string().c_str(), double(level_used), key.c_str(), kept_total, all.triangles.size(), rebuilt,
                seconds);
  }
  return 0;
}

// rtmesh morph-bake / morph — morphing between meshes of different
// connectivity (paper §V.A, issue 5).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>

#include <nlohmann/json.hpp>

#include "cli.h"
#include "commands.h"
#include "rt_mesh/asset/file_io.h"
#include "rt_mesh/asset/gltf.h"
#include "rt_mesh/asset/obj.h"
#include "rt_mesh/bake/morph/morph_bake.h"
#include "rt_mesh/runtime/executor.h"
#include "rt_mesh/runtime/morph_eval.h"

namespace {

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

/// The input mesh for a morph: one triangle primitive, welded, without
/// unreferenced vertices.
rtm::Mesh morph_input(const std::string& path) {
  auto mesh = rtm::load_single_mesh(path);
  if (!mesh) throw cli::Failure{mesh.error().message + " (a morph takes a mesh with exactly one)"};
  return std::move(mesh.value());
}

void write_pairs(const std::filesystem::path& path, const std::vector<rtm::MorphPair>& pairs) {
  nlohmann::json j;
  j["pairs"] = nlohmann::json::array();
  for (const rtm::MorphPair& p : pairs)
    j["pairs"].push_back({{"source", {p.source.x, p.source.y, p.source.z}},
                          {"destination", {p.destination.x, p.destination.y, p.destination.z}}});
  if (rtm::Status s = rtm::write_file_atomically(path, j.dump(2) + "\n"); !s) throw cli::Failure{s.error().message};
}

}  // namespace

int cmd_morph_bake(const std::vector<std::string>& argv) {
  cli::Args args("morph-bake", "rtmesh morph-bake SRC DST -o OUT.gltf [--pairs PAIRS.json | --auto-pairs N] [--layout L] [--write-pairs P.json] "
                 "[--negative-weight W] [--threshold T] [--no-align] [--aligned-end] [--linear-path] [--schedule S] [--force] [--json]",
                 R"(Bakes a morph between two meshes of equal genus with different vertex counts and connectivity
(paper §V.A): the same chart graph on both meshes, grown from control-point pairs where that
gives matching graphs, else cut along curves traced between the control points in the same order
on both meshes (Praun et al. 2001; genus 0; edges around control points may be split, which adds
vertices to that end), corners matched, boundaries mapped by arc length, interior vertices by
nearest uv, invalid mappings and fade-ins decided by threshold insertion on w_min. The asset holds
the source positions with the destination as glTF morph target 0; t = 0 rebuilds the source's
triangles exactly and t = 1 the destination's (refined where edges were split). Without --pairs, matched tips (high geodesic eccentricity) and then spread pairs are tried
after aligning the destination's pose and size with the source's (principal axes). Genus 1: both
meshes are cut open along a meridian and a longitude and the control points are a 3 x 4 grid in
those coordinates (no --pairs); genus 2 and above: cut open into one disk along meridians, longitudes
and connectors, the layout a template triangulation of that polygon (no --pairs). At any genus a
chart whose weights fail gets a Steiner point and the layout is traced again (json steiner_points).
Between the ends the vertices follow a path fitted at t = 1/4, 1/2, 3/4 so that each triangle turns and
stretches from its t = 0 shape to its t = 1 shape instead of moving along the straight line between its
two ends, which shrinks and folds whatever turns (--linear-path: the straight blend).)");
  args.positional("SRC", "source mesh (.obj/.gltf/.glb, one triangle primitive)")
      .positional("DST", "destination mesh")
      .option("-o", "OUT", "output asset (.gltf or .glb)")
      .option("--pairs", "PAIRS.json", "control-point pairs {\"pairs\": [{\"source\": [x,y,z], \"destination\": [x,y,z]}]}")
      .option("--auto-pairs", "N", "without --pairs: N spread pairs (4..12), rotations tried until the graphs match",
              "6")
      .option("--layout", "L", "auto (grown charts where both graphs match, else traced curves), grown or traced",
              "auto")
      .option("--write-pairs", "P.json", "save the pairs that were used")
      .option("--negative-weight", "W", "w_min an invalid mapping goes to (chart weight-rank units)", "-1")
      .option("--threshold", "T", "insert a vertex while its interpolated w_min >= T (in (W, 0])", "0")
      .flag("--no-align", "do not move the destination by the mass-spring relaxation")
      .flag("--aligned-end", "t = 1 is the destination in the source's pose and size (default: as given)")
      .flag("--linear-path", "the straight blend (1 - t) p0 + t p1 between the ends, no path")
      .flag("--curve-guide", "the destination's curves follow the source's (better onto a deformed copy, worse between different shapes)")
      .flag("--pose-pairs", "without --pairs: each destination point nearest its source point under the pose (default: matched tips / extremes)")
      .flag("--plain-correspondence", "without --pairs: bake only the plain correspondence (default: also the guided one, --curve-guide --pose-pairs, and keep the one that crumples less at t = 0.25/0.5/0.75)")
      .option("--schedule", "S", "geometric (vertex count N0^(1-t) N1^t) or paper (w_min crossing times)", "geometric")
      .flag("--force", "overwrite OUT if it exists")
      .flag("--json", "print one JSON object on stdout");
  if (!args.parse(argv)) return 0;
  const std::filesystem::path out = args.get("-o");
  if (out.empty()) throw cli::UsageError{"morph-bake: -o OUT.gltf is required"};
  const std::string ext = out.extension().string();
  if (ext != ".gltf" && ext != ".glb") throw cli::UsageError{"morph-bake: -o must end in .gltf or .glb"};
  rtm::MorphOptions options;
  options.negative_weight = float(args.number("--negative-weight"));
  options.threshold = float(args.number("--threshold"));
  if (!(options.negative_weight < options.threshold) || !(options.threshold <= 0))
    throw cli::UsageError{"morph-bake: need --negative-weight < --threshold <= 0"};
  options.align = !args.flag_set("--no-align");
  options.aligned_end = args.flag_set("--aligned-end");
  if (args.flag_set("--linear-path")) options.path_keys = 0;
  options.guide_curves = args.flag_set("--curve-guide");
  options.pose_pairs = args.flag_set("--pose-pairs");
  options.choose_correspondence = !args.flag_set("--plain-correspondence");
  rtm::ThreadPool pool(2);  // the plain and the guided correspondence bake at once
  options.executor = &pool;
  if (const std::string sc = args.get("--schedule"); sc == "geometric") options.schedule = rtm::MorphSchedule::geometric;
  else if (sc == "paper") options.schedule = rtm::MorphSchedule::paper;
  else throw cli::UsageError{"morph-bake: --schedule must be geometric or paper"};
  if (const std::string l = args.get("--layout"); l == "auto") options.layout = rtm::MorphLayout::automatic;
  else if (l == "grown") options.layout = rtm::MorphLayout::grown;
  else if (l == "traced") options.layout = rtm::MorphLayout::traced;
  else throw cli::UsageError{"morph-bake: --layout must be auto, grown or traced"};
  const double auto_n = args.number("--auto-pairs");
  if (!(auto_n >= 4 && auto_n <= 12) || auto_n != std::floor(auto_n))
    throw cli::UsageError{"morph-bake: --auto-pairs must be an integer in [4, 12]"};
  cli::check_output(out, args.flag_set("--force"));
  for (const char* key : {"SRC", "DST"})
    if (std::filesystem::exists(out) && std::filesystem::equivalent(out, args.get(key)))
      throw cli::Failure{out.string() + ": refusing to overwrite an input"};

  const auto t0 = std::chrono::steady_clock::now();
  const rtm::Mesh src = morph_input(args.get("SRC")), dst = morph_input(args.get("DST"));
  // Unequal topology: one line, before any control pair is tried.
  if (auto s = rtm::check_morph_pair(src, dst); !s)
    throw cli::Failure{args.get("SRC") + " -> " + args.get("DST") + ": " + s.error().message};
  std::vector<rtm::MorphPair> pairs;
  rtm::Result<rtm::MorphMesh> morph = rtm::make_error("no pairs tried");
  rtm::MorphBakeReport report;
  std::uint32_t attempts = 0;
  std::size_t feature_points = 0;
  rtm::AutoPairsReport used;
  if (args.has("--pairs")) {
    auto p = rtm::load_pairs(args.get("--pairs"));
    if (!p) throw cli::Failure{p.error().message};
    pairs = std::move(p.value());
    morph = rtm::morph_bake(src, dst, pairs, options, &report);
    attempts = 1;
    if (!morph) throw cli::Failure{args.get("--pairs") + ": " + morph.error().message};
  } else {
    // Progress on stderr: each attempt that did not bake, and why.
    auto progress = [&](std::uint32_t attempt, const std::string& why) {
      std::fprintf(stderr, "morph-bake: attempt %u (%.1f s): %s\n", attempt + 1, seconds_since(t0), why.c_str());
    };
    morph = rtm::morph_bake_auto(src, dst, std::size_t(auto_n), options, &report, &used, 256, progress);
    if (!morph) throw cli::Failure{morph.error().message + "; give --pairs"};
    pairs = used.pairs;
    attempts = used.attempts;
    feature_points = used.feature_points;
  }
  const double bake_s = seconds_since(t0);
  if (auto s = rtm::write_morph_asset(*morph, out); !s) throw cli::Failure{s.error().message};
  if (args.has("--write-pairs")) write_pairs(args.get("--write-pairs"), pairs);
  const double seconds = seconds_since(t0);
  if (args.flag_set("--json")) {
    cli::print_json({{"output", out.string()}, {"source_vertices", src.positions.size()},
                     {"destination_vertices", dst.positions.size()}, {"union_vertices", morph->position0.size()},
                     {"charts", morph->charts.size()}, {"pairs", pairs.size()}, {"attempts", attempts},
                     {"feature_points", feature_points},
                     {"correspondence", args.has("--pairs") ? "pairs" : (used.guided || options.guide_curves || options.pose_pairs ? "guided" : "plain")},
                     {"crumpling", {used.crumpling_plain, used.crumpling_guided}},
                     {"layout", report.layout == rtm::MorphLayout::traced ? "traced" : "grown"},
                     {"refined_vertices", report.refined_vertices}, {"steiner_points", report.steiner_points},
                     {"corners", morph->corners.size()}, {"invalid_mappings", report.invalid_mappings},
                     {"fade_ins", report.fade_ins}, {"relaxation_residual", report.relaxation_residual},
                     {"alignment_scale", morph->alignment.scale}, {"path_keys", morph->path_keys},
                     {"bake_seconds", bake_s}, {"seconds", seconds}});
  } else {
    const std::string from = pairs.empty() ? "the handle loops" : std::to_string(pairs.size()) + " pairs";
    std::printf("%s: %zu charts from %s%s, %zu + %zu vertices -> %zu (%zu invalid mappings, %zu fade-ins), "
                "t=0 and t=1 verified (%.2f s)\n",
                out.string().c_str(), morph->charts.size(), from.c_str(),
                used.guided ? " (guided correspondence: crumples less)" : "", src.positions.size(),
                dst.positions.size(), morph->position0.size(), report.invalid_mappings, report.fade_ins, seconds);
  }
  return 0;
}

int cmd_morph(const std::vector<std::string>& argv) {
  cli::Args args("morph", "rtmesh morph ASSET --t T -o OUT.obj [--force] [--json]",
                 R"(Rebuilds the connectivity of a morph asset at t (regular triangulation per chart of the vertices
whose interpolated w_min reaches the threshold) and writes the mesh at t as OBJ with every
vertex of the asset in order.)");
  args.positional("ASSET", "a morph asset from rtmesh morph-bake")
      .option("--t", "T", "morph parameter in [0, 1]")
      .option("-o", "OUT.obj", "output mesh")
      .flag("--force", "overwrite OUT if it exists")
      .flag("--json", "print one JSON object on stdout");
  if (!args.parse(argv)) return 0;
  const std::filesystem::path out = args.get("-o");
  if (out.empty()) throw cli::UsageError{"morph: -o OUT.obj is required"};
  if (!args.has("--t")) throw cli::UsageError{"morph: --t T is required"};
  const double t = args.number("--t");
  if (!(t >= 0 && t <= 1)) throw cli::UsageError{"morph: --t must be in [0, 1]"};
  cli::check_output(out, args.flag_set("--force"));
  const auto t0 = std::chrono::steady_clock::now();
  auto asset = rtm::load_asset(args.get("ASSET"));
  if (!asset) throw cli::Failure{asset.error().message};
  const rtm::AssetPrimitive* prim = nullptr;
  for (const auto& p : asset->primitives)
    if (p.morph) prim = &p;
  if (!prim) throw cli::Failure{args.get("ASSET") + ": not a morph asset (no extras.rtmesh.morph; see morph-bake)"};
  const auto tr = std::chrono::steady_clock::now();
  rtm::MorphFrameStats stats;
  rtm::Mesh mesh;
  mesh.triangles = rtm::morph_triangles(*prim->morph, t, &stats);
  const double rebuild_s = seconds_since(tr);
  mesh.positions = rtm::morph_positions(*prim->morph, t);
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> edges;
  for (const rtm::Tri& f : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = f[k], b = f[(k + 1) % 3];
      ++edges[{std::min(a, b), std::max(a, b)}];
    }
  std::size_t boundary = 0, nonmanifold = 0;
  for (const auto& [e, n] : edges) boundary += n == 1, nonmanifold += n > 2;
  if (auto s = rtm::save_obj(out, mesh); !s) throw cli::Failure{s.error().message};
  const double seconds = seconds_since(t0);
  if (args.flag_set("--json")) {
    cli::print_json({{"output", out.string()}, {"t", t}, {"triangles", mesh.triangles.size()},
                     {"inserted", stats.inserted}, {"hidden", stats.hidden}, {"dropped", stats.dropped},
                     {"boundary_edges", boundary}, {"nonmanifold_edges", nonmanifold},
                     {"rebuild_seconds", rebuild_s}, {"seconds", seconds}});
  } else {
    std::printf("%s: t = %g: %zu triangles (%zu inserted, %zu hidden), %zu boundary / %zu non-manifold edges "
                "(rebuild %.3f s)\n",
                out.string().c_str(), t, mesh.triangles.size(), stats.inserted, stats.hidden, boundary, nonmanifold,
                rebuild_s);
  }
  return 0;
}

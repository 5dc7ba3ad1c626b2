// rtmesh bake / verify / info — the offline pipeline and its checks.
#include <unistd.h>
#ifdef __GLIBC__
#include <malloc.h>
#endif

#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <unordered_map>

#include "cli.h"
#include "commands.h"
#include "rt_mesh/asset/gltf.h"
#include "rt_mesh/bake/bake.h"
#include "rt_mesh/bake/lod_keys.h"
#include "rt_mesh/bake/primitive.h"
#include "rt_mesh/bake/subdiv.h"
#include "rt_mesh/core/predicates.h"
#include "rt_mesh/core/topology.h"
#include "rt_mesh/runtime/keys.h"
#include "rt_mesh/runtime/verify.h"

namespace {

/// Progress on stderr — the primitive, the stage, charts done of known —
/// only when stderr is a terminal and not --json. One line, redrawn.
class Progress {
 public:
  Progress(bool enabled, std::string label) : enabled_(enabled && isatty(2)), label_(std::move(label)) {}
  ~Progress() {
    if (enabled_ && shown_) std::fprintf(stderr, "\r\033[K");
  }
  void operator()(const rtm::BakeProgress& p) {
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    // Redraw on a new stage, or at most 20 times a second.
    if (p.stage == last_stage_ && now - last_ < std::chrono::milliseconds(50)) return;
    last_stage_ = p.stage, last_ = now;
    if (p.total > 0)
      std::fprintf(stderr, "\r\033[K%s: %s %zu/%zu", label_.c_str(), p.stage, p.done, p.total);
    else
      std::fprintf(stderr, "\r\033[K%s: %s", label_.c_str(), p.stage);
    shown_ = true;
  }

 private:
  bool enabled_, shown_ = false;
  std::string label_;
  const char* last_stage_ = nullptr;
  std::chrono::steady_clock::time_point last_{};
};

std::vector<rtm::Vec3> read_seeds(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw cli::Failure{path + ": cannot open"};
  std::vector<rtm::Vec3> seeds;
  std::string line;
  std::size_t no = 0;
  while (std::getline(in, line)) {
    ++no;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[0] == '#') continue;
    std::istringstream s(line);
    rtm::Vec3 p;
    if (!(s >> p.x >> p.y >> p.z) || !std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      throw cli::Failure{path + ":" + std::to_string(no) + ": expected three finite numbers x y z"};
    seeds.push_back(p);
  }
  return seeds;
}

}  // namespace

int cmd_bake(const std::vector<std::string>& argv) {
  cli::Args args("bake", "rtmesh bake IN -o OUT.gltf [--charts N] [--param tutte|cotan|auto] [--weights lift|lp|auto] [--json]",
                 R"(Cuts every triangle primitive of IN (.obj, .gltf, .glb) into disk charts, maps each chart onto
the unit disk, computes weights that make each chart's triangulation regular, verifies every
chart from its float32 values as written, and writes a glTF asset with extras.rtmesh.)");
  args.positional("IN", "input mesh: .obj, .gltf or .glb")
      .option("-o", "OUT.gltf", "output asset (.gltf, or .glb); never the input file")
      .option("--charts", "N", "number of charts per primitive (0: from --chart-faces)", "0")
      .option("--chart-faces", "F", "target faces per chart", "1500")
      .option("--seeds", "FILE", "chart seeds: one 3D point 'x y z' per line")
      .option("--param", "tutte|cotan|auto", "parameterization: uniform Tutte, clamped cotangent weights, or per chart\n"
              "the one whose LOD error measures lower (bakes both; about 2.5x charts, weights and removal order)", "tutte")
      .option("--weights", "lift|lp|auto", "weights: Maxwell-Cremona lifting, the paper's LP, or lift then LP", "auto")
      .option("--objective", "paper|margin", "LP objective", "paper")
      .option("--roi", "x,y,z", "LOD: also store roi keys (geodesic distance to these points)", std::nullopt, true)
      .option("--subdiv", "K", "LOD: Loop-subdivide the input K times (OpenSubdiv, limit surface) and bake that;\n"
              "stores limit-curvature keys (lod --key subdiv); .obj input only", "0")
      .option("--uv-weight", "W", "LOD: weight of TEXCOORD_0 in the removal order's price (0: positions only)", "1")
      .option("--normal-weight", "W", "LOD: weight of NORMAL in the removal order's price (0: positions only)", "1")
      .flag("--repair", "split non-manifold vertices/edges, drop duplicate faces, fix orientation")
      .flag("--force", "overwrite OUT if it exists")
      .flag("--json", "print one JSON object on stdout");
  if (!args.parse(argv)) return 0;
  const bool json = args.flag_set("--json");
  const std::filesystem::path in = args.get("IN"), out = args.get("-o");
  if (out.empty()) throw cli::UsageError{"bake: -o OUT.gltf is required"};
  {
    std::string ext = out.extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    if (ext != ".gltf" && ext != ".glb") throw cli::Failure{out.string() + ": output must end in .gltf or .glb"};
  }
  cli::check_output(out, args.flag_set("--force"));
  std::error_code ec;
  if (std::filesystem::exists(in) && std::filesystem::equivalent(in, out, ec))
    throw cli::Failure{out.string() + ": is the input file"};

  rtm::BakeOptions opt;
  const double charts = args.number("--charts"), faces = args.number("--chart-faces");
  if (charts < 0 || faces < 1) throw cli::UsageError{"bake: --charts must be >= 0 and --chart-faces >= 1"};
  opt.charts.charts = std::uint32_t(charts);
  opt.charts.target_faces = std::uint32_t(faces);
  if (args.has("--seeds")) opt.charts.seeds = read_seeds(args.get("--seeds"));
  const std::string param = args.get("--param"), weights = args.get("--weights"), objective = args.get("--objective");
  if (param == "tutte") opt.parameterization = rtm::EdgeWeighting::uniform;
  else if (param == "cotan") opt.parameterization = rtm::EdgeWeighting::cotan_clamped;
  else if (param != "auto") throw cli::UsageError{"bake: --param must be tutte, cotan or auto"};
  if (weights == "lift") opt.weights = rtm::WeightMethod::lift;
  else if (weights == "lp") opt.weights = rtm::WeightMethod::lp;
  else if (weights == "auto") opt.weights = rtm::WeightMethod::automatic;
  else throw cli::UsageError{"bake: --weights must be lift, lp or auto"};
  if (objective == "paper") opt.objective = rtm::LpObjective::paper;
  else if (objective == "margin") opt.objective = rtm::LpObjective::margin;
  else throw cli::UsageError{"bake: --objective must be paper or margin"};

  std::vector<rtm::Vec3> roi;
  if (args.has("--roi")) roi = parse_roi_points(args.all("--roi"), "bake");
  const double subdiv = args.number("--subdiv");
  if (!(subdiv >= 0 && subdiv <= 6) || subdiv != std::floor(subdiv))
    throw cli::UsageError{"bake: --subdiv must be an integer in [0, 6]"};

  const auto t0 = std::chrono::steady_clock::now();
  auto scene = rtm::load_source(in);
  if (!scene) throw cli::Failure{scene.error().message};
  const double load_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  double choice_s = 0;
  std::size_t cotan_charts = 0;
  if (scene->primitives.empty()) throw cli::Failure{in.string() + ": no triangle primitives"};
  for (const std::string& note : scene->notes)
    if (!json) std::fprintf(stderr, "rtmesh bake: note: %s\n", note.c_str());

  std::vector<rtm::BakedMesh> baked;
  std::size_t n_charts = 0, vertices = 0, triangles = 0, exact = 0, splits = 0, repaired = 0, seam_edges = 0;
  rtm::BakeTimings timings;
  double lod_s = 0, repair_s = 0, weld_s = 0, subdiv_s = 0, protect_s = 0, greedy_s = 0;
  rtm::PrimitiveBakeOptions popt;
  popt.bake = opt;
  popt.repair = args.flag_set("--repair");
  popt.subdiv = int(subdiv);
  popt.roi = roi;
  popt.choose_parameterization = param == "auto";
  popt.uv_weight = args.number("--uv-weight");
  popt.normal_weight = args.number("--normal-weight");
  if (!(popt.uv_weight >= 0 && popt.uv_weight < 1e6) || !(popt.normal_weight >= 0 && popt.normal_weight < 1e6))
    throw cli::UsageError{"bake: --uv-weight and --normal-weight must be >= 0"};
  for (std::size_t p = 0; p < scene->primitives.size(); ++p) {
    rtm::SourcePrimitive& prim = scene->primitives[p];
    // "in.gltf: mesh 0 primitive 1: ..."; an OBJ's one primitive is the file itself.
    const std::string where = prim.gltf_mesh >= 0 ? in.string() + ": " + prim.name : in.string();
    Progress progress(!json, "rtmesh bake: " + prim.name + " (" + std::to_string(p + 1) + "/" +
                                 std::to_string(scene->primitives.size()) + ")");
    popt.bake.progress = [&](const rtm::BakeProgress& b) { progress(b); };
    rtm::PrimitiveBakeReport report;
    auto b = rtm::bake_primitive(prim, popt, &report);
    if (!b) {
      std::string msg = b.error().message;
      if (!popt.repair && !rtm::check_manifold(rtm::welded_mesh(prim), true)) msg += " (try --repair)";
      throw cli::Failure{where + ": " + msg};
    }
    lod_s += report.lod_keys_seconds;
    repair_s += report.repair_seconds;
    weld_s += report.weld_seconds, subdiv_s += report.subdiv_seconds, protect_s += report.protect_seconds;
    greedy_s += report.lod_greedy_seconds;
    choice_s += report.choice_seconds;
    cotan_charts += report.cotan_charts;
    repaired += report.repaired;
    seam_edges += report.seam_sides / 2;
    n_charts += b->charts.size();
    exact += b->charts.size();  // bake_mesh returns only verified charts
    splits += report.bake.splits;
    vertices += report.vertices;
    triangles += report.triangles;
    const rtm::BakeTimings& t = report.bake.timings;
    timings.charts += t.charts, timings.parameterization += t.parameterization;
    timings.weights += t.weights, timings.verification += t.verification;
    baked.push_back(std::move(b).value());
  }
  // Material boundaries inside a mesh stay closed at every level.
  const std::size_t shared_corners = rtm::keep_shared_positions(scene->primitives, baked);
#ifdef __GLIBC__
  // The bake's working memory (the removal order's, ~500 MB at 1M vertices)
  // is free but still mapped: give it back before the writer makes its
  // copies of the buffers, so the peak is the larger of the two, not their sum.
  malloc_trim(0);
#endif
  const auto tw = std::chrono::steady_clock::now();
  if (auto s = rtm::write_asset(*scene, baked, out); !s) throw cli::Failure{s.error().message};
  const double write_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - tw).count();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (json) {
    cli::print_json({{"charts", n_charts}, {"vertices", vertices}, {"triangles", triangles}, {"exact_charts", exact},
                     {"primitives", baked.size()}, {"splits", splits}, {"repaired_primitives", repaired},
                     {"seam_edges", seam_edges},
                     {"material_boundary_corners", shared_corners},
                     {"seconds", seconds},
                     // Stages in order; they add up to `seconds` ("other": the rest, loop and copies).
                     {"stages", {{"load", load_s}, {"weld", weld_s}, {"repair", repair_s}, {"subdivision", subdiv_s},
                                 {"charts", timings.charts}, {"parameterization", timings.parameterization},
                                 {"weights", timings.weights}, {"verification", timings.verification},
                                 {"parameterization_choice", choice_s},
                                 {"lod_keys", lod_s}, {"key_protection", protect_s}, {"removal_order", greedy_s},
                                 {"writing", write_s},
                                 {"other", seconds - (load_s + weld_s + repair_s + subdiv_s + timings.charts +
                                                      timings.parameterization + timings.weights +
                                                      timings.verification + choice_s + lod_s + protect_s +
                                                      greedy_s + write_s)}}},
                     {"cotan_charts", cotan_charts},
                     {"output", out.string()}});
  } else {
    std::printf("%s: %zu primitive(s), %zu vertices, %zu triangles, %zu charts, all verified exact (%.2f s)\n",
                out.string().c_str(), baked.size(), vertices, triangles, n_charts, seconds);
    const double other = seconds - (load_s + weld_s + repair_s + subdiv_s + timings.charts + timings.parameterization +
                                    timings.weights + timings.verification + choice_s + lod_s + protect_s + greedy_s +
                                    write_s);
    std::printf("  stages (s): load %.2f, weld %.2f, repair %.2f, subdivision %.2f, charts %.2f, "
                "parameterization %.2f, weights %.2f, verification %.2f, parameterization choice %.2f, lod keys %.2f, "
                "key protection %.2f, removal order %.2f, writing %.2f, other %.2f\n",
                load_s, weld_s, repair_s, subdiv_s, timings.charts, timings.parameterization, timings.weights,
                timings.verification, choice_s, lod_s, protect_s, greedy_s, write_s, other);
    if (param == "auto") std::printf("  --param auto: %zu of %zu charts took cotangent weights\n", cotan_charts, n_charts);
  }
  return 0;
}

int cmd_verify(const std::vector<std::string>& argv) {
  cli::Args args("verify", "rtmesh verify ASSET [--json]",
                 R"(Rebuilds every chart of a baked asset from the stored float32 uv and weights alone and
compares the triangles with the asset's full-detail indices. Exit 0 iff every chart is exact.)");
  args.positional("ASSET", "a baked .gltf/.glb").flag("--json", "print one JSON object on stdout");
  if (!args.parse(argv)) return 0;
  auto asset = rtm::load_asset(args.get("ASSET"));
  if (!asset) throw cli::Failure{asset.error().message};
  for (std::size_t i = 0; i < asset->primitives.size(); ++i) {
    const auto& p = asset->primitives[i];
    if (auto why = rtm::chart_faces_problem(p))
      throw cli::Failure{args.get("ASSET") + ": meshes[" + std::to_string(p.source.gltf_mesh) + "].primitives[" +
                         std::to_string(p.source.gltf_primitive) + "]: extras.rtmesh: " + *why};
  }
  std::size_t charts = 0, exact = 0, mismatched = 0, hidden = 0;
  nlohmann::json bad = nlohmann::json::array();
  for (const auto& p : asset->primitives) {
    const rtm::VerifyReport r = rtm::verify_charts(p.baked.charts, p.source.mesh.triangles, p.source.weld);
    charts += r.charts, exact += r.exact_charts, mismatched += r.mismatched_triangles, hidden += r.hidden_vertices;
    for (auto c : r.bad_charts) bad.push_back({{"primitive", p.source.name}, {"chart", c}});
  }
  const bool ok = exact == charts && mismatched == 0 && hidden == 0;
  if (args.flag_set("--json")) {
    cli::print_json({{"charts", charts}, {"exact_charts", exact}, {"mismatched_triangles", mismatched},
                     {"hidden_vertices", hidden}, {"bad_charts", bad}, {"exact", ok}});
  } else {
    std::printf("%s: %zu/%zu charts exact, %zu mismatched triangles, %zu hidden vertices\n",
                args.get("ASSET").c_str(), exact, charts, mismatched, hidden);
  }
  if (!ok && !args.flag_set("--json"))
    std::fprintf(stderr, "rtmesh verify: %s: %zu chart(s) do not rebuild exactly\n", args.get("ASSET").c_str(),
                 charts - exact);
  return ok ? 0 : 1;
}

int cmd_info(const std::vector<std::string>& argv) {
  cli::Args args("info", "rtmesh info ASSET [--json]",
                 R"(Summarizes a baked asset: primitives, charts, corners, sizes.)");
  args.positional("ASSET", "a baked .gltf/.glb").flag("--json", "print one JSON object on stdout");
  if (!args.parse(argv)) return 0;
  auto asset = rtm::load_asset(args.get("ASSET"));
  if (!asset) throw cli::Failure{asset.error().message};
  nlohmann::json prims = nlohmann::json::array();
  for (const auto& p : asset->primitives) {
    std::size_t largest = 0, lift = 0;
    for (const auto& c : p.baked.charts) {
      largest = std::max(largest, c.vertices.size());
      lift += c.method == "lift";
    }
    prims.push_back({{"name", p.source.name}, {"vertices", p.source.mesh.positions.size()},
                     {"triangles", p.source.mesh.triangles.size()}, {"charts", p.baked.charts.size()},
                     {"largest_chart_vertices", largest}, {"lift_charts", lift},
                     {"corners", p.baked.corners.size()}});
  }
  if (args.flag_set("--json")) {
    cli::print_json({{"asset", args.get("ASSET")}, {"primitives", prims}});
  } else {
    std::printf("%s\n", args.get("ASSET").c_str());
    for (const auto& p : prims)
      std::printf("  %s: %zu vertices, %zu triangles, %zu charts (largest %zu vertices, %zu lifted), %zu corners\n",
                  p["name"].get<std::string>().c_str(), p["vertices"].get<std::size_t>(),
                  p["triangles"].get<std::size_t>(), p["charts"].get<std::size_t>(),
                  p["largest_chart_vertices"].get<std::size_t>(), p["lift_charts"].get<std::size_t>(),
                  p["corners"].get<std::size_t>());
  }
  return 0;
}

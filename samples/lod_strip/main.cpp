// lod_strip — a strip of LOD levels like the paper's Figure 9 (offscreen, lavapipe).
//
//   lod_strip MESH [--key greedy|curvature|roi] [--roi x,y,z ...] [--levels 0.05,0.15,0.4,1 |
//             --fractions 0.1,0.25] [--meshopt] [--size 360] [--view x,y,z] -o OUT.png
//
// Panel (a): the full mesh with faces colored by the key (blue = dropped
// first, red = kept longest; for roi the control points are the red spots);
// panels (b)...: the rebuilt mesh at each level, wireframe on. The mesh is
// baked in memory (rtm::bake_primitive, as `rtmesh bake` does), each level
// selected and rebuilt with ChartRebuilder exactly as `rtmesh lod`. With
// --meshopt the key panel is left out and each level is followed by
// meshopt_simplify of the welded input at the same triangle count (target
// error 1, no options: lod_bench's baseline).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#ifdef RTMESH_HAVE_MESHOPTIMIZER
#include <meshoptimizer.h>
#endif

#include "cli.h"
#include "offscreen.h"
#include "rt_mesh/asset/gltf.h"
#include "rt_mesh/bake/primitive.h"
#include "rt_mesh/runtime/kept.h"
#include "rt_mesh/runtime/rebuilder.h"

namespace {

using namespace rtm;

/// mesh.frag colors a chart id c by a hash; find ids whose color is nearest
/// to a blue -> red ramp, so "chart" ids can carry a heat map.
std::vector<uint32_t> ramp_ids(int steps) {
  auto color = [](uint32_t c) {
    const uint32_t h = c * 2654435761u;
    return glm::vec3(float((h >> 8) & 255u), float((h >> 16) & 255u), float((h >> 24) & 255u)) / 255.0f * 0.6f + 0.3f;
  };
  std::vector<uint32_t> ids;
  for (int i = 0; i < steps; ++i) {
    const float t = float(i) / float(steps - 1);
    const glm::vec3 target = glm::mix(glm::vec3(0.3f, 0.4f, 0.9f), glm::vec3(0.9f, 0.3f, 0.3f), t) +
                             glm::vec3(0.0f, 0.5f * (1.0f - std::abs(2 * t - 1)), 0.0f) * 0.8f;
    uint32_t best = 0;
    float bd = 1e9f;
    for (uint32_t c = 0; c < (1u << 22); ++c) {
      const glm::vec3 d = color(c) - target;
      const float e = glm::dot(d, d);
      if (e < bd) bd = e, best = c;
    }
    ids.push_back(best);
  }
  return ids;
}

/// meshopt_simplify of the welded mesh to at most `triangles` triangles, in
/// the mesh's own vertex ids. meshopt gets only the referenced positions: the
/// unreferenced seam copies a welded glTF/OBJ mesh keeps (same position,
/// other id) would make it read every seam vertex as a seam with a missing
/// side, lock it, and collapse the rest the wrong way (spot at 10 %: a
/// crumpled shape stuck at 560 triangles for a 402 target).
std::vector<uint32_t> meshopt(const Mesh& mesh, std::size_t triangles) {
#ifdef RTMESH_HAVE_MESHOPTIMIZER
  std::vector<uint32_t> compact(mesh.positions.size(), UINT32_MAX), original;
  std::vector<float> xyz;
  std::vector<unsigned> in, out(3 * mesh.triangles.size());
  for (const Tri& t : mesh.triangles)
    for (uint32_t v : t) {
      if (compact[v] == UINT32_MAX) {
        compact[v] = uint32_t(original.size());
        original.push_back(v);
        const Vec3& p = mesh.positions[v];
        xyz.insert(xyz.end(), {float(p.x), float(p.y), float(p.z)});
      }
      in.push_back(compact[v]);
    }
  out.resize(meshopt_simplify(out.data(), in.data(), in.size(), xyz.data(), original.size(), 12, 3 * triangles, 1.0f,
                              0, nullptr));
  for (unsigned& v : out) v = original[v];
  return {out.begin(), out.end()};
#else
  (void)mesh, (void)triangles;
  throw cli::Failure{"lod_strip: built without meshoptimizer (--meshopt)"};
#endif
}

std::vector<uint32_t> flat(std::span<const Tri> tris) {
  std::vector<uint32_t> idx;
  for (const Tri& t : tris) idx.insert(idx.end(), {t[0], t[1], t[2]});
  return idx;
}

int lod_strip(const std::vector<std::string>& argv) {
  cli::Args args("lod_strip",
                 "lod_strip MESH [--key greedy|curvature|roi] [--roi x,y,z ...] [--levels L1,L2,.. | --fractions F1,..] "
                 "[--meshopt] [--size PX] [--view x,y,z] -o OUT.png",
                 R"(A strip of LOD levels (paper Figure 9): the key, then the rebuilt mesh at each level.
With --meshopt: each level, then meshopt_simplify at the same triangle count.)");
  args.positional("MESH", "input mesh (.obj/.gltf/.glb), baked in memory")
      .option("--key", "greedy|curvature|roi", "LOD key (greedy: the bake's removal order, the default)", "greedy")
      .option("--roi", "x,y,z", "region-of-interest points (--key roi)", std::nullopt, true)
      .option("--levels", "L1,L2,..", "levels in [0, 1]", "0.05,0.15,0.4,1")
      .option("--fractions", "F1,F2,..", "instead of levels: fractions of the vertices kept (level_for_vertex_count)")
      .flag("--meshopt", "compare: each level followed by meshopt_simplify at the same triangle count")
      .option("--size", "PX", "panel size", "360")
      .option("--view", "x,y,z", "view direction", "0,0,1")
      .option("-o", "OUT.png", "output image");
  if (!args.parse(argv)) return 0;
  const std::string key = args.get("--key"), out = args.get("-o");
  if (out.empty()) throw cli::UsageError{"lod_strip: -o OUT.png is required"};
  if (key != "greedy" && key != "curvature" && key != "roi")
    throw cli::UsageError{"lod_strip: --key must be greedy, curvature or roi"};
  const bool compare = args.flag_set("--meshopt");
  std::vector<Vec3> roi;
  for (const std::string& r : args.all("--roi")) {
    const auto p = cli::parse_vec3(r, "lod_strip: --roi");
    roi.push_back({p[0], p[1], p[2]});
  }
  if (key == "roi" && roi.empty()) throw cli::UsageError{"lod_strip: --key roi needs --roi x,y,z"};
  const bool by_fraction = args.has("--fractions");
  const std::vector<double> levels = by_fraction ? cli::parse_numbers(args.get("--fractions"), "lod_strip: --fractions")
                                                 : cli::parse_numbers(args.get("--levels"), "lod_strip: --levels");
  for (double l : levels)
    if (!(l >= 0 && l <= 1)) throw cli::UsageError{"lod_strip: levels and fractions must be in [0, 1]"};
  const auto view = cli::parse_vec3(args.get("--view"), "lod_strip: --view");
  const double size = args.number("--size");
  if (!(size >= 16 && size <= 4096)) throw cli::UsageError{"lod_strip: --size must be in [16, 4096]"};

  auto scene = load_source(args.get("MESH"));
  if (!scene) throw cli::Failure{scene.error().message};
  SourcePrimitive& prim = scene->primitives[0];
  PrimitiveBakeOptions opt;
  if (key == "roi") opt.roi = roi;
  auto baked = bake_primitive(prim, opt);
  if (!baked) throw cli::Failure{args.get("MESH") + ": " + baked.error().message};
  const Mesh mesh = welded_mesh(prim);
  const LodKeys keys = key == "greedy" ? baked->lod_greedy : key == "curvature" ? baked->lod_curvature : baked->lod_roi;

  glm::vec3 lo(1e30f), hi(-1e30f);
  for (const Tri& t : mesh.triangles)
    for (auto v : t) lo = glm::min(lo, sample::gv(mesh.positions[v])), hi = glm::max(hi, sample::gv(mesh.positions[v]));
  const sample::BoxView camera = sample::box_view(lo, hi, glm::vec3(float(view[0]), float(view[1]), float(view[2])));

  // The chart id of each vertex carries the key's color (panel a).
  const auto ramp = ramp_ids(9);
  std::vector<uint32_t> color(mesh.positions.size());
  for (std::size_t v = 0; v < color.size(); ++v) {
    const float k = v < keys.size() ? keys[v] : 0.0f;
    color[v] = ramp[std::size_t(std::clamp(int(k * float(ramp.size())), 0, int(ramp.size()) - 1))];
  }
  const auto verts = sample::smooth_vertices(mesh.positions, mesh.triangles, color);

  const uint32_t px = uint32_t(size);
  auto off = sample::make_offscreen(px, px);
  if (!off) throw cli::Failure{off.error().message};
  engine::DrawParams p = camera.params();
  const std::size_t panels = compare ? 2 * levels.size() : levels.size() + 1;
  sample::PanelStrip strip(px, px, uint32_t(panels));
  std::size_t used = 0;
  for (auto u : used_vertices(mesh)) used += u;
  ChartRebuilder rebuilder(*baked);
  std::printf("%s, %s keys: %zu vertices, %zu triangles, %zu charts\n", args.get("MESH").c_str(), key.c_str(),
              kept_count(*baked, std::vector<std::uint8_t>(mesh.positions.size(), 1)), mesh.triangles.size(),
              baked->charts.size());
  auto draw = [&](std::size_t panel, const std::vector<uint32_t>& idx) {
    auto img = sample::render_mesh(*off, verts, idx, p);
    if (!img) throw cli::Failure{img.error().message};
    strip.put(uint32_t(panel), *img);
  };
  std::size_t panel = 0;
  if (!compare) {
    p.chart_colors = true, p.wireframe = false;
    draw(panel++, flat(mesh.triangles));
  }
  p.chart_colors = false, p.wireframe = true;
  for (double l : levels) {
    const float level = by_fraction ? level_for_position_count(*baked, keys, prim.weld, std::size_t(std::llround(l * double(used))))
                                    : float(l);
    const auto kept = kept_vertices(*baked, keys, level);
    const auto& tris = rebuilder.rebuild(kept);
    std::printf("  L = %.3g: %zu vertices (%zu with seam copies), %zu triangles\n", double(level),
                std::size_t(std::llround(l * double(used))), kept_count(*baked, kept), tris.size());
    draw(panel++, flat(tris));
    if (compare) {
      const std::vector<uint32_t> mo = meshopt(mesh, tris.size());
      std::printf("    meshopt_simplify: %zu triangles\n", mo.size() / 3);
      draw(panel++, mo);
    }
  }
  if (Status s = strip.write(out); !s) throw cli::Failure{s.error().message};
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return cli::run_main("lod_strip", argc, argv, lod_strip); }

// morph_strip — a morph sequence like the paper's Figure 8 (offscreen, lavapipe).
//
//   morph_strip ASSET [--steps 8] [--size PX] [--view x,y,z] [--charts] [--linear-path] -o OUT.png
//   morph_strip --sheet OUT.png IN.png ...        (stack PNG strips into one contact sheet)
//
// ASSET is a morph asset (`rtmesh morph-bake`). Panel k shows t = k/(steps-1):
// the connectivity rebuilt at t (rtm::morph_triangles, exactly what `rtmesh
// morph` writes and the engine's worker publishes) on the positions at t,
// wireframe on; --charts colors the faces by chart instead; --linear-path
// draws the straight blend instead of the morph's path (the comparison).
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "cli.h"
#include "offscreen.h"
#include "rt_mesh/asset/gltf.h"
#include "rt_mesh/runtime/morph_eval.h"

namespace {

using namespace rtm;

/// Stacks PNG strips vertically, 4 white pixels apart.
int sheet(const std::vector<std::string>& argv) {
  if (argv.size() < 3) throw cli::UsageError{"morph_strip: usage: morph_strip --sheet OUT.png IN.png ..."};
  std::vector<engine::CpuImage> in;
  std::uint32_t width = 0, height = 0;
  for (std::size_t i = 2; i < argv.size(); ++i) {
    auto img = engine::read_png(argv[i]);
    if (!img) throw cli::Failure{img.error().message};
    width = std::max(width, img->width);
    height += img->height + (in.empty() ? 0 : 4);
    in.push_back(std::move(img).value());
  }
  engine::CpuImage out;
  out.width = width, out.height = height;
  out.rgba.assign(std::size_t(width) * height * 4, 255);
  std::uint32_t y0 = 0;
  for (const engine::CpuImage& img : in) {
    for (std::uint32_t y = 0; y < img.height; ++y)
      std::memcpy(&out.rgba[(std::size_t(y0 + y) * width) * 4], &img.rgba[std::size_t(y) * img.width * 4],
                  std::size_t(img.width) * 4);
    y0 += img.height + 4;
  }
  if (auto s = engine::write_png(out, argv[1]); !s) throw cli::Failure{s.error().message};
  std::printf("wrote %s (%ux%u, %zu strips)\n", argv[1].c_str(), width, height, in.size());
  return 0;
}

int morph_strip(const std::vector<std::string>& argv) {
  if (!argv.empty() && argv[0] == "--sheet") return sheet(argv);
  cli::Args args("morph_strip", "morph_strip ASSET [--steps N] [--size PX] [--view x,y,z] [--charts] -o OUT.png\n"
                 "       morph_strip --sheet OUT.png IN.png ...",
                 R"(A morph sequence (paper Figure 8): the connectivity rebuilt at t = k/(steps-1).)");
  args.positional("ASSET", "a morph asset (rtmesh morph-bake)")
      .option("--steps", "N", "panels, in [2, 64]", "8")
      .option("--size", "PX", "panel size, in [16, 4096]", "256")
      .option("--view", "x,y,z", "view direction", "0,0,1")
      .flag("--charts", "color faces by chart instead of the wireframe")
      .flag("--linear-path", "the straight blend (1 - t) p0 + t p1, without the morph's path")
      .option("-o", "OUT.png", "output image");
  if (!args.parse(argv)) return 0;
  const std::string asset_path = args.get("ASSET"), out = args.get("-o");
  if (out.empty()) throw cli::UsageError{"morph_strip: -o OUT.png is required"};
  const double steps_arg = args.number("--steps"), size_arg = args.number("--size");
  if (!(steps_arg >= 2 && steps_arg <= 64) || !(size_arg >= 16 && size_arg <= 4096))
    throw cli::UsageError{"morph_strip: --steps in [2, 64], --size in [16, 4096]"};
  const int steps = int(steps_arg);
  const auto view = cli::parse_vec3(args.get("--view"), "morph_strip: --view");
  const bool charts = args.flag_set("--charts");
  auto asset = load_asset(asset_path);
  if (!asset) throw cli::Failure{asset.error().message};
  const AssetPrimitive* prim = nullptr;
  for (const auto& p : asset->primitives)
    if (p.morph) prim = &p;
  if (!prim) throw cli::Failure{asset_path + ": not a morph asset"};
  // Drawn in the source's frame (the blend without the end pose, which moves
  // and scales it to the destination as given): one camera shows the shape.
  MorphMesh aligned = *prim->morph;
  aligned.end_pose = {};
  if (args.flag_set("--linear-path")) aligned.path_keys = 0, aligned.path_offsets.clear();
  const MorphMesh& m = aligned;

  // Camera: the bounding box of both ends.
  glm::vec3 lo(1e30f), hi(-1e30f);
  for (const auto* ps : {&m.position0, &m.position1})
    for (const Vec3& p : *ps) lo = glm::min(lo, sample::gv(p)), hi = glm::max(hi, sample::gv(p));
  const sample::BoxView camera = sample::box_view(lo, hi, glm::vec3(float(view[0]), float(view[1]), float(view[2])));
  const uint32_t px = uint32_t(size_arg);
  auto off = sample::make_offscreen(px, px);
  if (!off) throw cli::Failure{off.error().message};
  engine::DrawParams p = camera.params();
  p.chart_colors = charts;
  p.wireframe = !charts;

  // Chart id per vertex (first chart holding it) for --charts.
  std::vector<std::uint32_t> chart_of(m.position0.size(), 0);
  for (std::size_t c = m.charts.size(); c-- > 0;)
    for (std::uint32_t v : m.charts[c].vertices) chart_of[v] = std::uint32_t(c);
  std::printf("%s: %zu charts, %zu vertices (%u source), %u path keys\n", asset_path.c_str(), m.charts.size(),
              m.position0.size(), m.source_vertices, m.path_keys);
  sample::PanelStrip strip(px, px, uint32_t(steps));
  const MorphEnds ends(m);  // the liftings every 0 < t < 1 reads, built once
  for (int k = 0; k < steps; ++k) {
    const double t = double(k) / double(steps - 1);
    MorphFrameStats stats;
    const std::vector<Tri> tris = morph_triangles(m, t, &stats, &ends);
    std::vector<uint32_t> idx;
    for (const Tri& f : tris) idx.insert(idx.end(), {f[0], f[1], f[2]});
    const auto verts = sample::smooth_vertices(morph_positions(m, t), tris, chart_of);
    auto img = sample::render_mesh(*off, verts, idx, p);
    if (!img) throw cli::Failure{img.error().message};
    strip.put(uint32_t(k), *img);
    std::printf("  t = %.3f: %zu triangles (%zu inserted, %zu hidden)\n", t, tris.size(), stats.inserted,
                stats.hidden);
  }
  if (Status s = strip.write(out); !s) throw cli::Failure{s.error().message};
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return cli::run_main("morph_strip", argc, argv, morph_strip); }

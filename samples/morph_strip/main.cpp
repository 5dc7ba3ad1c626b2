// morph_strip — a morph sequence like the paper's Figure 8 (offscreen, lavapipe).
//
//   morph_strip ASSET [--steps 8] [--size PX] [--view x,y,z] [--charts] -o OUT.png
//   morph_strip --sheet OUT.png IN.png ...        (stack PNG strips into one contact sheet)
//
// ASSET is a morph asset (`rtmesh morph-bake`). Panel k shows t = k/(steps-1):
// the connectivity rebuilt at t (rtm::morph_triangles, exactly what `rtmesh
// morph` writes and the engine's worker publishes) on the positions at t,
// wireframe on; --charts colors the faces by chart instead.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "engine/gpu/context.h"
#include "engine/gpu/device.h"
#include "engine/render/mesh.h"
#include "engine/render/renderer.h"
#include "engine/render/target.h"
#include "rt_mesh/asset/gltf.h"
#include "rt_mesh/bake/morph_bake.h"
#include "rt_mesh/runtime/morph_eval.h"

namespace {

using namespace rtm;

[[noreturn]] void fail(const std::string& m) {
  std::fprintf(stderr, "morph_strip: %s\n", m.c_str());
  std::exit(1);
}

glm::vec3 gv(Vec3 p) { return {float(p.x), float(p.y), float(p.z)}; }

int sheet(int argc, char** argv) {
  if (argc < 4) fail("usage: morph_strip --sheet OUT.png IN.png ...");
  std::vector<engine::CpuImage> in;
  std::uint32_t width = 0, height = 0;
  for (int i = 3; i < argc; ++i) {
    auto img = engine::read_png(argv[i]);
    if (!img) fail(img.error().message);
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
  if (auto s = engine::write_png(out, argv[2]); !s) fail(s.error().message);
  std::printf("wrote %s (%ux%u, %zu strips)\n", argv[2], width, height, in.size());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 2 && std::string(argv[1]) == "--sheet") return sheet(argc, argv);
  std::string asset_path, out, view_arg;
  int size = 256, steps = 8;
  bool charts = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) fail(a + " needs a value");
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      std::printf("usage: morph_strip ASSET [--steps N] [--size PX] [--view x,y,z] [--charts] -o OUT.png\n"
                  "       morph_strip --sheet OUT.png IN.png ...\n");
      return 0;
    }
    if (a == "--steps") steps = std::atoi(next().c_str());
    else if (a == "--size") size = std::atoi(next().c_str());
    else if (a == "--view") view_arg = next();
    else if (a == "--charts") charts = true;
    else if (a == "-o") out = next();
    else if (asset_path.empty()) asset_path = a;
    else fail("unexpected argument " + a);
  }
  if (asset_path.empty() || out.empty()) fail("usage: morph_strip ASSET -o OUT.png");
  if (steps < 2 || steps > 64 || size < 16 || size > 4096) fail("--steps in [2, 64], --size in [16, 4096]");
  auto asset = load_asset(asset_path);
  if (!asset) fail(asset.error().message);
  const AssetPrimitive* prim = nullptr;
  for (const auto& p : asset->primitives)
    if (p.morph) prim = &p;
  if (!prim) fail(asset_path + ": not a morph asset");
  const MorphMesh& m = *prim->morph;

  // Camera: the bounding box of both ends, looking from --view (default +z).
  glm::vec3 lo(1e30f), hi(-1e30f);
  for (const auto* ps : {&m.position0, &m.position1})
    for (const Vec3& p : *ps) lo = glm::min(lo, gv(p)), hi = glm::max(hi, gv(p));
  const glm::vec3 center = (lo + hi) * 0.5f;
  const float radius = glm::length(hi - lo) * 0.5f;
  glm::vec3 dir(0, 0, 1);
  if (!view_arg.empty()) {
    std::string t = view_arg;
    std::replace(t.begin(), t.end(), ',', ' ');
    std::istringstream in(t);
    float x, y, z;
    if (!(in >> x >> y >> z)) fail("--view wants x,y,z");
    dir = glm::normalize(glm::vec3(x, y, z));
  }
  const float fov = glm::radians(35.0f);
  const float dist = radius / std::sin(fov / 2) * 1.02f;
  const glm::vec3 eye = center + dir * dist;
  const glm::vec3 up = std::abs(dir.y) > 0.9f ? glm::vec3(0, 0, 1) : glm::vec3(0, 1, 0);

  engine::ContextOptions copt;
  auto ctx = engine::Context::create(copt);
  if (!ctx) fail(ctx.error().message);
  auto dev = engine::Device::create(**ctx);
  if (!dev) fail(dev.error().message);
  auto ren = engine::Renderer::create(**dev);
  if (!ren) fail(ren.error().message);
  const uint32_t w = uint32_t(size), h = uint32_t(size);
  auto target = (*ren)->create_target(w, h);
  if (!target) fail(target.error().message);
  engine::CpuImage strip;
  strip.width = w * uint32_t(steps);
  strip.height = h;
  strip.rgba.assign(std::size_t(strip.width) * h * 4, 0);
  engine::DrawParams p;
  p.view_proj = engine::view_projection(eye, center, up, fov, 1.0f, dist * 0.05f, dist * 4.0f);
  p.light_dir = glm::normalize(-dir + glm::vec3(0.3f, -0.4f, 0.0f));
  p.clear_color = {1.0f, 1.0f, 1.0f, 1.0f};
  p.chart_colors = charts;
  p.wireframe = !charts;

  // Chart id per vertex (first chart holding it) for --charts.
  std::vector<std::uint32_t> chart_of(m.position0.size(), 0);
  for (std::size_t c = m.charts.size(); c-- > 0;)
    for (std::uint32_t v : m.charts[c].vertices) chart_of[v] = std::uint32_t(c);
  std::printf("%s: %zu charts, %zu vertices (%u source)\n", asset_path.c_str(), m.charts.size(), m.position0.size(),
              m.source_vertices);
  for (int k = 0; k < steps; ++k) {
    const double t = double(k) / double(steps - 1);
    MorphFrameStats stats;
    const std::vector<Tri> tris = morph_triangles(m, t, &stats);
    const std::vector<Vec3> pos = morph_positions(m, t);
    std::vector<engine::MeshVertex> verts(pos.size());
    std::vector<glm::vec3> normals(pos.size(), glm::vec3(0));
    std::vector<uint32_t> idx;
    for (const Tri& f : tris) {
      const glm::vec3 n = glm::cross(gv(pos[f[1]]) - gv(pos[f[0]]), gv(pos[f[2]]) - gv(pos[f[0]]));
      for (auto v : f) normals[v] += n;
      idx.insert(idx.end(), {f[0], f[1], f[2]});
    }
    for (std::size_t v = 0; v < pos.size(); ++v) {
      verts[v].position = verts[v].target = gv(pos[v]);
      const float l = glm::length(normals[v]);
      verts[v].normal = verts[v].target_normal = l > 0 ? normals[v] / l : glm::vec3(0, 0, 1);
      verts[v].chart = chart_of[v];
    }
    auto gpu = engine::upload_mesh(**dev, verts, idx);
    if (!gpu) fail(gpu.error().message);
    auto drawn = (*ren)->draw_indexed(*target, *gpu, p);
    if (!drawn) fail(drawn.error().message);
    auto img = (*ren)->read_back(*target);
    if (!img) fail(img.error().message);
    for (uint32_t y = 0; y < h; ++y)
      std::memcpy(&strip.rgba[(std::size_t(y) * strip.width + std::size_t(k) * w) * 4],
                  &img->rgba[std::size_t(y) * w * 4], std::size_t(w) * 4);
    auto waited = (*dev)->wait_idle();
    (void)waited;
    std::printf("  t = %.3f: %zu triangles (%zu inserted, %zu hidden)\n", t, tris.size(), stats.inserted,
                stats.hidden);
  }
  for (int k = 1; k < steps; ++k)
    for (uint32_t y = 0; y < h; ++y) {
      uint8_t* px = &strip.rgba[(std::size_t(y) * strip.width + std::size_t(k) * w) * 4];
      px[0] = px[1] = px[2] = 180, px[3] = 255;
    }
  if (auto s = engine::write_png(strip, out); !s) fail(s.error().message);
  std::printf("wrote %s (%ux%u)\n", out.c_str(), strip.width, strip.height);
  return 0;
}

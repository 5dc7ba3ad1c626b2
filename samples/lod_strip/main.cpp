// lod_strip — a strip of LOD levels like the paper's Figure 9 (offscreen, lavapipe).
//
//   lod_strip MESH --key curvature|roi [--roi x,y,z ...] [--levels 0.05,0.15,0.4,1] [--size 360]
//             [--view x,y,z] -o OUT.png
//
// Panel (a): the full mesh with faces colored by the key (blue = dropped
// first, red = kept longest; for roi the control points are the red spots);
// panels (b)...: the rebuilt mesh at each level, wireframe on. The mesh is
// baked in memory (rtm::bake_primitive, as `rtmesh bake` does), each level
// selected and rebuilt with ChartRebuilder exactly as `rtmesh lod`.
#include <algorithm>
#include <cctype>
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
#include "rt_mesh/bake/primitive.h"
#include "rt_mesh/runtime/kept.h"
#include "rt_mesh/runtime/rebuilder.h"

namespace {

using namespace rtm;

[[noreturn]] void fail(const std::string& m) {
  std::fprintf(stderr, "lod_strip: %s\n", m.c_str());
  std::exit(1);
}

std::vector<double> numbers(const std::string& s) {
  std::string t = s;
  for (char& c : t)
    if (c == ',') c = ' ';
  std::istringstream in(t);
  std::vector<double> v;
  double x;
  while (in >> x) v.push_back(x);
  return v;
}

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

}  // namespace

int main(int argc, char** argv) {
  std::string mesh_path, key = "curvature", out, levels_arg = "0.05,0.15,0.4,1", view_arg;
  std::vector<Vec3> roi;
  int size = 360;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) fail(a + " needs a value");
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      std::printf("usage: lod_strip MESH --key curvature|roi [--roi x,y,z ...] [--levels L1,L2,..] [--size PX] "
                  "[--view x,y,z] -o OUT.png\n");
      return 0;
    }
    if (a == "--key") key = next();
    else if (a == "--levels") levels_arg = next();
    else if (a == "--size") size = std::atoi(next().c_str());
    else if (a == "--view") view_arg = next();
    else if (a == "-o") out = next();
    else if (a == "--roi") {
      while (i + 1 < argc && (argv[i + 1][0] != '-' || std::isdigit(static_cast<unsigned char>(argv[i + 1][1])) ||
                              argv[i + 1][1] == '.')) {
        const auto v = numbers(argv[++i]);
        if (v.size() != 3) fail("--roi wants x,y,z");
        roi.push_back({v[0], v[1], v[2]});
      }
    } else if (mesh_path.empty()) mesh_path = a;
    else fail("unexpected argument " + a);
  }
  if (mesh_path.empty() || out.empty()) fail("usage: lod_strip MESH --key curvature|roi -o OUT.png");
  if (key != "curvature" && key != "roi") fail("--key must be curvature or roi");
  const std::vector<double> levels = numbers(levels_arg);

  auto scene = load_source(mesh_path);
  if (!scene) fail(scene.error().message);
  if (key == "roi" && roi.empty()) fail("--key roi needs --roi x,y,z");
  SourcePrimitive& prim = scene->primitives[0];
  PrimitiveBakeOptions opt;
  if (key == "roi") opt.roi = roi;
  auto baked = bake_primitive(prim, opt);
  if (!baked) fail(mesh_path + ": " + baked.error().message);
  const Mesh mesh = welded_mesh(prim);
  const LodKeys keys = key == "curvature" ? baked->lod_curvature : baked->lod_roi;

  // Camera: bounding box, looking from --view direction (default +z).
  glm::vec3 lo(1e30f), hi(-1e30f);
  for (const Tri& t : mesh.triangles)
    for (auto v : t) {
      const glm::vec3 p(mesh.positions[v].x, mesh.positions[v].y, mesh.positions[v].z);
      lo = glm::min(lo, p), hi = glm::max(hi, p);
    }
  const glm::vec3 center = (lo + hi) * 0.5f;
  const float radius = glm::length(hi - lo) * 0.5f;
  glm::vec3 dir(0, 0, 1);
  if (!view_arg.empty()) {
    const auto v = numbers(view_arg);
    if (v.size() != 3) fail("--view wants x,y,z");
    dir = glm::normalize(glm::vec3(float(v[0]), float(v[1]), float(v[2])));
  }
  const float fov = glm::radians(35.0f);
  const float dist = radius / std::sin(fov / 2) * 1.02f;
  const glm::vec3 eye = center + dir * dist;
  const glm::vec3 up = std::abs(dir.y) > 0.9f ? glm::vec3(0, 0, 1) : glm::vec3(0, 1, 0);

  // Vertices with smooth normals of the full mesh; the chart id carries the key color.
  const auto ramp = ramp_ids(9);
  std::vector<engine::MeshVertex> verts(mesh.positions.size());
  std::vector<glm::vec3> normals(mesh.positions.size(), glm::vec3(0));
  for (const Tri& t : mesh.triangles) {
    const glm::vec3 a(mesh.positions[t[0]].x, mesh.positions[t[0]].y, mesh.positions[t[0]].z);
    const glm::vec3 b(mesh.positions[t[1]].x, mesh.positions[t[1]].y, mesh.positions[t[1]].z);
    const glm::vec3 c(mesh.positions[t[2]].x, mesh.positions[t[2]].y, mesh.positions[t[2]].z);
    const glm::vec3 n = glm::cross(b - a, c - a);
    for (auto v : t) normals[v] += n;
  }
  for (std::size_t v = 0; v < verts.size(); ++v) {
    const glm::vec3 p(mesh.positions[v].x, mesh.positions[v].y, mesh.positions[v].z);
    verts[v].position = verts[v].target = p;
    const float l = glm::length(normals[v]);
    verts[v].normal = verts[v].target_normal = l > 0 ? normals[v] / l : glm::vec3(0, 0, 1);
    const float k = v < keys.size() ? keys[v] : 0.0f;
    verts[v].chart = ramp[std::size_t(std::clamp(int(k * float(ramp.size())), 0, int(ramp.size()) - 1))];
  }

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
  strip.width = w * uint32_t(levels.size() + 1);
  strip.height = h;
  strip.rgba.assign(std::size_t(strip.width) * h * 4, 0);
  engine::DrawParams p;
  p.view_proj = engine::view_projection(eye, center, up, fov, 1.0f, dist * 0.05f, dist * 4.0f);
  p.light_dir = glm::normalize(-dir + glm::vec3(0.3f, -0.4f, 0.0f));
  p.clear_color = {1.0f, 1.0f, 1.0f, 1.0f};

  ChartRebuilder rebuilder(*baked);
  std::printf("%s, %s keys: %zu vertices, %zu triangles, %zu charts\n", mesh_path.c_str(), key.c_str(),
              kept_count(*baked, std::vector<std::uint8_t>(mesh.positions.size(), 1)), mesh.triangles.size(),
              baked->charts.size());
  for (std::size_t panel = 0; panel <= levels.size(); ++panel) {
    std::vector<uint32_t> idx;
    if (panel == 0) {
      for (const Tri& t : mesh.triangles) idx.insert(idx.end(), {t[0], t[1], t[2]});
      p.chart_colors = true, p.wireframe = false;
    } else {
      const float level = float(levels[panel - 1]);
      const auto kept = kept_vertices(*baked, keys, level);
      const auto& tris = rebuilder.rebuild(kept);
      for (const Tri& t : tris) idx.insert(idx.end(), {t[0], t[1], t[2]});
      p.chart_colors = false, p.wireframe = true;
      std::printf("  L = %.3g: %zu vertices, %zu triangles\n", double(level), kept_count(*baked, kept), tris.size());
    }
    auto gpu = engine::upload_mesh(**dev, verts, idx);
    if (!gpu) fail(gpu.error().message);
    auto drawn = (*ren)->draw_indexed(*target, *gpu, p);
    if (!drawn) fail(drawn.error().message);
    auto img = (*ren)->read_back(*target);
    if (!img) fail(img.error().message);
    for (uint32_t y = 0; y < h; ++y)
      std::memcpy(&strip.rgba[(std::size_t(y) * strip.width + panel * w) * 4], &img->rgba[std::size_t(y) * w * 4],
                  std::size_t(w) * 4);
    auto waited = (*dev)->wait_idle();
    (void)waited;
  }
  // A thin grey separator between panels.
  for (std::size_t panel = 1; panel <= levels.size(); ++panel)
    for (uint32_t y = 0; y < h; ++y) {
      uint8_t* px = &strip.rgba[(std::size_t(y) * strip.width + panel * w) * 4];
      px[0] = px[1] = px[2] = 180, px[3] = 255;
    }
  if (auto s = engine::write_png(strip, out); !s) fail(s.error().message);
  std::printf("wrote %s (%ux%u)\n", out.c_str(), strip.width, strip.height);
  return 0;
}

// scene_bench: what LOD buys in a scene (issue 27) — the same scene and
// camera path drawn three ways on the headless device (lavapipe):
//   full   every placement at full detail;
//   rt     screen-space RT LOD at pixel error P through the engine's
//          RtLodCache (engine/rt/rt_lod_cache.h): one cache per asset
//          primitive, index lists rebuilt per error bucket on the
//          RebuildScheduler and shared by every placement in the bucket;
//   chain  a meshopt LOD chain per asset primitive (6 levels: full, then
//          meshopt_simplify to r, r^2 ... r^5 of the triangles, --chain-ratio
//          r, default 0.5), each level with its result error times
//          meshopt_simplifyScale, the coarsest level whose error projects at
//          or below P pixels chosen per placement per frame.
// Both LOD modes project with the same rule: distance from the eye to the
// placement's bounding sphere (at least 0.5 m), the placement's scale.
// Per mode and P: triangles drawn per frame (mean, p95), frame time (mean,
// p95: record, submit and wait of the draw, read back included), CPU ms per
// frame spent on LOD (rt: the render thread's cache calls plus the build
// jobs' time over the frames; chain: the selection), index memory (rt: the
// most the caches' buckets held at once; chain: every level), popping
// (fraction of pixels that change by more than 8/255 in a channel between
// consecutive frames; full's is the motion's own) and accuracy (mean absolute
// channel difference from the full-detail frame at the same camera, 1/255).
//
// The scene: --scene SCENE.json (the walkthrough's scene format,
// samples/walkthrough/scene.h: objects with asset, position, radius, yaw,
// squash_y; the camera path's eye/look keyframes; morph objects are left
// out), every primitive of each asset placed by its nodes and drawn with its
// material (base colour and texture). samples/walkthrough/make_scene.py
// writes the game-scale scene of issue 27. Or ASSET.gltf...: --instances N
// placements (round robin) over a --ground M metre square, radius 1-4 m,
// random yaw (fixed seed), a straight path at 2 m height across it
// (--path-length L: its first L metres only, a slow camera). --path-part
// A,B runs the part of either path between the fractions A and B of its
// keyframe parameter (a slow camera over part of the scene file's path).
//
//   --pictures DIR: PNGs of the middle of the frames at 1/3 and 2/3 of the
//   path, full | rt | chain, the LOD modes' x8 difference from full below;
//   --per-frame F.csv: triangles, frame ms and LOD ms per mode, P and frame
//   (tests/benchmarks/plot_scene.py F.csv OUT.png plots them).
#include <meshoptimizer.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

#include "bench_mesh.h"
#include "camera.h"
#include "engine/gpu/context.h"
#include "engine/gpu/device.h"
#include "engine/render/materials.h"
#include "engine/render/mesh.h"
#include "engine/render/renderer.h"
#include "engine/rt/rt_lod_cache.h"
#include "engine/rt/rt_mesh_instance.h"
#include "placement.h"
#include "rt_mesh/asset/gltf.h"
#include "rt_mesh/runtime/vertex_data.h"
#include "scene.h"

using namespace rtm::engine;
using Clock = std::chrono::steady_clock;

namespace {

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

[[noreturn]] void die(const std::string& m) {
  std::fprintf(stderr, "scene_bench: %s\n", m.c_str());
  std::exit(1);
}

template <class T>
T check(rtm::Result<T> r, const std::string& what) {
  if (!r) die(what + ": " + r.error().message);
  return std::move(r).value();
}

/// One primitive of an asset as its node places it: one vertex buffer for
/// full detail and every chain level.
struct Part {
  rtm::AssetPrimitive prim;
  glm::mat4 node{1.0f};
  float node_scale = 1.0f;  // the node's largest axis scale
  Buffer vertices;
  std::vector<Buffer> chain;  // level 0 = full detail
  std::vector<std::uint32_t> chain_count;
  std::vector<float> chain_error;  // model units
  std::size_t chain_index_bytes = 0;
  const Material* material = nullptr;
  bool flat = false;
};

struct Asset {
  std::string file;
  std::vector<Part> parts;
  std::vector<std::unique_ptr<Material>> materials;
  glm::dvec3 center{0.0};
  double radius = 1;
};

struct Placement {
  std::size_t asset = 0;
  glm::mat4 model{1.0f};   // world from the asset's node space
  glm::vec3 center{0.0f};  // world
  float radius = 1.0f, scale = 1.0f;
  double distance_to(const glm::vec3& eye) const {
    return std::max(0.5, double(glm::length(center - eye)) - double(radius));
  }
};

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0 : s / double(v.size());
}
double p95(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, std::size_t(0.95 * double(v.size())))];
}

/// Fraction of pixels whose largest channel difference exceeds 8/255, and the
/// mean absolute channel difference (in 1/255).
std::pair<double, double> compare(const CpuImage& a, const CpuImage& b) {
  std::size_t changed = 0;
  double sum = 0;
  const std::size_t n = std::size_t(a.width) * a.height;
  for (std::size_t i = 0; i < n; ++i) {
    int worst = 0;
    for (int c = 0; c < 3; ++c) {
      const int d = std::abs(int(a.rgba[4 * i + c]) - int(b.rgba[4 * i + c]));
      worst = std::max(worst, d);
      sum += d;
    }
    changed += worst > 8;
  }
  return {double(changed) / double(n), sum / double(3 * n)};
}

Buffer upload(Device& device, const void* data, std::size_t bytes, VkBufferUsageFlags usage, const char* what) {
  return check(device.create_buffer({std::max<std::size_t>(bytes, 16), usage, MemoryUsage::upload, data}), what);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> paths;
  std::string scene_file, asset_dir;
  int instances = 500, frames = 90;
  uint32_t width = 1920, height = 1080;
  double ground = 1000, chain_ratio = 0.5, path_length = 0, bucket_octaves = 0.5;
  double path_from = 0, path_to = 1;  // --path-part: the part of the camera path run
  double index_budget = RtLodCacheCreateInfo{}.index_budget;
  int evict_frames = 30;
  std::vector<double> pixel_errors = {0.5, 1, 2};
  bool json = false;
  std::string pictures, per_frame, modes = "full,rt,chain";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--instances" && i + 1 < argc) instances = std::atoi(argv[++i]);
    else if (a == "--scene" && i + 1 < argc) scene_file = argv[++i];
    else if (a == "--asset-dir" && i + 1 < argc) asset_dir = argv[++i];
    else if (a == "--frames" && i + 1 < argc) frames = std::atoi(argv[++i]);
    else if (a == "--size" && i + 1 < argc) std::sscanf(argv[++i], "%ux%u", &width, &height);
    else if (a == "--ground" && i + 1 < argc) ground = std::atof(argv[++i]);
    else if (a == "--chain-ratio" && i + 1 < argc) chain_ratio = std::atof(argv[++i]);
    else if (a == "--path-length" && i + 1 < argc) path_length = std::atof(argv[++i]);
    else if (a == "--path-part" && i + 1 < argc) std::sscanf(argv[++i], "%lf,%lf", &path_from, &path_to);
    else if (a == "--pixel-errors" && i + 1 < argc) pixel_errors = bench::parse_list(argv[++i]);
    else if (a == "--json") json = true;
    else if (a == "--pictures" && i + 1 < argc) pictures = argv[++i];
    else if (a == "--bucket-octaves" && i + 1 < argc) bucket_octaves = std::atof(argv[++i]);
    else if (a == "--evict-frames" && i + 1 < argc) evict_frames = std::atoi(argv[++i]);
    else if (a == "--per-frame" && i + 1 < argc) per_frame = argv[++i];
    else if (a == "--modes" && i + 1 < argc) modes = argv[++i];
    else if (a == "--index-budget" && i + 1 < argc) index_budget = std::atof(argv[++i]);
    else if (!a.empty() && a[0] == '-') die("unknown option " + a);
    else paths.push_back(a);
  }
  if ((paths.empty() == scene_file.empty()) || instances < 1 || frames < 2 || width < 16 || height < 16 ||
      !(chain_ratio > 0 && chain_ratio < 1))
    die("usage: scene_bench (--scene SCENE.json [--asset-dir DIR] | ASSET.gltf... [--instances N] [--ground M] "
        "[--path-length L]) [--path-part A,B] [--frames F] [--size WxH] [--pixel-errors 0.5,1,2] [--chain-ratio R] "
        "[--bucket-octaves B] [--evict-frames E] [--index-budget X] [--modes full,rt,chain] [--pictures DIR] [--per-frame F.csv] [--json]");
  if (!(bucket_octaves > 0)) die("--bucket-octaves must be > 0");
  if (!(path_from >= 0 && path_from < path_to && path_to <= 1)) die("--path-part A,B: 0 <= A < B <= 1");
  auto runs = [&](const char* m) { return ("," + modes + ",").find("," + std::string(m) + ",") != std::string::npos; };
  if (!runs("full") && !runs("rt") && !runs("chain")) die("--modes: a comma list of full, rt, chain");
  if (evict_frames < 1) die("--evict-frames must be >= 1");

  // What is placed where: the scene file's objects, or random placements.
  std::vector<walkthrough::ObjectSpec> objects;
  std::vector<glm::vec3> eye_keys, look_keys;
  float fov = glm::radians(50.0f);
  if (!scene_file.empty()) {
    try {
      walkthrough::SceneSpec spec = walkthrough::load_scene(scene_file, asset_dir);
      fov = glm::radians(spec.fov_degrees);
      eye_keys = spec.eye, look_keys = spec.look;
      for (walkthrough::ObjectSpec& o : spec.objects) objects.push_back(std::move(o));
    } catch (const walkthrough::Failure& f) {
      die(f.message);
    }
    if (eye_keys.size() < 2) die(scene_file + ": camera.path needs at least 2 keyframes");
  }

  auto ctx = check(Context::create({}), "context");
  auto dev = check(Device::create(*ctx), "device");
  Device& device = *dev;
  auto renderer = check(Renderer::create(device), "renderer");
  auto target = check(renderer->create_target(width, height), "target");
  rtm::RebuildScheduler scheduler;

  // Assets (one per distinct file), their parts and chains.
  std::vector<Asset> assets;
  std::map<std::string, std::size_t> asset_of;
  std::size_t skipped_morphs = 0;
  auto load = [&](const std::string& file) -> std::size_t {
    if (auto it = asset_of.find(file); it != asset_of.end()) return it->second;
    rtm::Asset a = check(rtm::load_asset(file), file);
    if (a.primitives.empty()) die(file + ": no primitive");
    Asset& as = assets.emplace_back();
    as.file = file;
    walkthrough::asset_bounds(a, as.center, as.radius);
    as.materials = check(create_scene_materials(*renderer, a.graph, file,
                                                [&](const std::string& w) { std::fprintf(stderr, "scene_bench: %s\n", w.c_str()); }),
                         file + ": materials");
    std::size_t tris = 0, chain_tris = 0;
    for (const walkthrough::NodePlacement& np : walkthrough::node_placements(a)) {
      const rtm::AssetPrimitive& prim = a.primitives[np.primitive];
      if (prim.morph) {
        ++skipped_morphs;
        continue;
      }
      Part& pt = as.parts.emplace_back();
      pt.prim = prim;
      pt.node = glm::mat4(np.world);
      pt.node_scale = float(std::max({glm::length(glm::dvec3(np.world[0])), glm::length(glm::dvec3(np.world[1])),
                                      glm::length(glm::dvec3(np.world[2]))}));
      const int mat = pt.prim.source.material;
      pt.material = mat >= 0 && std::size_t(mat) < as.materials.size() ? as.materials[std::size_t(mat)].get() : nullptr;
      pt.flat = rtm::draws_flat_normals(pt.prim);
      const std::vector<MeshVertex> verts = rt_mesh_vertices(pt.prim);
      pt.vertices = upload(device, verts.data(), verts.size() * sizeof(MeshVertex), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT,
                           "vertices");
      std::vector<float> pos;
      pos.reserve(3 * verts.size());
      for (const MeshVertex& v : verts) pos.insert(pos.end(), {v.position.x, v.position.y, v.position.z});
      std::vector<std::uint32_t> full, welded;
      for (const rtm::Tri& t : pt.prim.source.mesh.triangles) full.insert(full.end(), {t[0], t[1], t[2]});
      // The chain simplifies the attribute-welded triangles (same position,
      // uv, normal, colour: one vertex), as an engine's import would: an
      // unindexed primitive (the Fox) would not simplify at all.
      const std::vector<std::uint32_t> weld = rtm::attribute_weld(pt.prim.source);
      for (std::uint32_t v : full) welded.push_back(v < weld.size() ? weld[v] : v);
      const float scale = meshopt_simplifyScale(pos.data(), verts.size(), 12);
      for (int level = 0; level < 6; ++level) {
        std::vector<std::uint32_t> idx = level == 0 ? full : welded;
        float err = 0;
        if (level > 0) {
          const std::size_t want =
              std::max<std::size_t>(3, std::size_t(double(full.size() / 3) * std::pow(chain_ratio, level)) * 3);
          idx.resize(meshopt_simplify(idx.data(), welded.data(), welded.size(), pos.data(), verts.size(), 12, want, 1.0f,
                                      0, &err));
        }
        pt.chain.push_back(upload(device, idx.data(), idx.size() * 4, VK_BUFFER_USAGE_INDEX_BUFFER_BIT, "chain"));
        pt.chain_count.push_back(std::uint32_t(idx.size()));
        pt.chain_error.push_back(err * scale);
        pt.chain_index_bytes += idx.size() * sizeof(std::uint32_t);
      }
      tris += full.size() / 3, chain_tris += pt.chain_count.back() / 3;
    }
    if (as.parts.empty()) die(file + ": no LOD primitive (morph assets are left out)");
    std::fprintf(stderr, "scene_bench: %s: %zu primitives, %zu triangles, chain down to %zu\n", file.c_str(),
                 as.parts.size(), tris, chain_tris);
    asset_of.emplace(file, assets.size() - 1);
    return assets.size() - 1;
  };

  std::vector<Placement> scene;
  auto place = [&](std::size_t a, const walkthrough::ObjectSpec& o) {
    const Asset& as = assets[a];
    Placement& pl = scene.emplace_back();
    pl.asset = a;
    pl.scale = float(double(o.radius) / std::max(as.radius, 1e-12));
    pl.radius = o.radius, pl.center = o.position;
    // The walkthrough's placement (placement.h): recentred, scaled, squashed, turned, moved.
    glm::mat4 m = glm::translate(glm::mat4(1.0f), o.position);
    m = glm::rotate(m, glm::radians(o.yaw_degrees), glm::vec3(0, 1, 0));
    m = glm::scale(m, glm::vec3(1.0f, o.squash_y, 1.0f));
    m = glm::scale(m, glm::vec3(pl.scale));
    pl.model = glm::translate(m, -glm::vec3(as.center));
  };
  if (!scene_file.empty()) {
    for (const walkthrough::ObjectSpec& o : objects) {
      const std::string file = o.asset.string();
      const std::size_t a = load(file);
      place(a, o);
    }
  } else {
    for (const std::string& p : paths) load(p);
    std::mt19937 rng(27);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (int i = 0; i < instances; ++i) {
      walkthrough::ObjectSpec o;
      o.radius = 1.0f + 3.0f * u(rng);
      o.position = glm::vec3(float(ground) * u(rng), o.radius, float(ground) * u(rng));
      o.yaw_degrees = 360.0f * u(rng);
      place(std::size_t(i) % assets.size(), o);
    }
    // From (0.05, 0.05) of the ground towards (0.95, 0.65), at 2 m, looking ahead.
    const glm::vec3 from(float(ground) * 0.05f, 2.0f, float(ground) * 0.05f);
    const glm::vec3 to(float(ground) * 0.95f, 2.0f, float(ground) * 0.65f);
    const float full = glm::length(to - from);
    const float used = path_length > 0 ? std::min(float(path_length), full) : full;
    const glm::vec3 end = from + (to - from) * (used / full), ahead = glm::normalize(to - from);
    eye_keys = {from, end};
    look_keys = {from + ahead, end + ahead};
  }
  std::size_t parts = 0;
  for (const Placement& pl : scene) parts += assets[pl.asset].parts.size();
  std::fprintf(stderr, "scene_bench: %zu placements (%zu draws) of %zu assets, %d frames at %ux%u%s\n", scene.size(),
               parts, assets.size(), frames, width, height,
               skipped_morphs ? " (morph primitives left out)" : "");
  // Two keyframes: a straight line (the spline through two keys is one).
  auto u_at = [&](int f) { return float(path_from + (path_to - path_from) * double(f) / double(frames - 1)); };
  auto eye_at = [&](int f) { return walkthrough::spline(eye_keys, u_at(f)); };
  auto params_at = [&](int f) {
    const glm::vec3 eye = eye_at(f);
    glm::vec3 look = look_keys.size() == eye_keys.size() ? walkthrough::spline(look_keys, u_at(f))
                                                         : eye + glm::vec3(1, 0, 0);
    if (glm::length(look - eye) < 1e-6f) look = eye + glm::vec3(1, 0, 0);
    DrawParams p;
    p.view_proj = view_projection(eye, look, {0, 1, 0}, fov, float(width) / float(height), 0.5f, 4000.0f);
    return p;
  };
  double path_metres = 0;
  for (int f = 1; f < frames; ++f) path_metres += double(glm::length(eye_at(f) - eye_at(f - 1)));
  std::fprintf(stderr, "scene_bench: camera path %.1f m (%.2f m a frame)\n", path_metres, path_metres / (frames - 1));

  struct Row {
    std::string mode;
    double pixel_error = 0;
    std::vector<double> tris, frame_ms, lod_ms, popping, accuracy;
    std::size_t index_bytes = 0;
    std::uint64_t builds = 0, evictions = 0, buckets = 0;
  };
  std::vector<Row> rows;
  std::vector<CpuImage> full_frames;  // every full-detail frame, for the other modes' accuracy
  const int picture_frames[2] = {frames / 3, (2 * frames) / 3};
  std::map<std::string, CpuImage> shots;  // "f<frame> <mode> <P>"
  auto shot_key = [](int f, const std::string& mode, double P) {
    char b[96];
    std::snprintf(b, sizeof b, "f%d %s %.2f", f, mode.c_str(), P);
    return std::string(b);
  };
  auto draw_part = [](const Part& pt, const Placement& pl, std::size_t level) {
    MeshDraw d{};
    d.vertices = pt.vertices.vk(), d.indices = pt.chain[level].vk(), d.index_count = pt.chain_count[level];
    d.model = pl.model * pt.node, d.material = pt.material, d.flat_normals = pt.flat;
    return d;
  };
  // One measured frame of a mode (its clock started at t0): draw, read back,
  // and the row's per-frame figures; full's frames are kept for the others.
  auto record = [&](Row& r, int f, const std::vector<MeshDraw>& draws, double tris, Clock::time_point t0,
                    CpuImage& prev) {
    check(renderer->draw(target, draws, params_at(f)), "draw");
    CpuImage img = check(renderer->read_back(target), "read back");
    r.frame_ms.push_back(ms_since(t0));
    r.tris.push_back(tris);
    if (f > 0) r.popping.push_back(compare(prev, img).first);
    const bool full = r.mode == "full";
    if (full || std::size_t(f) < full_frames.size())  // without full (--modes): no accuracy
      r.accuracy.push_back(full ? 0.0 : compare(full_frames[std::size_t(f)], img).second);
    if (full) full_frames.push_back(img);
    if (!pictures.empty() && (f == picture_frames[0] || f == picture_frames[1])) shots[shot_key(f, r.mode, r.pixel_error)] = img;
    prev = std::move(img);
  };
  if (runs("full")) {
    Row r{"full", 0, {}, {}, {}, {}, {}, 0};
    for (const Asset& as : assets)
      for (const Part& pt : as.parts) r.index_bytes += std::size_t(pt.chain_count[0]) * 4;
    CpuImage prev;
    for (int f = 0; f < frames; ++f) {
      const auto t0 = Clock::now();
      std::vector<MeshDraw> draws;
      double tris = 0;
      for (const Placement& pl : scene)
        for (const Part& pt : assets[pl.asset].parts) draws.push_back(draw_part(pt, pl, 0)), tris += pt.chain_count[0] / 3;
      r.lod_ms.push_back(0);
      record(r, f, draws, tris, t0, prev);
    }
    rows.push_back(std::move(r));
  }
  for (double P : pixel_errors) {
    // rt: one RtLodCache per part, made for this P's row (its builds and
    // memory are the row's).
    if (runs("rt")) {
      Row r{"rt", P, {}, {}, {}, {}, {}, 0};
      std::vector<std::vector<std::unique_ptr<RtLodCache>>> caches(assets.size());
      RtLodCacheCreateInfo info;
      info.scheduler = &scheduler, info.bucket_octaves = bucket_octaves, info.evict_frames = std::uint32_t(evict_frames);
      info.index_budget = index_budget;
      for (std::size_t a = 0; a < assets.size(); ++a)
        for (const Part& pt : assets[a].parts) {
          caches[a].push_back(check(RtLodCache::create(device, pt.prim, info), assets[a].file + ": RtLodCache"));
          caches[a].back()->set_material(pt.material);
        }
      auto error_of = [&](const Placement& pl, const Part& pt, const glm::vec3& eye) {
        return RtLodCache::screen_error(pl.distance_to(eye), float(P), fov, float(height), double(pl.scale * pt.node_scale));
      };
      // Start from this P's first frame built everywhere.
      {
        std::vector<std::vector<std::vector<double>>> first(assets.size());
        for (std::size_t a = 0; a < assets.size(); ++a) first[a].resize(assets[a].parts.size());
        for (const Placement& pl : scene)
          for (std::size_t k = 0; k < assets[pl.asset].parts.size(); ++k)
            first[pl.asset][k].push_back(error_of(pl, assets[pl.asset].parts[k], eye_at(0)));
        for (std::size_t a = 0; a < assets.size(); ++a)
          for (std::size_t k = 0; k < caches[a].size(); ++k)
            if (rtm::Status st = caches[a][k]->prepare(first[a][k], std::chrono::seconds(20)); !st) die(st.error().message);
      }
      double build_start = 0;
      std::uint64_t builds_start = 0, evictions_start = 0;
      for (const auto& v : caches)
        for (const auto& c : v) {
          const RtLodCacheStats st = c->stats();
          build_start += st.build_seconds, builds_start += st.builds, evictions_start += st.evictions;
        }
      std::size_t held_peak = 0;
      CpuImage prev;
      for (int f = 0; f < frames; ++f) {
        const glm::vec3 eye = eye_at(f);
        const auto ts = Clock::now();
        for (auto& v : caches)
          for (auto& c : v)
            if (!c->update()) die("RtLodCache::update");
        std::vector<MeshDraw> draws;
        double tris = 0;
        for (const Placement& pl : scene)
          for (std::size_t k = 0; k < assets[pl.asset].parts.size(); ++k) {
            const Part& pt = assets[pl.asset].parts[k];
            MeshDraw d = caches[pl.asset][k]->draw(error_of(pl, pt, eye), pl.model * pt.node);
            tris += d.index_count / 3;
            draws.push_back(d);
          }
        r.lod_ms.push_back(ms_since(ts));
        const auto t0 = Clock::now();
        record(r, f, draws, tris, t0, prev);
        std::size_t held = 0;
        for (const auto& v : caches)
          for (const auto& c : v) held += c->stats().index_bytes;
        held_peak = std::max(held_peak, held);
      }
      double build_end = 0;
      for (std::size_t a = 0; a < assets.size(); ++a) {
        double asset_seconds = 0;
        std::uint64_t asset_builds = 0;
        std::size_t asset_peak = 0;
        for (const auto& c : caches[a]) {
          const RtLodCacheStats st = c->stats();
          build_end += st.build_seconds, r.builds += st.builds, r.evictions += st.evictions, r.buckets += st.buckets;
          asset_seconds += st.build_seconds, asset_builds += st.builds, asset_peak += st.index_bytes_peak;
        }
        std::fprintf(stderr, "scene_bench: rt at P %.2f: %s: %llu builds, %.3f s, index peak %.2f MB\n", P,
                     assets[a].file.c_str(), (unsigned long long)asset_builds, asset_seconds, double(asset_peak) / 1e6);
      }
      r.builds -= builds_start, r.evictions -= evictions_start, r.index_bytes = held_peak;
      // LOD CPU per frame: the render thread's cache calls plus the jobs' builds.
      const double per_frame_jobs = 1000.0 * (build_end - build_start) / frames;
      for (double& x : r.lod_ms) x += per_frame_jobs;
      std::fprintf(stderr, "scene_bench: rt at P %.2f: %llu bucket builds, %llu evictions, %llu buckets at the end, "
                   "index bytes peak %zu, builds %.2f ms a frame\n", P, (unsigned long long)r.builds,
                   (unsigned long long)r.evictions, (unsigned long long)r.buckets, held_peak, per_frame_jobs);
      if (!device.wait_idle().ok()) die("wait_idle");
      rows.push_back(std::move(r));
    }
    if (runs("chain")) {
      Row r{"chain", P, {}, {}, {}, {}, {}, 0};
      for (const Asset& as : assets)
        for (const Part& pt : as.parts) r.index_bytes += pt.chain_index_bytes;
      CpuImage prev;
      for (int f = 0; f < frames; ++f) {
        const glm::vec3 eye = eye_at(f);
        const auto ts = Clock::now();
        std::vector<MeshDraw> draws;
        double tris = 0;
        for (const Placement& pl : scene) {
          const double d = pl.distance_to(eye);
          for (const Part& pt : assets[pl.asset].parts) {
            // The same rule as rt: the coarsest level whose error is within the screen-space error.
            const double allowed = RtLodCache::screen_error(d, float(P), fov, float(height), double(pl.scale * pt.node_scale));
            std::size_t level = 0;
            for (std::size_t k = 1; k < pt.chain.size(); ++k)
              if (double(pt.chain_error[k]) <= allowed) level = k;
            draws.push_back(draw_part(pt, pl, level));
            tris += pt.chain_count[level] / 3;
          }
        }
        r.lod_ms.push_back(ms_since(ts));
        const auto t0 = Clock::now();
        record(r, f, draws, tris, t0, prev);
      }
      rows.push_back(std::move(r));
    }
  }
  if (!device.wait_idle().ok()) die("wait_idle");

  nlohmann::json out = nlohmann::json::array();
  if (!json)
    std::printf("%-6s %5s | %10s %10s | %9s %9s | %8s | %12s | %8s %8s | %8s\n", "mode", "P", "tris mean", "tris p95",
                "frame ms", "p95", "lod ms", "index bytes", "pop mean", "pop max", "accuracy");
  for (const Row& r : rows) {
    const double pop_max = r.popping.empty() ? 0 : *std::max_element(r.popping.begin(), r.popping.end());
    if (json) {
      out.push_back({{"mode", r.mode}, {"pixel_error", r.pixel_error}, {"triangles_mean", mean(r.tris)},
                     {"triangles_p95", p95(r.tris)}, {"frame_ms_mean", mean(r.frame_ms)}, {"frame_ms_p95", p95(r.frame_ms)},
                     {"lod_cpu_ms_mean", mean(r.lod_ms)}, {"index_bytes", r.index_bytes},
                     {"popping_mean", mean(r.popping)}, {"popping_max", pop_max}, {"accuracy_mean", mean(r.accuracy)},
                     {"bucket_builds", r.builds}, {"evictions", r.evictions}, {"buckets_at_end", r.buckets}});
    } else {
      std::printf("%-6s %5.2f | %10.0f %10.0f | %9.1f %9.1f | %8.2f | %12zu | %8.4f %8.4f | %8.3f\n", r.mode.c_str(),
                  r.pixel_error, mean(r.tris), p95(r.tris), mean(r.frame_ms), p95(r.frame_ms), mean(r.lod_ms),
                  r.index_bytes, mean(r.popping), pop_max, mean(r.accuracy));
    }
  }
  if (!per_frame.empty()) {  // mode, P, frame, triangles, frame ms, LOD ms
    std::FILE* csv = std::fopen(per_frame.c_str(), "w");
    if (!csv) die(per_frame + ": cannot write");
    std::fprintf(csv, "mode,pixel_error,frame,triangles,frame_ms,lod_ms\n");
    for (const Row& r : rows)
      for (std::size_t f = 0; f < r.tris.size(); ++f)
        std::fprintf(csv, "%s,%.2f,%zu,%.0f,%.3f,%.3f\n", r.mode.c_str(), r.pixel_error, f, r.tris[f], r.frame_ms[f],
                     r.lod_ms[f]);
    std::fclose(csv);
  }
  if (!pictures.empty()) {
    // Per picture frame and P: the middle of the frame (half its width and
    // height, at full resolution: where the path's near objects stand) for
    // full | rt | chain, and below each LOD mode its difference from full, times 8.
    for (int f : picture_frames)
      for (double P : pixel_errors) {
        const char* modes[] = {"full", "rt", "chain"};
        constexpr int kModes = 3;
        const uint32_t w = width / 2, h = height / 2, x0 = width / 4, y0 = height / 4, gap = 4;
        CpuImage img;
        img.width = kModes * w + (kModes - 1) * gap, img.height = 2 * h + gap;
        img.rgba.assign(std::size_t(img.width) * img.height * 4, 255);
        for (uint32_t y = h + gap; y < img.height; ++y)  // under full: no difference, black like the others'
          for (uint32_t x = 0; x < w; ++x) std::fill_n(&img.rgba[(std::size_t(y) * img.width + x) * 4], 3, uint8_t(0));
        const auto full_it = shots.find(shot_key(f, "full", 0.0));
        for (int m = 0; m < kModes; ++m) {
          const auto it = shots.find(shot_key(f, modes[m], m == 0 ? 0.0 : P));
          if (it == shots.end()) continue;
          const CpuImage& src = it->second;
          for (uint32_t y = 0; y < h; ++y)
            for (uint32_t x = 0; x < w; ++x) {
              const std::size_t si = (std::size_t(y0 + y) * src.width + x0 + x) * 4;
              const std::size_t top = (std::size_t(y) * img.width + m * (w + gap) + x) * 4;
              const std::size_t bottom = (std::size_t(y + h + gap) * img.width + m * (w + gap) + x) * 4;
              for (int c = 0; c < 4; ++c) {
                img.rgba[top + c] = src.rgba[si + c];
                if (m > 0 && full_it != shots.end())
                  img.rgba[bottom + c] =
                      c == 3 ? 255 : uint8_t(std::min(255, 8 * std::abs(int(src.rgba[si + c]) - int(full_it->second.rgba[si + c]))));
              }
            }
        }
        char name[64];
        std::snprintf(name, sizeof name, "/scene_f%d_p%.1f.png", f, P);
        if (!write_png(img, pictures + name).ok()) die(pictures + name + ": cannot write");
        std::fprintf(stderr, "scene_bench: wrote %s%s (full | rt | chain; below: x8 difference from full)\n",
                     pictures.c_str(), name);
      }
  }
  if (json) std::printf("%s\n", nlohmann::json{{"device", ctx->properties().deviceName}, {"rows", out}}.dump().c_str());
  else std::printf("device: %s; frame ms = draw + read back\n", ctx->properties().deviceName);
  return 0;
}

// scene_bench: what LOD buys in a scene (issue 27) — the same scene and
// camera path drawn three ways on the headless device (lavapipe), through
// samples/walkthrough/lod_scene.h (what the walkthrough's --lod-mode draws):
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
// jobs' CPU time, on every thread they ran on, over the frames; their wall
// clock is reported beside it; chain: the selection), index memory (rt: the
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
#include <nlohmann/json.hpp>

#include "bench_mesh.h"
#include "camera.h"
#include "engine/gpu/context.h"
#include "engine/gpu/device.h"
#include "engine/render/mesh.h"
#include "engine/render/renderer.h"
#include "engine/rt/rt_lod_cache.h"
#include "lod_scene.h"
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

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> paths;
  std::string scene_file, asset_dir;
  int instances = 500, frames = 90;
  uint32_t width = 1920, height = 1080;
  double ground = 1000, chain_ratio = 0.5, path_length = 0, bucket_octaves = 0.5;
  double path_from = 0, path_to = 1;  // --path-part: the part of the camera path run
  double index_budget = RtLodCacheCreateInfo{}.index_budget;
  int evict_frames = int(RtLodCacheCreateInfo{}.evict_frames);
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

  // Assets (one per distinct file), their parts and chains; placements
  // (samples/walkthrough/lod_scene.h, shared with the walkthrough's --lod-mode).
  walkthrough::LodSceneOptions lopt;
  lopt.chain_ratio = chain_ratio;
  lopt.log = [](const std::string& m) { std::fprintf(stderr, "scene_bench: %s\n", m.c_str()); };
  std::unique_ptr<walkthrough::LodScene> lod_scene;
  try {
    lod_scene = std::make_unique<walkthrough::LodScene>(device, *renderer, lopt);
    auto load = [&](const std::string& file) {
      const std::size_t before = lod_scene->assets().size();
      const std::size_t a = lod_scene->add_asset(file);
      if (a == walkthrough::LodScene::kNoLod || lod_scene->assets().size() == before) return a;
      const walkthrough::LodAsset& as = lod_scene->assets()[a];
      std::size_t tris = 0, chain_tris = 0;
      for (const walkthrough::LodPart& pt : as.parts) tris += pt.chain_count[0] / 3, chain_tris += pt.chain_count.back() / 3;
      std::fprintf(stderr, "scene_bench: %s: %zu primitives, %zu triangles, chain down to %zu\n", file.c_str(),
                   as.parts.size(), tris, chain_tris);
      return a;
    };
    if (!scene_file.empty()) {
      for (const walkthrough::ObjectSpec& o : objects)
        if (const std::size_t a = load(o.asset.string()); a != walkthrough::LodScene::kNoLod) lod_scene->place(a, o);
    } else {
      std::vector<std::size_t> ids;
      for (const std::string& p : paths)
        if (const std::size_t a = load(p); a != walkthrough::LodScene::kNoLod) ids.push_back(a);
      if (ids.empty()) die("no LOD asset (morph assets are left out)");
      std::mt19937 rng(27);
      std::uniform_real_distribution<float> u(0.0f, 1.0f);
      for (int i = 0; i < instances; ++i) {
        walkthrough::ObjectSpec o;
        o.radius = 1.0f + 3.0f * u(rng);
        o.position = glm::vec3(float(ground) * u(rng), o.radius, float(ground) * u(rng));
        o.yaw_degrees = 360.0f * u(rng);
        lod_scene->place(ids[std::size_t(i) % ids.size()], o);
      }
    }
  } catch (const walkthrough::Failure& f) {
    die(f.message);
  }
  walkthrough::LodScene& ls = *lod_scene;
  if (scene_file.empty()) {
    // From (0.05, 0.05) of the ground towards (0.95, 0.65), at 2 m, looking ahead.
    const glm::vec3 from(float(ground) * 0.05f, 2.0f, float(ground) * 0.05f);
    const glm::vec3 to(float(ground) * 0.95f, 2.0f, float(ground) * 0.65f);
    const float full = glm::length(to - from);
    const float used = path_length > 0 ? std::min(float(path_length), full) : full;
    const glm::vec3 end = from + (to - from) * (used / full), ahead = glm::normalize(to - from);
    eye_keys = {from, end};
    look_keys = {from + ahead, end + ahead};
  }
  std::fprintf(stderr, "scene_bench: %zu placements (%zu draws) of %zu assets, %d frames at %ux%u\n",
               ls.placements().size(), ls.draw_count(), ls.assets().size(), frames, width, height);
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
    std::uint64_t builds = 0, evictions = 0, buckets = 0, dropped = 0;
    double jobs_wall_ms = 0;  // rt: the build jobs' wall clock a frame (their CPU time is in lod_ms)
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
  using walkthrough::LodMode;
  // Each mode's frames through LodScene::frame (the walkthrough's --lod-mode
  // draws the same); the chain's and full's CPU is the selection.
  auto run_frames = [&](Row& r, LodMode mode, float P) {
    CpuImage prev;
    for (int f = 0; f < frames; ++f) {
      const glm::vec3 eye = eye_at(f);
      const auto ts = Clock::now();
      walkthrough::LodFrame fr;
      try {
        if (mode == LodMode::rt) ls.update();
        fr = ls.frame(mode, P, eye, fov, height);
      } catch (const walkthrough::Failure& e) {
        die(e.message);
      }
      r.lod_ms.push_back(mode == LodMode::full ? 0.0 : ms_since(ts));
      const auto t0 = Clock::now();
      record(r, f, fr.draws, fr.triangles, t0, prev);
      if (mode == LodMode::rt) r.index_bytes = std::max(r.index_bytes, ls.index_bytes(LodMode::rt));
    }
  };
  if (runs("full")) {
    Row r{"full", 0, {}, {}, {}, {}, {}, ls.index_bytes(LodMode::full)};
    run_frames(r, LodMode::full, 0);
    rows.push_back(std::move(r));
  }
  for (double P : pixel_errors) {
    // rt: one RtLodCache per part, made for this P's row (its builds and
    // memory are the row's), starting from its first frame built everywhere.
    if (runs("rt")) {
      Row r{"rt", P, {}, {}, {}, {}, {}, 0};
      RtLodCacheCreateInfo info;
      info.bucket_octaves = bucket_octaves, info.evict_frames = std::uint32_t(evict_frames);
      info.index_budget = index_budget;
      try {
        ls.make_caches(scheduler, info);
        ls.prepare(float(P), eye_at(0), fov, height, std::chrono::seconds(20));
      } catch (const walkthrough::Failure& e) {
        die(e.message);
      }
      auto totals = [&](RtLodCacheStats& t) {
        t = {};
        for (const walkthrough::LodAsset& as : ls.assets())
          for (const walkthrough::LodPart& pt : as.parts) {
            const RtLodCacheStats st = pt.cache->stats();
            t.build_cpu_seconds += st.build_cpu_seconds, t.build_seconds += st.build_seconds, t.builds += st.builds;
            t.evictions += st.evictions, t.dropped += st.dropped, t.buckets += st.buckets;
          }
      };
      RtLodCacheStats before, after;
      totals(before);
      run_frames(r, LodMode::rt, float(P));
      totals(after);
      for (const walkthrough::LodAsset& as : ls.assets()) {
        double cpu = 0;
        std::uint64_t builds = 0;
        std::size_t peak = 0;
        for (const walkthrough::LodPart& pt : as.parts) {
          const RtLodCacheStats st = pt.cache->stats();
          cpu += st.build_cpu_seconds, builds += st.builds, peak += st.index_bytes_peak;
        }
        std::fprintf(stderr, "scene_bench: rt at P %.2f: %s: %llu builds, %.3f CPU s, index peak %.2f MB\n", P,
                     as.file.c_str(), (unsigned long long)builds, cpu, double(peak) / 1e6);
      }
      r.builds = after.builds - before.builds, r.evictions = after.evictions - before.evictions;
      r.dropped = after.dropped - before.dropped, r.buckets = after.buckets;
      r.jobs_wall_ms = 1000.0 * (after.build_seconds - before.build_seconds) / frames;
      // LOD CPU per frame: the render thread's cache calls plus the jobs'
      // builds (their CPU time on every thread they ran on).
      const double per_frame_jobs = 1000.0 * (after.build_cpu_seconds - before.build_cpu_seconds) / frames;
      for (double& x : r.lod_ms) x += per_frame_jobs;
      std::fprintf(stderr, "scene_bench: rt at P %.2f: %llu bucket builds, %llu evictions, %llu buckets at the end, "
                   "index bytes peak %zu, builds %.2f CPU ms a frame (%.2f ms wall), %llu requests dropped\n", P,
                   (unsigned long long)r.builds, (unsigned long long)r.evictions, (unsigned long long)r.buckets,
                   r.index_bytes, per_frame_jobs, r.jobs_wall_ms, (unsigned long long)r.dropped);
      if (!device.wait_idle().ok()) die("wait_idle");
      ls.drop_caches();
      rows.push_back(std::move(r));
    }
    if (runs("chain")) {
      Row r{"chain", P, {}, {}, {}, {}, {}, ls.index_bytes(LodMode::chain)};
      run_frames(r, LodMode::chain, float(P));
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
                     {"bucket_builds", r.builds}, {"evictions", r.evictions}, {"buckets_at_end", r.buckets},
                     {"requests_dropped", r.dropped}, {"lod_jobs_wall_ms_mean", r.jobs_wall_ms}});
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

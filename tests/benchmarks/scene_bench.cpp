// scene_bench: what LOD buys in a scene (issue 27, first cut) — the same
// scene and camera path drawn three ways on the headless device (lavapipe):
//   full   every instance at full detail;
//   rt     screen-space RT LOD at pixel error P: each instance an
//          RtMeshInstance posting Selection{eye in model space, P, fov,
//          height} every frame (rebuilds on the scheduler, shown at frame
//          boundaries);
//   chain  a meshopt LOD chain per asset (6 levels: full, then
//          meshopt_simplify to r, r^2 ... r^5 of the triangles (--chain-ratio r,
//          default 0.5: 1/2 ... 1/32), each with
//          its result error times meshopt_simplifyScale), the coarsest level
//          whose error projects at or below P pixels chosen per instance per
//          frame (distance to the bounding sphere, the same projection as RT's).
// Per mode and P: triangles drawn per frame (mean, p95), frame time (mean,
// p95: record, submit and wait of the draw), CPU ms per frame spent on LOD
// (rt: the rebuild jobs' time divided by frames; chain: the selection),
// index memory (rt: every instance's index slots; chain: every asset's
// levels), popping (fraction of pixels that change by more than 8/255 in a
// channel between consecutive frames; full's is the motion's own) and
// accuracy (mean absolute difference per channel from the full-detail frame
// at the same camera, in 1/255).
//
// The scene: --instances N placements of the given baked assets (round
// robin; each asset's first primitive only) over a --ground M metre square,
// radius 1-4 m, random yaw (fixed seed), and a straight camera path at 2 m
// height across it, looking ahead. Not run by ctest.
//
//   rt-cache  the cache of rebuilt index lists (issue 27 item 4): buckets of
//          a view-independent error threshold in --bucket-octaves steps,
//          built off the render thread, exact-size index buffers over the
//          asset's one vertex buffer, evicted after --evict-frames unused.
//   rt-shared  instances of an asset at a similar screen-space error share one
//          RtMeshInstance (the error threshold quantised to quarter octaves,
//          each bucket built once on first use, drawn with every member's
//          model matrix).
//
// What this first cut does not do yet (issue 27): rt gives every placement its
// own RtMeshInstance (own vertex buffer, three index slots); rt-shared's
// buckets are never evicted and are built on the render thread; no ground
// mesh, no walkthrough mode; each asset's first primitive only, untextured.
//
//   --pictures DIR: PNGs of the middle of the frames at 1/3 and 2/3 of the
//   path, every mode side by side, the LOD modes' x8 difference from full
//   below; --per-frame F.csv: triangles, frame ms and LOD ms per mode, P and
//   frame (tests/benchmarks/plot_scene.py F.csv OUT.png plots them). JSON rows
//   also carry rt_instances (rt: one per placement; rt-shared: the buckets),
//   rebuilds and charts_rebuilt (RtMeshInstance stats over the row).
//
//   usage: scene_bench ASSET.gltf... [--instances N] [--frames F] [--size WxH] [--ground M]
//                      [--pixel-errors 0.5,1,2] [--chain-ratio R] [--path-length L] [--pictures DIR]
//                      [--per-frame F.csv] [--json]
//   --path-length L: only the first L metres of the path (a slow camera: popping
//   from LOD changes rather than from the motion)
#include <meshoptimizer.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>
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
#include "engine/gpu/context.h"
#include "engine/gpu/device.h"
#include "engine/render/mesh.h"
#include "engine/render/renderer.h"
#include "engine/rt/rt_mesh_instance.h"
#include "rt_mesh/asset/gltf.h"
#include "rt_mesh/runtime/keys.h"
#include "rt_mesh/runtime/rebuilder.h"

using namespace rtm::engine;
using Clock = std::chrono::steady_clock;

namespace {

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

[[noreturn]] void die(const std::string& m) {
  std::fprintf(stderr, "scene_bench: %s\n", m.c_str());
  std::exit(1);
}

template <class T>
T check(rtm::Result<T> r, const char* what) {
  if (!r) die(std::string(what) + ": " + r.error().message);
  return std::move(r).value();
}

struct Asset {
  rtm::AssetPrimitive prim;
  std::vector<MeshVertex> vertices;
  glm::vec3 center{0.0f};
  float radius = 1.0f;
  std::vector<GpuMesh> chain;     // level 0 = full detail
  std::vector<float> chain_error;  // model units
  std::size_t chain_index_bytes = 0;
};

struct Instance {
  std::size_t asset = 0;
  glm::mat4 model{1.0f};
  glm::vec3 center{0.0f};  // world
  float radius = 1.0f, scale = 1.0f;
  std::unique_ptr<RtMeshInstance> rt;
  /// Distance from the eye to the bounding sphere (at least 0.5 m): what the
  /// screen-space error rules of every LOD mode project with.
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

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> paths;
  int instances = 500, frames = 90;
  uint32_t width = 1920, height = 1080;
  double ground = 1000, chain_ratio = 0.5, path_length = 0, bucket_octaves = 0.5;
  int evict_frames = 30;
  std::vector<double> pixel_errors = {0.5, 1, 2};
  bool json = false;
  std::string pictures, per_frame;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--instances" && i + 1 < argc) instances = std::atoi(argv[++i]);
    else if (a == "--frames" && i + 1 < argc) frames = std::atoi(argv[++i]);
    else if (a == "--size" && i + 1 < argc) std::sscanf(argv[++i], "%ux%u", &width, &height);
    else if (a == "--ground" && i + 1 < argc) ground = std::atof(argv[++i]);
    else if (a == "--chain-ratio" && i + 1 < argc) chain_ratio = std::atof(argv[++i]);
    else if (a == "--path-length" && i + 1 < argc) path_length = std::atof(argv[++i]);
    else if (a == "--pixel-errors" && i + 1 < argc) pixel_errors = bench::parse_list(argv[++i]);
    else if (a == "--json") json = true;
    else if (a == "--pictures" && i + 1 < argc) pictures = argv[++i];
    else if (a == "--bucket-octaves" && i + 1 < argc) bucket_octaves = std::atof(argv[++i]);
    else if (a == "--evict-frames" && i + 1 < argc) evict_frames = std::atoi(argv[++i]);
    else if (a == "--per-frame" && i + 1 < argc) per_frame = argv[++i];
    else if (!a.empty() && a[0] == '-') die("unknown option " + a);
    else paths.push_back(a);
  }
  if (paths.empty() || instances < 1 || frames < 2 || width < 16 || height < 16 || !(chain_ratio > 0 && chain_ratio < 1))
    die("usage: scene_bench ASSET.gltf... [--instances N] [--frames F] [--size WxH] [--ground M] "
        "[--pixel-errors 0.5,1,2] [--chain-ratio R] [--path-length L] [--bucket-octaves B] [--evict-frames E] "
        "[--pictures DIR] [--per-frame F.csv] [--json]");
  if (!(bucket_octaves > 0)) die("--bucket-octaves must be > 0");
  const float fov = glm::radians(50.0f);
  const double focal = double(height) / (2.0 * std::tan(double(fov) / 2));

  auto ctx = check(Context::create({}), "context");
  auto dev = check(Device::create(*ctx), "device");
  Device& device = *dev;
  auto renderer = check(Renderer::create(device), "renderer");
  auto target = check(renderer->create_target(width, height), "target");
  rtm::RebuildScheduler scheduler;

  // Assets and their chains.
  std::vector<Asset> assets;
  for (const std::string& p : paths) {
    auto a = check(rtm::load_asset(p), p.c_str());
    if (a.primitives.empty()) die(p + ": no primitive");
    Asset& as = assets.emplace_back();
    as.prim = std::move(a.primitives.front());
    as.vertices = rt_mesh_vertices(as.prim);
    std::vector<float> pos;
    glm::vec3 lo(1e30f), hi(-1e30f);
    for (const MeshVertex& v : as.vertices) {
      pos.insert(pos.end(), {v.position.x, v.position.y, v.position.z});
      lo = glm::min(lo, v.position), hi = glm::max(hi, v.position);
    }
    as.center = 0.5f * (lo + hi);
    as.radius = std::max(0.5f * glm::length(hi - lo), 1e-6f);
    std::vector<std::uint32_t> full;
    for (const rtm::Tri& t : as.prim.source.mesh.triangles) full.insert(full.end(), {t[0], t[1], t[2]});
    const float scale = meshopt_simplifyScale(pos.data(), as.vertices.size(), 12);
    for (int level = 0; level < 6; ++level) {
      std::vector<std::uint32_t> idx = full;
      float err = 0;
      if (level > 0) {
        const std::size_t want =
            std::max<std::size_t>(3, std::size_t(double(full.size() / 3) * std::pow(chain_ratio, level)) * 3);
        idx.resize(meshopt_simplify(idx.data(), full.data(), full.size(), pos.data(), as.vertices.size(), 12, want,
                                    1.0f, 0, &err));
      }
      as.chain.push_back(check(upload_mesh(device, as.vertices, idx), "chain upload"));
      as.chain_error.push_back(err * scale);
      as.chain_index_bytes += idx.size() * sizeof(std::uint32_t);
    }
    std::fprintf(stderr, "scene_bench: %s: %zu vertices, %zu triangles, chain %u..%u triangles\n", p.c_str(),
                 as.vertices.size(), full.size() / 3, as.chain.back().index_count / 3, as.chain[0].index_count / 3);
  }

  // The scene.
  std::mt19937 rng(27);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<Instance> scene(static_cast<std::size_t>(instances));
  for (std::size_t i = 0; i < scene.size(); ++i) {
    Instance& in = scene[i];
    in.asset = i % assets.size();
    const Asset& as = assets[in.asset];
    in.radius = 1.0f + 3.0f * u(rng);
    in.scale = in.radius / as.radius;
    const glm::vec3 at(float(ground) * u(rng), in.radius, float(ground) * u(rng));
    glm::mat4 m = glm::translate(glm::mat4(1.0f), at);
    m = glm::rotate(m, 6.2831853f * u(rng), glm::vec3(0, 1, 0));
    m = glm::scale(m, glm::vec3(in.scale));
    in.model = glm::translate(m, -as.center);
    in.center = at;
    RtMeshInstanceCreateInfo info;
    info.initial = rtm::Selection{0.05f, 0.0f};
    info.scheduler = &scheduler;
    in.rt = check(RtMeshInstance::create(device, as.prim, info), "rt instance");
    in.rt->set_model(in.model);
  }
  std::fprintf(stderr, "scene_bench: %d instances of %zu assets over %.0f m, %d frames at %ux%u\n", instances,
               assets.size(), ground, frames, width, height);
  // The path: from (0.05, 0.05) of the ground towards (0.95, 0.65), its
  // whole length or --path-length metres of it from the start.
  const glm::vec3 path_from(float(ground) * 0.05f, 2.0f, float(ground) * 0.05f);
  const glm::vec3 path_to(float(ground) * 0.95f, 2.0f, float(ground) * 0.65f);
  const float path_full = glm::length(path_to - path_from);
  const float path_used = path_length > 0 ? std::min(float(path_length), path_full) : path_full;
  auto eye_at = [&](int f) {
    const float s = float(f) / float(frames - 1);
    return path_from + (path_to - path_from) * (s * path_used / path_full);
  };
  std::fprintf(stderr, "scene_bench: camera path %.1f m (%.2f m a frame)\n", double(path_used),
               double(path_used) / double(frames - 1));
  auto params_at = [&](int f) {
    const glm::vec3 eye = eye_at(f), ahead = path_to - path_from;
    DrawParams p;
    p.view_proj = view_projection(eye, eye + glm::normalize(ahead), {0, 1, 0}, fov, float(width) / float(height), 0.5f,
                                  float(2 * ground));
    return p;
  };

  struct Row {
    std::string mode;
    double pixel_error = 0;
    std::vector<double> tris, frame_ms, lod_ms, popping, accuracy;
    std::size_t index_bytes = 0;
    std::uint64_t rebuilds = 0, charts_rebuilt = 0, instances = 0;  // RtMeshInstance requests rebuilt, over the row
    std::size_t index_bytes_peak = 0;  // rt-cache: the most its live buckets held at once
  };
  std::vector<Row> rows;
  std::vector<CpuImage> full_frames;  // every full-detail frame, for the other modes' accuracy
  // --pictures: the frames at a third and two thirds of the path, per mode and P.
  const int picture_frames[2] = {frames / 3, (2 * frames) / 3};
  std::map<std::string, CpuImage> shots;  // "f<frame> <mode> <P>"
  auto shot_key = [](int f, const std::string& mode, double P) {
    char b[96];
    std::snprintf(b, sizeof b, "f%d %s %.2f", f, mode.c_str(), P);
    return std::string(b);
  };
  auto draw_of = [](const GpuMesh& g, const glm::mat4& model) {
    return MeshDraw{g.vertices.vk(), g.indices.vk(), g.index_count, 0.0f, model, nullptr, false};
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
    r.accuracy.push_back(full ? 0.0 : compare(full_frames[std::size_t(f)], img).second);
    if (full) full_frames.push_back(img);
    if (!pictures.empty() && (f == picture_frames[0] || f == picture_frames[1])) shots[shot_key(f, r.mode, r.pixel_error)] = img;
    prev = std::move(img);
  };
  // full
  {
    Row r{"full", 0, {}, {}, {}, {}, {}, 0};
    for (const Asset& as : assets) r.index_bytes += std::size_t(as.chain[0].index_count) * 4;
    CpuImage prev;
    for (int f = 0; f < frames; ++f) {
      const auto t0 = Clock::now();
      std::vector<MeshDraw> draws;
      double tris = 0;
      for (const Instance& in : scene) {
        draws.push_back(draw_of(assets[in.asset].chain[0], in.model));
        tris += draws.back().index_count / 3;
      }
      r.lod_ms.push_back(0);
      record(r, f, draws, tris, t0, prev);
    }
    rows.push_back(std::move(r));
  }
  for (double P : pixel_errors) {
    // rt
    {
      Row r{"rt", P, {}, {}, {}, {}, {}, 0};
      for (const Instance& in : scene) r.index_bytes += in.rt->index_capacity() * 4 * 3;
      CpuImage prev;
      auto post_all = [&](int f) {
        const glm::vec3 eye = eye_at(f);
        for (Instance& in : scene) {
          const glm::vec4 e = glm::inverse(in.model) * glm::vec4(eye, 1.0f);
          rtm::Selection s;
          s.pixel_error = float(P), s.eye = {e.x, e.y, e.z}, s.fov_y = fov, s.viewport_height = float(height);
          in.rt->post(s);
        }
      };
      // Start from this P's first frame shown everywhere.
      post_all(0);
      for (Instance& in : scene)
        if (!in.rt->wait_shown(in.rt->latest_request()).ok()) die("wait_shown");
      double rebuild_start = 0;
      std::uint64_t rebuilds_start = 0, charts_start = 0;
      for (const Instance& in : scene) {
        const RebuildStats st = in.rt->stats();
        rebuild_start += st.total_seconds, rebuilds_start += st.rebuilds, charts_start += st.charts_rebuilt;
      }
      for (int f = 0; f < frames; ++f) {
        post_all(f);
        const auto t0 = Clock::now();
        std::vector<MeshDraw> draws;
        double tris = 0;
        for (Instance& in : scene) {
          if (!in.rt->update()) die("update");
          draws.push_back(in.rt->draw_view());
          tris += in.rt->shown().index_count / 3;
        }
        record(r, f, draws, tris, t0, prev);
      }
      double rebuild_end = 0;
      for (const Instance& in : scene) {
        const RebuildStats st = in.rt->stats();
        rebuild_end += st.total_seconds, r.rebuilds += st.rebuilds, r.charts_rebuilt += st.charts_rebuilt;
      }
      r.rebuilds -= rebuilds_start, r.charts_rebuilt -= charts_start, r.instances = scene.size();
      r.lod_ms.push_back(1000.0 * (rebuild_end - rebuild_start) / frames);
      rows.push_back(std::move(r));
    }
    // rt-shared: instances of an asset at a similar screen-space error share
    // one RtMeshInstance: the error threshold tau = P d / focal (model units,
    // d the distance to the bounding sphere) quantised to quarter octaves
    // (rounded down: at least the asked detail), each bucket one instance
    // built once for an eye at distance tau focal / P from the asset's
    // centre, then drawn with every instance's model matrix.
    {
      Row r{"rt-shared", P, {}, {}, {}, {}, {}, 0};
      std::vector<std::map<int, std::unique_ptr<RtMeshInstance>>> buckets(assets.size());
      CpuImage prev;
      for (int f = 0; f < frames; ++f) {
        const glm::vec3 eye = eye_at(f);
        const auto ts = Clock::now();
        std::vector<MeshDraw> draws;
        double tris = 0;
        for (const Instance& in : scene) {
          const Asset& as = assets[in.asset];
          const double d = in.distance_to(eye);
          const double tau = P * d / focal / double(in.scale);
          const int b = int(std::floor(4.0 * std::log2(tau)));
          auto& slot = buckets[in.asset][b];
          if (!slot) {
            const double D = std::exp2(double(b) / 4.0) * focal / P;
            RtMeshInstanceCreateInfo info;
            info.initial.pixel_error = float(P);
            info.initial.eye = {as.center.x, as.center.y, as.center.z + D};
            info.initial.fov_y = fov, info.initial.viewport_height = float(height);
            info.scheduler = &scheduler;
            slot = check(RtMeshInstance::create(device, as.prim, info), "rt-shared instance");
          }
          MeshDraw v = slot->draw_view();
          v.model = in.model;
          draws.push_back(v);
          tris += slot->shown().index_count / 3;
        }
        r.lod_ms.push_back(ms_since(ts));
        const auto t0 = Clock::now();
        record(r, f, draws, tris, t0, prev);
      }
      std::size_t count = 0;
      for (const auto& m : buckets)
        for (const auto& [b, inst] : m) {
          r.index_bytes += inst->index_capacity() * 4 * 3, ++count;
          const RebuildStats st = inst->stats();
          r.rebuilds += st.rebuilds, r.charts_rebuilt += st.charts_rebuilt;
        }
      r.instances = count;
      std::fprintf(stderr, "scene_bench: rt-shared at P %.2f: %zu shared instances for %d placements\n", P, count,
                   instances);
      if (!device.wait_idle().ok()) die("wait_idle");
      rows.push_back(std::move(r));
    }
    // rt-cache: the cache of rebuilt index lists, shared by every
    // placement of an asset at a similar error. A bucket is an error
    // threshold tau_b = 2^(b * B) model units (B = --bucket-octaves); a
    // placement at distance d (to its bounding sphere) takes the bucket with
    // the largest tau_b <= P d / focal / scale (at least the detail asked).
    // Its index list is built off the render thread (one worker; one
    // PrimitiveRebuilder per asset, moved from bucket to bucket
    // incrementally) for a view-independent selection (an eye 1000 radii
    // away, pixel error scaled to match), written into an index buffer of
    // its exact size drawn with the asset's one vertex buffer. Until a bucket
    // is ready the placement draws the finest ready bucket finer than it,
    // else full detail. Buckets unused for --evict-frames frames are freed.
    {
      Row r{"rt-cache", P, {}, {}, {}, {}, {}, 0};
      struct Bucket {
        Buffer indices;
        uint32_t count = 0;
        int last_used = 0;
        bool ready = false, queued = false;
      };
      struct Built {
        std::size_t asset;
        int b;
        std::vector<std::uint32_t> indices;
      };
      std::vector<std::map<int, Bucket>> cache(assets.size());
      std::vector<std::unique_ptr<rtm::PrimitiveRebuilder>> rebuilders;
      std::vector<rtm::LodKeys> keys;
      for (const Asset& as : assets) keys.push_back(rtm::primitive_keys(as.prim));
      for (std::size_t a = 0; a < assets.size(); ++a)
        rebuilders.push_back(std::make_unique<rtm::PrimitiveRebuilder>(assets[a].prim, keys[a]));
      std::mutex mu;
      std::condition_variable wake, finished;
      std::deque<std::pair<std::size_t, int>> queue;
      std::vector<Built> done;
      bool stop = false;
      std::size_t pending = 0;
      double job_seconds = 0;  // the worker's rebuild + write time
      std::thread worker([&] {
        for (;;) {
          std::pair<std::size_t, int> job;
          {
            std::unique_lock lock(mu);
            wake.wait(lock, [&] { return stop || !queue.empty(); });
            if (stop) return;
            job = queue.front();
            queue.pop_front();
          }
          const auto t0 = Clock::now();
          const Asset& as = assets[job.first];
          const double tau = std::exp2(double(job.second) * bucket_octaves);
          const double D = 1000.0 * double(as.radius);
          rtm::Selection sel;
          sel.pixel_error = float(tau * focal / D), sel.fov_y = fov, sel.viewport_height = float(height);
          sel.eye = {as.center.x, as.center.y, as.center.z + D};
          rtm::PrimitiveRebuilder& rb = *rebuilders[job.first];
          rb.rebuild(sel);
          Built out{job.first, job.second, std::vector<std::uint32_t>(rb.index_count())};
          out.indices.resize(rb.write_indices(out.indices));
          const double sec = std::chrono::duration<double>(Clock::now() - t0).count();
          std::lock_guard lock(mu);
          job_seconds += sec;
          done.push_back(std::move(out));
          --pending;
          finished.notify_all();
        }
      });
      auto bucket_of = [&](const Instance& in, const glm::vec3& eye) {
        const double d = in.distance_to(eye);
        return int(std::floor(std::log2(P * d / focal / double(in.scale)) / bucket_octaves));
      };
      auto take_done = [&] {  // render thread: upload what the worker finished
        std::vector<Built> got;
        {
          std::lock_guard lock(mu);
          got.swap(done);
        }
        for (Built& bt : got) {
          Bucket& bk = cache[bt.asset][bt.b];
          const std::size_t bytes = std::max<std::size_t>(bt.indices.size(), 3) * sizeof(std::uint32_t);
          bk.count = uint32_t(bt.indices.size());
          if (bt.indices.empty()) bt.indices = {0, 0, 0};  // a zero-sized buffer is invalid
          bk.indices = check(device.create_buffer({bytes, VK_BUFFER_USAGE_INDEX_BUFFER_BIT, MemoryUsage::upload,
                                                   bt.indices.data()}),
                             "rt-cache index buffer");
          bk.ready = true, bk.queued = false;
          ++r.rebuilds;
        }
      };
      auto ask = [&](std::size_t asset, int b) {  // render thread, mu not held
        Bucket& bk = cache[asset][b];
        if (bk.ready || bk.queued) return;
        bk.queued = true;
        std::lock_guard lock(mu);
        queue.emplace_back(asset, b);
        ++pending;
        wake.notify_one();
      };
      // Start from this P's first frame built (as rt starts from its first frame shown).
      for (const Instance& in : scene) ask(in.asset, bucket_of(in, eye_at(0)));
      {
        std::unique_lock lock(mu);
        finished.wait(lock, [&] { return pending == 0; });
      }
      take_done();
      const double job_start = job_seconds;
      CpuImage prev;
      for (int f = 0; f < frames; ++f) {
        const glm::vec3 eye = eye_at(f);
        const auto ts = Clock::now();
        take_done();
        std::vector<MeshDraw> draws;
        double tris = 0;
        for (const Instance& in : scene) {
          const int b = bucket_of(in, eye);
          ask(in.asset, b);
          auto& m = cache[in.asset];
          Bucket* use = nullptr;
          for (auto it = m.find(b);; --it) {  // this bucket, else the finest ready one finer than it
            if (it->second.ready) {
              use = &it->second;
              break;
            }
            if (it == m.begin()) break;
          }
          const Asset& as = assets[in.asset];
          if (use) {
            use->last_used = f;
            draws.push_back(MeshDraw{as.chain[0].vertices.vk(), use->indices.vk(), use->count, 0.0f, in.model, nullptr, false});
          } else {
            draws.push_back(draw_of(as.chain[0], in.model));
          }
          tris += draws.back().index_count / 3;
        }
        r.lod_ms.push_back(ms_since(ts));
        const auto t0 = Clock::now();
        record(r, f, draws, tris, t0, prev);
        // Frames wait for their GPU work (record reads back), so a bucket
        // left unused can go now.
        std::size_t live = 0;
        for (auto& m : cache)
          for (auto it = m.begin(); it != m.end();) {
            if (it->second.ready && f - it->second.last_used > evict_frames) it = m.erase(it);
            else live += it->second.ready ? std::size_t(std::max<uint32_t>(it->second.count, 3)) * 4 : 0, ++it;
          }
        r.index_bytes_peak = std::max(r.index_bytes_peak, live);
      }
      r.index_bytes = r.index_bytes_peak;
      {
        std::unique_lock lock(mu);
        stop = true;
        wake.notify_all();
      }
      worker.join();
      take_done();
      // LOD CPU per frame: the render thread's lookups and uploads plus the worker's builds.
      const double per_frame_jobs = 1000.0 * (job_seconds - job_start) / frames;
      for (double& x : r.lod_ms) x += per_frame_jobs;
      std::size_t buckets = 0;
      for (const auto& m : cache)
        for (const auto& [b, bk] : m) buckets += bk.ready;
      r.instances = buckets;
      std::fprintf(stderr, "scene_bench: rt-cache at P %.2f: %llu bucket builds, %zu buckets at the end, index bytes "
                   "peak %zu, builds %.1f ms a frame\n", P, (unsigned long long)r.rebuilds, buckets, r.index_bytes_peak,
                   per_frame_jobs);
      rows.push_back(std::move(r));
    }
    // chain
    {
      Row r{"chain", P, {}, {}, {}, {}, {}, 0};
      for (const Asset& as : assets) r.index_bytes += as.chain_index_bytes;
      CpuImage prev;
      for (int f = 0; f < frames; ++f) {
        const glm::vec3 eye = eye_at(f);
        const auto ts = Clock::now();
        std::vector<MeshDraw> draws;
        double tris = 0;
        for (const Instance& in : scene) {
          const Asset& as = assets[in.asset];
          const double d = in.distance_to(eye);
          std::size_t level = 0;
          for (std::size_t k = 1; k < as.chain.size(); ++k)
            if (double(as.chain_error[k]) * in.scale / d * focal <= P) level = k;
          draws.push_back(draw_of(as.chain[level], in.model));
          tris += draws.back().index_count / 3;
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
                     {"rt_instances", r.instances}, {"rebuilds", r.rebuilds}, {"charts_rebuilt", r.charts_rebuilt},
                     {"index_bytes_peak", std::max(r.index_bytes_peak, r.index_bytes)}});
    } else {
      std::printf("%-6s %5.2f | %10.0f %10.0f | %9.1f %9.1f | %8.2f | %12zu | %8.4f %8.4f | %8.3f\n", r.mode.c_str(),
                  r.pixel_error, mean(r.tris), p95(r.tris), mean(r.frame_ms), p95(r.frame_ms), mean(r.lod_ms),
                  r.index_bytes, mean(r.popping), pop_max, mean(r.accuracy));
    }
  }
  if (!per_frame.empty()) {  // mode, P, frame, triangles, frame ms, LOD ms (rt: the row's mean)
    std::FILE* csv = std::fopen(per_frame.c_str(), "w");
    if (!csv) die(per_frame + ": cannot write");
    std::fprintf(csv, "mode,pixel_error,frame,triangles,frame_ms,lod_ms\n");
    for (const Row& r : rows)
      for (std::size_t f = 0; f < r.tris.size(); ++f)
        std::fprintf(csv, "%s,%.2f,%zu,%.0f,%.3f,%.3f\n", r.mode.c_str(), r.pixel_error, f, r.tris[f], r.frame_ms[f],
                     r.lod_ms.size() == r.tris.size() ? r.lod_ms[f] : mean(r.lod_ms));
    std::fclose(csv);
  }
  if (!pictures.empty()) {
    // Per picture frame and P: the middle of the frame (half its width and
    // height, at full resolution: where the path's near objects stand) for
    // full | rt-cache | rt | chain, and below each LOD mode its difference
    // from full, times 8.
    for (int f : picture_frames)
      for (double P : pixel_errors) {
        const char* modes[] = {"full", "rt-cache", "rt", "chain"};
        const uint32_t w = width / 2, h = height / 2, x0 = width / 4, y0 = height / 4, gap = 4;
        CpuImage out;
        out.width = 4 * w + 3 * gap, out.height = 2 * h + gap;
        out.rgba.assign(std::size_t(out.width) * out.height * 4, 255);
        for (uint32_t y = h + gap; y < out.height; ++y)  // under full: no difference, black like the others'
          for (uint32_t x = 0; x < w; ++x) std::fill_n(&out.rgba[(std::size_t(y) * out.width + x) * 4], 3, uint8_t(0));
        const auto full_it = shots.find(shot_key(f, "full", 0.0));
        for (int m = 0; m < 4; ++m) {
          const auto it = shots.find(shot_key(f, modes[m], m == 0 ? 0.0 : P));
          if (it == shots.end()) continue;
          const CpuImage& src = it->second;
          for (uint32_t y = 0; y < h; ++y)
            for (uint32_t x = 0; x < w; ++x) {
              const std::size_t si = (std::size_t(y0 + y) * src.width + x0 + x) * 4;
              const std::size_t top = (std::size_t(y) * out.width + m * (w + gap) + x) * 4;
              const std::size_t bottom = (std::size_t(y + h + gap) * out.width + m * (w + gap) + x) * 4;
              for (int c = 0; c < 4; ++c) {
                out.rgba[top + c] = src.rgba[si + c];
                if (m > 0 && full_it != shots.end())
                  out.rgba[bottom + c] =
                      c == 3 ? 255 : uint8_t(std::min(255, 8 * std::abs(int(src.rgba[si + c]) - int(full_it->second.rgba[si + c]))));
              }
            }
        }
        char name[64];
        std::snprintf(name, sizeof name, "/scene_f%d_p%.1f.png", f, P);
        if (!write_png(out, pictures + name).ok()) die(pictures + name + ": cannot write");
        std::fprintf(stderr, "scene_bench: wrote %s%s (full | rt-cache | rt | chain; below: x8 difference from full)\n",
                     pictures.c_str(), name);
      }
  }
  if (json) std::printf("%s\n", nlohmann::json{{"device", ctx->properties().deviceName}, {"rows", out}}.dump().c_str());
  else std::printf("device: %s; frame ms = draw + read back\n", ctx->properties().deviceName);
  for (Instance& in : scene) in.rt.reset();
  return 0;
}

// engine_bench: frame time of an RT mesh instance vs the same mesh as a static
// indexed draw, and the frames from a selection change until it is shown
// (rebuild job on the scheduler + swap at a frame boundary), on the headless
// device (lavapipe). Then, paced at 60 Hz (each frame starts on a 16.7 ms
// tick, as with vsync): 1 % LOD steps (L walks 0.45 -> 0.55 -> 0.45 ... by 0.01,
// one step posted after each shown one) and full level jumps (L = 1 <-> 0.1):
// frames from the post to the first frame that shows it, inclusive, mean and
// max, and milliseconds. Not run by ctest.
//   usage: engine_bench ASSET.gltf... [--frames N] [--changes K] [--size WxH]
//                       [--steps S] [--threads T]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "engine/gpu/context.h"
#include "engine/gpu/device.h"
#include "engine/render/mesh.h"
#include "engine/render/renderer.h"
#include "engine/rt/rt_mesh_instance.h"
#include "rt_mesh/asset/gltf.h"

using namespace rtm::engine;
using Clock = std::chrono::steady_clock;

namespace {

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

[[noreturn]] void die(const std::string& m) {
  std::fprintf(stderr, "engine_bench: %s\n", m.c_str());
  std::exit(1);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> assets;
  int frames = 200, changes = 30, steps = 60, threads = 0;
  uint32_t width = 512, height = 512;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--frames" && i + 1 < argc) frames = std::atoi(argv[++i]);
    else if (a == "--changes" && i + 1 < argc) changes = std::atoi(argv[++i]);
    else if (a == "--size" && i + 1 < argc) std::sscanf(argv[++i], "%ux%u", &width, &height);
    else if (a == "--steps" && i + 1 < argc) steps = std::atoi(argv[++i]);
    else if (a == "--threads" && i + 1 < argc) threads = std::atoi(argv[++i]);
    else assets.push_back(a);
  }
  if (assets.empty()) die("usage: engine_bench ASSET.gltf... [--frames N] [--changes K] [--size WxH]");

  auto ctx = Context::create({});
  if (!ctx) die(ctx.error().message);
  auto dev = Device::create(**ctx);
  if (!dev) die(dev.error().message);
  Device& device = **dev;
  rtm::RebuildScheduler scheduler{std::size_t(std::max(0, threads))};
  std::printf("device: %s, %ux%u, %d frames per measurement, %d selection changes\n\n",
              (*ctx)->properties().deviceName, width, height, frames, changes);
  std::printf("%-16s %8s %9s | %10s %10s %7s | %10s %7s | %8s %8s %8s %9s\n", "asset", "verts", "tris", "static ms",
              "rt L=1 ms", "ratio", "rt L=.5 ms", "ratio", "frames", "max", "ms", "rebuild");
  std::printf("%-16s %8s %9s | %10s %10s %7s | %10s %7s | %8s %8s %8s %9s\n", "", "", "", "/frame", "/frame", "",
              "/frame", "", "to show", "frames", "to show", "ms");
  {
    auto ren = Renderer::create(device);
    if (!ren) die(ren.error().message);
    auto target = (*ren)->create_target(width, height);
    if (!target) die(target.error().message);
    for (const std::string& path : assets) {
      auto asset = rtm::load_asset(path);
      if (!asset) die(asset.error().message);
      rtm::AssetPrimitive prim = std::move(asset->primitives.at(0));
      const std::vector<MeshVertex> vertices = rt_mesh_vertices(prim);
      RtMeshInstanceCreateInfo info;
      info.initial = rtm::Selection{1.0f, 0.0f};
      info.scheduler = &scheduler;
      auto inst = RtMeshInstance::create(device, prim, info);
      if (!inst) die(inst.error().message);
      RtMeshInstance& rt = **inst;
      // The static draw: the same vertices and the full-detail indices as shown.
      const std::vector<uint32_t> full(rt.shown().host_indices.begin(), rt.shown().host_indices.end());
      auto mesh = upload_mesh(device, vertices, full);
      if (!mesh) die(mesh.error().message);
      DrawParams p;
      const glm::vec3 dir = glm::normalize(glm::vec3(0.3f, 0.2f, 1.0f));
      const float dist = rt.radius() / std::sin(glm::radians(18.0f));
      p.view_proj = view_projection(rt.center() + dir * dist, rt.center(), {0, 1, 0}, glm::radians(40.0f),
                                    float(width) / float(height), dist * 0.05f, dist + 2 * rt.radius());

      auto time_frames = [&](auto&& one) {
        for (int i = 0; i < 10; ++i) one();  // warm up
        if (!device.wait_idle().ok()) die("wait_idle");
        const auto t0 = Clock::now();
        for (int i = 0; i < frames; ++i) one();
        if (!device.wait_idle().ok()) die("wait_idle");
        return ms_since(t0) / frames;
      };
      const double static_ms = time_frames([&] {
        if (auto d = (*ren)->draw_indexed(*target, *mesh, p); !d) die(d.error().message);
      });
      const double rt_full_ms = time_frames([&] {
        if (auto d = draw_instance(**ren, *target, rt, p); !d) die(d.error().message);
      });
      if (!rt.wait_shown(rt.post({0.5f, 0.0f})).ok()) die("wait_shown");
      const double rt_half_ms = time_frames([&] {
        if (auto d = draw_instance(**ren, *target, rt, p); !d) die(d.error().message);
      });
      // The static draw of the L = 0.5 indices, for the ratio at that level.
      const std::vector<uint32_t> half(rt.shown().host_indices.begin(), rt.shown().host_indices.end());
      if (!replace_indices(device, *mesh, half).ok()) die("replace_indices");
      const double static_half_ms = time_frames([&] {
        if (auto d = (*ren)->draw_indexed(*target, *mesh, p); !d) die(d.error().message);
      });

      // Latency: post a change, keep rendering, count frames until shown.
      std::vector<int> lat_frames;
      std::vector<double> lat_ms;
      const double rebuild0 = rt.stats().total_seconds;
      const uint64_t rebuilds0 = rt.stats().rebuilds;
      for (int k = 0; k < changes; ++k) {
        const float level = (k % 2) ? 0.7f : 0.3f;
        const auto t0 = Clock::now();
        const uint64_t id = rt.post({level, 0.0f});
        int n = 0;
        for (;;) {
          if (auto d = draw_instance(**ren, *target, rt, p); !d) die(d.error().message);
          if (rt.shown().request >= id) break;  // this frame drew it
          ++n;
          if (n > 100000) die("selection never shown");
        }
        lat_frames.push_back(n + 1);  // frames recorded from the post to the first that shows it, inclusive
        lat_ms.push_back(ms_since(t0));
      }
      if (!device.wait_idle().ok()) die("wait_idle");
      const auto st = rt.stats();
      double mean_f = 0, mean_ms = 0;
      for (int f : lat_frames) mean_f += f;
      for (double m : lat_ms) mean_ms += m;
      mean_f /= double(changes), mean_ms /= double(changes);
      const double rebuild_ms = 1000.0 * (st.total_seconds - rebuild0) / double(std::max<uint64_t>(1, st.rebuilds - rebuilds0));
      std::string name = path.substr(path.find_last_of('/') + 1);
      std::printf("%-16s %8u %9zu | %10.3f %10.3f %7.3f | %10.3f %7.3f | %8.2f %8d %8.2f %9.2f\n", name.c_str(),
                  rt.vertex_count(), full.size() / 3, static_ms, rt_full_ms, rt_full_ms / static_ms, rt_half_ms,
                  rt_half_ms / static_half_ms, mean_f, *std::max_element(lat_frames.begin(), lat_frames.end()),
                  mean_ms, rebuild_ms);
      std::printf("%-16s %8s %9zu   (L=.5: static %.3f ms/frame)\n", "", "", half.size() / 3, static_half_ms);

      // Paced at 60 Hz: the latency a player sees with vsync.
      const auto period = std::chrono::microseconds(16667);
      // Per measurement: frames from post to shown (mean, max), ms, and apart
      // the rebuild job's cost (change list + kernels, then the slot write)
      // and the frame's own cost (draw_instance: swap, record, submit, wait).
      struct Paced {
        double frames = 0, ms = 0, rebuild = 0, write = 0, frame = 0, changed = 0;
        int max_frames = 0;
      };
      auto paced = [&](auto&& next_level, int count) {
        std::vector<int> fr;
        double total_ms = 0, frame_ms = 0;
        int frame_count = 0;
        const auto s0 = rt.stats();
        auto tick = Clock::now();
        double changed = 0;
        for (int k = 0; k < count; ++k) {
          const auto t0 = Clock::now();
          const uint64_t id = rt.post({next_level(k), 0.0f});
          int n = 0;
          for (;;) {
            std::this_thread::sleep_until(tick);
            tick = std::max(tick + period, Clock::now());
            const auto f0 = Clock::now();
            if (auto d = draw_instance(**ren, *target, rt, p); !d) die(d.error().message);
            frame_ms += ms_since(f0), ++frame_count;
            ++n;
            if (rt.shown().request >= id) break;
            if (n > 100000) die("selection never shown");
          }
          fr.push_back(n);
          total_ms += ms_since(t0);
          changed += double(rt.stats().last_vertices_changed);
          if (std::getenv("ENGINE_BENCH_FRAMES") && k < 4)
            std::printf("step %d: %d frames, rebuild %.1f ms, write %.1f ms, %zu indices written\n", k, n,
                        1e3 * rt.stats().last_rebuild_seconds, 1e3 * rt.stats().last_write_seconds,
                        rt.stats().last_indices_written);
        }
        if (!device.wait_idle().ok()) die("wait_idle");
        if (std::getenv("ENGINE_BENCH_FRAMES")) {  // every measurement's frames, in order
          std::printf("frames:");
          for (int f : fr) std::printf(" %d", f);
          std::printf("\n");
        }
        Paced out;
        for (int f : fr) out.frames += f;
        out.frames /= double(count);
        out.max_frames = *std::max_element(fr.begin(), fr.end());
        out.ms = total_ms / double(count);
        const auto s2 = rt.stats();
        const double n = double(std::max<uint64_t>(1, s2.rebuilds - s0.rebuilds));
        out.rebuild = 1000.0 * (s2.total_rebuild_seconds - s0.total_rebuild_seconds) / n;
        out.write = 1000.0 * (s2.total_write_seconds - s0.total_write_seconds) / n;
        out.frame = frame_ms / double(std::max(1, frame_count));
        out.changed = changed / double(count);
        return out;
      };
      // The steps walk 0.46, 0.47, ... 0.51, 0.50, ... from 0.45: every one is 1 %.
      if (!rt.wait_shown(rt.post({0.45f, 0.0f})).ok()) die("wait_shown");
      const Paced step =
          paced([](int k) { return 0.45f + 0.01f * float(k % 20 < 10 ? k % 20 + 1 : 19 - k % 20); }, steps);
      const Paced jump = paced([](int k) { return k % 2 ? 1.0f : 0.1f; }, std::max(4, changes / 2));
      for (const auto& [what, m] : {std::pair{"1% step", step}, std::pair{"jump L=1<->0.1", jump}})
        std::printf("%-16s 60 Hz, %s: %.2f frames to show (max %d), %.1f ms; rebuild %.2f ms + slot write %.2f ms "
                    "(%.0f vertices changed); frame %.2f ms  [%zu pool threads]\n",
                    "", what, m.frames, m.max_frames, m.ms, m.rebuild, m.write, m.changed, m.frame,
                    scheduler.executor().concurrency());
    }
  }
  if (!device.wait_idle().ok()) die("wait_idle");
  return 0;
}

// embed — a host program that owns its Vulkan instance, device and queue and
// uses rtmesh as a library (docs/DESIGN.md "Runtime and threading": the embedding
// case; issue 7). Builds inside the rtmesh tree and, standalone, against an
// installed rtmesh (find_package(rtmesh), see CMakeLists.txt).
//
//   embed ASSET -o OUT.png [--levels 0.4,1] [--frames 3] [--size 320] [--shaders DIR] [--validation]
//
// ASSET is an asset baked by `rtmesh bake` (.gltf/.glb with extras.rtmesh):
// the host only renders, so it links the runtime, asset and engine parts of
// rtmesh and none of the bake's dependencies (CLP, OpenSubdiv, Eigen).
// Steps, one line each on stdout: host instance, host device, engine on the
// host's handles, the host's job system as rtmesh's executor, asset, RT mesh
// instance (its rebuilds run as jobs there), a few frames per LOD level
// (offscreen), the PNG (one panel per level, side by side), teardown in order
// (engine objects, then the host's device and instance). Any error: one line
// on stderr, exit 1.
#include <vulkan/vulkan.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "engine/gpu/context.h"
#include "engine/gpu/device.h"
#include "engine/render/renderer.h"
#include "engine/rt/rt_mesh_instance.h"
#include "engine/render/target.h"
#include "cli.h"
#include "host_vulkan.h"
#include "rt_mesh/asset/gltf.h"
#include "rt_mesh/runtime/scheduler.h"

#ifndef EMBED_SHADER_DIR
#define EMBED_SHADER_DIR ""
#endif

namespace {

using namespace rtm;
using namespace rtm::engine;

[[noreturn]] void fail(const std::string& m) { throw cli::Failure{"error: " + m}; }

void step(const std::string& m) {
  std::printf("embed: %s\n", m.c_str());
  std::fflush(stdout);
}


/// Stands in for the host engine's job system: a queue and its workers. All
/// rtmesh needs from one is rtm::Executor's submit() and concurrency(); the
/// RT mesh instances' rebuilds (and their chart-parallel loops) run here, and
/// rtmesh starts no thread of its own.
class HostJobSystem final : public rtm::Executor {
 public:
  explicit HostJobSystem(unsigned workers) {
    for (unsigned i = 0; i < workers; ++i)
      threads_.emplace_back([this] {
        for (;;) {
          std::function<void()> job;
          {
            std::unique_lock lock(mutex_);
            cv_.wait(lock, [&] { return stop_ || !jobs_.empty(); });
            if (jobs_.empty()) return;
            job = std::move(jobs_.front());
            jobs_.pop_front();
          }
          job();
        }
      });
  }
  ~HostJobSystem() override {
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    for (auto& t : threads_) t.join();
  }
  void submit(std::function<void()> job) override {
    {
      std::lock_guard lock(mutex_);
      jobs_.push_back(std::move(job));
    }
    cv_.notify_one();
  }
  std::size_t concurrency() const override { return threads_.size(); }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<std::function<void()>> jobs_;
  bool stop_ = false;
  std::vector<std::thread> threads_;
};

const char* device_type(VkPhysicalDeviceType t) {
  switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return "cpu";
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return "discrete gpu";
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return "integrated gpu";
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return "virtual gpu";
    default: return "other";
  }
}

/// Camera looking at the bounding sphere from `from`, the sphere filling 90 %
/// of the image height.
glm::mat4 fit_camera(glm::vec3 center, float radius, glm::vec3 from, float aspect) {
  const float fovy = glm::radians(40.0f);
  const float dist = radius / std::sin(std::atan(std::tan(fovy / 2) * 0.9f));
  const glm::vec3 dir = glm::normalize(from);
  return view_projection(center + dir * dist, center, {0, 1, 0}, fovy, aspect, dist * 0.05f, dist + 2 * radius);
}

std::string fmt(double v, int prec = 2) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}

}  // namespace

int embed(const std::vector<std::string>& argv) {
  cli::Args args("embed", "embed ASSET -o OUT.png [--levels 0.4,1] [--frames 3] [--size 320] [--shaders DIR] [--validation]",
                 R"(A host program that owns its Vulkan instance, device and queue and renders a baked asset with
rtmesh on them: a few offscreen frames per LOD level, one panel per level in OUT.png.)");
  args.positional("ASSET", "an rtmesh asset (.gltf/.glb from rtmesh bake)")
      .option("-o", "OUT.png", "output image")
      .option("--levels", "L1,L2,..", "LOD levels in [0, 1]", "0.4,1")
      .option("--frames", "N", "frames per level, in [1, 1000]", "3")
      .option("--size", "PX", "panel size, in [16, 4096]", "320")
      .option("--shaders", "DIR", "folder with mesh.vert.spv/mesh.frag.spv (default: $RTMESH_SHADER_DIR, else " +
                                      std::string(EMBED_SHADER_DIR[0] ? EMBED_SHADER_DIR : "the engine's build folder") +
                                      ")")
      .flag("--validation", "VK_LAYER_KHRONOS_validation on the host's instance; any message fails the run");
  if (!args.parse(argv)) return 0;
  const std::string asset_path = args.get("ASSET"), out = args.get("-o");
  std::string shader_dir = args.get("--shaders");
  const bool validation = args.flag_set("--validation");
  if (out.empty()) throw cli::UsageError{"embed: -o OUT.png is required"};
  std::vector<float> levels;
  for (double l : cli::parse_numbers(args.get("--levels"), "embed: --levels")) {
    if (!(l >= 0 && l <= 1)) throw cli::UsageError{"embed: --levels: " + fmt(l) + " is not in [0,1]"};
    levels.push_back(float(l));
  }
  if (levels.empty()) throw cli::UsageError{"embed: --levels wants numbers in [0,1], e.g. 0.4,1"};
  const double frames_arg = args.number("--frames"), size_arg = args.number("--size");
  if (!(frames_arg >= 1 && frames_arg <= 1000)) throw cli::UsageError{"embed: --frames must be in 1..1000"};
  if (!(size_arg >= 16 && size_arg <= 4096)) throw cli::UsageError{"embed: --size must be in 16..4096"};
  const int frames = int(frames_arg);
  const uint32_t size = uint32_t(size_arg);
  if (shader_dir.empty()) {
    const char* env = std::getenv("RTMESH_SHADER_DIR");
    shader_dir = env && *env ? env : EMBED_SHADER_DIR;
  }

  // ---- host: its own instance (validation layer when asked), device choice
  // (a CPU device first, so the picture is the same on every machine), device
  host::VulkanOptions ho;
  ho.application_name = "rtmesh embed sample";
  ho.validation = validation;
  host::Vulkan hv;
  std::string why;
  if (!host::create(ho, hv, why)) fail(why);
  step("host instance: Vulkan 1.1, " + std::to_string(hv.physical_device_count) + " physical device(s)" +
       (validation ? ", validation on" : ""));
  step(std::string("host device: ") + hv.properties.deviceName + " (" + device_type(hv.properties.deviceType) +
       "), queue family " + std::to_string(hv.queue_family) + ", fillModeNonSolid " +
       (hv.fill_mode_non_solid ? "on" : "off"));

  {
    // ---- engine on the host's handles; it destroys none of them
    const ExternalHandles h = host::external_handles(hv, validation);
    auto ctx = Context::adopt(h);
    if (!ctx) fail(ctx.error().message);
    auto dev = Device::create(**ctx);
    if (!dev) fail(dev.error().message);
    RendererOptions ro;
    ro.shader_dir = shader_dir;
    auto ren = Renderer::create(**dev, ro);
    if (!ren) fail(ren.error().message);
    step("engine: adopted the host's device, shaders from " +
         (shader_dir.empty() ? default_shader_dir() + " (engine default)" : shader_dir));

    // ---- asset: baked offline (`rtmesh bake`); a renderer links no baker
    const auto t0 = std::chrono::steady_clock::now();
    // ---- the host's job system runs rtmesh's rebuilds (declared before the
    // instance: it must outlive it)
    HostJobSystem jobs(2);
    RebuildScheduler scheduler(jobs);
    step("executor: the host's job system, " + std::to_string(jobs.concurrency()) + " workers");

    auto asset = load_asset(asset_path);
    if (!asset) fail(asset.error().message);
    if (asset->primitives.empty()) fail(asset_path + ": no primitives");
    AssetPrimitive prim = std::move(asset->primitives.front());
    const std::string how = "loaded";
    const double asset_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    step("asset: " + std::filesystem::path(asset_path).filename().string() + " " + how + ", " +
         std::to_string(prim.baked.charts.size()) + " charts, " + std::to_string(prim.source.mesh.positions.size()) +
         " vertices, " + std::to_string(prim.source.mesh.triangles.size()) + " triangles (" + fmt(asset_s) + " s)");

    // ---- RT mesh instance: rebuild jobs on the host's job system, double-buffered index buffers
    RtMeshInstanceCreateInfo info;
    info.initial = Selection{levels.front(), 0.0f};
    info.scheduler = &scheduler;
    auto inst = RtMeshInstance::create(**dev, std::move(prim), info);
    if (!inst) fail(inst.error().message);
    step("rt mesh instance: " + std::to_string((*inst)->vertex_count()) + " vertices on the GPU, index capacity " +
         std::to_string((*inst)->index_capacity()));

    // ---- a few frames per level, offscreen; the last one of each is read back
    auto target = (*ren)->create_target(size, size);
    if (!target) fail(target.error().message);
    DrawParams p;
    p.chart_colors = true;
    p.wireframe = (*ren)->wireframe_supported();
    const auto bg = [&] {
      std::array<uint8_t, 4> c{};
      for (int k = 0; k < 4; ++k) c[k] = uint8_t(std::lround(std::clamp(p.clear_color[k], 0.0f, 1.0f) * 255.0f));
      return c;
    }();
    CpuImage sheet{size * uint32_t(levels.size()), size, {}};
    sheet.rgba.assign(std::size_t(sheet.width) * sheet.height * 4, 0);
    for (std::size_t li = 0; li < levels.size(); ++li) {
      const uint64_t id = (*inst)->post({levels[li], 0.0f});
      if (Status s = (*inst)->wait_shown(id); !s) fail(s.error().message);
      for (int f = 0; f < frames; ++f) {
        // The camera turns a little per frame: the same connectivity, new frames.
        const float a = 0.6f + 0.15f * float(f);
        p.view_proj = fit_camera((*inst)->center(), (*inst)->radius(), {std::sin(a), 0.25f, std::cos(a)}, 1.0f);
        auto drawn = draw_instance(**ren, *target, **inst, p);
        if (!drawn) fail(drawn.error().message);
      }
      auto back = (*ren)->read_back(*target);
      if (!back) fail(back.error().message);
      const CpuImage img = std::move(back).value();
      std::size_t covered = 0;
      for (uint32_t y = 0; y < size; ++y)
        for (uint32_t x = 0; x < size; ++x) {
          const auto px = img.pixel(x, y);
          bool same = true;
          for (int k = 0; k < 3; ++k) same = same && std::abs(int(px[k]) - int(bg[k])) <= 2;
          covered += !same;
          std::memcpy(&sheet.rgba[(std::size_t(y) * sheet.width + li * size + x) * 4], &img.rgba[(std::size_t(y) * size + x) * 4], 4);
        }
      const double coverage = double(covered) / double(size * size);
      const ShownConnectivity& shown = (*inst)->shown();
      step("frames: level " + fmt(levels[li]) + ", " + std::to_string(frames) + " frames, " +
           std::to_string(shown.index_count / 3) + " triangles, coverage " + fmt(coverage, 3));
      if (covered == 0) fail("level " + fmt(levels[li]) + ": the frame shows nothing but background");
    }
    if (Status s = write_png(sheet, out); !s) fail(s.error().message);
    step("png: " + out + " (" + std::to_string(sheet.width) + "x" + std::to_string(sheet.height) + ", " +
         std::to_string(levels.size()) + " panels)");

    // ---- teardown, innermost first: instance (joins its worker), target,
    // renderer, device (waits for frames in flight), context.
    inst->reset();
    *target = OffscreenTarget{};
    ren->reset();
    if (Status s = (*dev)->wait_idle(); !s) fail(s.error().message);
    const int64_t live = (*dev)->live_objects();
    if (live != 0) fail(std::to_string(live) + " engine objects outlived their owners");
    dev->reset();
    if (const std::size_t msgs = (*ctx)->debug_messages().count(); msgs != 0) {
      const auto first = (*ctx)->debug_messages().snapshot().front();
      fail(std::to_string(msgs) + " validation message(s), first: " + first.id_name + ": " + first.text);
    }
    ctx->reset();
  }
  // ---- host: its handles outlived the engine; it destroys them itself
  host::destroy(hv);
  step(std::string("teardown: engine objects, then the host's device and instance destroyed") +
       (validation ? ", 0 validation messages" : ""));
  return 0;
}

int main(int argc, char** argv) { return cli::run_main("embed", argc, argv, embed); }

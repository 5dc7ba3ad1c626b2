// walkthrough — a scene of baked assets (screen-space LOD, morphing)
// along a scripted camera path, rendered through engine::RtMeshInstance
// exactly as the engine is meant to be used: every frame each object posts
// its Selection (only when it changed), draw_instances() runs update() of each
// instance at the frame boundary and draws the shown connectivity.
//
//   walkthrough [ASSET ...] [--scene SCENE.json] [--asset-dir DIR] [--headless | --window]
//               [--frames N] [--size WxH] [-o OUT_DIR] [--no-png] [--pixel-error P] [--lod-bias B] [--wireframe]
//               [--lod-mode full|rt|chain] [--validation] [--json]
//
// Headless (no display, or --headless): N frames offscreen on lavapipe, a PNG
// sequence OUT_DIR/frame_0000.png..., and a timing summary (frame time mean /
// p95, rebuilds, frames from a selection change until it is shown).
// With a display (engine::Window::available(), or --window): the user flies
// the camera — W/A/S/D move, Q/E down/up, Shift faster, arrow keys or
// left-drag turn — [ and ] change the pixel tolerance (and the LOD bias), ,
// and . the morph t, Space toggles the morph animation, M the LOD mode
// (with --lod-mode), Esc quits; the title shows the values.
//
// Screen-space LOD (lod "screen", the default for assets that store removal
// errors, i.e. any baked by this rtmesh): each object posts a Selection with
// the eye, the pixel tolerance (--pixel-error, default 1), the field of view
// and the image height; a vertex is kept while the geometric error at which
// the bake removed it, projected at its distance, exceeds the tolerance
// (rtm::kept_for_view). The errors are scaled with the object's placement.
// A new selection is posted when the eye has moved by more than 2 % of its
// distance to the object since the last one.
//
// LOD from camera distance (lod "distance", and the fallback for assets
// without removal errors): an object's projected radius r (pixels, from its
// bounding sphere, the camera's distance and field of view) against the
// radius at which it is drawn at full detail (0.3 of the image height):
// level = 2^bias * (r / r_full)^2 (the kept vertex fraction follows the
// projected area), clamped to [1/64, 1] and quantized to quarter octaves with
// hysteresis so a slowly moving camera does not post a new level every frame.
// Morph assets ignore the level (Selection docs); their t follows a
// ping-pong script (headless) or the keyboard.
//
// --lod-mode (issue 27) draws the LOD objects the way a game would with many
// placements, one of three ways (lod_scene.h): full detail, RT LOD through
// the engine's RtLodCache (one per asset primitive, buckets shared by the
// placements), or a meshopt LOD chain chosen by the same screen-space rule;
// M in a window switches between them. Assets are shared, not copied per
// object; morph objects stay RtMeshInstances. Without it every object is its
// own RtMeshInstance (posting its Selection), the engine's other path.
//
// An asset is a whole baked glTF scene: every primitive its default scene's
// nodes place, with its material (base-color factor, PNG/JPEG texture,
// COLOR_0). The node matrices and the object's placement are applied to the
// primitive's positions before the instance is created (the charts' uv and
// weights are unaffected; removal errors scale with the placement).
//
// Files: scene.h (the scene file), placement.h (node and object placement),
// camera.h (camera path, distance LOD), fly_camera.h (the window's camera),
// lod_scene.h (--lod-mode), stats.h (measurements); this file: the command
// line and the frame loop.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include <unistd.h>

#include <glm/glm.hpp>
#include <glm/gtc/constants.hpp>
#include <nlohmann/json.hpp>

#include "engine/gpu/context.h"
#include "engine/gpu/device.h"
#include "engine/render/materials.h"
#include "engine/render/renderer.h"
#include "engine/rt/rt_mesh_instance.h"
#include "engine/render/target.h"
#include "engine/present/window.h"
#include "rt_mesh/asset/gltf.h"

#include "camera.h"
#include "fly_camera.h"
#include "lod_scene.h"
#include "options.h"
#include "placement.h"
#include "scene.h"
#include "stats.h"

namespace fs = std::filesystem;
using namespace rtm;
using namespace rtm::engine;
using namespace walkthrough;

namespace {

struct Object {
  ObjectSpec spec;
  std::string name;
  std::vector<std::unique_ptr<RtMeshInstance>> prims;
  bool morph = false;
  glm::vec3 center{0.0f};
  float radius = 1.0f;
  Selection posted{};
  bool screen = false;     // screen-space LOD (every primitive stores removal errors)
  glm::vec3 posted_eye{0.0f};
  bool eye_posted = false;
  float log_level = 0.0f;  // quantized log2 of the level (hysteresis state)
  bool level_init = false;
};

struct PendingChange {
  std::size_t object;
  std::uint64_t request;  // of the object's first primitive (all get the same selection)
  std::uint64_t frame;
  std::chrono::steady_clock::time_point when;
};

}  // namespace

int run(int argc, char** argv) {
  Options opt = parse_options(argc, argv);
  if (opt.help) {
    std::fputs(usage(), stdout);
    return 0;
  }
  const std::vector<fs::path>& assets = opt.assets;
  const fs::path &scene_path = opt.scene_path, &asset_dir = opt.asset_dir, &out_dir = opt.out_dir;
  const bool headless = opt.headless, force_window = opt.force_window, no_png = opt.no_png, soak = opt.soak;
  const bool wireframe = opt.wireframe, validation = opt.validation, json = opt.json, frames_given = opt.frames_given;
  const int frames = opt.frames, rss_every = opt.rss_every;
  const uint32_t width = opt.width, height = opt.height;
  float lod_bias = opt.lod_bias;
  const std::optional<float> pixel_error = opt.pixel_error;
  const std::optional<double> max_rss_growth = opt.max_rss_growth;
  std::optional<LodMode> lod_mode = opt.lod_mode;

  SceneSpec scene;
  if (!scene_path.empty()) {
    scene = load_scene(scene_path, asset_dir);
  } else {
    for (std::size_t i = 0; i < assets.size(); ++i) {
      ObjectSpec s;
      s.asset = assets[i];
      s.position = {3.0f * float(i), 0.0f, 0.0f};
      s.yaw_degrees = 30.0f;
      s.t = float(i) / float(assets.size());  // phases spread
      scene.objects.push_back(s);
    }
  }

  if (pixel_error) scene.pixel_error = *pixel_error;

  // ---- mode
  bool windowed = false;
  if (!headless) {
    windowed = Window::available();
    if (force_window && !windowed) fail("--window: no window available: " + Window::unavailable_reason());
    if (!windowed)
      std::fprintf(stderr, "walkthrough: note: %s; rendering headless\n", Window::unavailable_reason().c_str());
  }

  // ---- assets (each loaded once, copied per object)
  std::map<fs::path, Asset> loaded;
  for (const ObjectSpec& s : scene.objects) {
    if (loaded.count(s.asset)) continue;
    std::error_code ec;
    if (!fs::is_regular_file(s.asset, ec)) fail(s.asset.string() + ": no such file");
    auto a = load_asset(s.asset);
    if (!a) fail(one_line(a.error().message));
    if (a->primitives.empty()) fail(s.asset.string() + ": no primitives");
    loaded.emplace(s.asset, std::move(a).value());
  }

  if (!windowed && !no_png) {
    std::error_code ec;
    fs::create_directories(out_dir, ec);
    if (ec || !fs::is_directory(out_dir))
      fail(out_dir.string() + ": cannot create the output folder (" + (ec ? ec.message() : "not a directory") + ")");
  }

  // ---- Vulkan
  ContextOptions copt;
  copt.application_name = "walkthrough";
  copt.validation = validation;
  if (windowed)
    if (Status s = Window::prepare_context_options(copt); !s) fail(s.error().message);
  auto ctx = Context::create(copt);
  if (!ctx) fail(ctx.error().message);
  Context& context = **ctx;
  auto check_messages = [&](const char* when) {
    if (context.debug_messages().count() == 0) return;
    const auto msgs = context.debug_messages().snapshot();
    fail(std::to_string(msgs.size()) + " validation message(s) " + when + "; first: " +
         one_line((msgs[0].id_name.empty() ? "" : msgs[0].id_name + ": ") + msgs[0].text));
  };

  Window window;
  if (windowed) {
    auto w = Window::create(context, {"walkthrough", width, height, true, true});
    if (!w) fail(w.error().message);
    window = std::move(w).value();
  }

  Summary sum;
  std::size_t instance_count = 0;
  RebuildStats rs_total;
  // --lod-mode: triangles drawn per frame, and the RtLodCaches' work.
  std::vector<double> frame_triangles;
  std::size_t lod_placements = 0, lod_index_bytes = 0;  // index memory: the most any frame's mode held
  std::uint64_t lod_builds = 0;
  double lod_build_cpu = 0;
  std::string device_name = context.properties().deviceName;
  std::uint64_t frames_drawn = 0;
  const float fovy = glm::radians(scene.fov_degrees);
  {
    auto dev_r = Device::create(context);
    if (!dev_r) fail(dev_r.error().message);
    Device& dev = **dev_r;
    // The application's rebuild scheduler: one pool (hardware threads) for
    // every object's rebuilds; declared before the objects, which it outlives.
    RebuildScheduler scheduler;
    // Also on an error path: present()'s copies finish before the Device
    // destroys the retired target (its deletion lists do not cover them).
    struct IdleGuard {
      Window& w;
      ~IdleGuard() { (void)w.wait_idle(); }
    } idle_guard{window};
    {
      auto ren_r = Renderer::create(dev);
      if (!ren_r) fail(ren_r.error().message);
      Renderer& ren = **ren_r;

      std::map<fs::path, std::vector<std::unique_ptr<Material>>> materials;  // outlives the objects' frames
      std::vector<Object> objects;
      // --lod-mode: the LOD objects, drawn from shared assets (morph objects stay instances).
      std::unique_ptr<LodScene> lods;
      if (lod_mode) {
        LodSceneOptions lo;
        lo.make_chain = chain_available();
        lo.log = [](const std::string& m) { std::fprintf(stderr, "walkthrough: note: %s\n", one_line(m).c_str()); };
        lods = std::make_unique<LodScene>(dev, ren, lo);
      }
      for (std::size_t i = 0; i < scene.objects.size(); ++i) {
        const ObjectSpec& s = scene.objects[i];
        const Asset& a = loaded.at(s.asset);
        bool any_morph = false;
        for (const AssetPrimitive& p : a.primitives) any_morph = any_morph || static_cast<bool>(p.morph);
        if (lods && !any_morph) {
          lods->place(lods->add_asset(s.asset.string(), a), s);
          continue;
        }
        glm::dvec3 c;
        double r;
        asset_bounds(a, c, r);
        if (!(r > 0)) fail(s.asset.string() + ": degenerate bounds");
        Object o;
        o.spec = s;
        o.name = s.asset.filename().string();
        o.center = s.position;
        o.radius = s.radius;
        for (const AssetPrimitive& p : a.primitives) o.morph = o.morph || static_cast<bool>(p.morph);
        o.screen = s.lod == "screen" && !o.morph;
        for (const AssetPrimitive& p : a.primitives) o.screen = o.screen && !p.baked.lod_error.empty();
        if (s.lod == "screen" && !o.morph && !o.screen)
          std::fprintf(stderr, "walkthrough: note: %s stores no removal errors (baked by an older rtmesh): LOD from "
                       "camera distance\n", o.name.c_str());
        objects.push_back(std::move(o));
        Object& obj = objects.back();
        // Frame 0's selection is the initial one: no rebuild needed before the first frame.
        Selection init;
        init.level = obj.morph || s.lod == "fixed" ? s.level : 1.0f;
        init.morph_t = s.t;
        obj.posted = init;
        // The asset's materials, made once per asset file.
        if (!materials.count(s.asset)) {
          auto mats = create_scene_materials(ren, a.graph, s.asset.string(), [](const std::string& w) {
            std::fprintf(stderr, "walkthrough: warning: %s\n", one_line(w).c_str());
          });
          if (!mats) fail(one_line(mats.error().message));
          materials[s.asset] = std::move(mats).value();
        }
        const auto& mats = materials[s.asset];
        // Every primitive of the asset's scene graph, where its nodes place it.
        for (const NodePlacement& n : node_placements(a)) {
          const std::size_t k = n.primitive;
          RtMeshInstanceCreateInfo info;
          info.initial = init;
          info.scheduler = &scheduler;  // one pool for every object
          auto inst = RtMeshInstance::create(dev, placed(a.primitives[k], c, double(s.radius) / r, s, n.world), info);
          if (!inst)
            fail(s.asset.string() + ": primitive " + std::to_string(k) + ": " + one_line(inst.error().message));
          const int m = a.primitives[k].source.material;
          if (m >= 0 && std::size_t(m) < mats.size()) (*inst)->set_material(mats[std::size_t(m)].get());
          obj.prims.push_back(std::move(inst).value());
          ++instance_count;
        }
      }
      std::vector<RtMeshInstance*> raw;
      for (Object& o : objects)
        for (auto& p : o.prims) raw.push_back(p.get());

      // Camera path: the scene's keyframes, or a generated fly-by.
      std::vector<glm::vec3> eyes = scene.eye, looks = scene.look;
      if (eyes.empty()) {
        glm::vec3 lo(INFINITY), hi(-INFINITY);
        for (const ObjectSpec& o : scene.objects)
          lo = glm::min(lo, o.position - o.radius), hi = glm::max(hi, o.position + o.radius);
        const glm::vec3 mid = (lo + hi) * 0.5f;
        const float extent = std::max(glm::length(hi - lo) * 0.5f, 1.0f);
        std::vector<const ObjectSpec*> order;
        for (const ObjectSpec& o : scene.objects) order.push_back(&o);
        std::sort(order.begin(), order.end(), [](auto* a, auto* b) { return a->position.x < b->position.x; });
        // Far in front of the row, then past each object at about 3.5 radii
        // (the LOD rises as it comes near), then back out above the row.
        eyes.push_back(mid + glm::vec3(-0.2f * extent, 0.6f * extent, 3.2f * extent));
        looks.push_back(mid);
        for (const ObjectSpec* o : order) {
          eyes.push_back(o->position + glm::vec3(-0.8f, 0.9f, 3.3f) * o->radius);
          looks.push_back(o->position);
        }
        eyes.push_back(mid + glm::vec3(0.3f * extent, 1.2f * extent, 3.6f * extent));
        looks.push_back(mid);
      }
      // Per-object morph t of the script at frame f.
      auto scripted_t = [&](const Object& o, double f) {
        if (o.spec.morph == "fixed") return o.spec.t;
        const double period = o.spec.period > 0 ? double(o.spec.period) : double(std::max(frames - 1, 1));
        const double t = 0.5 - 0.5 * std::cos(2.0 * glm::pi<double>() * (f / period + double(o.spec.t)));
        return float(std::round(std::clamp(t, 0.0, 1.0) * 1000.0) / 1000.0);
      };

      std::vector<PendingChange> pending;
      if (soak) {
        // The run's own statistics are stored per frame and per change: their
        // memory is taken (and touched) now, so that the resident memory the
        // soak samples is the engine's, not these vectors growing.
        const std::size_t changes = std::size_t(frames) * objects.size() + 16;
        sum.frame_ms.assign(std::size_t(frames), 0.0), sum.frame_ms.clear();
        sum.latency_frames.assign(changes, 0.0), sum.latency_frames.clear();
        sum.latency_ms.assign(changes, 0.0), sum.latency_ms.clear();
        sum.rss.assign(std::size_t(frames / rss_every + 1), {}), sum.rss.clear();
        pending.assign(changes, {}), pending.clear();
      }
      // Posts the selection of every object for this camera; records changes.
      auto post_all = [&](glm::vec3 eye, uint32_t image_h, float bias, std::optional<float> user_t, double script_f) {
        for (std::size_t i = 0; i < objects.size(); ++i) {
          Object& o = objects[i];
          Selection s = o.posted;
          if (soak) {
            // A different selection every frame: LOD level or morph t.
            const long long f = static_cast<long long>(script_f);
            if (o.morph)
              s.morph_t = float((f * 37 + static_cast<long long>(i) * 101) % 1001) / 1000.0f;
            else
              s.pixel_error = 0.0f, s.level = 0.05f + 0.95f * float((f * 53 + static_cast<long long>(i) * 17) % 997) / 996.0f;
          } else if (o.morph) {
            s.morph_t = user_t ? *user_t : scripted_t(o, script_f);
          } else if (o.screen) {
            // A new eye only when it moved by more than 2 % of its distance to the object.
            const float d = std::max(glm::length(eye - o.center), 1e-6f);
            if (!o.eye_posted || glm::length(eye - o.posted_eye) > 0.02f * d || s.pixel_error != scene.pixel_error ||
                s.viewport_height != float(image_h)) {
              s.eye = {eye.x, eye.y, eye.z};
              s.pixel_error = scene.pixel_error;
              s.fov_y = fovy;
              s.viewport_height = float(image_h);
              o.posted_eye = eye;
              o.eye_posted = true;
            }
          } else if (o.spec.lod != "fixed") {
            s.level = distance_level(o.center, o.radius, o.log_level, o.level_init, eye, fovy, image_h, bias);
          }
          if (s == o.posted) continue;
          o.posted = s;
          std::uint64_t id = 0;
          for (auto& p : o.prims) {
            const std::uint64_t r = p->post(s);
            if (!id) id = r;
          }
          pending.push_back({i, id, frames_drawn, std::chrono::steady_clock::now()});
          ++sum.changes;
        }
      };
      // After a frame was drawn: the changes whose connectivity it showed.
      auto note_shown = [&]() {
        const auto now = std::chrono::steady_clock::now();
        for (std::size_t k = 0; k < pending.size();) {
          const PendingChange& c = pending[k];
          if (objects[c.object].prims[0]->shown().request >= c.request) {
            sum.latency_frames.push_back(double(frames_drawn - c.frame));
            sum.latency_ms.push_back(std::chrono::duration<double, std::milli>(now - c.when).count());
            pending.erase(pending.begin() + static_cast<std::ptrdiff_t>(k));
          } else {
            ++k;
          }
        }
      };
      // The depth range: 0.02-200 m for the sample scene, farther for a
      // larger one (issue 27's 1 km ground), 1 : 10^4 either way.
      float scene_size = 1.0f;
      for (const ObjectSpec& o : scene.objects) scene_size = std::max(scene_size, glm::length(o.position) + o.radius);
      const float z_far = std::max(200.0f, 3.0f * scene_size), z_near = z_far / 10000.0f;
      DrawParams params;
      params.wireframe = wireframe;
      params.light_dir = {-0.4f, -0.7f, -0.6f};
      // One frame: the instances (update() of each, then their draws), and
      // with --lod-mode the LOD objects' draws for this eye.
      double lod_triangles = 0;
      auto draw_frame = [&](OffscreenTarget& target, const glm::vec3& eye) {
        if (!lods) return draw_instances(ren, target, raw, params);
        if (*lod_mode == LodMode::rt && !lods->has_caches()) {
          RtLodCacheCreateInfo ci;
          lods->make_caches(scheduler, ci);
          lods->prepare(scene.pixel_error, eye, fovy, target.height());
        }
        lods->update();
        LodFrame fr = lods->frame(*lod_mode, scene.pixel_error, eye, fovy, target.height());
        for (RtMeshInstance* inst : raw) {
          if (auto u = inst->update(); !u) return Result<DrawResult>(u.error());
          fr.draws.push_back(inst->draw_view());
          fr.triangles += double(inst->shown().index_count / 3);
        }
        lod_triangles = fr.triangles;
        frame_triangles.push_back(fr.triangles);
        lod_index_bytes = std::max(lod_index_bytes, lods->index_bytes(*lod_mode));  // the most held at once
        return ren.draw(target, fr.draws, params);
      };

      if (!windowed) {
        // ---------------------------------------------------------- headless
        auto target_r = ren.create_target(width, height);
        if (!target_r) fail(target_r.error().message);
        OffscreenTarget& target = *target_r;
        const float aspect = float(width) / float(height);
        for (int f = 0; f < frames; ++f) {
          const auto t0 = std::chrono::steady_clock::now();
          const float u = frames > 1 ? float(f) / float(frames - 1) : 0.0f;
          const glm::vec3 eye = spline(eyes, u), look = spline(looks, u);
          post_all(eye, height, lod_bias, std::nullopt, double(f));
          params.view_proj = view_projection(eye, look, {0, 1, 0}, fovy, aspect, z_near, z_far);
          auto drawn = draw_frame(target, eye);
          if (!drawn) fail(one_line(drawn.error().message));
          ++frames_drawn;
          auto img = ren.read_back(target);
          if (!img) fail(img.error().message);
          note_shown();
          sum.frame_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
          check_messages("while rendering");
          if ((f + 1) % rss_every == 0) sum.rss.push_back({f + 1, resident_mb()});
          if (!no_png) {
            const auto p0 = std::chrono::steady_clock::now();
            char name[32];
            std::snprintf(name, sizeof name, "frame_%04d.png", f);
            if (Status s = write_png(*img, (out_dir / name).string()); !s) fail((out_dir / name).string() + ": " + s.error().message);
            sum.png_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - p0).count();
          }
        }
      } else {
        // ---------------------------------------------------------- windowed
        VkExtent2D ext = window.extent();
        auto target_r = ren.create_target(std::max(ext.width, 16u), std::max(ext.height, 16u));
        if (!target_r) fail(target_r.error().message);
        OffscreenTarget target = std::move(target_r).value();
        FlyCamera fly;
        fly.start(spline(eyes, 0.0f), spline(looks, 0.0f));
        fly.speed_scale = scene_size;
        float user_t = 0.0f;
        bool animate = true;
        double anim_f = 0.0;
        auto last = std::chrono::steady_clock::now(), last_title = last;
        // --frames in a window: quit after that many frames (otherwise: until closed).
        while (!window.should_close() && (!frames_given || frames_drawn < std::uint64_t(frames))) {
          window.poll_events();
          const auto now = std::chrono::steady_clock::now();
          const float dt = std::min(std::chrono::duration<float>(now - last).count(), 0.1f);
          last = now;
          for (Key k : window.take_key_presses()) {
            if (k == Key::Escape) window.set_should_close(true);
            else if (k == Key::LeftBracket) {  // coarser
              lod_bias = std::max(lod_bias - 0.5f, -8.0f);
              scene.pixel_error = std::min(scene.pixel_error * 1.41421356f, 1000.0f);
            } else if (k == Key::RightBracket) {  // finer
              lod_bias = std::min(lod_bias + 0.5f, 8.0f);
              scene.pixel_error = std::max(scene.pixel_error / 1.41421356f, 0.01f);
            }
            else if (k == Key::Comma || k == Key::Period) {
              if (animate) {  // take over from the script at its current t
                animate = false;
                for (const Object& o : objects)
                  if (o.morph) {
                    user_t = o.posted.morph_t;
                    break;
                  }
              }
              user_t = std::clamp(user_t + (k == Key::Comma ? -0.05f : 0.05f), 0.0f, 1.0f);
              user_t = std::round(user_t * 100.0f) / 100.0f;
            } else if (k == Key::Space) animate = !animate;
            else if (k == Key::M && lods)  // full -> rt -> chain (if built) -> full
              lod_mode = *lod_mode == LodMode::full ? LodMode::rt
                         : *lod_mode == LodMode::rt && chain_available() ? LodMode::chain : LodMode::full;
          }
          fly.step(window, dt);
          const glm::vec3 fwd = fly.forward();
          if (animate) anim_f += double(dt) * 60.0 * 120.0 / double(std::max(frames - 1, 1));  // one ping-pong per ~2 s at 120 frames

          ext = window.extent();
          if (ext.width && ext.height && (ext.width != target.width() || ext.height != target.height())) {
            if (Status s = window.wait_idle(); !s) fail(s.error().message);  // present() read the old target
            auto t = ren.create_target(ext.width, ext.height);
            if (!t) fail(t.error().message);
            target = std::move(t).value();
          }
          const auto t0 = std::chrono::steady_clock::now();
          post_all(fly.eye, target.height(), lod_bias, animate ? std::nullopt : std::optional<float>(user_t), anim_f);
          params.view_proj = view_projection(fly.eye, fly.eye + fwd, {0, 1, 0}, fovy,
                                             float(target.width()) / float(target.height()), z_near, z_far);
          auto drawn = draw_frame(target, fly.eye);
          if (!drawn) fail(one_line(drawn.error().message));
          ++frames_drawn;
          note_shown();
          auto presented = window.present(target);
          if (!presented) fail(presented.error().message);
          if (!presented->presented && window.extent().width == 0)  // minimized: do not spin
            std::this_thread::sleep_for(std::chrono::milliseconds(16));
          sum.frame_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
          check_messages("while rendering");
          if (std::chrono::duration<double>(now - last_title).count() > 0.25) {
            last_title = now;
            std::ostringstream title;
            title.precision(3);
            title << "walkthrough  " << scene.pixel_error << " px  LOD bias " << lod_bias;
            if (lods) title << "  " << lod_mode_name(*lod_mode) << " (M) " << lod_triangles << " tris";
            title << "  t ";
            if (animate) title << "animated";
            else title << user_t;
            for (const Object& o : objects)
              if (o.screen) title << "  " << o.name << " " << o.prims[0]->shown().index_count / 3 << " tris";
              else title << "  " << o.name << (o.morph ? " t=" : " L=") << (o.morph ? o.posted.morph_t : o.posted.level);
            title << "  " << (sum.frame_ms.empty() ? 0.0 : sum.frame_ms.back()) << " ms";
            window.set_title(title.str());
          }
        }
        if (Status s = window.wait_idle(); !s) fail(s.error().message);
      }
      sum.pending_at_end = pending.size();
      if (lods) {
        lod_placements = lods->placements().size();
        for (const LodAsset& as : lods->assets())
          for (const LodPart& pt : as.parts)
            if (pt.cache) lod_builds += pt.cache->stats().builds, lod_build_cpu += pt.cache->stats().build_cpu_seconds;
        lods.reset();
      }
      for (const Object& o : objects)
        for (const auto& p : o.prims) {
          const RebuildStats s = p->stats();
          rs_total.rebuilds += s.rebuilds;
          rs_total.charts_rebuilt += s.charts_rebuilt;
          rs_total.total_seconds += s.total_seconds;
          rs_total.swaps += s.swaps;
        }
      objects.clear();  // instances retire their buffers through the Device
    }
    if (Status s = dev.wait_idle(); !s) fail(s.error().message);
    if (dev.live_objects() != 0) fail("internal: " + std::to_string(dev.live_objects()) + " GPU objects outlived the run");
  }
  window = Window();
  check_messages("at shutdown");

  // ---- summary (the initial build of each instance is not counted as a rebuild)
  const std::uint64_t rebuilds = rs_total.rebuilds > instance_count ? rs_total.rebuilds - instance_count : 0;
  const std::uint64_t swaps = rs_total.swaps > instance_count ? rs_total.swaps - instance_count : 0;
  const double rebuild_ms_mean = rs_total.rebuilds ? rs_total.total_seconds * 1000.0 / double(rs_total.rebuilds) : 0.0;
  // Resident memory after warm-up (the first 10 % of the frames): the largest
  // sample after it over the first sample at or past it.
  double rss_warm = 0, rss_peak = 0, rss_growth = 0;
  for (const auto& [f, mb] : sum.rss) {
    if (rss_warm == 0 && f >= std::max(1, frames / 10)) rss_warm = mb;
    if (rss_warm > 0) rss_peak = std::max(rss_peak, mb);
  }
  if (rss_warm > 0) rss_growth = 100.0 * (rss_peak - rss_warm) / rss_warm;
  nlohmann::json rss_samples = nlohmann::json::array();
  for (const auto& [f, mb] : sum.rss) rss_samples.push_back({f, mb});
  if (json) {
    nlohmann::json j = {{"mode", windowed ? "window" : "headless"},
                        {"soak", soak},
                        {"rss_mb_samples", rss_samples},
                        {"rss_mb_after_warmup", rss_warm},
                        {"rss_mb_peak_after_warmup", rss_peak},
                        {"rss_growth_percent", rss_growth},
                        {"device", device_name},
                        {"width", width},
                        {"height", height},
                        {"frames", frames_drawn},
                        {"objects", scene.objects.size()},
                        {"instances", instance_count},
                        {"lod_mode", lod_mode ? lod_mode_name(*lod_mode) : "instances"},
                        {"lod_placements", lod_placements},
                        {"triangles_mean", mean(frame_triangles)},
                        {"lod_index_bytes", lod_index_bytes},
                        {"lod_bucket_builds", lod_builds},
                        {"lod_build_cpu_ms_per_frame", frames_drawn ? 1000.0 * lod_build_cpu / double(frames_drawn) : 0.0},
                        {"frame_ms_mean", mean(sum.frame_ms)},
                        {"frame_ms_p95", percentile(sum.frame_ms, 0.95)},
                        {"frame_ms_max", max_of(sum.frame_ms)},
                        {"selection_changes", sum.changes},
                        {"rebuilds", rebuilds},
                        {"swaps", swaps},
                        {"charts_rebuilt", rs_total.charts_rebuilt},
                        {"rebuild_ms_mean", rebuild_ms_mean},
                        {"latency_frames_mean", mean(sum.latency_frames)},
                        {"latency_frames_p95", percentile(sum.latency_frames, 0.95)},
                        {"latency_frames_max", max_of(sum.latency_frames)},
                        {"latency_ms_mean", mean(sum.latency_ms)},
                        {"latency_ms_p95", percentile(sum.latency_ms, 0.95)},
                        {"changes_not_shown_at_end", sum.pending_at_end},
                        {"png_seconds", sum.png_seconds},
                        {"output", (windowed || no_png) ? "" : out_dir.string()}};
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("walkthrough (%s, %s): %llu frames %ux%u, %zu objects, %zu instances\n",
                windowed ? "window" : "headless", device_name.c_str(), static_cast<unsigned long long>(frames_drawn),
                width, height, scene.objects.size(), instance_count);
    std::printf("  frame time:        mean %.2f ms, p95 %.2f ms, max %.2f ms (post + update + draw + readback)\n",
                mean(sum.frame_ms), percentile(sum.frame_ms, 0.95), max_of(sum.frame_ms));
    if (lod_mode)
      std::printf("  --lod-mode %s:    %zu placements from shared assets, %.0f triangles a frame, index memory %.2f MB, "
                  "%llu bucket builds (%.2f CPU ms a frame)\n",
                  lod_mode_name(*lod_mode), lod_placements, mean(frame_triangles), double(lod_index_bytes) / 1e6,
                  static_cast<unsigned long long>(lod_builds),
                  frames_drawn ? 1000.0 * lod_build_cpu / double(frames_drawn) : 0.0);
    std::printf("  selection changes: %llu posted, %llu rebuilds (coalesced: %lld), %llu swaps, %llu charts, "
                "%.2f ms per rebuild\n",
                static_cast<unsigned long long>(sum.changes), static_cast<unsigned long long>(rebuilds),
                static_cast<long long>(sum.changes) - static_cast<long long>(rebuilds),
                static_cast<unsigned long long>(swaps), static_cast<unsigned long long>(rs_total.charts_rebuilt),
                rebuild_ms_mean);
    std::printf("  change -> shown:   mean %.2f frames (%.2f ms), p95 %.0f frames (%.2f ms), max %.0f frames; "
                "%llu not shown at the end\n",
                mean(sum.latency_frames), mean(sum.latency_ms), percentile(sum.latency_frames, 0.95),
                percentile(sum.latency_ms, 0.95), max_of(sum.latency_frames),
                static_cast<unsigned long long>(sum.pending_at_end));
    if (!sum.rss.empty())
      std::printf("  resident memory:   %.1f MiB after warm-up (frame %d), peak %.1f MiB after it: %+.2f %% "
                  "(%zu samples, every %d frames)\n",
                  rss_warm, std::max(1, frames / 10), rss_peak, rss_growth, sum.rss.size(), rss_every);
    if (!windowed && !no_png)
      std::printf("  wrote %s/frame_0000.png .. frame_%04d.png (PNG encoding %.2f s, not in the frame time)\n",
                  out_dir.string().c_str(), frames - 1, sum.png_seconds);
  }
  if (max_rss_growth && rss_growth > *max_rss_growth) {
    std::fprintf(stderr, "walkthrough: resident memory grew %.2f %% after warm-up (limit %.2f %%)\n", rss_growth,
                 *max_rss_growth);
    return 1;
  }
  return 0;
}

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const Failure& f) {
    std::fprintf(stderr, "walkthrough: %s\n", one_line(f.message).c_str());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "walkthrough: %s\n", one_line(e.what()).c_str());
    return 1;
  }
}

// walkthrough — a scene of baked assets (screen-space LOD, morphing)
// along a scripted camera path, rendered through engine::RtMeshInstance
// exactly as the engine is meant to be used: every frame each object posts
// its Selection (only when it changed), draw_instances() runs update() of each
// instance at the frame boundary and draws the shown connectivity.
//
//   walkthrough [ASSET ...] [--scene SCENE.json] [--asset-dir DIR] [--headless | --window]
//               [--frames N] [--size WxH] [-o OUT_DIR] [--no-png] [--pixel-error P] [--lod-bias B] [--wireframe]
//               [--validation] [--json]
//
// Headless (no display, or --headless): N frames offscreen on lavapipe, a PNG
// sequence OUT_DIR/frame_0000.png..., and a timing summary (frame time mean /
// p95, rebuilds, frames from a selection change until it is shown).
// With a display (engine::Window::available(), or --window): the user flies
// the camera — W/A/S/D move, Q/E down/up, Shift faster, arrow keys or
// left-drag turn — [ and ] change the pixel tolerance (and the LOD bias), ,
// and . the morph t, Space toggles the morph animation, Esc quits; the title
// shows the values.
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
// An asset is a whole baked glTF scene: every primitive its default scene's
// nodes place, with its material (base-color factor, PNG/JPEG texture,
// COLOR_0). The node matrices and the object's placement are applied to the
// primitive's positions before the instance is created (the charts' uv and
// weights are unaffected; removal errors scale with the placement).
//
// Files: scene.h (the scene file), placement.h (node and object placement),
// camera.h (camera path, distance LOD), stats.h (measurements); this file:
// the command line and the frame loop.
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

void parse_size(const std::string& s, uint32_t& w, uint32_t& h) {
  unsigned a = 0, b = 0;
  char x = 0, extra = 0;
  if (std::sscanf(s.c_str(), "%u%c%u%c", &a, &x, &b, &extra) != 3 || x != 'x' || a < 16 || b < 16 || a > 8192 ||
      b > 8192)
    fail("--size must be WxH with 16 <= W, H <= 8192 (got '" + s + "')");
  w = a, h = b;
}

const char* kUsage =
    "usage: walkthrough [ASSET ...] [--scene SCENE.json] [--asset-dir DIR] [--headless | --window]\n"
    "                   [--frames N] [--size WxH] [-o OUT_DIR] [--no-png] [--pixel-error P] [--lod-bias B]\n"
    "                   [--wireframe]\n"
    "                   [--validation] [--json]\n"
    "A scene of baked assets (rtmesh bake / morph-bake) along a scripted camera path. Screen-space LOD\n"
    "(a vertex stays while its removal error projects above the pixel tolerance), morph assets\n"
    "ping-pong in t. Headless (no display or --headless): N frames offscreen (lavapipe), PNGs in\n"
    "OUT_DIR, a timing summary. With a display: fly the camera (WASD/QE, Shift, arrows or left-drag),\n"
    "[ ] tolerance / LOD bias, , . morph t, Space animate, Esc quit.\n"
    "  ASSET ...        assets placed in a row (radius 1, 3 apart); or --scene (see samples/walkthrough/scene.json)\n"
    "  --asset-dir DIR  folder the scene's relative asset paths are in (default: the scene's folder)\n"
    "  --frames N       headless frames (default 120); in a window: quit after N frames\n"
    "  --size WxH       image / initial window size (default 640x360)\n"
    "  -o OUT_DIR       PNG folder (default walkthrough_out)\n"
    "  --pixel-error P  screen-space tolerance in pixels (default 1, or the scene's camera.pixel_error)\n"
    "  --lod-bias B     log2 bias on every distance level (lod \"distance\" objects; +1 = twice the vertices)\n"
    "  --validation     VK_LAYER_KHRONOS_validation; any message fails the run\n"
    "  --soak           a new selection for every object every frame (LOD level, morph t); resident memory\n"
    "                   sampled every --rss-every N frames (default 1000), its growth after the first\n"
    "                   10 % of the frames reported; --max-rss-growth P fails the run above P percent\n"
    "  --json           print the summary as one JSON object\n";

}  // namespace

int run(int argc, char** argv) {
  std::vector<fs::path> assets;
  fs::path scene_path, asset_dir, out_dir = "walkthrough_out";
  bool headless = false, force_window = false, no_png = false, wireframe = false, validation = false, json = false;
  int frames = 120;
  bool frames_given = false;
  uint32_t width = 640, height = 360;
  float lod_bias = 0.0f;
  std::optional<float> pixel_error;
  bool soak = false;
  int rss_every = 1000;
  std::optional<double> max_rss_growth;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) fail(a + ": needs a value");
      return argv[++i];
    };
    auto number = [&](const std::string& v) {
      char* end = nullptr;
      const double x = std::strtod(v.c_str(), &end);
      if (v.empty() || *end || !std::isfinite(x)) fail(a + ": not a number: '" + v + "'");
      return x;
    };
    if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (a == "--scene") scene_path = next();
    else if (a == "--asset-dir") asset_dir = next();
    else if (a == "--headless") headless = true;
    else if (a == "--window") force_window = true;
    else if (a == "--frames") {
      const double f = number(next());
      if (f < 1 || f > 100000 || f != std::floor(f)) fail("--frames must be an integer in [1, 100000]");
      frames = int(f);
      frames_given = true;
    } else if (a == "--size") parse_size(next(), width, height);
    else if (a == "-o") out_dir = next();
    else if (a == "--no-png") no_png = true;
    else if (a == "--lod-bias") {
      lod_bias = float(number(next()));
      if (std::abs(lod_bias) > 8) fail("--lod-bias must be in [-8, 8]");
    } else if (a == "--pixel-error") {
      pixel_error = float(number(next()));
      if (!(*pixel_error > 0 && *pixel_error <= 1000)) fail("--pixel-error must be in (0, 1000]");
    } else if (a == "--soak") soak = true;
    else if (a == "--rss-every") {
      const double v = number(next());
      if (v < 1 || v > 100000 || v != std::floor(v)) fail("--rss-every must be an integer in [1, 100000]");
      rss_every = int(v);
    } else if (a == "--max-rss-growth") {
      max_rss_growth = number(next());
      if (!(*max_rss_growth >= 0)) fail("--max-rss-growth must be >= 0 (percent)");
    } else if (a == "--wireframe") wireframe = true;
    else if (a == "--validation") validation = true;
    else if (a == "--json") json = true;
    else if (!a.empty() && a[0] == '-') fail("unknown option " + a + " (see --help)");
    else assets.emplace_back(a);
  }
  if (headless && force_window) fail("--headless and --window exclude each other");
  if (scene_path.empty() == assets.empty())
    fail(assets.empty() ? "no scene: give ASSET paths or --scene SCENE.json (see --help)"
                        : "give either ASSET paths or --scene, not both");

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
      for (std::size_t i = 0; i < scene.objects.size(); ++i) {
        const ObjectSpec& s = scene.objects[i];
        const Asset& a = loaded.at(s.asset);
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
        for (const Object& o : objects) lo = glm::min(lo, o.center - o.radius), hi = glm::max(hi, o.center + o.radius);
        const glm::vec3 mid = (lo + hi) * 0.5f;
        const float extent = std::max(glm::length(hi - lo) * 0.5f, 1.0f);
        std::vector<const Object*> order;
        for (const Object& o : objects) order.push_back(&o);
        std::sort(order.begin(), order.end(), [](const Object* a, const Object* b) { return a->center.x < b->center.x; });
        // Far in front of the row, then past each object at about 3.5 radii
        // (the LOD rises as it comes near), then back out above the row.
        eyes.push_back(mid + glm::vec3(-0.2f * extent, 0.6f * extent, 3.2f * extent));
        looks.push_back(mid);
        for (const Object* o : order) {
          eyes.push_back(o->center + glm::vec3(-0.8f, 0.9f, 3.3f) * o->radius);
          looks.push_back(o->center);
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
      DrawParams params;
      params.wireframe = wireframe;
      params.light_dir = {-0.4f, -0.7f, -0.6f};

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
          params.view_proj = view_projection(eye, look, {0, 1, 0}, fovy, aspect, 0.02f, 200.0f);
          auto drawn = draw_instances(ren, target, raw, params);  // update() of each, then the frame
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
        glm::vec3 eye = spline(eyes, 0.0f);
        const glm::vec3 dir0 = glm::normalize(spline(looks, 0.0f) - eye);
        float yaw = std::atan2(dir0.x, -dir0.z), pitch = std::asin(std::clamp(dir0.y, -1.0f, 1.0f));
        float scene_size = 1.0f;
        for (const Object& o : objects) scene_size = std::max(scene_size, glm::length(o.center) + o.radius);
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
          }
          const glm::vec2 drag = window.take_mouse_drag();
          const float turn = 1.5f * dt;
          yaw += drag.x * 0.005f + (window.key_down(Key::Right) ? turn : 0.0f) - (window.key_down(Key::Left) ? turn : 0.0f);
          pitch += -drag.y * 0.005f + (window.key_down(Key::Up) ? turn : 0.0f) - (window.key_down(Key::Down) ? turn : 0.0f);
          pitch = std::clamp(pitch, -1.5f, 1.5f);
          const glm::vec3 fwd(std::cos(pitch) * std::sin(yaw), std::sin(pitch), -std::cos(pitch) * std::cos(yaw));
          const glm::vec3 right = glm::normalize(glm::cross(fwd, glm::vec3(0, 1, 0)));
          const float speed = 0.4f * scene_size * dt * (window.key_down(Key::LeftShift) ? 4.0f : 1.0f);
          if (window.key_down(Key::W)) eye += fwd * speed;
          if (window.key_down(Key::S)) eye -= fwd * speed;
          if (window.key_down(Key::D)) eye += right * speed;
          if (window.key_down(Key::A)) eye -= right * speed;
          if (window.key_down(Key::E)) eye.y += speed;
          if (window.key_down(Key::Q)) eye.y -= speed;
          if (animate) anim_f += double(dt) * 60.0 * 120.0 / double(std::max(frames - 1, 1));  // one ping-pong per ~2 s at 120 frames

          ext = window.extent();
          if (ext.width && ext.height && (ext.width != target.width() || ext.height != target.height())) {
            if (Status s = window.wait_idle(); !s) fail(s.error().message);  // present() read the old target
            auto t = ren.create_target(ext.width, ext.height);
            if (!t) fail(t.error().message);
            target = std::move(t).value();
          }
          const auto t0 = std::chrono::steady_clock::now();
          post_all(eye, target.height(), lod_bias, animate ? std::nullopt : std::optional<float>(user_t), anim_f);
          params.view_proj = view_projection(eye, eye + fwd, {0, 1, 0}, fovy,
                                             float(target.width()) / float(target.height()), 0.02f, 200.0f);
          auto drawn = draw_instances(ren, target, raw, params);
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
            title << "walkthrough  " << scene.pixel_error << " px  LOD bias " << lod_bias << "  t ";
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

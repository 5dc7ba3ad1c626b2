// rtmesh render — one offscreen frame of a baked asset on lavapipe: each
// primitive an RT mesh instance, rebuilt by its worker for --level / --t.
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>
#include <system_error>

#include "cli.h"
#include "commands.h"
#include "engine/gpu/context.h"
#include "engine/gpu/device.h"
#include "engine/render/materials.h"
#include "engine/render/renderer.h"
#include "engine/rt/rt_mesh_instance.h"
#include "engine/render/target.h"
#include "rt_mesh/asset/gltf.h"

#include <glm/gtc/type_ptr.hpp>


int cmd_render(const std::vector<std::string>& argv) {
  cli::Args args("render", "rtmesh render ASSET -o OUT.png [--t T] [--level L] [--size WxH] [--wireframe] [--charts] [--json]",
                 R"(Renders a baked asset offscreen (Vulkan, lavapipe when headless) with its connectivity rebuilt
for LOD level L (1 = full detail) and morph t, the camera fitting the bounding sphere.
Draws the default scene: node transforms, materials (base-color factor and PNG/JPEG texture, COLOR_0).)");
  args.positional("ASSET", "baked asset (.gltf/.glb from rtmesh bake)")
      .option("-o", "OUT.png", "output image")
      .option("--level", "L", "LOD level in [0, 1]", "1")
      .option("--t", "T", "morph parameter in [0, 1]", "0")
      .option("--size", "WxH", "image size", "512x512")
      .option("--view", "X,Y,Z", "direction from the center to the camera", "0.3,0.2,1")
      .flag("--wireframe", "dark edge overlay")
      .flag("--charts", "color by chart")
      .flag("--verify", "check every chart against the stored triangles first; a primitive that fails is drawn from its stored full-detail triangles (with a warning)")
      .flag("--validation", "enable VK_LAYER_KHRONOS_validation; fail on its warnings and errors (loader notes, e.g. about VK_INSTANCE_LAYERS, are not failures)")
      .flag("--force", "overwrite OUT if it exists")
      .flag("--json", "print one JSON object on stdout");
  if (!args.parse(argv)) return 0;
  const std::filesystem::path in = args.get("ASSET"), out = args.get("-o");
  if (out.empty()) throw cli::UsageError{"render: -o OUT.png is required"};
  cli::check_output(out, args.flag_set("--force"));
  const double level = args.number("--level"), t = args.number("--t");
  if (!(level >= 0 && level <= 1)) throw cli::UsageError{"render: --level must be in [0, 1]"};
  if (!(t >= 0 && t <= 1)) throw cli::UsageError{"render: --t must be in [0, 1]"};
  uint32_t width = 0, height = 0;
  cli::parse_size(args.get("--size"), 1, 16384, width, height, "render: --size");
  glm::vec3 view{0.3f, 0.2f, 1.0f};
  {
    std::istringstream s(args.get("--view"));
    char c1 = 0, c2 = 0;
    if (!(s >> view.x >> c1 >> view.y >> c2 >> view.z) || c1 != ',' || c2 != ',' || glm::length(view) == 0.0f)
      throw cli::UsageError{"render: --view must be X,Y,Z, not all zero"};
  }

  const auto t0 = std::chrono::steady_clock::now();
  auto asset = rtm::load_asset(in);
  if (!asset) throw cli::Failure{asset.error().message};
  if (asset->primitives.empty()) throw cli::Failure{in.string() + ": no primitives"};

  using namespace rtm::engine;
  ContextOptions copt;
  copt.validation = args.flag_set("--validation");
  auto ctx = Context::create(copt);
  if (!ctx) throw cli::Failure{ctx.error().message};
  std::string result_error;
  CpuImage image;
  rtm::engine::RebuildStats stats_sum;
  std::size_t triangles = 0, fallbacks = 0;
  bool wire_skipped = false;
  {
    auto dev = Device::create(**ctx);
    if (!dev) throw cli::Failure{dev.error().message};
    {
      auto ren = Renderer::create(**dev);
      if (!ren) throw cli::Failure{ren.error().message};
      const rtm::Selection sel{float(level), float(t)};
      // Materials: base-color factor and texture; an image this renderer
      // cannot decode (KTX2, ...) leaves the factor alone, with one warning.
      const rtm::SceneGraph& graph = asset->graph;
      auto mats = create_scene_materials(**ren, graph, in.string(), [](const std::string& w) {
        std::fprintf(stderr, "rtmesh render: warning: %s\n", w.c_str());
      });
      if (!mats) throw cli::Failure{mats.error().message};
      std::vector<std::unique_ptr<Material>> materials = std::move(mats).value();
      std::vector<std::unique_ptr<RtMeshInstance>> instances;
      std::vector<int> prim_mesh, prim_material;
      for (std::size_t i = 0; i < asset->primitives.size(); ++i) {
        prim_mesh.push_back(asset->primitives[i].source.gltf_mesh);
        prim_material.push_back(asset->primitives[i].source.material);
        RtMeshInstanceCreateInfo info;
        info.initial = sel;
        info.verify = args.flag_set("--verify");
        // A primitive whose connectivity data fails a check draws its stored triangles; say so once.
        info.log = [](const std::string& m) { std::fprintf(stderr, "rtmesh render: warning: %s\n", m.c_str()); };
        auto inst = RtMeshInstance::create(**dev, std::move(asset->primitives[i]), info);
        if (!inst) throw cli::Failure{in.string() + ": primitive " + std::to_string(i) + ": " + inst.error().message};
        instances.push_back(std::move(inst).value());
      }
      // What is drawn: every primitive of every mesh the default scene's nodes
      // place, with the node's world matrix (a primitive no node places: once,
      // untransformed).
      struct Placed {
        std::size_t primitive;
        glm::mat4 world;
      };
      std::vector<Placed> placed;
      std::vector<std::uint8_t> is_placed(instances.size(), 0);
      for (const rtm::MeshInstance& node : graph.instances)
        for (std::size_t i = 0; i < instances.size(); ++i)
          if (prim_mesh[i] == node.mesh) placed.push_back({i, glm::make_mat4(node.world)}), is_placed[i] = 1;
      for (std::size_t i = 0; i < instances.size(); ++i)
        if (!is_placed[i]) placed.push_back({i, glm::mat4(1.0f)});
      // Camera: the union of the placed primitives' bounding spheres.
      auto sphere = [&](const Placed& p) {
        const glm::mat4& w = p.world;
        const float scale = std::max({glm::length(glm::vec3(w[0])), glm::length(glm::vec3(w[1])),
                                      glm::length(glm::vec3(w[2]))});
        return std::pair{glm::vec3(w * glm::vec4(instances[p.primitive]->center(), 1.0f)),
                         instances[p.primitive]->radius() * scale};
      };
      glm::vec3 lo(INFINITY), hi(-INFINITY);
      for (const Placed& p : placed) {
        const auto [c, r] = sphere(p);
        lo = glm::min(lo, c - r), hi = glm::max(hi, c + r);
      }
      const glm::vec3 center = (lo + hi) * 0.5f;
      float radius = 0.0f;
      for (const Placed& p : placed) {
        const auto [c, r] = sphere(p);
        radius = std::max(radius, glm::length(c - center) + r);
      }
      const float aspect = float(width) / float(height), fovy = glm::radians(40.0f);
      float half = std::tan(fovy / 2);
      if (aspect < 1.0f) half *= aspect;
      const float dist = radius / std::sin(std::atan(half * 0.92f));
      const glm::vec3 dir = glm::normalize(view);
      const glm::vec3 up = std::abs(dir.y) > 0.99f ? glm::vec3(0, 0, 1) : glm::vec3(0, 1, 0);
      DrawParams p;
      p.view_proj = view_projection(center + dir * dist, center, up, fovy, aspect, dist * 0.05f, dist + 2 * radius);
      p.wireframe = args.flag_set("--wireframe");
      p.chart_colors = args.flag_set("--charts");

      auto target = (*ren)->create_target(width, height);
      if (!target) throw cli::Failure{target.error().message};
      std::vector<MeshDraw> draws;
      for (auto& inst : instances)
        if (auto u = inst->update(); !u) throw cli::Failure{u.error().message};
      for (const Placed& pl : placed) {
        MeshDraw d = instances[pl.primitive]->draw_view();
        d.model = pl.world;
        const int m = prim_material[pl.primitive];
        if (m >= 0 && std::size_t(m) < materials.size()) d.material = materials[std::size_t(m)].get();
        draws.push_back(d);
      }
      auto drawn = (*ren)->draw(*target, draws, p);
      if (!drawn) throw cli::Failure{drawn.error().message};
      wire_skipped = drawn->wireframe_skipped;
      auto img = (*ren)->read_back(*target);
      if (!img) throw cli::Failure{img.error().message};
      image = std::move(img).value();
      for (auto& inst : instances) {
        triangles += inst->shown().index_count / 3;
        const auto s = inst->stats();
        stats_sum.rebuilds += s.rebuilds;
        stats_sum.total_seconds += s.total_seconds;
        fallbacks += s.fallback;
      }
    }
    if (rtm::Status s = (*dev)->wait_idle(); !s) throw cli::Failure{s.error().message};
  }
  if ((*ctx)->debug_messages().count() > 0)
    throw cli::Failure{"validation messages:\n" + (*ctx)->debug_messages().to_string()};
  if (rtm::Status s = write_png(image, out.string()); !s) throw cli::Failure{s.error().message};
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (wire_skipped) std::fprintf(stderr, "rtmesh render: note: the device has no fillModeNonSolid; no wireframe\n");
  if (args.flag_set("--json")) {
    cli::print_json({{"output", out.string()},
                     {"width", width},
                     {"height", height},
                     {"level", level},
                     {"t", t},
                     {"primitives", asset->primitives.size()},
                     {"triangles", triangles},
                     {"device", (*ctx)->properties().deviceName},
                     {"rebuild_seconds", stats_sum.total_seconds},
                     {"fallback_primitives", fallbacks},
                     {"seconds", seconds}});
  } else {
    std::printf("%s: %ux%u, level %.3g, t %.3g, %zu triangles (%s)\n", out.string().c_str(), width, height, level, t,
                triangles, (*ctx)->properties().deviceName);
  }
  return 0;
}

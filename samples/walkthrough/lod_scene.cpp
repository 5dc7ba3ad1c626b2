// The three ways of drawing a scene's LOD assets (lod_scene.h).
#include "lod_scene.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <glm/gtc/matrix_transform.hpp>

#if RTMESH_WALKTHROUGH_MESHOPT
#include <meshoptimizer.h>
#endif

#include "engine/rt/rt_mesh_instance.h"
#include "placement.h"
#include "rt_mesh/asset/gltf.h"
#include "rt_mesh/runtime/vertex_data.h"

namespace walkthrough {

using namespace rtm::engine;

LodMode parse_lod_mode(const std::string& s, const std::string& option) {
  if (s == "full") return LodMode::full;
  if (s == "rt") return LodMode::rt;
  if (s == "chain") return LodMode::chain;
  fail(option + ": '" + s + "' is not a mode (full, rt, chain)");
}

const char* lod_mode_name(LodMode m) {
  switch (m) {
    case LodMode::full: return "full";
    case LodMode::rt: return "rt";
    case LodMode::chain: return "chain";
  }
  return "?";
}

bool chain_available() { return RTMESH_WALKTHROUGH_MESHOPT != 0; }

double LodPlacement::distance_to(const glm::vec3& eye) const {
  return std::max(0.5, double(glm::length(center - eye)) - double(radius));
}

LodScene::LodScene(Device& device, Renderer& renderer, LodSceneOptions options)
    : device_(device), renderer_(renderer), options_(std::move(options)) {
  if (options_.make_chain && !chain_available())
    fail("the LOD chain needs meshoptimizer, which this build was configured without");
  if (options_.chain_levels < 1 || options_.chain_levels > 16) fail("the chain needs 1 to 16 levels");
  if (!(options_.chain_ratio > 0 && options_.chain_ratio < 1)) fail("the chain ratio must be in (0, 1)");
}

LodScene::~LodScene() = default;

void LodScene::note(const std::string& m) const {
  if (options_.log) options_.log(m);
  else std::fprintf(stderr, "%s\n", m.c_str());
}

namespace {

Buffer upload(Device& device, const void* data, std::size_t bytes, VkBufferUsageFlags usage, const std::string& what) {
  auto b = device.create_buffer({std::max<std::size_t>(bytes, 16), usage, MemoryUsage::upload, data});
  if (!b) fail(what + ": " + b.error().message);
  return std::move(b).value();
}

}  // namespace

std::size_t LodScene::add_asset(const std::string& file) {
  if (auto it = asset_of_.find(file); it != asset_of_.end()) return it->second;
  auto loaded = rtm::load_asset(file);
  if (!loaded) fail(one_line(loaded.error().message));
  return add_asset(file, *loaded);
}

std::size_t LodScene::add_asset(const std::string& file, const rtm::Asset& a) {
  if (auto it = asset_of_.find(file); it != asset_of_.end()) return it->second;
  if (a.primitives.empty()) fail(file + ": no primitives");
  LodAsset as;
  as.file = file;
  asset_bounds(a, as.center, as.radius);
  if (!(as.radius > 0)) fail(file + ": degenerate bounds");
  auto mats = create_scene_materials(renderer_, a.graph, file, [&](const std::string& w) { note("warning: " + w); });
  if (!mats) fail(one_line(mats.error().message));
  as.materials = std::move(mats).value();
  for (const NodePlacement& np : node_placements(a)) {
    const rtm::AssetPrimitive& prim = a.primitives[np.primitive];
    if (prim.morph) continue;
    LodPart& pt = as.parts.emplace_back();
    pt.prim = prim;
    pt.node = glm::mat4(np.world);
    pt.node_scale = float(std::max({glm::length(glm::dvec3(np.world[0])), glm::length(glm::dvec3(np.world[1])),
                                    glm::length(glm::dvec3(np.world[2]))}));
    const int mat = pt.prim.source.material;
    pt.material = mat >= 0 && std::size_t(mat) < as.materials.size() ? as.materials[std::size_t(mat)].get() : nullptr;
    pt.flat = rtm::draws_flat_normals(pt.prim);
    const std::vector<MeshVertex> verts = rt_mesh_vertices(pt.prim);
    pt.vertices = upload(device_, verts.data(), verts.size() * sizeof(MeshVertex), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT,
                         file + ": vertices");
    std::vector<std::uint32_t> full;
    full.reserve(3 * pt.prim.source.mesh.triangles.size());
    for (const rtm::Tri& t : pt.prim.source.mesh.triangles) full.insert(full.end(), {t[0], t[1], t[2]});
    const int levels = options_.make_chain ? options_.chain_levels : 1;
#if RTMESH_WALKTHROUGH_MESHOPT
    // The chain simplifies the attribute-welded triangles (same position,
    // uv, normal, colour: one vertex), as an engine's import would: an
    // unindexed primitive (the Fox) would not simplify at all.
    std::vector<float> pos;
    std::vector<std::uint32_t> welded;
    float scale = 1;
    if (levels > 1) {
      pos.reserve(3 * verts.size());
      for (const MeshVertex& v : verts) pos.insert(pos.end(), {v.position.x, v.position.y, v.position.z});
      const std::vector<std::uint32_t> weld = rtm::attribute_weld(pt.prim.source);
      welded.reserve(full.size());
      for (std::uint32_t v : full) welded.push_back(v < weld.size() ? weld[v] : v);
      scale = meshopt_simplifyScale(pos.data(), verts.size(), 12);
    }
#endif
    for (int level = 0; level < levels; ++level) {
      std::vector<std::uint32_t> idx = full;
      float err = 0;
#if RTMESH_WALKTHROUGH_MESHOPT
      if (level > 0) {
        const std::size_t want = std::max<std::size_t>(
            3, std::size_t(double(full.size() / 3) * std::pow(options_.chain_ratio, level)) * 3);
        idx.resize(meshopt_simplify(idx.data(), welded.data(), welded.size(), pos.data(), verts.size(), 12, want, 1.0f,
                                    0, &err));
        err *= scale;
      }
#endif
      pt.chain.push_back(upload(device_, idx.data(), idx.size() * 4, VK_BUFFER_USAGE_INDEX_BUFFER_BIT, file + ": chain"));
      pt.chain_count.push_back(std::uint32_t(idx.size()));
      pt.chain_error.push_back(err);
      pt.chain_index_bytes += idx.size() * sizeof(std::uint32_t);
    }
  }
  if (as.parts.empty()) {
    note(file + ": no LOD primitive (a morph asset): left out");
    asset_of_.emplace(file, kNoLod);
    return kNoLod;
  }
  assets_.push_back(std::move(as));
  asset_of_.emplace(file, assets_.size() - 1);
  return assets_.size() - 1;
}

void LodScene::place(std::size_t asset, const ObjectSpec& o) {
  if (asset >= assets_.size()) fail("internal: no asset " + std::to_string(asset));
  const LodAsset& as = assets_[asset];
  LodPlacement& pl = placements_.emplace_back();
  pl.asset = asset;
  pl.scale = float(double(o.radius) / std::max(as.radius, 1e-12));
  pl.radius = o.radius, pl.center = o.position;
  // placement.h's placed(), as a matrix: recentred, scaled, squashed, turned, moved.
  glm::mat4 m = glm::translate(glm::mat4(1.0f), o.position);
  m = glm::rotate(m, glm::radians(o.yaw_degrees), glm::vec3(0, 1, 0));
  m = glm::scale(m, glm::vec3(1.0f, o.squash_y, 1.0f));
  m = glm::scale(m, glm::vec3(pl.scale));
  pl.model = glm::translate(m, -glm::vec3(as.center));
}

void LodScene::make_caches(rtm::RebuildScheduler& scheduler, const RtLodCacheCreateInfo& info) {
  drop_caches();
  RtLodCacheCreateInfo in = info;
  in.scheduler = &scheduler;
  for (LodAsset& as : assets_)
    for (LodPart& pt : as.parts) {
      auto c = RtLodCache::create(device_, pt.prim, in);
      if (!c) fail(as.file + ": RtLodCache: " + one_line(c.error().message));
      pt.cache = std::move(c).value();
      pt.cache->set_material(pt.material);
    }
  caches_ = true;
}

void LodScene::drop_caches() {
  for (LodAsset& as : assets_)
    for (LodPart& pt : as.parts) pt.cache.reset();  // buffers retire through the Device
  caches_ = false;
}

namespace {

double part_error(const LodPlacement& pl, const LodPart& pt, const glm::vec3& eye, float P, float fov, std::uint32_t h) {
  return RtLodCache::screen_error(pl.distance_to(eye), P, fov, float(h), double(pl.scale * pt.node_scale));
}

}  // namespace

void LodScene::prepare(float P, const glm::vec3& eye, float fov, std::uint32_t h, std::chrono::milliseconds timeout) {
  if (!caches_) fail("internal: prepare() without caches");
  std::map<const LodPart*, std::vector<double>> errors;
  for (const LodPlacement& pl : placements_)
    for (const LodPart& pt : assets_[pl.asset].parts) errors[&pt].push_back(part_error(pl, pt, eye, P, fov, h));
  for (auto& [pt, e] : errors)
    if (rtm::Status s = pt->cache->prepare(e, timeout); !s) fail(one_line(s.error().message));
}

void LodScene::update() {
  for (LodAsset& as : assets_)
    for (LodPart& pt : as.parts)
      if (pt.cache)
        if (auto u = pt.cache->update(); !u) fail(as.file + ": " + one_line(u.error().message));
}

LodFrame LodScene::frame(LodMode mode, float P, const glm::vec3& eye, float fov, std::uint32_t h) {
  if (mode == LodMode::rt && !caches_) fail("internal: the rt mode without caches");
  if (mode == LodMode::chain && !options_.make_chain) fail("internal: the chain mode without a chain");
  LodFrame out;
  out.draws.reserve(draw_count());
  for (const LodPlacement& pl : placements_)
    for (LodPart& pt : assets_[pl.asset].parts) {
      const glm::mat4 model = pl.model * pt.node;
      MeshDraw d{};
      if (mode == LodMode::rt) {
        d = pt.cache->draw(part_error(pl, pt, eye, P, fov, h), model);
      } else {
        std::size_t level = 0;
        if (mode == LodMode::chain) {
          // The same rule as rt: the coarsest level whose error is within the screen-space error.
          const double allowed = part_error(pl, pt, eye, P, fov, h);
          for (std::size_t k = 1; k < pt.chain.size(); ++k)
            if (double(pt.chain_error[k]) <= allowed) level = k;
        }
        d.vertices = pt.vertices.vk(), d.indices = pt.chain[level].vk(), d.index_count = pt.chain_count[level];
        d.model = model, d.material = pt.material, d.flat_normals = pt.flat;
      }
      out.triangles += double(d.index_count / 3);
      out.draws.push_back(d);
    }
  return out;
}

std::size_t LodScene::draw_count() const {
  std::size_t n = 0;
  for (const LodPlacement& pl : placements_) n += assets_[pl.asset].parts.size();
  return n;
}

std::size_t LodScene::index_bytes(LodMode mode) const {
  std::size_t bytes = 0;
  for (const LodAsset& as : assets_)
    for (const LodPart& pt : as.parts) {
      if (mode == LodMode::full) bytes += std::size_t(pt.chain_count[0]) * sizeof(std::uint32_t);
      else if (mode == LodMode::chain) bytes += pt.chain_index_bytes;
      else if (pt.cache) bytes += pt.cache->stats().index_bytes;
    }
  return bytes;
}

}  // namespace walkthrough

// walkthrough/lod_scene.h — one scene's LOD assets drawn three ways (issue
// 27), for the walkthrough's --lod-mode and for scene_bench:
//   full   every placement at full detail (the stored triangles);
//   rt     screen-space RT LOD through the engine's RtLodCache: one cache per
//          asset primitive, index lists rebuilt per error bucket on the
//          RebuildScheduler and shared by every placement in the bucket;
//   chain  a meshopt LOD chain per asset primitive (full, then
//          meshopt_simplify to r, r^2 ... of the triangles), each level with
//          its result error times meshopt_simplifyScale; per placement per
//          frame the coarsest level whose error is within the placement's
//          screen-space error.
// Both LOD modes project with one rule (RtLodCache::screen_error): P pixels
// at the distance from the eye to the placement's bounding sphere (at least
// 0.5 m), under the placement's scale and its node's.
//
// Assets are loaded once per file and shared by their placements (one vertex
// buffer per primitive for every mode). Morph primitives are left out (their
// connectivity follows t: the walkthrough's instances draw them).
// Errors are thrown as Failure naming the file. Threads: the render thread.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "engine/gpu/buffer.h"
#include "engine/gpu/device.h"
#include "engine/render/materials.h"
#include "engine/render/renderer.h"
#include "engine/rt/rt_lod_cache.h"
#include "rt_mesh/asset/gltf.h"
#include "rt_mesh/asset/scene.h"
#include "rt_mesh/runtime/scheduler.h"
#include "scene.h"

namespace walkthrough {

enum class LodMode { full, rt, chain };
/// "full", "rt" or "chain"; anything else fails naming the option.
LodMode parse_lod_mode(const std::string& s, const std::string& option);
const char* lod_mode_name(LodMode m);
/// Whether this build can draw the chain (it needs meshoptimizer).
bool chain_available();

struct LodSceneOptions {
  int chain_levels = 6;      ///< levels of the chain, full detail included
  double chain_ratio = 0.5;  ///< triangles of a level over the one before
  bool make_chain = true;    ///< false: no chain (its modes fail)
  std::function<void(const std::string&)> log;  ///< notes (null: stderr)
};

/// One primitive of an asset as its node places it.
struct LodPart {
  rtm::AssetPrimitive prim;
  glm::mat4 node{1.0f};
  float node_scale = 1.0f;  ///< the node's largest axis scale
  rtm::engine::Buffer vertices;
  std::vector<rtm::engine::Buffer> chain;  ///< level 0 = full detail (the stored triangles)
  std::vector<std::uint32_t> chain_count;  ///< indices per level
  std::vector<float> chain_error;          ///< model units
  std::size_t chain_index_bytes = 0;       ///< every level's indices, full detail's included
  const rtm::engine::Material* material = nullptr;
  bool flat = false;
  std::unique_ptr<rtm::engine::RtLodCache> cache;  ///< rt mode (make_caches)
};

struct LodAsset {
  std::string file;
  std::vector<LodPart> parts;
  std::vector<std::unique_ptr<rtm::engine::Material>> materials;
  glm::dvec3 center{0.0};
  double radius = 1;
};

struct LodPlacement {
  std::size_t asset = 0;
  glm::mat4 model{1.0f};   ///< world from the asset's node space
  glm::vec3 center{0.0f};  ///< world
  float radius = 1.0f, scale = 1.0f;
  double distance_to(const glm::vec3& eye) const;
};

/// What one frame drew.
struct LodFrame {
  std::vector<rtm::engine::MeshDraw> draws;
  double triangles = 0;
};

class LodScene {
 public:
  LodScene(rtm::engine::Device& device, rtm::engine::Renderer& renderer, LodSceneOptions options = {});
  ~LodScene();
  LodScene(const LodScene&) = delete;
  LodScene& operator=(const LodScene&) = delete;

  static constexpr std::size_t kNoLod = SIZE_MAX;
  /// Loads a file once (its parts, materials and chains); returns its index,
  /// or kNoLod when it has no LOD primitive (a morph asset; noted once).
  std::size_t add_asset(const std::string& file);
  /// The same from an asset loaded already (copied).
  std::size_t add_asset(const std::string& file, const rtm::Asset& asset);
  /// Places an asset as the walkthrough places an object (recentred, scaled
  /// to its radius, squashed, turned, moved).
  void place(std::size_t asset, const ObjectSpec& object);

  /// One RtLodCache per part (replacing any), on `scheduler`.
  void make_caches(rtm::RebuildScheduler& scheduler, const rtm::engine::RtLodCacheCreateInfo& info);
  void drop_caches();
  bool has_caches() const { return caches_; }
  /// Builds the rt buckets of the frame seen from `eye` before it is drawn.
  void prepare(float pixel_error, const glm::vec3& eye, float fov_y, std::uint32_t height,
               std::chrono::milliseconds timeout = std::chrono::seconds(120));
  /// Frame boundary of the rt mode: every cache's update(). Outside a frame.
  void update();
  /// The draws of a frame seen from `eye` (full ignores the pixel error).
  LodFrame frame(LodMode mode, float pixel_error, const glm::vec3& eye, float fov_y, std::uint32_t height);

  std::vector<LodAsset>& assets() { return assets_; }
  const std::vector<LodPlacement>& placements() const { return placements_; }
  std::size_t draw_count() const;
  /// Index memory: the chain's levels (chain), the held buckets (rt), the stored lists (full).
  std::size_t index_bytes(LodMode mode) const;

 private:
  rtm::engine::Device& device_;
  rtm::engine::Renderer& renderer_;
  LodSceneOptions options_;
  std::vector<LodAsset> assets_;
  std::map<std::string, std::size_t> asset_of_;
  std::vector<LodPlacement> placements_;
  bool caches_ = false;
  void note(const std::string& m) const;
};

}  // namespace walkthrough

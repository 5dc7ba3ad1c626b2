// engine/rt_lod_cache.h — one baked LOD primitive drawn by many placements
// (issue 27 item 4): index lists rebuilt once per error bucket and shared by
// every placement whose screen-space error falls in it, instead of one
// RtMeshInstance (own vertex buffer, three full-size index slots, one rebuild
// per frame) per placement.
//
// Buckets. Bucket b is the view-independent error threshold
// tau_b = 2^(b * bucket_octaves) model units: every vertex whose removal
// error (lod_error) exceeds tau_b is kept, the regular triangulation of the
// kept points is rebuilt (PrimitiveRebuilder, incrementally from the bucket
// built before) and copied into an index buffer of its exact size, drawn over
// the cache's one vertex buffer. A placement seen at distance d (to its
// bounding sphere) with pixel error P and focal length f (pixels) under a
// model scale s may show any error up to P d / (f s) (screen_error); it takes
// the bucket with the largest tau_b at or below that, so it never shows more
// error than asked.
//
// Jobs. draw() of a bucket that is not built asks for it; the build runs as
// the cache's SerialTask on the RebuildScheduler (the application's pool or a
// host job system, runtime/scheduler.h), one job per cache at a time, the
// queued bucket nearest the last one built first (the incremental rebuild's
// cost is the change); a request no draw() repeated in the frame before is
// dropped unbuilt (the camera moved on). update() on the render thread
// uploads what the job finished and frees buckets no draw() used for
// evict_frames updates, or
// sooner while the buckets hold more than index_budget (their buffers retire
// through the Device's frame fences). Until its bucket is
// built a placement draws the nearest built bucket finer than it (more
// detail, never more error), else the nearest coarser one; a built bucket up
// to reuse_finer steps finer than the one asked is drawn without asking for
// it (hysteresis: less error, a few more triangles); the bucket of
// RtLodCacheCreateInfo::initial_error is built in create() and never
// evicted, so there is always one to draw.
//
// Index buffers live in host-visible memory (MemoryUsage::upload): where it
// is also device-local (lavapipe, integrated GPUs, resizable BAR) that is
// what the GPU reads; on a discrete GPU without it they are read over the bus
// (no staging copy yet; RtMeshInstance has one).
//
// Not for morph assets (their connectivity depends on t: RtMeshInstance).
//
// Threads: create(), destruction: owner, no other call in progress, the
// Device outside a frame; update(), draw(), prepare(): the render thread;
// stats(): any thread. The scheduler and the Device outlive the cache.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "engine/gpu/buffer.h"
#include "engine/gpu/device.h"
#include "engine/render/renderer.h"
#include "rt_mesh/asset/scene.h"
#include "rt_mesh/core/result.h"
#include "rt_mesh/runtime/rebuilder.h"
#include "rt_mesh/runtime/scheduler.h"

namespace rtm::engine {

struct RtLodCacheCreateInfo {
  /// Where the builds run; null: RebuildScheduler::shared().
  RebuildScheduler* scheduler = nullptr;
  /// Bucket step in octaves of error (> 0): 0.5 = thresholds a factor
  /// sqrt(2) apart. Smaller: closer to the asked error (fewer triangles),
  /// more buckets to build and hold.
  double bucket_octaves = 0.5;
  /// A placement whose bucket is not built draws a built bucket up to this
  /// many steps finer (less error than asked) without asking for its own
  /// (0: always its own). 1: on scene_bench's six 933k-vertex statues the
  /// builds went 24-32 -> 12 and the build CPU 13-16 -> 8.3-8.6 ms a frame
  /// for 10-17 % more triangles drawn.
  std::uint32_t reuse_finer = 1;
  /// update() calls a bucket may go undrawn before it is freed (> 0), even
  /// under index_budget: a minute at 60 frames a second. The budget is what
  /// frees buckets while a scene is in use; a short time limit only made the
  /// cache build again what a moving camera asked for a moment later
  /// (scene_bench's path at 0.79 m a frame: 30 frames, 1802 builds and
  /// 4.1 ms a frame; 3000, 291 builds and 1.9 ms, 36 -> 40 MB of indices).
  std::uint32_t evict_frames = 3600;
  /// A soft cap on the buckets' index memory, as a multiple of the
  /// full-detail index list (0: none). Above it update() frees the buckets
  /// not drawn in the last frame, least recently drawn first, before their
  /// evict_frames are up (buckets drawn in the last frame and the pinned one
  /// stay, so the cap can be exceeded). 1.5 holds less than a meshopt chain
  /// of halving levels (1 + 1/2 + 1/4 ... = 2x).
  double index_budget = 1.5;
  /// The cap is never below this many bytes: a small asset's buckets are
  /// cheap to hold and its many placements would otherwise evict and rebuild
  /// them frame after frame.
  std::size_t index_budget_floor = std::size_t(1) << 20;
  /// The bucket built in create() and kept for good (model units; <= 0: a
  /// hundredth of the bounding radius).
  double initial_error = 0;
  /// Untrusted assets: verify every chart's full-detail rebuild at creation
  /// (verify_charts); on a mismatch every bucket is the stored triangles.
  bool verify = false;
  /// Told once, from the job's thread, when the asset falls back to its stored
  /// triangles. Null: one line on stderr. Thread-safe.
  std::function<void(const std::string&)> log = {};
};

struct RtLodCacheStats {
  std::uint64_t builds = 0;     ///< buckets built (an evicted bucket asked again is built again)
  std::uint64_t evictions = 0;  ///< buckets freed unused (evict_frames or index_budget)
  std::uint64_t dropped = 0;    ///< requests dropped unbuilt: no draw asked for them in the last frame
  std::size_t buckets = 0;      ///< built and held now
  std::size_t queued = 0;       ///< asked, not built yet
  std::size_t index_bytes = 0;  ///< the held buckets' index buffers now
  std::size_t index_bytes_peak = 0;
  double build_seconds = 0;     ///< the jobs' rebuild + copy time, total (wall clock)
  /// The CPU time of that work, summed over the threads it ran on (the job's
  /// and the executor's helpers for its charts): what the builds cost the
  /// machine, without the time they waited for a core.
  double build_cpu_seconds = 0;
  std::size_t charts_rebuilt = 0;
  bool fallback = false;
  std::string fallback_reason;
};

class RtLodCache {
 public:
  /// Uploads the static vertices and builds the initial bucket (on the
  /// scheduler, waited for). Owner thread, Device outside a frame. The
  /// primitive is moved in; it must be an LOD primitive with charts.
  static Result<std::unique_ptr<RtLodCache>> create(Device& device, AssetPrimitive primitive,
                                                    const RtLodCacheCreateInfo& info = {});
  /// Cancels the job (waits for a running one); buffers retire through the Device.
  ~RtLodCache();
  RtLodCache(const RtLodCache&) = delete;
  RtLodCache& operator=(const RtLodCache&) = delete;

  /// The error (model units) a placement may show: pixel_error pixels at
  /// `distance` (world units, eye to the bounding sphere, at least a small
  /// positive value) under a vertical field of view fov_y (radians) over
  /// viewport_height pixels, for a model scaled by `scale` (world / model).
  static double screen_error(double distance, float pixel_error, float fov_y, float viewport_height, double scale = 1);
  /// The bucket a placement that may show `error` takes (largest tau_b <= error).
  int bucket_of(double error) const;
  /// tau_b (model units).
  double bucket_error(int bucket) const;

  /// Frame boundary: uploads finished buckets, frees those undrawn for
  /// evict_frames calls. Returns whether a bucket became ready, or the job's
  /// error. Render thread, outside a Device frame.
  Result<bool> update();
  /// The draw of a placement that may show `error` (screen_error) with world
  /// matrix `model`: its bucket, or a built one up to reuse_finer steps finer,
  /// if built (asked for otherwise), else the nearest built one finer than it,
  /// else the nearest coarser one. Render thread; valid until the next update().
  MeshDraw draw(double error, const glm::mat4& model);
  /// The bucket draw() would use for `error` now (without asking), and
  /// whether it is the one it asks for (its own, or one reuse_finer allows).
  std::pair<int, bool> shown_bucket(double error) const;
  /// A built bucket's index list as the GPU reads it (empty: not built):
  /// for CPU-side use (picking, checks). Render thread; valid until update().
  std::span<const std::uint32_t> bucket_indices(int bucket) const;
  /// Asks for the buckets of these errors and waits until they are built and
  /// uploaded (a first frame without stand-ins); fails on the job's error or
  /// after `timeout`. Render thread, outside a frame.
  Status prepare(std::span<const double> errors, std::chrono::milliseconds timeout = std::chrono::seconds(120));

  /// Base colour for every draw (null: the engine's grey). Render thread.
  void set_material(const Material* material) { material_ = material; }
  RtLodCacheStats stats() const;
  const AssetPrimitive& primitive() const { return primitive_; }
  /// Bounding sphere of the chart vertices (model units).
  glm::vec3 center() const { return center_; }
  float radius() const { return radius_; }
  VkBuffer vertex_buffer() const { return vertices_.vk(); }
  std::uint32_t vertex_count() const { return vertex_count_; }

 private:
  struct Bucket {
    Buffer indices;
    std::uint32_t count = 0;
    mutable std::uint64_t last_used = 0;  // update() count when last drawn (draw() marks it)
    std::uint64_t asked = 0;              // update() count when last asked for (draw(), prepare())
    bool ready = false, queued = false, pinned = false;
  };
  struct Built {
    int bucket;
    std::vector<std::uint32_t> indices;
  };

  RtLodCache(Device& device, AssetPrimitive primitive, RebuildScheduler& scheduler, const RtLodCacheCreateInfo& info);
  void step();                        // the build job (SerialTask)
  void ask(int bucket);               // render thread
  int wanted(double error) const;     // the bucket a draw asks for (reuse_finer applied); render thread
  /// The bucket a draw at `bucket` shows (end(): none built). Render thread.
  std::map<int, Bucket>::const_iterator pick(int bucket) const;
  Status upload(Built& built);        // render thread
  Result<bool> take(bool frame);      // render thread: uploads; a frame also evicts

  Device& device_;
  const AssetPrimitive primitive_;
  const LodKeys keys_;
  const double octaves_;
  const int reuse_finer_;
  const std::uint32_t evict_frames_;
  std::size_t budget_bytes_ = 0;  // index_budget in bytes (0: none)
  std::uint32_t vertex_count_ = 0;
  glm::vec3 center_{0.0f};
  float radius_ = 1.0f;
  Buffer vertices_;
  const Material* material_ = nullptr;
  bool flat_normals_ = false;

  // Render thread only.
  std::map<int, Bucket> buckets_;
  std::uint64_t updates_ = 0;
  std::size_t held_bytes_ = 0;

  // The job's own.
  RebuildScheduler& scheduler_;
  std::unique_ptr<PrimitiveRebuilder> rebuilder_;
  int last_built_ = 0;
  /// CPU time of the executor's helpers on the builds' charts (shared with
  /// the helper jobs, which may outlive a build).
  std::shared_ptr<std::atomic<std::int64_t>> helper_cpu_ns_ = std::make_shared<std::atomic<std::int64_t>>(0);
  std::function<void(const std::string&)> log_;

  // Shared, under mutex_.
  mutable std::mutex mutex_;
  std::vector<int> queue_;     // asked buckets, not taken by the job
  std::vector<Built> done_;    // built, not uploaded
  bool stop_ = false;
  std::optional<Error> error_;
  RtLodCacheStats stats_;

  SerialTask task_;  // last: cancelled first
};

/// The buckets' selection: every vertex whose removal error exceeds `error`
/// (model units) kept, for a primitive whose bounding sphere is
/// (center, radius): an eye 1000 radii away on the +z axis with the pixel
/// error scaled to match (the distances to the vertices differ by at most
/// 0.1 %). Any thread.
Selection uniform_error_selection(double error, const glm::vec3& center, float radius, float fov_y = 1.0471976f,
                                  float viewport_height = 1080.0f);

}  // namespace rtm::engine

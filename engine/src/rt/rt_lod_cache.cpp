// RtLodCache: one vertex buffer, index lists rebuilt per error bucket on the
// scheduler and shared by every placement in the bucket (rt_lod_cache.h).
#include "engine/rt/rt_lod_cache.h"

#include <time.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <thread>

#include "rt_mesh/runtime/keys.h"
#include "rt_mesh/runtime/vertex_data.h"
#include "rt_mesh/runtime/verify.h"
#include "engine/rt/rt_mesh_instance.h"

namespace rtm::engine {

namespace {

/// CPU time of the calling thread (wall clock where the platform has no
/// per-thread clock).
double thread_cpu_seconds() {
#if defined(CLOCK_THREAD_CPUTIME_ID)
  timespec ts{};
  if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts) == 0) return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
#endif
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// Passes jobs on to `inner` and adds the CPU time each one takes to a
/// counter the jobs share (they may start after the rebuild that submitted
/// them returned, finding no work: the counter, not this object, outlives them).
class MeteredExecutor final : public Executor {
 public:
  MeteredExecutor(Executor& inner, std::shared_ptr<std::atomic<std::int64_t>> ns) : inner_(inner), ns_(std::move(ns)) {}
  void submit(std::function<void()> job) override {
    inner_.submit([ns = ns_, job = std::move(job)] {
      const double t0 = thread_cpu_seconds();
      job();
      ns->fetch_add(std::int64_t(1e9 * (thread_cpu_seconds() - t0)), std::memory_order_relaxed);
    });
  }
  std::size_t concurrency() const override { return inner_.concurrency(); }

 private:
  Executor& inner_;
  std::shared_ptr<std::atomic<std::int64_t>> ns_;
};

}  // namespace

Selection uniform_error_selection(double error, const glm::vec3& center, float radius, float fov_y,
                                  float viewport_height) {
  // kept_for_view keeps a vertex while lod_error * focal / distance > P, i.e.
  // lod_error > P distance / focal = screen_error(distance, P): at distance D,
  // P = error / screen_error(D, 1 pixel).
  const double D = 1000.0 * std::max(double(radius), 1e-30);
  Selection sel;
  sel.pixel_error = float(std::max(error, 1e-30) / RtLodCache::screen_error(D, 1.0f, fov_y, viewport_height));
  sel.fov_y = fov_y, sel.viewport_height = viewport_height;
  sel.eye = {double(center.x), double(center.y), double(center.z) + D};
  return sel;
}

double RtLodCache::screen_error(double distance, float pixel_error, float fov_y, float viewport_height, double scale) {
  const double focal = double(viewport_height) / (2.0 * std::tan(double(fov_y) / 2.0));
  return double(pixel_error) * std::max(distance, 1e-6) / focal / std::max(scale, 1e-30);
}

int RtLodCache::bucket_of(double error) const {
  const double b = std::floor(std::log2(std::max(error, 1e-300)) / octaves_);
  return int(std::clamp(b, -4096.0, 4096.0));
}

double RtLodCache::bucket_error(int bucket) const { return std::exp2(double(bucket) * octaves_); }

RtLodCache::RtLodCache(Device& device, AssetPrimitive primitive, RebuildScheduler& scheduler,
                       const RtLodCacheCreateInfo& info)
    : device_(device),
      primitive_(std::move(primitive)),
      keys_(primitive_keys(primitive_)),
      octaves_(info.bucket_octaves),
      reuse_finer_(int(info.reuse_finer)),
      evict_frames_(info.evict_frames),
      scheduler_(scheduler),
      log_(info.log),
      task_(scheduler, [this] { step(); }) {}

Result<std::unique_ptr<RtLodCache>> RtLodCache::create(Device& device, AssetPrimitive primitive,
                                                       const RtLodCacheCreateInfo& info) {
  const std::string who = "RtLodCache::create: " + (primitive.source.name.empty() ? std::string("primitive")
                                                                                   : primitive.source.name);
  if (device.in_frame()) return make_error(who + ": a Device frame is open");
  if (primitive.morph) return make_error(who + ": a morph asset (its connectivity depends on t): use RtMeshInstance");
  if (!(info.bucket_octaves > 0) || !std::isfinite(info.bucket_octaves))
    return make_error(who + ": bucket_octaves must be > 0");
  if (info.evict_frames == 0) return make_error(who + ": evict_frames must be > 0");
  if (info.reuse_finer > 16) return make_error(who + ": reuse_finer must be at most 16");
  if (!(info.index_budget >= 0) || !std::isfinite(info.index_budget))
    return make_error(who + ": index_budget must be >= 0");
  if (Status s = check_rt_primitive(primitive, who); !s) return s.error();
  const std::size_t n = primitive.source.mesh.positions.size();

  RebuildScheduler& scheduler = info.scheduler ? *info.scheduler : RebuildScheduler::shared();
  std::unique_ptr<RtLodCache> cache(new RtLodCache(device, std::move(primitive), scheduler, info));
  const AssetPrimitive& p = cache->primitive_;
  cache->vertex_count_ = std::uint32_t(n);
  const std::vector<MeshVertex> vertices = rt_mesh_vertices(p);
  cache->flat_normals_ = draws_flat_normals(p);
  chart_bounds(p, vertices, cache->center_, cache->radius_);
  auto vb = device.create_buffer({vertices.size() * sizeof(MeshVertex), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT,
                                  MemoryUsage::upload, vertices.data()});
  if (!vb) return vb.error();
  cache->vertices_ = std::move(vb).value();
  cache->rebuilder_ = std::make_unique<PrimitiveRebuilder>(cache->primitive_, cache->keys_);
  if (info.index_budget > 0)
    cache->budget_bytes_ = std::max(info.index_budget_floor,
                                    std::size_t(info.index_budget * double(3 * p.source.mesh.triangles.size() *
                                                                          sizeof(std::uint32_t))));
  if (info.verify) {
    const VerifyReport rep = verify_charts(p.baked.charts, p.source.mesh.triangles, p.source.weld);
    if (!rep.exact())
      cache->rebuilder_->force_fallback("verify: " + std::to_string(rep.mismatched_triangles) +
                                        " full-detail triangles do not rebuild from the stored charts");
  }
  const double first = info.initial_error > 0 ? info.initial_error : 0.01 * double(cache->radius_);
  const int b = cache->bucket_of(first);
  cache->buckets_[b].pinned = true;
  if (Status s = cache->prepare(std::span<const double>(&first, 1)); !s) return s.error();
  return cache;
}

RtLodCache::~RtLodCache() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  task_.cancel();
}

void RtLodCache::step() {
  try {
    int b;
    {
      std::lock_guard lock(mutex_);
      if (stop_ || queue_.empty()) return;
      // The queued bucket nearest the last one built: the incremental
      // rebuild's cost is the change between the two.
      auto it = std::min_element(queue_.begin(), queue_.end(),
                                 [&](int x, int y) { return std::abs(x - last_built_) < std::abs(y - last_built_); });
      b = *it;
      queue_.erase(it);
    }
    const auto t0 = std::chrono::steady_clock::now();
    const double cpu0 = thread_cpu_seconds();
    MeteredExecutor metered(scheduler_.executor(), helper_cpu_ns_);
    rebuilder_->rebuild(uniform_error_selection(bucket_error(b), center_, radius_), &metered);
    Built out{b, std::vector<std::uint32_t>(rebuilder_->index_count())};
    out.indices.resize(rebuilder_->write_indices(out.indices));
    last_built_ = b;
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = thread_cpu_seconds() - cpu0;
    bool tell = false, more = false;
    {
      std::lock_guard lock(mutex_);
      stats_.build_seconds += sec;
      stats_.build_cpu_seconds += cpu;
      stats_.charts_rebuilt += rebuilder_->last_rebuilt_charts();
      if (!stats_.fallback && !rebuilder_->fallback().empty()) {
        stats_.fallback = true;
        stats_.fallback_reason = rebuilder_->fallback();
        tell = true;
      }
      done_.push_back(std::move(out));
      more = !queue_.empty();
    }
    if (more) task_.kick();  // runs again once this returns (SerialTask)
    if (tell) report_fallback(log_, "rt lod cache", primitive_.source.name, rebuilder_->fallback());
  } catch (const std::exception& e) {
    std::lock_guard lock(mutex_);
    error_ = make_error(std::string("rt lod cache build: ") + e.what());
  }
}

void RtLodCache::ask(int b) {
  Bucket& bk = buckets_[b];
  bk.asked = updates_;
  if (bk.ready || bk.queued) return;
  bk.queued = true;
  {
    std::lock_guard lock(mutex_);
    queue_.push_back(b);
  }
  task_.kick();
}

Status RtLodCache::upload(Built& bt) {
  Bucket& bk = buckets_[bt.bucket];
  bk.count = std::uint32_t(bt.indices.size());
  if (bt.indices.empty()) bt.indices = {0, 0, 0};  // a zero-sized buffer is invalid; drawn with count 0
  auto ib = device_.create_buffer({bt.indices.size() * sizeof(std::uint32_t), VK_BUFFER_USAGE_INDEX_BUFFER_BIT,
                                   MemoryUsage::upload, bt.indices.data()});
  if (!ib) return ib.error();
  if (bk.ready) held_bytes_ -= std::size_t(bk.indices.size());
  bk.indices = std::move(ib).value();
  held_bytes_ += std::size_t(bk.indices.size());
  bk.ready = true, bk.queued = false;
  bk.last_used = updates_;
  return {};
}

Result<bool> RtLodCache::take(bool frame) {
  std::vector<Built> got;
  {
    std::lock_guard lock(mutex_);
    if (error_) return *error_;
    got.swap(done_);
  }
  if (frame) ++updates_;
  for (Built& bt : got)
    if (Status s = upload(bt); !s) return s.error();
  std::uint64_t evicted = 0, dropped = 0;
  // Requests no draw repeated in the frame just ended go before the job
  // spends time on them: a moving camera leaves buckets behind (on the
  // 933k-vertex statues of scene_bench's path a third of the build time went
  // to buckets never drawn). A bucket the job is building is not in the queue.
  if (frame) {
    std::lock_guard lock(mutex_);
    std::erase_if(queue_, [&](int b) {
      const auto it = buckets_.find(b);
      if (it == buckets_.end() || it->second.asked + 1 >= updates_) return false;
      if (it->second.pinned) {
        it->second.queued = false;
      } else {
        buckets_.erase(it);
      }
      ++dropped;
      return true;
    });
  }
  for (auto it = buckets_.begin(); frame && it != buckets_.end();) {
    Bucket& bk = it->second;
    if (bk.ready && !bk.pinned && updates_ - bk.last_used > evict_frames_) {
      held_bytes_ -= std::size_t(bk.indices.size());
      it = buckets_.erase(it);  // the buffer retires through the Device's frames
      ++evicted;
    } else {
      ++it;
    }
  }
  // Over the budget: the buckets not drawn in the last frame go, least
  // recently drawn first (the larger first among equals).
  while (frame && budget_bytes_ > 0 && held_bytes_ > budget_bytes_) {
    auto victim = buckets_.end();
    for (auto it = buckets_.begin(); it != buckets_.end(); ++it) {
      const Bucket& bk = it->second;
      if (!bk.ready || bk.pinned || bk.last_used + 1 >= updates_) continue;
      if (victim == buckets_.end() || bk.last_used < victim->second.last_used ||
          (bk.last_used == victim->second.last_used && bk.count > victim->second.count))
        victim = it;
    }
    if (victim == buckets_.end()) break;
    held_bytes_ -= std::size_t(victim->second.indices.size());
    buckets_.erase(victim);
    ++evicted;
  }
  std::size_t ready = 0, queued = 0;
  for (const auto& [b, bk] : buckets_) ready += bk.ready, queued += bk.queued;
  std::lock_guard lock(mutex_);
  stats_.builds += got.size();
  stats_.evictions += evicted;
  stats_.dropped += dropped;
  stats_.buckets = ready;
  stats_.queued = queued;
  stats_.index_bytes = held_bytes_;
  stats_.index_bytes_peak = std::max(stats_.index_bytes_peak, held_bytes_);
  return !got.empty();
}

Result<bool> RtLodCache::update() {
  if (device_.in_frame()) return make_error("RtLodCache::update: call it between frames");
  return take(true);
}

std::map<int, RtLodCache::Bucket>::const_iterator RtLodCache::pick(int b) const {
  // This bucket, else the nearest built one finer than it, else the nearest
  // coarser one (the pinned bucket is always built).
  const auto it = buckets_.upper_bound(b);
  for (auto f = std::make_reverse_iterator(it); f != buckets_.rend(); ++f)
    if (f->second.ready) return std::prev(f.base());
  for (auto c = it; c != buckets_.end(); ++c)
    if (c->second.ready) return c;
  return buckets_.end();
}

std::pair<int, bool> RtLodCache::shown_bucket(double error) const {
  const int b = wanted(error);
  const auto it = pick(b);
  const int picked = it == buckets_.end() ? b : it->first;
  return {picked, picked == b};
}

int RtLodCache::wanted(double error) const {
  // A built bucket up to reuse_finer steps finer is drawn as it is (less
  // error than asked): a placement moving away, or two placements a step
  // apart, do not make the job build the exact one.
  const int b = bucket_of(error);
  for (int k = 1; k <= reuse_finer_; ++k)
    if (const auto f = buckets_.find(b - k); f != buckets_.end() && f->second.ready) return b - k;
  return b;
}

MeshDraw RtLodCache::draw(double error, const glm::mat4& model) {
  const int b = wanted(error);
  ask(b);
  const auto it = pick(b);
  const Bucket* use = it == buckets_.end() ? nullptr : &it->second;
  if (use) use->last_used = updates_;
  MeshDraw d{};
  d.vertices = vertices_.vk();
  d.indices = use ? use->indices.vk() : VK_NULL_HANDLE;
  d.index_count = use ? use->count : 0;
  d.model = model;
  d.material = material_;
  d.flat_normals = flat_normals_;
  return d;
}

std::span<const std::uint32_t> RtLodCache::bucket_indices(int bucket) const {
  const auto it = buckets_.find(bucket);
  if (it == buckets_.end() || !it->second.ready) return {};
  return {static_cast<const std::uint32_t*>(it->second.indices.mapped()), it->second.count};
}

Status RtLodCache::prepare(std::span<const double> errors, std::chrono::milliseconds timeout) {
  if (device_.in_frame()) return make_error("RtLodCache::prepare: call it between frames");
  // Waiting is not a frame: nothing is evicted meanwhile, and the buckets
  // prepared count as drawn by the current frame.
  const auto start = std::chrono::steady_clock::now();
  for (;;) {
    bool all = true;
    int missing = 0;
    for (double e : errors) {
      const int b = bucket_of(e);
      ask(b);
      Bucket& bk = buckets_[b];
      bk.last_used = updates_;
      if (!bk.ready) all = false, missing = b;
    }
    if (all) return {};
    if (std::chrono::steady_clock::now() - start > timeout) {
      std::size_t queued;
      {
        std::lock_guard lock(mutex_);
        queued = queue_.size();
      }
      return make_error("RtLodCache::prepare: " + primitive_.source.name + ": bucket " + std::to_string(missing) +
                        " not built after " +
                        std::to_string(std::chrono::duration_cast<std::chrono::seconds>(timeout).count()) + " s (" +
                        std::to_string(queued) + " queued)");
    }
    std::this_thread::sleep_for(std::chrono::microseconds(200));
    if (auto u = take(false); !u) return u.error();
  }
}

RtLodCacheStats RtLodCache::stats() const {
  std::lock_guard lock(mutex_);
  RtLodCacheStats st = stats_;
  st.build_cpu_seconds += 1e-9 * double(helper_cpu_ns_->load(std::memory_order_relaxed));
  return st;
}

}  // namespace rtm::engine

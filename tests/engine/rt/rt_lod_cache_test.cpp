// RtLodCache: buckets are fresh rebuilds at their error, placements in one
// bucket share one build, a placement whose bucket is not built draws a finer
// one (never more error) and a built bucket one step finer is used as it is,
// unused buckets are freed, requests no draw repeats are dropped unbuilt, bad
// input is refused.
// The fixture name starts with RtMesh: the ThreadSanitizer stage runs it.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <mutex>
#include <vector>

#include "engine/rt/rt_lod_cache.h"
#include "rt_mesh/runtime/executor.h"
#include "rt_mesh/runtime/keys.h"
#include "rt_mesh/runtime/rebuilder.h"
#include "rt_scene.h"

namespace rtm::engine {
namespace {

class RtMeshLodCacheTest : public test::ValidatedTest {
 protected:
  void release() override { cache_.reset(); }
  void make(const std::string& mesh, RtLodCacheCreateInfo info = {}) {
    auto prim = test::baked_primitive(mesh);
    ASSERT_TRUE(prim.ok()) << prim.error().message;
    info.scheduler = &scheduler_;
    auto c = RtLodCache::create(*device_, std::move(prim).value(), info);
    ASSERT_TRUE(c.ok()) << c.error().message;
    cache_ = std::move(c).value();
  }
  RebuildScheduler scheduler_{2};
  std::unique_ptr<RtLodCache> cache_;
};

TEST_F(RtMeshLodCacheTest, BucketsAreFreshRebuildsAtTheirError) {
  make("armadillo.obj");
  const double r = cache_->radius();
  // Coarse, fine, coarse again: the job moves one rebuilder incrementally.
  const std::vector<double> errors{0.02 * r, 0.001 * r, 0.005 * r};
  ASSERT_TRUE(cache_->prepare(errors).ok());
  const LodKeys keys = primitive_keys(cache_->primitive());
  std::size_t previous = 0;
  for (double e : {0.02 * r, 0.005 * r, 0.001 * r}) {
    const int b = cache_->bucket_of(e);
    EXPECT_LE(cache_->bucket_error(b), e * (1 + 1e-12));
    EXPECT_GT(cache_->bucket_error(b + 1), e);
    const auto got = cache_->bucket_indices(b);
    const auto ref = reference_indices(cache_->primitive(), keys,
                                       uniform_error_selection(cache_->bucket_error(b), cache_->center(), cache_->radius()));
    ASSERT_EQ(got.size(), ref.size()) << "error " << e;
    // The same triangles with the same winding (the incremental list's order differs).
    EXPECT_EQ(test::hash_indices(got), test::hash_indices(ref)) << "error " << e;
    EXPECT_GT(got.size(), previous) << "a smaller error keeps more";
    previous = got.size();
  }
  EXPECT_LT(previous, 3 * cache_->primitive().source.mesh.triangles.size()) << "0.1 % of the radius removes something";
}

TEST_F(RtMeshLodCacheTest, PlacementsInABucketShareOneBuildAndStandInsAreFiner) {
  make("bunny.obj");
  const std::uint64_t initial = cache_->stats().builds;  // the pinned bucket
  EXPECT_EQ(initial, 1u);
  const double r = cache_->radius();
  const double fine = 0.002 * r, coarse = 0.03 * r;
  ASSERT_TRUE(cache_->prepare(std::span<const double>(&fine, 1)).ok());
  // A coarse bucket asked for: until update() uploads it, draws show the
  // finest built bucket finer than it.
  const int bc = cache_->bucket_of(coarse), bf = cache_->bucket_of(fine);
  const MeshDraw stand_in = cache_->draw(coarse, glm::mat4(1.0f));
  const int pinned = cache_->bucket_of(0.01 * r);
  ASSERT_TRUE(bf < pinned && pinned < bc) << bf << " " << pinned << " " << bc;
  const auto [shown, exact] = cache_->shown_bucket(coarse);
  EXPECT_FALSE(exact);
  EXPECT_EQ(shown, pinned) << "the nearest built bucket finer than the one asked";
  EXPECT_EQ(stand_in.index_count, cache_->bucket_indices(pinned).size());
  // Fifty placements at errors inside the coarse bucket: one build.
  const double lo = cache_->bucket_error(bc), hi = cache_->bucket_error(bc + 1);
  for (int k = 0; k < 50; ++k) cache_->draw(lo + (hi - lo) * (k + 0.5) / 50, glm::mat4(1.0f));
  ASSERT_TRUE(cache_->prepare(std::span<const double>(&coarse, 1)).ok());
  const MeshDraw d = cache_->draw(coarse, glm::mat4(1.0f));
  EXPECT_EQ(d.index_count, cache_->bucket_indices(bc).size());
  EXPECT_LT(d.index_count, stand_in.index_count);
  EXPECT_EQ(d.vertices, cache_->vertex_buffer()) << "one vertex buffer for every bucket";
  const RtLodCacheStats st = cache_->stats();
  EXPECT_EQ(st.builds, initial + 2) << "the fine and the coarse bucket, once each";
  EXPECT_EQ(st.buckets, 3u);
  EXPECT_EQ(st.queued, 0u);
  const std::size_t bytes = 4 * (cache_->bucket_indices(bf).size() + cache_->bucket_indices(pinned).size() +
                                 cache_->bucket_indices(bc).size());
  EXPECT_EQ(st.index_bytes, bytes);
}

TEST_F(RtMeshLodCacheTest, UnusedBucketsAreFreedAndBuiltAgainWhenAsked) {
  RtLodCacheCreateInfo info;
  info.evict_frames = 3;
  make("spot.obj", info);
  const double r = cache_->radius();
  const double e = 0.05 * r;
  ASSERT_NE(cache_->bucket_of(e), cache_->bucket_of(0.01 * r));
  ASSERT_TRUE(cache_->prepare(std::span<const double>(&e, 1)).ok());
  const std::size_t held = cache_->stats().index_bytes;
  for (int f = 0; f < 3; ++f) {
    cache_->draw(e, glm::mat4(1.0f));
    ASSERT_TRUE(cache_->update().ok());
  }
  EXPECT_EQ(cache_->stats().buckets, 2u) << "drawn every frame: kept";
  for (int f = 0; f < 5; ++f) ASSERT_TRUE(cache_->update().ok());
  RtLodCacheStats st = cache_->stats();
  EXPECT_EQ(st.buckets, 1u) << "only the pinned bucket is left";
  EXPECT_EQ(st.evictions, 1u);
  EXPECT_LT(st.index_bytes, held);
  EXPECT_EQ(st.index_bytes_peak, held);
  EXPECT_TRUE(cache_->bucket_indices(cache_->bucket_of(e)).empty());
  ASSERT_TRUE(cache_->prepare(std::span<const double>(&e, 1)).ok());
  EXPECT_EQ(cache_->stats().builds, 3u) << "asked again: built again";
  EXPECT_EQ(cache_->stats().index_bytes, held);
}

TEST_F(RtMeshLodCacheTest, OverTheIndexBudgetUndrawnBucketsGoFirst) {
  RtLodCacheCreateInfo info;
  info.evict_frames = 1000;  // only the budget frees here
  info.index_budget = 1.0;   // one full-detail index list
  info.index_budget_floor = 0;
  make("armadillo.obj", info);
  const double r = cache_->radius();
  const std::size_t full = 3 * cache_->primitive().source.mesh.triangles.size() * sizeof(std::uint32_t);
  // About full detail (1.0x the full list), mid (0.56x), coarse (0.03x); the pinned bucket is 0.18x.
  const std::vector<double> errors{1e-5 * r, 3e-3 * r, 0.05 * r};
  ASSERT_TRUE(cache_->prepare(errors).ok());
  ASSERT_GT(cache_->stats().index_bytes, full) << "prepare() frees nothing";
  // Frame 1: everything counts as drawn (prepared) in the last frame, nothing
  // goes. Frame 2: the full bucket was not drawn in frame 1: it goes, and
  // that is enough. Then only the coarse one is drawn: under the budget, the
  // mid one stays.
  cache_->draw(errors[1], glm::mat4(1.0f));
  cache_->draw(errors[2], glm::mat4(1.0f));
  ASSERT_TRUE(cache_->update().ok());
  cache_->draw(errors[1], glm::mat4(1.0f));
  cache_->draw(errors[2], glm::mat4(1.0f));
  ASSERT_TRUE(cache_->update().ok());
  RtLodCacheStats st = cache_->stats();
  EXPECT_TRUE(cache_->bucket_indices(cache_->bucket_of(errors[0])).empty()) << "the least recently drawn went";
  EXPECT_FALSE(cache_->bucket_indices(cache_->bucket_of(errors[1])).empty()) << "drawn in the last frame: kept";
  EXPECT_FALSE(cache_->bucket_indices(cache_->bucket_of(0.01 * r)).empty()) << "pinned";
  EXPECT_EQ(st.evictions, 1u);
  EXPECT_LE(st.index_bytes, full);
  cache_->draw(errors[2], glm::mat4(1.0f));
  ASSERT_TRUE(cache_->update().ok());
  cache_->draw(errors[2], glm::mat4(1.0f));
  ASSERT_TRUE(cache_->update().ok());
  st = cache_->stats();
  EXPECT_FALSE(cache_->bucket_indices(cache_->bucket_of(errors[1])).empty()) << "under the budget: kept";
  EXPECT_EQ(st.evictions, 1u);
}

// Holds the jobs it is given while closed; runs them on one worker once open.
class GateExecutor final : public Executor {
 public:
  void submit(std::function<void()> job) override {
    std::lock_guard lock(mutex_);
    if (open_) pool_.submit(std::move(job));
    else held_.push_back(std::move(job));
  }
  std::size_t concurrency() const override { return 1; }
  void set_open(bool open) {
    std::lock_guard lock(mutex_);
    open_ = open;
    if (open)
      for (auto& j : held_) pool_.submit(std::move(j));
    if (open) held_.clear();
  }

 private:
  ThreadPool pool_{1};
  std::mutex mutex_;
  bool open_ = true;
  std::vector<std::function<void()>> held_;
};

TEST_F(RtMeshLodCacheTest, RequestsNoDrawRepeatsAreDroppedUnbuilt) {
  GateExecutor gate;
  RebuildScheduler scheduler(gate);
  auto prim = test::baked_primitive("spot.obj");
  ASSERT_TRUE(prim.ok()) << prim.error().message;
  RtLodCacheCreateInfo info;
  info.scheduler = &scheduler;
  auto made = RtLodCache::create(*device_, std::move(prim).value(), info);
  ASSERT_TRUE(made.ok()) << made.error().message;
  std::unique_ptr<RtLodCache> cache = std::move(made).value();
  const double r = cache->radius(), far = 0.05 * r, other = 0.1 * r;
  ASSERT_NE(cache->bucket_of(far), cache->bucket_of(0.01 * r));
  ASSERT_NE(cache->bucket_of(far), cache->bucket_of(other));
  ASSERT_NE(cache->bucket_of(other), cache->bucket_of(0.01 * r));
  gate.set_open(false);  // the job cannot run: requests wait in the queue
  cache->draw(far, glm::mat4(1.0f));
  cache->draw(other, glm::mat4(1.0f));
  ASSERT_TRUE(cache->update().ok());
  EXPECT_EQ(cache->stats().queued, 2u) << "asked in the frame just ended: kept";
  cache->draw(other, glm::mat4(1.0f));  // only `other` is asked again
  ASSERT_TRUE(cache->update().ok());
  RtLodCacheStats st = cache->stats();
  EXPECT_EQ(st.dropped, 1u);
  EXPECT_EQ(st.queued, 1u);
  gate.set_open(true);
  ASSERT_TRUE(cache->prepare(std::span<const double>(&other, 1)).ok());
  st = cache->stats();
  EXPECT_EQ(st.builds, 2u) << "the pinned bucket and `other`; the dropped one was never built";
  EXPECT_TRUE(cache->bucket_indices(cache->bucket_of(far)).empty());
  EXPECT_GT(st.build_cpu_seconds, 0.0);
  // Asked again later: built then.
  ASSERT_TRUE(cache->prepare(std::span<const double>(&far, 1)).ok());
  EXPECT_FALSE(cache->bucket_indices(cache->bucket_of(far)).empty());
  EXPECT_EQ(cache->stats().builds, 3u);
}

TEST_F(RtMeshLodCacheTest, ABuiltBucketOneStepFinerIsDrawnWithoutAskingForItsOwn) {
  for (std::uint32_t reuse : {1u, 0u}) {
    RtLodCacheCreateInfo info;
    info.reuse_finer = reuse;
    make("bunny.obj", info);
    const double r = cache_->radius();
    const int b = cache_->bucket_of(0.05 * r);
    ASSERT_LT(cache_->bucket_of(0.01 * r), b - 1) << "the pinned bucket is not in reach";
    const double finer = cache_->bucket_error(b - 1) * 1.01, own = cache_->bucket_error(b) * 1.01;
    ASSERT_TRUE(cache_->prepare(std::span<const double>(&finer, 1)).ok());
    const std::uint64_t builds = cache_->stats().builds;
    const MeshDraw d = cache_->draw(own, glm::mat4(1.0f));
    ASSERT_TRUE(cache_->update().ok());
    const auto [shown, exact] = cache_->shown_bucket(own);
    if (reuse) {
      EXPECT_EQ(d.index_count, cache_->bucket_indices(b - 1).size()) << "the finer bucket, as it is";
      EXPECT_EQ(shown, b - 1);
      EXPECT_TRUE(exact) << "what draw() asks for";
      EXPECT_EQ(cache_->stats().queued, 0u);
      ASSERT_TRUE(cache_->prepare(std::span<const double>(&finer, 1)).ok());
      EXPECT_EQ(cache_->stats().builds, builds) << "no build for the coarser bucket";
    } else {
      ASSERT_TRUE(cache_->prepare(std::span<const double>(&own, 1)).ok());
      EXPECT_EQ(cache_->stats().builds, builds + 1) << "reuse_finer 0: its own bucket is built";
      EXPECT_EQ(cache_->shown_bucket(own).first, b);
    }
    cache_.reset();
  }
}

TEST_F(RtMeshLodCacheTest, RefusesMorphsAndBadOptions) {
  auto prim = test::baked_primitive("spot.obj");
  ASSERT_TRUE(prim.ok());
  RtLodCacheCreateInfo bad;
  bad.scheduler = &scheduler_;
  bad.bucket_octaves = 0;
  auto c = RtLodCache::create(*device_, *prim, bad);
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.error().message.find("bucket_octaves"), std::string::npos) << c.error().message;
  bad.bucket_octaves = 0.5, bad.evict_frames = 0;
  c = RtLodCache::create(*device_, *prim, bad);
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.error().message.find("evict_frames"), std::string::npos) << c.error().message;
  bad.evict_frames = 30, bad.reuse_finer = 17;
  c = RtLodCache::create(*device_, *prim, bad);
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.error().message.find("reuse_finer"), std::string::npos) << c.error().message;
  bad.reuse_finer = 1, bad.index_budget = -1;
  c = RtLodCache::create(*device_, *prim, bad);
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.error().message.find("index_budget"), std::string::npos) << c.error().message;
  auto morph = test::morph_primitive("spot.obj", "bunny.obj", "spot_bunny.pairs.json");  // cached per process
  ASSERT_TRUE(morph.ok()) << morph.error().message;
  c = RtLodCache::create(*device_, *morph, {});
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.error().message.find("morph"), std::string::npos) << c.error().message;
  AssetPrimitive no_charts = *prim;
  no_charts.baked.charts.clear();
  c = RtLodCache::create(*device_, no_charts, {});
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.error().message.find("no charts"), std::string::npos) << c.error().message;
  AssetPrimitive out_of_range = *prim;
  out_of_range.baked.charts[0].vertices[0] = 1u << 30;
  c = RtLodCache::create(*device_, out_of_range, {});
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.error().message.find("out of range"), std::string::npos) << c.error().message;
}

}  // namespace
}  // namespace rtm::engine

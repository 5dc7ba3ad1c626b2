// RtMeshInstance: the worker rebuild, coalescing, the double-buffered swap at
// frame boundaries, morph t carried with the connectivity, shutdown, and the
// 10,000-selection stress test (run it under ThreadSanitizer too).
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <deque>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <thread>

#include "engine/rt/rt_mesh_instance.h"
#include "rt_scene.h"
#include "rt_mesh/runtime/indices.h"
#include "rt_mesh/runtime/rebuilder.h"
#include "rt_mesh/runtime/scheduler.h"

namespace rtm::engine {
namespace {

using test::baked_primitive;
using test::hash_indices;

/// Indices with each vertex replaced by its position's representative (the
/// two sides of a uv seam are different vertices at one position).
std::vector<uint32_t> welded(std::span<const uint32_t> idx, const std::vector<uint32_t>& weld) {
  std::vector<uint32_t> out(idx.begin(), idx.end());
  for (uint32_t& v : out)
    if (v < weld.size()) v = weld[v];
  return out;
}

std::set<std::array<uint32_t, 3>> canonical(std::span<const uint32_t> idx, bool keep_orientation) {
  std::set<std::array<uint32_t, 3>> out;
  for (std::size_t i = 0; i + 2 < idx.size(); i += 3) {
    std::array<uint32_t, 3> t{idx[i], idx[i + 1], idx[i + 2]};
    if (keep_orientation) {
      std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
    } else {
      std::sort(t.begin(), t.end());
    }
    out.insert(t);
  }
  return out;
}

class RtMeshInstanceTest : public test::ValidatedTest {
 protected:
  void release() override { instance_.reset(); }
  void make(const std::string& mesh, Selection initial = {}) {
    auto prim = baked_primitive(mesh);
    ASSERT_TRUE(prim.ok()) << prim.error().message;
    auto inst = RtMeshInstance::create(*device_, std::move(prim).value(), {initial});
    ASSERT_TRUE(inst.ok()) << inst.error().message;
    instance_ = std::move(inst).value();
  }
  std::unique_ptr<RtMeshInstance> instance_;
};

TEST_F(RtMeshInstanceTest, FullDetailIsTheInputMeshWithItsOrientation) {
  make("spot.obj");
  const ShownConnectivity& s = instance_->shown();
  EXPECT_EQ(s.request, 1u);
  EXPECT_EQ(s.selection, Selection{});
  const auto ref = reference_indices(instance_->primitive(), instance_->keys(), Selection{});
  ASSERT_EQ(s.host_indices.size(), ref.size());
  EXPECT_TRUE(std::equal(ref.begin(), ref.end(), s.host_indices.begin()));
  // L = 1 rebuilds exactly the input triangles, each with the input's winding
  // (so front faces are front faces: the crack test relies on it).
  // Compared by position: spot.obj's vt seams make two vertices of one position.
  const auto& weld = instance_->primitive().source.weld;
  std::vector<uint32_t> input;
  for (const Tri& t : instance_->primitive().source.mesh.triangles) input.insert(input.end(), t.begin(), t.end());
  EXPECT_EQ(canonical(welded(s.host_indices, weld), false), canonical(welded(input, weld), false));
  EXPECT_EQ(canonical(welded(s.host_indices, weld), true), canonical(welded(input, weld), true))
      << "rebuilt winding differs from the input's";
  // And by vertex: at full detail every triangle uses exactly the input's attribute vertices.
  EXPECT_EQ(canonical(s.host_indices, true), canonical(input, true));
  EXPECT_LE(s.index_count, instance_->index_capacity());
}

TEST_F(RtMeshInstanceTest, LowerLevelsKeepFewerVerticesAndRebuildOnlyChangedCharts) {
  make("armadillo.obj");
  const auto count_vertices = [](std::span<const uint32_t> idx) { return std::set<uint32_t>(idx.begin(), idx.end()).size(); };
  std::size_t prev = count_vertices(instance_->shown().host_indices);
  for (float level : {0.6f, 0.3f, 0.1f}) {
    const uint64_t id = instance_->post({level, 0.0f});
    ASSERT_TRUE(instance_->wait_shown(id).ok());
    EXPECT_EQ(instance_->shown().selection.level, level);
    const std::size_t now = count_vertices(instance_->shown().host_indices);
    EXPECT_LT(now, prev) << "level " << level;
    prev = now;
    const auto ref = reference_indices(instance_->primitive(), instance_->keys(), {level, 0.0f});
    EXPECT_EQ(hash_indices(ref), hash_indices(instance_->shown().host_indices));
  }
  // The same selection again: no chart changed its kept set.
  const uint64_t id = instance_->post({0.1f, 0.0f});
  ASSERT_TRUE(instance_->wait_shown(id).ok());
  EXPECT_EQ(instance_->stats().last_charts_rebuilt, 0u);
  EXPECT_GE(instance_->stats().swaps, 5u);
}

// Index-space crack test: on a closed input every shown index list is
// watertight and consistently oriented — each directed edge once, and its
// reverse once — at every level (docs/DESIGN.md "Crack-free boundaries").
TEST_F(RtMeshInstanceTest, ShownConnectivityIsWatertightAtEveryLevel) {
  for (const char* mesh : {"spot.obj", "bunny.obj"}) {
    make(mesh);
    for (float level : {0.05f, 0.2f, 0.4f, 0.6f, 0.8f, 1.0f}) {
      const uint64_t id = instance_->post({level, 0.0f});
      ASSERT_TRUE(instance_->wait_shown(id).ok());
      // Welded by position: the sides of a uv seam are different vertices.
      const auto idx = welded(instance_->shown().host_indices, instance_->primitive().source.weld);
      std::map<std::pair<uint32_t, uint32_t>, int> directed;
      for (std::size_t i = 0; i < idx.size(); i += 3)
        for (int k = 0; k < 3; ++k) ++directed[{idx[i + k], idx[i + (k + 1) % 3]}];
      std::size_t open = 0, doubled = 0;
      for (const auto& [e, n] : directed) {
        doubled += n > 1;
        open += !directed.count({e.second, e.first});
      }
      EXPECT_EQ(open, 0u) << mesh << " level " << level << ": edges without a twin (cracks)";
      EXPECT_EQ(doubled, 0u) << mesh << " level " << level << ": directed edges used twice";
    }
    instance_.reset();
  }
}

// View-dependent LOD by screen-space error: the selection carries the eye
// and a pixel tolerance; the worker shows what a fresh rebuild gives, the
// shown mesh stays watertight, and it gains vertices as the eye comes near.
TEST_F(RtMeshInstanceTest, ScreenSpaceErrorFollowsTheEye) {
  make("spot.obj");
  ASSERT_FALSE(instance_->primitive().baked.lod_error.empty()) << "the bake stores no removal errors";
  const auto count_vertices = [](std::span<const uint32_t> idx) { return std::set<uint32_t>(idx.begin(), idx.end()).size(); };
  std::size_t prev = 0;
  for (float d : {40.0f, 12.0f, 4.0f, 1.5f}) {
    Selection sel;
    sel.pixel_error = 1.0f;
    sel.viewport_height = 720;
    const glm::vec3 c = instance_->center();
    sel.eye = {c.x, c.y, c.z + d * instance_->radius()};
    const uint64_t id = instance_->post(sel);
    ASSERT_TRUE(instance_->wait_shown(id).ok());
    EXPECT_EQ(instance_->shown().selection, sel);
    const auto& idx = instance_->shown().host_indices;
    EXPECT_EQ(hash_indices(reference_indices(instance_->primitive(), instance_->keys(), sel)), hash_indices(idx));
    const auto widx = welded(idx, instance_->primitive().source.weld);
    std::map<std::pair<uint32_t, uint32_t>, int> directed;
    for (std::size_t i = 0; i < widx.size(); i += 3)
      for (int k = 0; k < 3; ++k) ++directed[{widx[i + k], widx[i + (k + 1) % 3]}];
    std::size_t open = 0;
    for (const auto& [e, n] : directed) open += n != 1 || !directed.count({e.second, e.first});
    EXPECT_EQ(open, 0u) << "eye at " << d << " radii: not watertight";
    const std::size_t now = count_vertices(idx);
    EXPECT_GT(now, prev) << "eye at " << d << " radii";
    prev = now;
  }
}

TEST_F(RtMeshInstanceTest, MorphTIsCarriedWithTheConnectivity) {
  make("spot.obj");
  auto target = renderer_->create_target(96, 96);
  ASSERT_TRUE(target.ok());
  DrawParams p;
  p.view_proj = test::fit_camera(instance_->center(), instance_->radius(), {0, 0, 1});
  p.morph_t = 0.9f;  // ignored: the instance draws at its shown t
  std::vector<CpuImage> images;
  for (float t : {0.0f, 0.7f}) {
    const uint64_t id = instance_->post({0.5f, t});
    ASSERT_TRUE(instance_->wait_shown(id).ok());
    EXPECT_EQ(instance_->shown().selection.morph_t, t);
    EXPECT_EQ(instance_->draw_view().morph_t, t);
    ASSERT_TRUE(draw_instance(*renderer_, *target, *instance_, p).ok());
    auto img = renderer_->read_back(*target);
    ASSERT_TRUE(img.ok());
    images.push_back(std::move(img).value());
  }
  // The asset has no morph target yet (target = source): t changes nothing.
  EXPECT_EQ(images[0].rgba, images[1].rgba);
}

TEST_F(RtMeshInstanceTest, ShutdownWhileBusyJoinsTheWorker) {
  make("armadillo.obj");
  for (int i = 0; i < 50; ++i) instance_->post({0.05f + 0.9f * float(i % 7) / 6.0f, 0.0f});
  const auto t0 = std::chrono::steady_clock::now();
  instance_.reset();  // worker mid-rebuild or waiting for a slot
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
}

TEST_F(RtMeshInstanceTest, BadPrimitiveIsAnError) {
  auto prim = baked_primitive("spot.obj");
  ASSERT_TRUE(prim.ok());
  AssetPrimitive bad = *prim;
  bad.baked.charts[0].vertices[0] = 1u << 30;
  auto inst = RtMeshInstance::create(*device_, bad);
  ASSERT_FALSE(inst.ok());
  EXPECT_NE(inst.error().message.find("chart 0"), std::string::npos) << inst.error().message;
  AssetPrimitive none = *prim;
  none.baked.charts.clear();
  EXPECT_FALSE(RtMeshInstance::create(*device_, none).ok());
}

// ---------------------------------------------------------------- stress

// The selection of request `id`: a pure function, so the render thread knows
// what any request id claims without sharing state with the poster.
constexpr float kLevels[] = {0.05f, 0.12f, 0.25f, 0.4f, 0.55f, 0.7f, 0.85f, 1.0f};
constexpr float kTs[] = {0.0f, 0.25f, 0.5f, 0.75f, 1.0f};
Selection selection_of(uint64_t id) {
  uint64_t h = id * 0x9E3779B97F4A7C15ull;
  h ^= h >> 29;
  return {kLevels[h % 8], kTs[(h >> 8) % 5]};
}

class RtMeshStressTest : public RtMeshInstanceTest {
  bool sync_validation() const override { return false; }  // thousands of frames
};

TEST_F(RtMeshStressTest, TenThousandSelectionChangesWhileRendering) {
  make("spot.obj", selection_of(1));
  ASSERT_EQ(instance_->shown().request, 1u);
  // Expected index hash per level, rebuilt from scratch on this thread.
  std::map<float, uint64_t> expected;
  for (float l : kLevels)
    expected[l] = hash_indices(reference_indices(instance_->primitive(), instance_->keys(), {l, 0.0f}));

  auto target = renderer_->create_target(64, 64);
  ASSERT_TRUE(target.ok());
  DrawParams p;
  p.view_proj = test::fit_camera(instance_->center(), instance_->radius(), {0.3f, 0.2f, 1.0f});

  constexpr int kPosts = 10000;
  std::atomic<bool> posted_all{false};
  std::thread poster([&] {
    for (int i = 0; i < kPosts; ++i) {
      const uint64_t id = instance_->latest_request() + 1;  // the only poster: post() returns exactly this
      const uint64_t got = instance_->post(selection_of(id));
      if (got != id) std::abort();
      if (i % 4 == 0) std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    posted_all = true;
  });

  struct InFlight {
    FrameTicket ticket;
    const uint32_t* data;
    std::size_t size;
    uint64_t hash;
  };
  std::deque<InFlight> in_flight;
  // Request 1 is shown already (one swap, in make()): it counts as shown, or a
  // first update() that swaps in a newer result would count two swaps as one.
  uint64_t frames = 0, distinct_shown = 1, last_request = instance_->shown().request, failures = 0;
  std::string first_failure;
  auto fail = [&](const std::string& what) {
    if (failures++ == 0) first_failure = what;
  };
  // The contents a frame read must not change until that frame completed.
  // Slots are freed only inside update(), so check before it: a slot that is
  // not the front may be freed by this update(), so finish its frames first.
  auto check_in_flight = [&] {
    while (!in_flight.empty()) {
      const InFlight& f = in_flight.front();
      const bool front = f.data == instance_->shown().host_indices.data();
      if (front && !device_->is_complete(f.ticket)) break;
      if (!front) {
        ASSERT_TRUE(device_->wait(f.ticket).ok());
      }
      if (hash_indices({f.data, f.size}) != f.hash) fail("frame " + std::to_string(f.ticket) + ": torn indices");
      in_flight.pop_front();
    }
  };
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(10);
  for (;;) {
    check_in_flight();
    auto u = instance_->update();
    ASSERT_TRUE(u.ok()) << u.error().message;
    const ShownConnectivity& s = instance_->shown();
    if (s.request < last_request) fail("request went back from " + std::to_string(last_request));
    if (s.request != last_request) ++distinct_shown;
    last_request = s.request;
    // What the frame claims must be what its indices are.
    if (!(s.selection == selection_of(s.request))) fail("request " + std::to_string(s.request) + ": wrong selection");
    const uint64_t h = hash_indices(s.host_indices);
    if (h != expected.at(s.selection.level))
      fail("request " + std::to_string(s.request) + " level " + std::to_string(s.selection.level) + ": stale indices");
    const MeshDraw view = instance_->draw_view();
    auto drawn = renderer_->draw(*target, std::span<const MeshDraw>(&view, 1), p);
    ASSERT_TRUE(drawn.ok()) << drawn.error().message;
    in_flight.push_back({drawn->frame, s.host_indices.data(), s.host_indices.size(), h});
    ++frames;
    if (posted_all && s.request == uint64_t(kPosts) + 1) break;
    ASSERT_LT(std::chrono::steady_clock::now(), deadline) << "last request never shown";
  }
  poster.join();
  ASSERT_TRUE(device_->wait_idle().ok());
  check_in_flight();
  EXPECT_EQ(failures, 0u) << first_failure;
  EXPECT_EQ(instance_->shown().selection, selection_of(kPosts + 1));
  const RebuildStats st = instance_->stats();
  std::printf("stress: %llu frames, %llu distinct requests shown, %llu rebuilds, %llu swaps for %d posts\n",
              (unsigned long long)frames, (unsigned long long)distinct_shown, (unsigned long long)st.rebuilds,
              (unsigned long long)st.swaps, kPosts);
  // Every result the render thread swapped in was shown (no torn or skipped
  // swap), and intermediate results were shown while the posts went on. (The
  // count itself depends on the machine: under ThreadSanitizer, with every
  // rebuilt chart checked, 20 in one run.)
  EXPECT_GE(distinct_shown, st.swaps);
  EXPECT_GT(distinct_shown, 2u);
  EXPECT_LE(st.rebuilds, uint64_t(kPosts) + 1);
  instance_.reset();  // clean shutdown: joins the worker; TearDown checks nothing is left
}


// One scheduler for all instances (issue 14): 200 instances on a pool of two
// threads create no thread of their own; 10k posts per instance from four
// threads coalesce (newest wins) and every instance ends showing its newest
// request, with the connectivity a fresh rebuild gives for it.
std::size_t thread_count() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("Threads:", 0) == 0) return std::stoul(line.substr(8));
  return 0;
}

TEST_F(RtMeshStressTest, TwoHundredInstancesShareOnePool) {
  auto prim = baked_primitive("hand_lowres.obj");
  ASSERT_TRUE(prim.ok()) << prim.error().message;
  RebuildScheduler scheduler(2);
  // One frame first: the driver starts its own threads on the first submit.
  auto target = renderer_->create_target(32, 32);
  ASSERT_TRUE(target.ok());
  DrawParams p;
  ASSERT_TRUE(renderer_->draw(*target, std::span<const MeshDraw>(), p).ok());
  ASSERT_TRUE(device_->wait_idle().ok());
  const std::size_t threads_before = thread_count();
  constexpr int kInstances = 200;
  const int posts_per_instance = std::getenv("RTMESH_STRESS_POSTS") ? std::atoi(std::getenv("RTMESH_STRESS_POSTS"))
                                                                     : 10000;
  std::vector<std::unique_ptr<RtMeshInstance>> instances;
  for (int i = 0; i < kInstances; ++i) {
    RtMeshInstanceCreateInfo info;
    info.initial = {1.0f, 0.0f};
    info.scheduler = &scheduler;
    auto inst = RtMeshInstance::create(*device_, *prim, info);
    ASSERT_TRUE(inst.ok()) << inst.error().message;
    instances.push_back(std::move(inst).value());
  }
  EXPECT_EQ(thread_count(), threads_before) << "instances started threads of their own";
  std::map<float, uint64_t> expected;
  for (float l : kLevels) expected[l] = hash_indices(reference_indices(*prim, instances[0]->keys(), {l, 0.0f}));

  // Four posters; poster k posts to instances k, k + 4, ...: the newest post
  // of each instance is known when the posters are done.
  constexpr int kPosters = 4;
  std::vector<Selection> last(kInstances);
  std::vector<uint64_t> last_id(kInstances);
  std::atomic<int> done{0};
  std::vector<std::thread> posters;
  for (int k = 0; k < kPosters; ++k)
    posters.emplace_back([&, k] {
      std::mt19937 rng(k);
      for (int round = 0; round < posts_per_instance; ++round) {
        if (round % 50 == 0) std::this_thread::sleep_for(std::chrono::microseconds(500));  // let frames interleave
        for (int i = k; i < kInstances; i += kPosters) {
          const Selection sel{kLevels[rng() % 8], 0.0f};
          last_id[std::size_t(i)] = instances[std::size_t(i)]->post(sel);
          last[std::size_t(i)] = sel;
        }
      }
      done.fetch_add(1);
    });
  EXPECT_EQ(thread_count(), threads_before + kPosters);
  p.view_proj = test::fit_camera(instances[0]->center(), instances[0]->radius(), {0.3f, 0.2f, 1.0f});
  std::vector<RtMeshInstance*> raw;
  for (auto& i : instances) raw.push_back(i.get());
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(10);
  std::uint64_t frames = 0;
  for (;;) {
    auto drawn = draw_instances(*renderer_, *target, raw, p);
    ASSERT_TRUE(drawn.ok()) << drawn.error().message;
    ++frames;
    if (done.load() == kPosters) {
      bool all = true;
      for (int i = 0; i < kInstances && all; ++i) all = instances[std::size_t(i)]->shown().request == last_id[std::size_t(i)];
      if (all) break;
    }
    ASSERT_LT(std::chrono::steady_clock::now(), deadline) << "an instance never showed its newest request";
  }
  for (auto& t : posters) t.join();
  ASSERT_TRUE(device_->wait_idle().ok());
  std::uint64_t rebuilds = 0, fewest = UINT64_MAX;
  for (int i = 0; i < kInstances; ++i) {
    const RtMeshInstance& inst = *instances[std::size_t(i)];
    ASSERT_EQ(inst.shown().selection, last[std::size_t(i)]) << "instance " << i;
    ASSERT_EQ(hash_indices(inst.shown().host_indices), expected.at(inst.shown().selection.level)) << "instance " << i;
    const RebuildStats st = inst.stats();
    rebuilds += st.rebuilds;
    fewest = std::min(fewest, st.rebuilds);
  }
  std::printf("scheduler: %d instances x %d posts, %llu frames, %llu rebuilds (fewest for one instance: %llu)\n",
              kInstances, posts_per_instance, (unsigned long long)frames, (unsigned long long)rebuilds,
              (unsigned long long)fewest);
  EXPECT_GE(fewest, 2u) << "an instance starved: only its initial build ran";
  EXPECT_LE(rebuilds, std::uint64_t(kInstances) * std::uint64_t(posts_per_instance + 1));
  instances.clear();
  EXPECT_EQ(thread_count(), threads_before);
}

}  // namespace
}  // namespace rtm::engine

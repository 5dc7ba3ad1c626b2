// Incremental and parallel rebuilds give what a fresh rebuild gives (issue 14).
//
// A PrimitiveRebuilder that lives across steps (its charts' triangulations
// updated in place by inserting and removing only the vertices whose kept
// flag changed, charts rebuilt on a thread pool) is compared after every one
// of 10k random steps — small (1 % of the level, a short camera move, a small
// t step) and large (any level, any camera position, any t) — with
// reference_indices(), a fresh single-threaded rebuild of the same selection.
// Triangles are compared as sets (the incremental order differs).
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

#include "rt_mesh/asset/gltf.h"
#include "rt_mesh/asset/json.h"
#include "rt_mesh/asset/obj.h"
#include "rt_mesh/bake/morph/morph_bake.h"
#include "rt_mesh/bake/primitive.h"
#include "rt_mesh/core/mesh.h"
#include "rt_mesh/runtime/executor.h"
#include "rt_mesh/runtime/keys.h"
#include "rt_mesh/runtime/rebuilder.h"

namespace fs = std::filesystem;

namespace {

// RTMESH_REBUILD_STEPS overrides the step count (the sanitizer stages use fewer).
int steps() {
  if (const char* s = std::getenv("RTMESH_REBUILD_STEPS")) return std::max(1, std::atoi(s));
  return 10000;
}

rtm::AssetPrimitive baked(const std::string& name) {
  auto scene = rtm::load_source(fs::path(RTMESH_DATA_DIR) / name);
  EXPECT_TRUE(scene.ok()) << (scene ? "" : scene.error().message);
  if (!scene || scene->primitives.empty()) return {};
  rtm::AssetPrimitive p;
  p.source = scene->primitives.front();
  auto b = rtm::bake_primitive(p.source, {});
  EXPECT_TRUE(b.ok()) << (b ? "" : b.error().message);
  if (b) p.baked = std::move(b).value();
  return p;
}

rtm::AssetPrimitive morph(const std::string& src, const std::string& dst, const std::string& pairs_file) {
  const fs::path data = RTMESH_DATA_DIR;
  auto a = rtm::load_obj(data / src);
  auto b = rtm::load_obj(data / dst);
  auto pairs = rtm::load_pairs(fs::path(RTMESH_TEST_DATA_DIR) / "morph" / pairs_file);
  EXPECT_TRUE(a && b && pairs);
  if (!a || !b || !pairs) return {};
  auto m = rtm::morph_bake(rtm::drop_unused_vertices(*a), rtm::drop_unused_vertices(*b), *pairs);
  EXPECT_TRUE(m.ok()) << (m ? "" : m.error().message);
  if (!m) return {};
  const fs::path out = fs::temp_directory_path() / ("rtmesh_rebuild_test_" + std::to_string(::getpid()) + ".glb");
  EXPECT_TRUE(rtm::write_morph_asset(*m, out).ok());
  auto asset = rtm::load_asset(out);
  fs::remove(out);
  EXPECT_TRUE(asset.ok() && !asset->primitives.empty() && asset->primitives.front().morph);
  if (!asset || asset->primitives.empty()) return {};
  return asset->primitives.front();
}

// The triangles of an index list, each rotated to start at its smallest
// index (orientation kept), sorted.
std::vector<rtm::Tri> as_set(const std::vector<std::uint32_t>& idx) {
  std::vector<rtm::Tri> t;
  for (std::size_t i = 0; i + 2 < idx.size(); i += 3) {
    rtm::Tri x{idx[i], idx[i + 1], idx[i + 2]};
    while (x[0] > x[1] || x[0] > x[2]) x = {x[1], x[2], x[0]};
    t.push_back(x);
  }
  std::sort(t.begin(), t.end());
  return t;
}

std::vector<std::uint32_t> indices(rtm::PrimitiveRebuilder& r, const rtm::Selection& s, rtm::Executor* ex) {
  r.rebuild(s, ex);
  std::vector<std::uint32_t> out(r.index_count());
  out.resize(r.write_indices(out));
  return out;
}

enum class Mode { lod, view, morph };

// Runs the random walk; returns the number of steps whose sets differed.
void walk(const rtm::AssetPrimitive& p, Mode mode, std::uint32_t seed) {
  ASSERT_FALSE(p.baked.charts.empty() && !p.morph);
  const rtm::LodKeys keys = p.morph ? rtm::LodKeys{} : rtm::primitive_keys(p);
  rtm::ThreadPool pool(2);
  rtm::PrimitiveRebuilder live(p, keys);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0, 1);
  // The mesh's bounding sphere, for the camera of the view mode.
  rtm::Vec3 lo{1e30, 1e30, 1e30}, hi{-1e30, -1e30, -1e30};
  for (const rtm::Vec3& x : p.source.mesh.positions)
    lo = {std::min(lo.x, x.x), std::min(lo.y, x.y), std::min(lo.z, x.z)},
    hi = {std::max(hi.x, x.x), std::max(hi.y, x.y), std::max(hi.z, x.z)};
  const rtm::Vec3 c{(lo.x + hi.x) / 2, (lo.y + hi.y) / 2, (lo.z + hi.z) / 2};
  const double radius = 0.5 * std::sqrt((hi.x - lo.x) * (hi.x - lo.x) + (hi.y - lo.y) * (hi.y - lo.y) +
                                        (hi.z - lo.z) * (hi.z - lo.z));
  rtm::Selection s;
  double az = 0, el = 0.3, dist = 3;
  std::size_t compared = 0, small = 0, large = 0;
  const int n = steps();
  for (int step = 0; step < n; ++step) {
    const bool big = u(rng) < 0.2f;
    (big ? large : small)++;
    switch (mode) {
      case Mode::lod:
        s.level = big ? u(rng) : std::clamp(s.level + (u(rng) < 0.5f ? -0.01f : 0.01f), 0.0f, 1.0f);
        break;
      case Mode::view: {
        if (big) {
          az = 6.2831853 * u(rng), el = 1.4 * (u(rng) - 0.5), dist = 1.2 + 20 * u(rng);
        } else {
          az += 0.05 * (u(rng) - 0.5), dist = std::clamp(dist * (1 + 0.04 * (u(rng) - 0.5)), 1.2, 25.0);
        }
        s.pixel_error = 1.0f;
        s.viewport_height = 720;
        s.eye = {c.x + radius * dist * std::cos(el) * std::cos(az), c.y + radius * dist * std::sin(el),
                 c.z + radius * dist * std::cos(el) * std::sin(az)};
        break;
      }
      case Mode::morph:
        s.morph_t = big ? u(rng) : std::clamp(s.morph_t + 0.01f * (u(rng) < 0.5f ? -1.0f : 1.0f), 0.0f, 1.0f);
        break;
    }
    const auto got = as_set(indices(live, s, &pool));
    const auto want = as_set(rtm::reference_indices(p, keys, s));
    ASSERT_EQ(got.size(), want.size()) << "step " << step << (big ? " (large)" : " (small)") << " level " << s.level
                                       << " t " << s.morph_t;
    ASSERT_TRUE(got == want) << "step " << step << (big ? " (large)" : " (small)") << ": same count, other triangles";
    ++compared;
  }
  EXPECT_EQ(compared, std::size_t(n));
  EXPECT_GT(small, 0u);
  EXPECT_GT(large, 0u);
}

TEST(IncrementalRebuild, LodStepsMatchFreshRebuilds) {
  const auto p = baked("hand_lowres.obj");
  walk(p, Mode::lod, 14);
}

TEST(IncrementalRebuild, ViewDependentStepsMatchFreshRebuilds) {
  const auto p = baked("torusknot.gltf");
  ASSERT_FALSE(p.baked.lod_error.empty()) << "the bake stores removal errors";
  walk(p, Mode::view, 15);
}

TEST(IncrementalRebuild, MorphStepsMatchFreshRebuilds) {
  const auto p = morph("bunny.obj", "blub_lowres.obj", "bunny_blub_lowres.pairs.json");
  ASSERT_TRUE(p.morph);
  walk(p, Mode::morph, 16);
}

// The chart-parallel loop: every index once, exceptions reach the caller,
// nesting does not deadlock on a pool of one thread.
TEST(Executor, ParallelForRunsEveryIndexOnceAndRethrows) {
  for (std::size_t threads : {std::size_t(1), std::size_t(2), std::size_t(4)}) {
    rtm::ThreadPool pool(threads);
    std::vector<std::atomic<int>> hits(1000);
    rtm::parallel_for(&pool, hits.size(), [&](std::size_t i) {
      rtm::parallel_for(&pool, 3, [&](std::size_t) {});
      hits[i].fetch_add(1);
    });
    for (const auto& h : hits) ASSERT_EQ(h.load(), 1);
    EXPECT_THROW(rtm::parallel_for(&pool, 100,
                                   [&](std::size_t i) {
                                     if (i == 57) throw std::runtime_error("chart 57");
                                   }),
                 std::runtime_error);
  }
}

}  // namespace

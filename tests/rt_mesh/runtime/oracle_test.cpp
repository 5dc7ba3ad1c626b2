// The runtime's own kernel against CGAL's Regular_triangulation_2 (the
// oracle, rt_mesh/cgal) on real data (issue 24.1): every chart of every
// shared asset at full detail, and 10k random steps each of LOD levels,
// screen-space selections and morph t, where after every step a rebuilt
// chart's triangles (and every chart's, every 500 steps) must be exactly the
// triangle set CGAL builds from the same weighted points — the points the
// kernel holds (kept, minus the peeled, plus guard vertices), as stored in
// float32. RTMESH_REBUILD_STEPS overrides the step count (the sanitizer
// stages use fewer); RTMESH_ORACLE_ASSETS (comma-separated) narrows the
// shared assets.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

#include "rt_mesh/asset/gltf.h"
#include "rt_mesh/asset/json.h"
#include "rt_mesh/asset/obj.h"
#include "rt_mesh/bake/morph/morph_bake.h"
#include "rt_mesh/bake/primitive.h"
#include "rt_mesh/cgal/regular_cgal.h"
#include "rt_mesh/core/mesh.h"
#include "rt_mesh/core/regular.h"
#include "rt_mesh/core/triangulation.h"
#include "rt_mesh/runtime/executor.h"
#include "rt_mesh/runtime/keys.h"
#include "rt_mesh/runtime/morph_eval.h"
#include "rt_mesh/runtime/rebuilder.h"

namespace fs = std::filesystem;

namespace {

int steps() {
  if (const char* s = std::getenv("RTMESH_REBUILD_STEPS")) return std::max(1, std::atoi(s));
  return 10000;
}

bool wanted(const std::string& name) {
  const char* e = std::getenv("RTMESH_ORACLE_ASSETS");
  if (!e) return true;
  std::stringstream ss(e);
  for (std::string s; std::getline(ss, s, ',');)
    if (s == name) return true;
  return false;
}

std::vector<rtm::AssetPrimitive> baked_all(const std::string& name, bool repair) {
  std::vector<rtm::AssetPrimitive> out;
  auto scene = rtm::load_source(fs::path(RTMESH_DATA_DIR) / name);
  EXPECT_TRUE(scene.ok()) << (scene ? "" : scene.error().message);
  if (!scene) return out;
  rtm::PrimitiveBakeOptions options;
  options.repair = repair;
  for (const rtm::SourcePrimitive& src : scene->primitives) {
    rtm::AssetPrimitive p;
    p.source = src;
    auto b = rtm::bake_primitive(p.source, options);
    EXPECT_TRUE(b.ok()) << name << ": " << (b ? "" : b.error().message);
    if (!b) return {};
    p.baked = std::move(b).value();
    out.push_back(std::move(p));
  }
  return out;
}

/// CGAL's triangles of the points `rt` holds in chart `bc` (mesh ids), and ours.
void expect_chart_matches(const rtm::BakedChart& bc, const rtm::DynamicRegular& rt, const std::string& what) {
  std::vector<float> uv, w;
  std::vector<std::uint32_t> ids;
  for (std::uint32_t i = 0; i < bc.vertices.size(); ++i)
    if (rt.asked(i)) uv.push_back(bc.uv[2 * i]), uv.push_back(bc.uv[2 * i + 1]), w.push_back(bc.weights[i]), ids.push_back(bc.vertices[i]);
  const rtm::RegularTriangulation ref = rtm::cgal::regular_triangulation(std::span<const float>(uv), std::span<const float>(w), ids);
  std::vector<rtm::Tri> mine;
  rt.triangles(bc.vertices, mine);
  ASSERT_EQ(rtm::canonical_triangles(mine), rtm::canonical_triangles(ref.triangles)) << what;
  ASSERT_EQ(rt.hidden(), ref.hidden) << what;
}

}  // namespace

TEST(Oracle, EveryChartOfEverySharedAssetMatchesCgal) {
  const std::vector<std::pair<std::string, bool>> assets = {
      {"bunny.obj", false}, {"hand_lowres.obj", false}, {"blub_lowres.obj", false}, {"spot.obj", false},
      {"skull_lowres.obj", false}, {"armadillo.obj", false}, {"mountain.obj", false}, {"plane_holes.obj", false},
      {"hammer.obj", false}, {"torusknot.gltf", false}, {"Fox.glb", false}, {"MorphStressTest.gltf", false},
      {"CesiumMilkTruck.glb", false}, {"AnisotropyBarnLamp/AnisotropyBarnLamp.gltf", false}, {"dragon_res2.obj", true}};
  std::size_t charts = 0, points = 0;
  for (const auto& [name, repair] : assets) {
    if (!wanted(name)) continue;
    for (const rtm::AssetPrimitive& p : baked_all(name, repair)) {
      const rtm::BakedMesh& b = p.baked;
      for (std::size_t c = 0; c < b.charts.size(); ++c) {
        const rtm::BakedChart& bc = b.charts[c];
        // The one-shot API and CGAL, from the stored float32 values.
        const auto mine = rtm::regular_triangulation(std::span<const float>(bc.uv), std::span<const float>(bc.weights), bc.vertices);
        const auto ref = rtm::cgal::regular_triangulation(std::span<const float>(bc.uv), std::span<const float>(bc.weights), bc.vertices);
        ASSERT_EQ(rtm::canonical_triangles(mine.triangles), rtm::canonical_triangles(ref.triangles))
            << name << " chart " << c;
        ASSERT_EQ(mine.hidden, ref.hidden) << name << " chart " << c;
        ++charts, points += bc.vertices.size();
      }
      // The seeded kernels of the rebuilder at full detail: the stored faces, verified.
      const rtm::LodKeys keys = rtm::primitive_keys(p);
      rtm::PrimitiveRebuilder r(p, keys);
      r.rebuild(rtm::Selection{});
      ASSERT_TRUE(r.fallback().empty()) << name << ": " << r.fallback();
      for (std::size_t c = 0; c < b.charts.size(); ++c)
        expect_chart_matches(b.charts[c], r.lod()->kernel(c), name + " seeded chart " + std::to_string(c));
    }
  }
  std::printf("%zu charts, %zu points: identical to CGAL\n", charts, points);
}

namespace {

rtm::AssetPrimitive single(const std::string& name) {
  auto all = baked_all(name, false);
  return all.empty() ? rtm::AssetPrimitive{} : all.front();
}

enum class Mode { lod, view };

void walk(const rtm::AssetPrimitive& p, Mode mode, std::uint32_t seed) {
  const rtm::LodKeys keys = rtm::primitive_keys(p);
  rtm::ThreadPool pool(2);
  rtm::PrimitiveRebuilder live(p, keys);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0, 1);
  rtm::Vec3 lo{1e30, 1e30, 1e30}, hi{-1e30, -1e30, -1e30};
  for (const rtm::Vec3& x : p.source.mesh.positions)
    lo = {std::min(lo.x, x.x), std::min(lo.y, x.y), std::min(lo.z, x.z)},
    hi = {std::max(hi.x, x.x), std::max(hi.y, x.y), std::max(hi.z, x.z)};
  const rtm::Vec3 c{(lo.x + hi.x) / 2, (lo.y + hi.y) / 2, (lo.z + hi.z) / 2};
  const double radius = 0.5 * std::sqrt((hi.x - lo.x) * (hi.x - lo.x) + (hi.y - lo.y) * (hi.y - lo.y) +
                                        (hi.z - lo.z) * (hi.z - lo.z));
  rtm::Selection s;
  double az = 0, el = 0.3, dist = 3;
  std::size_t compared = 0;
  const int n = steps();
  for (int step = 0; step < n; ++step) {
    const bool big = u(rng) < 0.2f;
    if (mode == Mode::lod) {
      s.level = big ? u(rng) : std::clamp(s.level + (u(rng) < 0.5f ? -0.01f : 0.01f), 0.0f, 1.0f);
    } else {
      if (big) az = 6.2831853 * u(rng), el = 1.4 * (u(rng) - 0.5), dist = 1.2 + 20 * u(rng);
      else az += 0.05 * (u(rng) - 0.5), dist = std::clamp(dist * (1 + 0.04 * (u(rng) - 0.5)), 1.2, 25.0);
      s.pixel_error = 1.0f;
      s.viewport_height = 720;
      s.eye = {c.x + radius * dist * std::cos(el) * std::cos(az), c.y + radius * dist * std::sin(el),
               c.z + radius * dist * std::cos(el) * std::sin(az)};
    }
    live.rebuild(s, &pool);
    ASSERT_TRUE(live.fallback().empty()) << live.fallback();
    const rtm::ChartRebuilder& cr = *live.lod();
    const auto& rebuilt = cr.last_rebuilt_list();
    const std::string what = "step " + std::to_string(step);
    if (step % 500 == 499) {
      for (std::size_t k = 0; k < p.baked.charts.size(); ++k) expect_chart_matches(p.baked.charts[k], cr.kernel(k), what);
      compared += p.baked.charts.size();
    } else if (!rebuilt.empty()) {
      const std::size_t k = rebuilt[rng() % rebuilt.size()];
      expect_chart_matches(p.baked.charts[k], cr.kernel(k), what + " chart " + std::to_string(k));
      ++compared;
    }
    if (::testing::Test::HasFatalFailure()) return;
  }
  std::printf("%d steps, %zu charts compared with CGAL: identical\n", n, compared);
}

}  // namespace

TEST(Oracle, RandomLodStepsMatchCgal) { walk(single("spot.obj"), Mode::lod, 1); }
TEST(Oracle, RandomViewStepsMatchCgal) { walk(single("spot.obj"), Mode::view, 2); }

namespace {
/// blub -> spot with its committed pairs (region-grown charts).
rtm::Result<rtm::MorphMesh> blub_spot_morph() {
  const fs::path data = RTMESH_DATA_DIR;
  auto a = rtm::load_obj(data / "blub_lowres.obj");
  auto b = rtm::load_obj(data / "spot.obj");
  auto pairs = rtm::load_pairs(fs::path(RTMESH_TEST_DATA_DIR) / "morph" / "blub_lowres_spot.pairs.json");
  if (!a || !b || !pairs) return rtm::make_error("blub_lowres / spot / their pairs did not load");
  return rtm::morph_bake(rtm::drop_unused_vertices(*a), rtm::drop_unused_vertices(*b), *pairs);
}
}  // namespace

TEST(Oracle, RandomMorphTMatchCgal) {
  // blub -> spot with its committed pairs: each chart's weighted points at t
  // (hidden ones and fade-ins included), ours against CGAL.
  auto m = blub_spot_morph();
  ASSERT_TRUE(m.ok()) << m.error().message;
  const rtm::MorphMesh& mm = *m;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<rtm::Vec2> uv;
  std::vector<double> w;
  std::vector<std::uint32_t> ids;
  double t = 0;
  std::size_t hidden = 0, compared = 0;
  const int n = steps();
  for (int step = 0; step < n; ++step) {
    t = u(rng) < 0.2 ? u(rng) : std::clamp(t + 0.01 * (u(rng) - 0.5), 0.0, 1.0);
    const bool all = step % 500 == 499;
    for (std::size_t c = 0; c < mm.charts.size(); ++c) {
      if (!all && c != rng() % mm.charts.size()) continue;
      rtm::morph_chart_points(mm, c, t, uv, w, ids);
      if (ids.size() < 3) continue;
      const auto mine = rtm::regular_triangulation(uv, w, ids);
      const auto ref = rtm::cgal::regular_triangulation(uv, w, ids);
      ASSERT_EQ(rtm::canonical_triangles(mine.triangles), rtm::canonical_triangles(ref.triangles))
          << "t = " << t << " chart " << c;
      ASSERT_EQ(mine.hidden, ref.hidden) << "t = " << t << " chart " << c;
      hidden += mine.hidden, ++compared;
    }
  }
  std::printf("%d values of t, %zu charts compared with CGAL: identical (%zu hidden points among them)\n", n, compared,
              hidden);
}

// The incremental evaluator (kept triangulations moved from t to t, flips,
// fades inserted and removed) against fresh one-shot triangulations (which
// the test above holds against CGAL), chart by chart, along a walk of t with
// small steps, jumps, the ends and repeats; on two threads, the pocket rule
// included. Also a traced pair (armadillo -> bunny: large charts).
TEST(Oracle, MorphEvaluatorMatchesFreshTriangulations) {
  const fs::path data = RTMESH_DATA_DIR;
  std::vector<rtm::MorphMesh> morphs;
  {
    auto m = blub_spot_morph();
    ASSERT_TRUE(m.ok()) << m.error().message;
    morphs.push_back(std::move(*m));
    auto c = rtm::load_single_mesh(data / "armadillo.obj");
    auto d = rtm::load_single_mesh(data / "bunny.obj");
    ASSERT_TRUE(c && d);
    auto traced = rtm::morph_bake_auto(*c, *d, 6);
    ASSERT_TRUE(traced.ok()) << traced.error().message;
    morphs.push_back(std::move(*traced));
  }
  rtm::ThreadPool pool(2);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  for (std::size_t k = 0; k < morphs.size(); ++k) {
    const rtm::MorphMesh& mm = morphs[k];
    rtm::MorphEvaluator ev(mm, &pool);
    double t = 0;
    const int n = k == 0 ? steps() / 5 : steps() / 50;
    for (int step = 0; step < n; ++step) {
      const double r = u(rng);
      t = r < 0.05 ? u(rng) : r < 0.07 ? double(rng() % 2) : r < 0.1 ? t : std::clamp(t + 0.02 * (u(rng) - 0.5), 0.0, 1.0);
      rtm::MorphFrameStats a, b;
      const auto mine = ev.chart_triangles(t, &a, &pool);
      const auto ref = rtm::morph_chart_triangles(mm, t, &b, &pool, &ev.ends());
      ASSERT_EQ(mine.size(), ref.size());
      for (std::size_t c = 0; c < ref.size(); ++c)
        ASSERT_EQ(rtm::canonical_triangles(mine[c]), rtm::canonical_triangles(ref[c]))
            << "morph " << k << " step " << step << " t = " << t << " chart " << c;
      ASSERT_EQ(a.hidden, b.hidden) << "t = " << t;
      ASSERT_EQ(a.inserted, b.inserted) << "t = " << t;
    }
    std::printf("morph %zu: %d values of t, %zu chart steps kept and flipped, %zu rebuilt: identical\n", k, n,
                ev.counts().kept, ev.counts().rebuilt);
    EXPECT_GT(ev.counts().kept, ev.counts().rebuilt) << "small steps should mostly keep the faces";
  }
}

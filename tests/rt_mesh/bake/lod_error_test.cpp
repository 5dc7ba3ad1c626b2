// The error-driven removal order (bake/lod_error.h, issue 13) and the
// screen-space selection built on its errors (runtime/kept.h kept_for_view).
//
// The greedy promises that every level of its keys is a state it measured:
// the runtime's guards (drop_outside_hull, the linked-diagonal guard) never
// have anything to do, the errors grow along the order, the vertices every
// level keeps are never removed, and each removed vertex lies within the
// level's recorded error of the rebuilt surface. The screen-space selection
// keeps a closed mesh closed along a 200-step camera path.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cfloat>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <numeric>
#include <string>
#include <unordered_map>
#include <vector>

#include "rt_mesh/asset/gltf.h"
#include "rt_mesh/bake/bake.h"
#include "rt_mesh/cgal/mesh_metrics.h"
#include "rt_mesh/bake/lod_error.h"
#include "rt_mesh/bake/primitive.h"
#include "rt_mesh/core/predicates.h"
#include "rt_mesh/core/topology.h"
#include "rt_mesh/runtime/executor.h"
#include "rt_mesh/runtime/kept.h"
#include "rt_mesh/runtime/keys.h"
#include "rt_mesh/runtime/rebuilder.h"
#include "rt_mesh/runtime/verify.h"

namespace {

namespace fs = std::filesystem;

struct Baked {
  rtm::Mesh mesh;
  rtm::BakedMesh baked;
  rtm::RemovalOrder order;
};

Baked bake(const std::string& name) {
  Baked out;
  auto s = rtm::load_source(fs::path(RTMESH_DATA_DIR) / name);
  EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().message);
  if (!s.ok()) return out;
  out.mesh = rtm::welded_mesh(s->primitives[0]);
  auto b = rtm::bake_mesh(out.mesh, {});
  EXPECT_TRUE(b.ok()) << (b.ok() ? "" : b.error().message);
  if (!b.ok()) return out;
  out.baked = std::move(b.value());
  auto o = rtm::removal_order(out.mesh, out.baked);
  EXPECT_TRUE(o.ok()) << (o.ok() ? "" : o.error().message);
  if (o.ok()) out.order = std::move(o.value());
  return out;
}

/// Edge-manifold and consistently oriented (every directed edge once) with
/// `loops` boundary loops (0: closed). Empty when it is.
std::string surface_problem(const std::vector<rtm::Tri>& tris, std::size_t loops) {
  std::unordered_map<rtm::EdgeKey, int> directed;
  for (const rtm::Tri& t : tris)
    for (int k = 0; k < 3; ++k) {
      if (t[k] == t[(k + 1) % 3]) return "repeated vertex";
      if (++directed[rtm::directed_key(t[k], t[(k + 1) % 3])] > 1) return "directed edge twice";
    }
  const std::size_t found = rtm::boundary_loops(tris, rtm::EdgeTable(tris)).size();
  if (found != loops) return std::to_string(found) + " boundary loops, the input has " + std::to_string(loops);
  return {};
}

class RemovalOrderMesh : public ::testing::TestWithParam<std::string> {};

TEST_P(RemovalOrderMesh, LevelsAreGreedyStatesAndErrorsGrow) {
  const Baked b = bake(GetParam());
  ASSERT_FALSE(b.baked.charts.empty());
  const rtm::RemovalOrder& o = b.order;
  const std::size_t input_loops = rtm::boundary_loops(b.mesh.triangles, rtm::EdgeTable(b.mesh.triangles)).size();
  const std::size_t n = b.mesh.positions.size();
  ASSERT_EQ(o.keys.size(), n);
  ASSERT_EQ(o.error.size(), n);
  const auto used = rtm::used_vertices(b.mesh);
  std::size_t used_count = 0;
  for (auto u : used) used_count += u;
  EXPECT_EQ(o.removed + o.kept, used_count);
  // Most vertices go; what stays is about the always-kept set.
  const auto always = rtm::always_kept(b.baked, n);
  std::size_t always_count = 0;
  for (auto a : always) always_count += a;
  EXPECT_GE(o.kept, always_count);
  EXPECT_LT(o.kept, always_count + used_count / 20) << "the greedy stalled: " << o.kept << " never removed";
  std::printf("%s: %zu vertices, %zu removed, %zu never removed (%zu always kept), %zu plans priced\n",
              GetParam().c_str(), used_count, o.removed, o.kept, always_count, o.evaluations);

  // Errors are non-decreasing along the order (by key), always-kept vertices never leave.
  std::vector<std::uint32_t> order;
  for (std::uint32_t v = 0; v < n; ++v)
    if (used[v]) order.push_back(v);
  std::sort(order.begin(), order.end(), [&](auto x, auto y) { return o.keys[x] < o.keys[y]; });
  for (std::size_t i = 1; i < order.size(); ++i)
    ASSERT_LE(o.error[order[i - 1]], o.error[order[i]]) << "error falls along the order at " << i;
  for (std::uint32_t v = 0; v < n; ++v)
    if (always[v]) {
      EXPECT_EQ(o.error[v], FLT_MAX) << "always-kept vertex " << v << " removed";
    }

  // The runtime's guards have nothing to do at any level of the default grid.
  rtm::LodKeys copy = o.keys;
  const rtm::ProtectReport rep = rtm::protect_keys(b.baked, copy);
  EXPECT_EQ(rep.raised, 0u);
  EXPECT_EQ(rep.unresolved, 0u);
  for (float level : {0.05f, 0.1f, 0.25f, 0.5f, 0.8f}) {
    SCOPED_TRACE("L = " + std::to_string(level));
    std::vector<std::uint8_t> kept(n, 0);
    for (std::uint32_t v = 0; v < n; ++v) kept[v] = o.keys[v] >= 1.0f - level || always[v];
    EXPECT_EQ(rtm::drop_outside_hull(b.baked, kept), 0u);

    // Every removed vertex lies within the level's error of the rebuilt surface.
    rtm::ChartRebuilder rebuilder(b.baked);
    const std::vector<rtm::Tri>& tris = rebuilder.rebuild(kept);
    EXPECT_EQ(surface_problem(tris, input_loops), "");
    double recorded = 0, measured = 0;
    for (std::uint32_t v = 0; v < n; ++v) {
      if (!used[v] || kept[v]) continue;
      recorded = std::max(recorded, double(o.error[v]));
      double d = INFINITY;
      const rtm::Vec3& p = b.mesh.positions[v];
      for (const rtm::Tri& t : tris)
        d = std::min(d, rtm::distance(p, rtm::closest_on_triangle(p, b.mesh.positions[t[0]], b.mesh.positions[t[1]],
                                                                 b.mesh.positions[t[2]])));
      measured = std::max(measured, d);
    }
    EXPECT_LE(measured, recorded * (1 + 1e-5) + 1e-12) << "a removed vertex is farther than the recorded error";
  }
}

// The bake's charts and the removal order run chart by chart in parallel
// (rounds of per-chart greedies, chart-boundary vertices between them): the
// result is the same on the calling thread alone and on pools of 2 and 3.
TEST_P(RemovalOrderMesh, SameResultOnAnyNumberOfThreads) {
  const Baked b = bake(GetParam());
  ASSERT_FALSE(b.baked.charts.empty());
  for (std::size_t threads : {2u, 3u}) {
    rtm::ThreadPool pool(threads);
    auto baked = rtm::bake_mesh(b.mesh, {}, nullptr, &pool);
    ASSERT_TRUE(baked.ok()) << baked.error().message;
    ASSERT_EQ(baked->charts.size(), b.baked.charts.size());
    for (std::size_t c = 0; c < baked->charts.size(); ++c) {
      EXPECT_EQ(baked->charts[c].vertices, b.baked.charts[c].vertices) << "chart " << c;
      EXPECT_EQ(baked->charts[c].uv, b.baked.charts[c].uv) << "chart " << c;
      EXPECT_EQ(baked->charts[c].weights, b.baked.charts[c].weights) << "chart " << c;
    }
    EXPECT_EQ(baked->face_chart, b.baked.face_chart);
    auto o = rtm::removal_order(b.mesh, *baked, &pool);
    ASSERT_TRUE(o.ok()) << o.error().message;
    EXPECT_EQ(o->keys, b.order.keys) << threads << " threads";
    EXPECT_EQ(o->error, b.order.error) << threads << " threads";
    EXPECT_EQ(o->removed, b.order.removed);
  }
}

// Two open grids that share their middle vertex (a pinched vertex, interior
// to a chart of each, so in two charts without being on a chart border):
// the same order on 1, 2 and 3 threads. (A rim vertex blocked by such a
// vertex waits on it from two charts' greedies at once, so those waits are
// written serially; this mesh does not happen to produce one — measured —
// so the test holds determinism on the shape, not that path.)
TEST(RemovalOrderThreads, PinchedVertexSharedByTwoCharts) {
  // Long narrow grids (3 rows), so the rims' chords soon pass the middle row.
  rtm::Mesh m;
  constexpr int nx = 15, ny = 3, cx = nx / 2, cy = ny / 2;
  std::vector<std::uint32_t> a(nx * ny), b(nx * ny);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const double x = (i - cx) * 0.1, y = (j - cy) * 0.1, bump = 0.02 * std::sin(3.0 * i + 2.0 * j);
      a[std::size_t(j * nx + i)] = std::uint32_t(m.positions.size());
      m.positions.push_back({x, y, bump});
    }
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      if (i == cx && j == cy) {
        b[std::size_t(j * nx + i)] = a[std::size_t(cy * nx + cx)];
        continue;
      }
      const double y = (i - cx) * 0.1, z = (j - cy) * 0.1, bump = 0.02 * std::cos(2.0 * i + 3.0 * j);
      b[std::size_t(j * nx + i)] = std::uint32_t(m.positions.size());
      m.positions.push_back({bump + 0.001, y, z});
    }
  for (const auto* g : {&a, &b})
    for (int j = 0; j + 1 < ny; ++j)
      for (int i = 0; i + 1 < nx; ++i) {
        const std::uint32_t v00 = (*g)[std::size_t(j * nx + i)], v10 = (*g)[std::size_t(j * nx + i + 1)];
        const std::uint32_t v01 = (*g)[std::size_t((j + 1) * nx + i)], v11 = (*g)[std::size_t((j + 1) * nx + i + 1)];
        m.triangles.push_back({v00, v10, v11});
        m.triangles.push_back({v00, v11, v01});
      }
  auto baked = rtm::bake_mesh(m, {});
  ASSERT_TRUE(baked.ok()) << baked.error().message;
  auto serial = rtm::removal_order(m, *baked);
  ASSERT_TRUE(serial.ok()) << serial.error().message;
  EXPECT_GT(serial->removed, 0u);
  for (std::size_t threads : {2u, 3u}) {
    rtm::ThreadPool pool(threads);
    for (int repeat = 0; repeat < 4; ++repeat) {
      auto o = rtm::removal_order(m, *baked, &pool);
      ASSERT_TRUE(o.ok()) << o.error().message;
      EXPECT_EQ(o->keys, serial->keys) << threads << " threads";
      EXPECT_EQ(o->error, serial->error) << threads << " threads";
    }
  }
}

// Attributes in the price (issue 26): on a flat grid every removal is free
// by position, so the order is decided by the attribute alone. A uv that
// oscillates over the left half keeps those vertices longer than the right
// half's smooth one.
TEST(RemovalOrderAttributes, VerticesWhoseAttributesVaryStayLonger) {
  rtm::Mesh m;
  constexpr int n = 17;
  rtm::RemovalAttributes attributes;
  attributes.stride = 2;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double x = -1 + 2.0 * i / (n - 1), y = -1 + 2.0 * j / (n - 1);
      m.positions.push_back({x, y, 0});
      const double wiggle = x < 0 ? 0.4 * std::sin(7.0 * y + 5.0 * x) : 0.0;
      attributes.values.push_back(float(x + wiggle));
      attributes.values.push_back(float(y));
    }
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const std::uint32_t v00 = std::uint32_t(j * n + i), v10 = v00 + 1, v01 = v00 + n, v11 = v01 + 1;
      m.triangles.push_back({v00, v10, v11});
      m.triangles.push_back({v00, v11, v01});
    }
  auto baked = rtm::bake_mesh(m, {});
  ASSERT_TRUE(baked.ok()) << baked.error().message;
  for (const rtm::BakedChart& c : baked->charts) attributes.chart_vertices.push_back(c.vertices);
  auto plain = rtm::removal_order(m, *baked);
  auto priced = rtm::removal_order(m, *baked, nullptr, &attributes);
  ASSERT_TRUE(plain.ok() && priced.ok());
  EXPECT_GT(priced->removed, std::size_t(n * n / 2));
  // Mean key (later removal = larger key) of the interior vertices of each half.
  auto mean_key = [&](const rtm::RemovalOrder& o, bool left) {
    double sum = 0;
    int count = 0;
    for (int j = 1; j + 1 < n; ++j)
      for (int i = 1; i + 1 < n; ++i) {
        if ((i < n / 2) != left || i == n / 2) continue;
        sum += o.keys[std::size_t(j * n + i)], ++count;
      }
    return sum / count;
  };
  EXPECT_GT(mean_key(*priced, true), mean_key(*priced, false) + 0.2);
  EXPECT_GT(mean_key(*priced, true) - mean_key(*priced, false), mean_key(*plain, true) - mean_key(*plain, false) + 0.2);
  // Attributes that do not match the charts are an error, not a guess.
  rtm::RemovalAttributes bad = attributes;
  bad.chart_vertices.back().pop_back();
  auto refused = rtm::removal_order(m, *baked, nullptr, &bad);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("chart"), std::string::npos) << refused.error().message;
  bad = attributes;
  bad.chart_vertices[0][0] = std::uint32_t(m.positions.size());
  EXPECT_FALSE(rtm::removal_order(m, *baked, nullptr, &bad).ok());
}

// Per-chart parameterization by measured error (issue 26): the torus knot,
// whose charts LOD better with cotangent weights, takes them; the mixed bake
// verifies exactly and every level is closed and oriented.
TEST(ChooseParameterization, TorusKnotTakesCotangentChartsAndStaysExact) {
  auto s = rtm::load_source(fs::path(RTMESH_DATA_DIR) / "torusknot.gltf");
  ASSERT_TRUE(s.ok()) << s.error().message;
  rtm::SourcePrimitive prim = s->primitives[0];
  rtm::PrimitiveBakeOptions options;
  options.choose_parameterization = true;
  // Its charts as split (26; merged, the 8 larger charts measure better
  // uniform, and the choice keeps uniform everywhere).
  options.bake.charts.merge = false;
  rtm::PrimitiveBakeReport report;
  auto b = rtm::bake_primitive(prim, options, &report);
  ASSERT_TRUE(b.ok()) << b.error().message;
  EXPECT_GT(report.cotan_charts, 0u);
  EXPECT_LE(report.cotan_charts, b->charts.size());
  EXPECT_GT(report.choice_seconds, 0.0);
  EXPECT_TRUE(rtm::verify_charts(b->charts, prim.mesh.triangles, prim.weld).exact());
  rtm::ChartRebuilder r(*b);
  for (float level : {0.1f, 0.25f, 0.5f, 1.0f}) {
    const auto tris = r.rebuild(rtm::kept_vertices(*b, b->lod_greedy, level));
    std::vector<rtm::Tri> welded = tris;
    for (rtm::Tri& t : welded)
      for (std::uint32_t& v : t) v = prim.weld[v];
    EXPECT_EQ(surface_problem(welded, 0), "") << "level " << level;
  }
  // Off: every chart keeps the asked (uniform) map.
  rtm::SourcePrimitive again = s->primitives[0];
  rtm::PrimitiveBakeReport plain;
  ASSERT_TRUE(rtm::bake_primitive(again, {}, &plain).ok());
  EXPECT_EQ(plain.cotan_charts, 0u);
}

INSTANTIATE_TEST_SUITE_P(SharedData, RemovalOrderMesh,
                         ::testing::Values("spot.obj", "bunny.obj", "torusknot.gltf", "hand_lowres.obj",
                                           "plane_holes.obj", "42400-IDGH.obj"),
                         [](const auto& info) {
                           std::string name = fs::path(info.param).stem().string();
                           std::replace_if(name.begin(), name.end(), [](char c) { return !std::isalnum(c); }, '_');
                           return std::isdigit(name[0]) ? "m" + name : name;
                         });

// The other side of the error (issue 26): the level's triangles against the
// input. On the PR2 wheel (a CAD part: a knurled hub on a flat annulus) the
// greedy, measuring only samples of the input against the new surface,
// made triangles with corners and edges on the hub and on the annulus and
// their middle in the air (2.7 % of the diagonal off at L = 0.5, 8.5x the
// recorded error), which no sample saw. With the new surface priced against
// the original faces it replaces (src/bake/lod_faces.h), the symmetric
// Hausdorff distance of each level is within 3x its recorded error
// (measured: 0.75 / 1.04 / 1.24x at L = 0.1 / 0.25 / 0.5; 0.75 / 2.21 /
// 8.50x without).
TEST(RemovalOrderReverse, TrianglesBentAcrossCreasesArePriced) {
  const Baked b = bake("pr2_wheel.obj");
  ASSERT_FALSE(b.baked.charts.empty());
  const std::size_t n = b.mesh.positions.size();
  rtm::Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (const rtm::Vec3& p : b.mesh.positions)
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)},
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  const double diagonal = rtm::distance(hi, lo);
  const auto always = rtm::always_kept(b.baked, n);
  rtm::ChartRebuilder rebuilder(b.baked);
  for (float level : {0.1f, 0.25f, 0.5f}) {
    std::vector<std::uint8_t> kept(n, 0);
    double recorded = 0;
    for (std::uint32_t v = 0; v < n; ++v) {
      kept[v] = b.order.keys[v] >= 1.0f - level || always[v];
      if (!kept[v] && b.order.error[v] < FLT_MAX) recorded = std::max(recorded, double(b.order.error[v]));
    }
    const std::vector<rtm::Tri> tris = rebuilder.rebuild(kept);
    const double hausdorff =
        rtm::cgal::surface_distance(b.mesh.positions, b.mesh.triangles, tris, 1e-4 * diagonal, 2000).hausdorff;
    std::printf("pr2_wheel L = %.2f: %zu triangles, Hausdorff %.3f %%, recorded error %.3f %% (%.2fx)\n", level,
                tris.size(), 100 * hausdorff / diagonal, 100 * recorded / diagonal, hausdorff / recorded);
    EXPECT_LE(hausdorff, 3 * recorded) << "L = " << level;
  }
}

// A camera path of 200 steps (a spiral from far to close, around and over
// the mesh): the screen-space selection keeps the surface closed at every
// step, keeps more vertices when the camera is near, and everything at a
// tolerance of zero.
TEST(ScreenSpaceLod, CameraPathKeepsTheSurfaceClosed) {
  for (const char* name : {"spot.obj", "torusknot.gltf", "42400-IDGH.obj"}) {
    SCOPED_TRACE(name);
    const Baked b = bake(name);
    ASSERT_FALSE(b.baked.charts.empty());
    rtm::BakedMesh baked = b.baked;
    baked.lod_error = b.order.error;
    rtm::Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    for (const rtm::Vec3& p : b.mesh.positions)
      lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)},
      hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
    const rtm::Vec3 centre = (lo + hi) * 0.5;
    const double radius = rtm::distance(hi, lo) / 2;
    rtm::ChartRebuilder rebuilder(baked);
    std::size_t near_kept = 0, far_kept = 0, bad = 0;
    for (int step = 0; step < 200; ++step) {
      const double s = step / 199.0, angle = 6 * std::numbers::pi * s;
      const double dist = radius * (8.0 - 6.9 * s);  // 8 radii out to just outside the surface
      rtm::Selection sel;
      sel.pixel_error = 1.0f;
      sel.viewport_height = 720;
      sel.eye = centre + rtm::Vec3{dist * std::cos(angle), radius * std::sin(3 * angle), dist * std::sin(angle)};
      const auto kept = rtm::kept_for_view(baked, baked.lod_error, b.mesh.positions, sel);
      const auto& tris = rebuilder.rebuild(kept);
      const std::string problem = surface_problem(tris, 0);
      if (!problem.empty()) {
        ++bad;
        ADD_FAILURE() << "step " << step << ": " << problem;
      }
      const std::size_t count = rtm::kept_count(baked, kept);
      if (step == 0) far_kept = count;
      if (step == 199) near_kept = count;
    }
    EXPECT_EQ(bad, 0u);
    EXPECT_GT(near_kept, far_kept);
    std::printf("%s: camera path: %zu vertices kept far, %zu near\n", name, far_kept, near_kept);
    // Tolerance 0 keeps every vertex with a non-zero error; a huge one only what always stays.
    rtm::Selection all;
    all.pixel_error = 1e-30f;
    all.eye = centre;
    const auto kept_all = rtm::kept_for_view(baked, baked.lod_error, b.mesh.positions, all);
    std::size_t nonzero = 0;
    for (std::size_t v = 0; v < baked.lod_error.size(); ++v) nonzero += baked.lod_error[v] > 0 && kept_all[v];
    std::size_t positive = 0;
    for (float e : baked.lod_error) positive += e > 0;
    EXPECT_EQ(nonzero, positive);
    rtm::Selection none = all;
    none.pixel_error = 1e30f;
    EXPECT_EQ(rtm::kept_count(baked, rtm::kept_for_view(baked, baked.lod_error, b.mesh.positions, none)),
              b.order.kept);
  }
}

}  // namespace

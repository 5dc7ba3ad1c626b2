// Level of detail from regular triangulations (paper §V.B, issue 4): for every
// manifold mesh of the test set, every key (curvature, roi, the greedy removal order) and levels
// 0.02 .. 1, the rebuilt mesh is watertight where the input was (edge-manifold,
// no boundary edges on closed meshes, the input's boundary loop count on open
// ones), no triangle is degenerate or inverted in its chart's stored uv, the
// triangle count never falls as L grows, and L = 1 is the input exactly.
#include <gtest/gtest.h>

#include <ostream>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <numeric>
#include <random>
#include <string>
#include <unordered_map>
#include <vector>

#include "rt_mesh/asset/gltf.h"
#include "rt_mesh/bake/bake.h"
#include "rt_mesh/bake/lod_error.h"
#include "rt_mesh/bake/lod_keys.h"
#include "rt_mesh/bake/subdiv.h"
#include "rt_mesh/core/predicates.h"
#include "rt_mesh/runtime/kept.h"
#include "rt_mesh/runtime/executor.h"
#include "rt_mesh/runtime/keys.h"
#include "rt_mesh/runtime/rebuilder.h"

namespace {

namespace fs = std::filesystem;

rtm::Mesh load_welded(const std::string& name) {
  auto s = rtm::load_source(fs::path(RTMESH_DATA_DIR) / name);
  EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().message);
  if (!s.ok() || s->primitives.empty()) return {};
  return rtm::welded_mesh(s->primitives[0]);
}

std::uint64_t edge_key(std::uint32_t a, std::uint32_t b) { return (std::uint64_t(a) << 32) | b; }

struct Topology {
  bool edge_manifold = true;  // every undirected edge in at most two faces, consistently oriented
  std::size_t boundary_edges = 0;
  std::size_t boundary_loops = 0;
  std::string problem;
};

Topology topology(const std::vector<rtm::Tri>& tris) {
  Topology t;
  std::unordered_map<std::uint64_t, int> directed;
  directed.reserve(tris.size() * 3);
  for (const rtm::Tri& f : tris)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = f[k], b = f[(k + 1) % 3];
      if (a == b) {
        t.edge_manifold = false, t.problem = "repeated vertex";
        continue;
      }
      if (++directed[edge_key(a, b)] > 1 && t.problem.empty())
        t.edge_manifold = false, t.problem = "directed edge (" + std::to_string(a) + "," + std::to_string(b) + ") twice";
    }
  // Boundary edges: no reverse. Loops: components of the boundary-edge graph.
  std::unordered_map<std::uint32_t, std::uint32_t> parent;
  auto find = [&](std::uint32_t x) {
    if (!parent.count(x)) parent[x] = x;
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const auto& [k, n] : directed) {
    const std::uint32_t a = std::uint32_t(k >> 32), b = std::uint32_t(k);
    if (directed.count(edge_key(b, a))) continue;
    ++t.boundary_edges;
    parent[find(a)] = find(b);
  }
  for (const auto& [v, p] : parent) t.boundary_loops += find(v) == v;
  return t;
}

/// Every triangle of every chart is counter-clockwise (exact, > 0) in the
/// chart's stored float uv.
std::size_t bad_uv_triangles(const rtm::BakedMesh& b, const std::vector<std::vector<rtm::Tri>>& per_chart) {
  std::size_t bad = 0;
  std::unordered_map<std::uint32_t, std::uint32_t> local;
  for (std::size_t c = 0; c < b.charts.size(); ++c) {
    const rtm::BakedChart& ch = b.charts[c];
    local.clear();
    for (std::uint32_t i = 0; i < ch.vertices.size(); ++i) local[ch.vertices[i]] = i;
    for (const rtm::Tri& t : per_chart[c]) {
      rtm::Vec2 p[3];
      for (int k = 0; k < 3; ++k) {
        const auto it = local.find(t[k]);
        if (it == local.end()) return bad + 1000000;
        p[k] = {double(ch.uv[2 * it->second]), double(ch.uv[2 * it->second + 1])};
      }
      bad += rtm::orientation(p[0], p[1], p[2]) <= 0;
    }
  }
  return bad;
}

const std::vector<float> kLevels = {0.02f, 0.05f, 0.1f, 0.2f, 0.35f, 0.5f, 0.75f, 1.0f};

struct Case {
  std::string file;
  bool closed;
};

[[maybe_unused]] void PrintTo(const Case& c, std::ostream* os) { *os << c.file; }

class LodMesh : public ::testing::TestWithParam<Case> {};

TEST_P(LodMesh, CrackFreeAtEveryLevelForEveryKey) {
  const auto t0 = std::chrono::steady_clock::now();
  const rtm::Mesh mesh = load_welded(GetParam().file);
  ASSERT_FALSE(mesh.triangles.empty());
  auto baked = rtm::bake_mesh(mesh, {});
  ASSERT_TRUE(baked.ok()) << baked.error().message;
  const double bake_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const Topology input = topology(mesh.triangles);
  ASSERT_TRUE(input.edge_manifold) << input.problem;
  if (GetParam().closed) {
    ASSERT_EQ(input.boundary_edges, 0u);
  }
  const auto reference = rtm::canonical_triangles(mesh.triangles);

  // roi: two control points, the first vertex and the one farthest from it.
  const auto used = rtm::used_vertices(mesh);
  std::uint32_t first = 0;
  while (!used[first]) ++first;
  const auto dist = rtm::geodesic_distance(mesh, std::vector<rtm::Vec3>{mesh.positions[first]});
  std::uint32_t far = first;
  for (std::uint32_t v = 0; v < dist.size(); ++v)
    if (used[v] && std::isfinite(dist[v]) && dist[v] > dist[far]) far = v;
  auto roi = rtm::roi_keys(mesh, std::vector<rtm::Vec3>{mesh.positions[first], mesh.positions[far]});
  ASSERT_TRUE(roi.ok());
  auto greedy = rtm::removal_order(mesh, *baked);
  ASSERT_TRUE(greedy.ok()) << greedy.error().message;
  std::map<std::string, rtm::LodKeys> keys = {
      {"curvature", rtm::curvature_keys(mesh)}, {"roi", *roi}, {"greedy", greedy->keys}};
  for (auto& [name, k] : keys) {
    const auto rep = rtm::protect_keys(*baked, k);
    std::printf("%s %s: protect_keys: %zu hole vertices fixed, %zu keys raised, %zu unresolved\n",
                GetParam().file.c_str(), name.c_str(), rep.loop_vertices, rep.raised, rep.unresolved);
  }

  for (const auto& [name, k] : keys) {
    SCOPED_TRACE(GetParam().file + " key " + name);
    ASSERT_EQ(k.size(), mesh.positions.size());
    rtm::ChartRebuilder rebuilder(*baked);
    std::size_t last_triangles = 0;
    std::vector<std::uint8_t> last_kept;
    for (float level : kLevels) {
      SCOPED_TRACE("L = " + std::to_string(level));
      const auto kept = rtm::kept_vertices(*baked, k, level);
      if (!last_kept.empty()) {
        for (std::size_t v = 0; v < kept.size(); ++v) {
          ASSERT_LE(last_kept[v], kept[v]) << "kept sets not nested";
        }
      }
      const std::vector<rtm::Tri>& tris = rebuilder.rebuild(kept);
      const Topology t = topology(tris);
      EXPECT_TRUE(t.edge_manifold) << t.problem;
      if (GetParam().closed) {
        EXPECT_EQ(t.boundary_edges, 0u);
      } else {
        EXPECT_EQ(t.boundary_loops, input.boundary_loops);
      }
      EXPECT_EQ(bad_uv_triangles(*baked, rebuilder.chart_triangles()), 0u);
      EXPECT_GE(tris.size(), last_triangles);
      last_triangles = tris.size();
      last_kept = kept;
      if (level == 1.0f) {
        EXPECT_EQ(rtm::canonical_triangles(tris), reference) << "L = 1 is not the input";
      }
    }
  }
  const double total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%s: %zu vertices, %zu charts, bake %.2f s, lod checks %.2f s\n", GetParam().file.c_str(),
              mesh.positions.size(), baked->charts.size(), bake_s, total_s - bake_s);
}

INSTANTIATE_TEST_SUITE_P(SharedData, LodMesh,
                         ::testing::Values(Case{"bunny.obj", true}, Case{"blub_lowres.obj", true},
                                           Case{"spot.obj", true}, Case{"skull_lowres.obj", true},
                                           Case{"armadillo.obj", true}, Case{"hammer.obj", true},
                                           Case{"torusknot.gltf", true}, Case{"hand_lowres.obj", false},
                                           Case{"mountain.obj", false}, Case{"plane_holes.obj", false}),
                         [](const auto& info) {
                           return fs::path(info.param.file).stem().string() + "_" +
                                  fs::path(info.param.file).extension().string().substr(1);
                         });

// The runtime guard alone (ChartRebuilder runs DiagonalGuard on every chart
// it rebuilds): keys NOT passed through protect_keys, 100 levels off any grid,
// closed meshes stay edge-manifold with no boundary edge. torusknot is where
// two charts meeting along two curves built the same chord (an edge in four
// faces) before the guard ran at every rebuild.
TEST(LodGuard, UnprotectedKeysStayClosedAtHundredLevels) {
  for (const char* name : {"torusknot.gltf", "spot.obj", "bunny.obj"}) {
    SCOPED_TRACE(name);
    const rtm::Mesh mesh = load_welded(name);
    auto baked = rtm::bake_mesh(mesh, {});
    ASSERT_TRUE(baked.ok()) << baked.error().message;
    auto greedy = rtm::removal_order(mesh, *baked);
    ASSERT_TRUE(greedy.ok()) << greedy.error().message;
    // No protect_keys: curvature keys rely on the runtime guard, the greedy's on its own admissibility rules.
    for (const auto& [key, keys] : {std::pair{"curvature", rtm::curvature_keys(mesh)}, std::pair{"greedy", greedy->keys}}) {
      SCOPED_TRACE(key);
      rtm::ChartRebuilder rebuilder(*baked);
      std::size_t bad_levels = 0;
      for (int i = 1; i <= 100; ++i) {
        const float level = 0.0137f * float(i) - 0.0037f;  // 0.01 .. 1.366, off the protect grid
        const auto& tris = rebuilder.rebuild(rtm::kept_vertices(*baked, keys, std::min(level, 1.0f)));
        const Topology t = topology(tris);
        if (!t.edge_manifold || t.boundary_edges != 0) {
          ++bad_levels;
          ADD_FAILURE() << "L = " << level << ": " << (t.edge_manifold ? "open edges" : t.problem) << " ("
                        << t.boundary_edges << " boundary edges)";
        }
        EXPECT_EQ(bad_uv_triangles(*baked, rebuilder.chart_triangles()), 0u) << "L = " << level;
      }
      EXPECT_EQ(bad_levels, 0u);
    }
  }
}

TEST(LodKeys, RankKeysKeepAFractionAndTargetCountsAreExact) {
  const rtm::Mesh mesh = load_welded("bunny.obj");
  auto baked = rtm::bake_mesh(mesh, {});
  ASSERT_TRUE(baked.ok()) << baked.error().message;
  const rtm::LodKeys k = rtm::curvature_keys(mesh);
  for (float x : k) {
    ASSERT_GE(x, 0.0f);  // NOLINT
    ASSERT_LT(x, 1.0f);
    ASSERT_EQ(1.0f - (1.0f - x), x) << "key off the 2^-24 grid";
  }
  const std::size_t n = mesh.positions.size();
  for (float level : {0.1f, 0.5f}) {
    const std::size_t kept = rtm::kept_count(*baked, rtm::kept_vertices(*baked, k, level));
    EXPECT_NEAR(double(kept), level * n + double(baked->corners.size()), 0.02 * n + baked->corners.size());
  }
  for (std::size_t target : {std::size_t(0), baked->corners.size() + 1, std::size_t(500), std::size_t(1000), n}) {
    const float level = rtm::level_for_vertex_count(*baked, k, target);
    const std::size_t got = rtm::kept_count(*baked, rtm::kept_vertices(*baked, k, level));
    EXPECT_GE(got, std::min(target, n)) << "target " << target << " level " << level;
    EXPECT_LE(got, std::max(target, baked->corners.size()) + 2) << "target " << target << " level " << level;
    if (level > 0) {
      const float less = level - 0x1p-24f;  // the next level down on the keys' grid
      EXPECT_LT(rtm::kept_count(*baked, rtm::kept_vertices(*baked, k, less)), target) << "not the smallest level";
    }
  }
}

TEST(LodKeys, RoiIsNearFirstAndViewKeysFavourNear) {
  const rtm::Mesh mesh = load_welded("spot.obj");
  const rtm::Vec3 p = mesh.positions[100];
  auto k = rtm::roi_keys(mesh, std::vector<rtm::Vec3>{{p.x + 1e-4, p.y, p.z}});
  ASSERT_TRUE(k.ok());
  EXPECT_EQ(*std::max_element(k->begin(), k->end()), (*k)[100]);
  EXPECT_FALSE(rtm::roi_keys(mesh, {}).ok());
  // Geodesic distance is at least the straight-line distance.
  const auto d = rtm::geodesic_distance(mesh, std::vector<rtm::Vec3>{p});
  for (std::size_t v = 0; v < d.size(); v += 37) {
    const rtm::Vec3 q = mesh.positions[v];
    EXPECT_GE(d[v] + 1e-12, std::hypot(q.x - p.x, q.y - p.y, q.z - p.z));
  }
  const rtm::Vec3 cam{10, 0, 0};
  const rtm::LodKeys view = rtm::view_keys(cam, mesh.positions, {}, rtm::used_vertices(mesh));
  std::size_t best = 0, worst = 0;
  auto dist = [&](std::size_t v) { return std::hypot(mesh.positions[v].x - cam.x, mesh.positions[v].y, mesh.positions[v].z); };
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    if (dist(v) < dist(best)) best = v;
    if (dist(v) > dist(worst)) worst = v;
  }
  EXPECT_GT(view[best], view[worst]);
  EXPECT_EQ(*std::max_element(view.begin(), view.end()), view[best]);
}

TEST(LodKeys, CurvatureOfASphereIsTwoOverRadius) {
  // A refined octahedron projected on a sphere of radius 2: sqrt(k1^2+k2^2) = sqrt(2)/2.
  rtm::Mesh m;
  m.positions = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  m.triangles = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  for (int l = 0; l < 4; ++l) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> mid;
    auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
      auto key = std::minmax(a, b);
      if (auto it = mid.find(key); it != mid.end()) return it->second;
      const rtm::Vec3 &p = m.positions[a], &q = m.positions[b];
      m.positions.push_back({(p.x + q.x) / 2, (p.y + q.y) / 2, (p.z + q.z) / 2});
      return mid[key] = std::uint32_t(m.positions.size() - 1);
    };
    std::vector<rtm::Tri> next;
    for (const rtm::Tri& t : m.triangles) {
      const auto ab = midpoint(t[0], t[1]), bc = midpoint(t[1], t[2]), ca = midpoint(t[2], t[0]);
      next.insert(next.end(), {{t[0], ab, ca}, {t[1], bc, ab}, {t[2], ca, bc}, {ab, bc, ca}});
    }
    m.triangles = next;
  }
  for (rtm::Vec3& p : m.positions) {
    const double r = std::hypot(p.x, p.y, p.z) / 2;
    p = {p.x / r, p.y / r, p.z / r};
  }
  const auto c = rtm::curvature_magnitude(m);
  double mean = 0;
  for (double x : c) mean += x / double(c.size());
  EXPECT_NEAR(mean, std::sqrt(2.0) / 2, 0.03);
}

TEST(LodSubdiv, LoopRefinementReachesBeyondTheCage) {
  if (!rtm::subdiv_available()) GTEST_SKIP() << "built without OpenSubdiv";
  const rtm::Mesh cage = load_welded("blub_lowres.obj");
  auto r = rtm::loop_subdivide(cage, 1);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->mesh.triangles.size(), 4 * cage.triangles.size());
  EXPECT_LT(r->limit_check, 1e-6) << "patch limit positions disagree with PrimvarRefiner::Limit";
  {  // the limit evaluation in parallel gives the same result
    rtm::ThreadPool pool(2);
    auto rp = rtm::loop_subdivide(cage, 1, &pool);
    ASSERT_TRUE(rp.ok()) << rp.error().message;
    EXPECT_EQ(rp->mesh.positions, r->mesh.positions);
    EXPECT_EQ(rp->curvature, r->curvature);
  }
  const Topology t = topology(r->mesh.triangles);
  EXPECT_TRUE(t.edge_manifold) << t.problem;
  EXPECT_EQ(t.boundary_edges, 0u);
  for (double x : r->curvature) {
    ASSERT_TRUE(std::isfinite(x));
  }
  // The refined mesh bakes, and its subdiv keys give crack-free levels from
  // below the cage's vertex count up to the refined mesh.
  auto baked = rtm::bake_mesh(r->mesh, {});
  ASSERT_TRUE(baked.ok()) << baked.error().message;
  rtm::ChartRebuilder rebuilder(*baked);
  std::size_t last = 0;
  for (float level : {0.1f, 0.25f, 0.5f, 1.0f}) {
    const auto& tris = rebuilder.rebuild(rtm::kept_vertices(*baked, r->keys, level));
    const Topology lt = topology(tris);
    EXPECT_TRUE(lt.edge_manifold) << lt.problem;
    EXPECT_EQ(lt.boundary_edges, 0u);
    EXPECT_GE(tris.size(), last);
    last = tris.size();
  }
  EXPECT_EQ(last, r->mesh.triangles.size());
  // Level 0 of a refinement is the cage moved onto its limit surface.
  auto r0 = rtm::loop_subdivide(cage, 0);
  ASSERT_TRUE(r0.ok()) << r0.error().message;
  EXPECT_EQ(r0->mesh.triangles.size(), cage.triangles.size());
  EXPECT_LT(r0->limit_check, 1e-6);
}

TEST(LodAsset, KeysRoundTripAndFallBackWhenAbsent) {
  auto scene = rtm::load_source(fs::path(RTMESH_DATA_DIR) / "blub_lowres.obj");
  ASSERT_TRUE(scene.ok());
  const rtm::Mesh mesh = rtm::welded_mesh(scene->primitives[0]);
  auto baked = rtm::bake_mesh(mesh, {});
  ASSERT_TRUE(baked.ok()) << baked.error().message;
  const fs::path dir = fs::temp_directory_path() / ("rtmesh_lod_test_" + std::to_string(std::random_device{}()));
  fs::create_directories(dir);
  // Without keys: the reader leaves them empty and the runtime falls back to
  // protected curvature keys (what rtmesh bake stores).
  ASSERT_TRUE(rtm::write_asset(*scene, std::vector<rtm::BakedMesh>{*baked}, dir / "plain.gltf").ok());
  auto plain = rtm::load_asset(dir / "plain.gltf");
  ASSERT_TRUE(plain.ok()) << plain.error().message;
  EXPECT_TRUE(plain->primitives[0].baked.lod_curvature.empty());
  rtm::LodKeys expected = rtm::curvature_keys(mesh);
  rtm::protect_keys(*baked, expected);
  EXPECT_EQ(rtm::primitive_keys(plain->primitives[0]), expected);
  EXPECT_TRUE(plain->primitives[0].baked.lod_roi.empty());
  // With keys: written as FLOAT accessors and read back bit for bit.
  baked->lod_curvature = rtm::curvature_keys(mesh);
  baked->lod_roi = *rtm::roi_keys(mesh, std::vector<rtm::Vec3>{mesh.positions[3]});
  ASSERT_TRUE(rtm::write_asset(*scene, std::vector<rtm::BakedMesh>{*baked}, dir / "keys.gltf").ok());
  auto keys = rtm::load_asset(dir / "keys.gltf");
  ASSERT_TRUE(keys.ok()) << keys.error().message;
  EXPECT_EQ(keys->primitives[0].baked.lod_curvature, baked->lod_curvature);
  EXPECT_EQ(keys->primitives[0].baked.lod_roi, baked->lod_roi);
  // Wrong counts and values are refused with the element named.
  rtm::BakedMesh bad = *baked;
  bad.lod_roi.pop_back();
  auto s = rtm::write_asset(*scene, std::vector<rtm::BakedMesh>{bad}, dir / "bad.gltf");
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("lod_roi"), std::string::npos) << s.error().message;
  bad = *baked;
  bad.lod_curvature[5] = 2.0f;
  s = rtm::write_asset(*scene, std::vector<rtm::BakedMesh>{bad}, dir / "bad.gltf");
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("lod_curvature[5]"), std::string::npos) << s.error().message;
  std::error_code ec;
  fs::remove_all(dir, ec);
}

}  // namespace

// Seams (issue 15): on every textured shared asset, every rebuilt triangle
// uses only attribute vertices of its own chart's side of every seam (so its
// texcoords are never the other side's), both sides of a seam keep and drop
// the same positions, and the surface welded by position has no crack — at 8
// levels and through the view-dependent key.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "rt_mesh/asset/gltf.h"
#include "rt_mesh/bake/primitive.h"
#include "rt_mesh/core/topology.h"
#include "rt_mesh/runtime/keys.h"
#include "rt_mesh/runtime/rebuilder.h"

namespace fs = std::filesystem;

namespace {

struct Case {
  const char* file;
};

class SeamTest : public ::testing::TestWithParam<Case> {};

// Edges of the welded mesh with one face: their vertices (welded ids).
std::set<std::uint32_t> boundary_vertices(const std::vector<rtm::Tri>& welded) {
  const rtm::EdgeTable edges(welded);
  std::set<std::uint32_t> out;
  for (std::uint32_t e = 0; e < edges.edge_count(); ++e)
    if (edges.face_count(e) == 1) out.insert(rtm::key_first(edges.key(e))), out.insert(rtm::key_second(edges.key(e)));
  return out;
}

TEST_P(SeamTest, RebuiltTrianglesStayOnTheirSideAndSeamsStayClosed) {
  auto scene = rtm::load_source(fs::path(RTMESH_DATA_DIR) / GetParam().file);
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  std::size_t seam_edges = 0, textured = 0, checked_triangles = 0;
  std::vector<rtm::BakedMesh> all;
  for (rtm::SourcePrimitive& source : scene->primitives) {
    rtm::PrimitiveBakeReport report;
    auto b = rtm::bake_primitive(source, {}, &report);
    ASSERT_TRUE(b.ok()) << source.name << ": " << b.error().message;
    seam_edges += report.seam_sides / 2;
    all.push_back(std::move(b).value());
  }
  // Material boundaries: positions two primitives of one mesh share.
  rtm::keep_shared_positions(scene->primitives, all);
  std::map<std::pair<int, std::array<double, 3>>, int> holders;  // (mesh, position) -> primitives holding it
  for (const rtm::SourcePrimitive& source : scene->primitives) {
    std::set<std::array<double, 3>> mine;
    for (const rtm::Vec3& q : source.mesh.positions) mine.insert({q.x, q.y, q.z});
    for (const auto& q : mine) ++holders[{source.gltf_mesh, q}];
  }
  std::size_t material_boundary = 0;
  for (std::size_t pi = 0; pi < scene->primitives.size(); ++pi) {
    const rtm::SourcePrimitive& source = scene->primitives[pi];
    SCOPED_TRACE(source.name);
    if (!source.texcoords.empty()) ++textured;
    const std::vector<std::uint32_t> aw = rtm::attribute_weld(source);
    rtm::AssetPrimitive p;
    p.source = source;
    p.baked = all[pi];
    const auto& weld = p.source.weld;
    const std::size_t n = p.source.mesh.positions.size();
    const std::size_t K = p.baked.charts.size();

    // Each chart's side: the attribute classes its own faces use.
    std::vector<std::set<std::uint32_t>> side(K);
    for (std::size_t f = 0; f < p.source.mesh.triangles.size(); ++f)
      for (std::uint32_t v : p.source.mesh.triangles[f]) side[p.baked.face_chart[f]].insert(aw[v]);
    // Positions held by several charts through different attribute vertices.
    std::map<std::uint32_t, std::set<std::uint32_t>> copies;
    for (const rtm::BakedChart& c : p.baked.charts)
      for (std::uint32_t v : c.vertices) copies[weld[v]].insert(v);
    std::vector<rtm::Tri> welded_full;
    for (const rtm::Tri& t : p.source.mesh.triangles) welded_full.push_back({weld[t[0]], weld[t[1]], weld[t[2]]});
    const std::set<std::uint32_t> open = boundary_vertices(welded_full);

    const rtm::LodKeys keys = rtm::primitive_keys(p);
    rtm::PrimitiveRebuilder rebuilder(p, keys);
    std::vector<rtm::Selection> selections;
    for (int i = 0; i < 8; ++i) selections.push_back({1.0f - 0.125f * float(i)});
    // The view-dependent key: the camera at three distances along a diagonal.
    rtm::Vec3 lo = p.source.mesh.positions[0], hi = lo;
    for (const rtm::Vec3& q : p.source.mesh.positions) {
      lo = {std::min(lo.x, q.x), std::min(lo.y, q.y), std::min(lo.z, q.z)};
      hi = {std::max(hi.x, q.x), std::max(hi.y, q.y), std::max(hi.z, q.z)};
    }
    const rtm::Vec3 mid{(lo.x + hi.x) / 2, (lo.y + hi.y) / 2, (lo.z + hi.z) / 2};
    const double diag = rtm::distance(lo, hi);
    for (double k : {1.0, 3.0, 10.0}) {
      rtm::Selection s;
      s.pixel_error = 1.0f;
      s.viewport_height = 720;
      s.eye = {mid.x + k * diag * 0.6, mid.y + k * diag * 0.5, mid.z + k * diag * 0.62};
      selections.push_back(s);
    }
    for (const rtm::Selection& sel : selections) {
      SCOPED_TRACE("level " + std::to_string(sel.level) + " pixel_error " + std::to_string(sel.pixel_error));
      rebuilder.rebuild(sel);
      const auto& per_chart = rebuilder.chart_triangles();
      ASSERT_EQ(per_chart.size(), K);
      std::size_t off_side = 0;
      std::vector<std::uint8_t> used(n, 0);
      std::vector<rtm::Tri> welded;
      for (std::size_t c = 0; c < K; ++c)
        for (const rtm::Tri& t : per_chart[c]) {
          for (std::uint32_t v : t) {
            off_side += !side[c].count(aw[v]);
            used[v] = 1;
          }
          welded.push_back({weld[t[0]], weld[t[1]], weld[t[2]]});
          ++checked_triangles;
        }
      EXPECT_EQ(off_side, 0u) << "triangle corners from the other side of a seam";
      // Both sides of a seam keep or drop the same positions.
      std::size_t disagree = 0;
      for (const auto& [w, vs] : copies) {
        if (vs.size() < 2) continue;
        std::size_t u = 0;
        for (std::uint32_t v : vs) u += used[v];
        disagree += u != 0 && u != vs.size();
      }
      EXPECT_EQ(disagree, 0u) << "positions kept on one side of a seam and dropped on the other";
      // Material boundaries: a position another primitive of the mesh holds is kept here too.
      std::size_t dropped_shared = 0;
      for (const rtm::BakedChart& c : p.baked.charts)
        for (std::uint32_t v : c.vertices) {
          const rtm::Vec3& q = p.source.mesh.positions[v];
          if (holders[{source.gltf_mesh, {q.x, q.y, q.z}}] < 2) continue;
          ++material_boundary;
          dropped_shared += !used[v];
        }
      EXPECT_EQ(dropped_shared, 0u) << "material-boundary positions dropped (the other primitive keeps them)";
      // No crack: every open edge of the welded rebuild is on the input's own boundary.
      std::size_t cracks = 0;
      for (std::uint32_t v : boundary_vertices(welded)) cracks += !open.count(v);
      EXPECT_EQ(cracks, 0u) << "vertices on an open edge that the input does not have";
    }
  }
  EXPECT_GT(textured, 0u) << "the asset has no TEXCOORD_0";
  EXPECT_GT(seam_edges, 0u) << "no seam found: the test would not test anything";
  EXPECT_GT(checked_triangles, 0u);
  if (std::string(GetParam().file) == "CesiumMilkTruck.glb") {
    EXPECT_GT(material_boundary, 0u) << "the truck's windows meet its body: the check must see them";
  }
}

INSTANTIATE_TEST_SUITE_P(Textured, SeamTest,
                         ::testing::Values(Case{"torusknot.gltf"}, Case{"Fox.glb"}, Case{"CesiumMilkTruck.glb"}, Case{"spot.obj"},
                                           Case{"AnisotropyBarnLamp/AnisotropyBarnLamp.gltf"},
                                           Case{"MorphStressTest.gltf"}),
                         [](const auto& info) {
                           std::string s = fs::path(info.param.file).stem().string();
                           std::replace_if(s.begin(), s.end(), [](char ch) { return !std::isalnum(ch); }, '_');
                           return s;
                         });

}  // namespace

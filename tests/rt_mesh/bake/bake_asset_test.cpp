// Round trip through the baked asset: loading it gives the input's positions
// and full-detail triangles, and every chart rebuilds exactly from the file.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "rt_mesh/asset/gltf.h"
#include "rt_mesh/bake/bake.h"
#include "rt_mesh/bake/primitive.h"
#include "rt_mesh/core/topology.h"
#include "rt_mesh/runtime/verify.h"

namespace {

class BakeAsset : public ::testing::TestWithParam<std::string> {};

TEST_P(BakeAsset, RoundTripKeepsPositionsTrianglesAndVerifies) {
  const std::string name = GetParam();
  auto scene = rtm::load_source(std::string(RTMESH_DATA_DIR) + "/" + name);
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  std::vector<rtm::BakedMesh> baked;
  for (const auto& prim : scene->primitives) {
    auto b = rtm::bake_mesh(rtm::welded_mesh(prim), {});
    ASSERT_TRUE(b.ok()) << prim.name << ": " << b.error().message;
    baked.push_back(std::move(b).value());
  }
  const auto dir = std::filesystem::temp_directory_path() / "rtmesh_bake_asset_test";
  std::filesystem::create_directories(dir);
  for (const char* ext : {".gltf", ".glb"}) {
    const auto out = dir / (name.substr(0, name.find('.')) + ext);
    ASSERT_TRUE(rtm::write_asset(*scene, baked, out).ok());
    auto asset = rtm::load_asset(out);
    ASSERT_TRUE(asset.ok()) << asset.error().message;
    ASSERT_EQ(asset->primitives.size(), scene->primitives.size());
    for (std::size_t p = 0; p < scene->primitives.size(); ++p) {
      const rtm::Mesh& in = scene->primitives[p].mesh;
      const rtm::AssetPrimitive& ap = asset->primitives[p];
      ASSERT_EQ(ap.source.mesh.positions.size(), in.positions.size());
      for (std::size_t v = 0; v < in.positions.size(); ++v) {
        // Stored as float32: the input's float values come back exactly.
        EXPECT_EQ(float(ap.source.mesh.positions[v].x), float(in.positions[v].x));
        EXPECT_EQ(float(ap.source.mesh.positions[v].y), float(in.positions[v].y));
        EXPECT_EQ(float(ap.source.mesh.positions[v].z), float(in.positions[v].z));
      }
      EXPECT_EQ(ap.source.mesh.triangles, in.triangles);
      const rtm::VerifyReport r = rtm::verify_charts(ap.baked.charts, ap.source.mesh.triangles, ap.source.weld);
      EXPECT_TRUE(r.exact()) << ext << " " << r.mismatched_triangles << " mismatched";
      EXPECT_EQ(ap.baked.charts.size(), baked[p].charts.size());
      EXPECT_EQ(ap.baked.corners, baked[p].corners);
    }
    std::filesystem::remove(out);
  }
}

INSTANTIATE_TEST_SUITE_P(SharedData, BakeAsset,
                         ::testing::Values("bunny.obj", "hand_lowres.obj", "spot.obj", "plane_holes.obj",
                                           "torusknot.gltf", "Fox.glb", "MorphStressTest.gltf",
                                           "CesiumMilkTruck.glb"),
                         [](const auto& info) { return info.param.substr(0, info.param.find('.')); });


// --repair on glTF input (issue 15): tests/data/repair/bowtie.gltf (made by
// tests/tools/make_repair_gltf.py) has a repeated-vertex face, a duplicate
// face and two closed pyramids pinched at one apex. The repair drops the two
// faces, splits the apex into a copy per fan carrying all of its attributes,
// and the written asset (every attribute and the morph target rebuilt through
// the split) loads back, rebuilds exactly and keeps the texcoords.
TEST(BakeAssetRepair, GltfRepairSplitsTheApexWithAllAttributes) {
  const auto in = std::filesystem::path(RTMESH_TEST_DATA_DIR) / "repair" / "bowtie.gltf";
  auto scene = rtm::load_source(in);
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  ASSERT_EQ(scene->primitives.size(), 1u);
  const rtm::SourcePrimitive before = scene->primitives[0];
  EXPECT_FALSE(rtm::bake_primitive(scene->primitives[0], {}).ok()) << "the input must need the repair";
  scene->primitives[0] = before;
  rtm::PrimitiveBakeOptions opt;
  opt.repair = true;
  rtm::PrimitiveBakeReport rep;
  auto b = rtm::bake_primitive(scene->primitives[0], opt, &rep);
  ASSERT_TRUE(b.ok()) << b.error().message;
  EXPECT_TRUE(rep.repaired);
  EXPECT_EQ(rep.dropped_faces, 2u);
  EXPECT_EQ(rep.split_vertices, 1u);
  const rtm::SourcePrimitive& sp = scene->primitives[0];
  ASSERT_EQ(sp.mesh.positions.size(), before.mesh.positions.size() + 1);
  ASSERT_EQ(sp.source_vertex.size(), sp.mesh.positions.size());
  ASSERT_EQ(sp.texcoords.size(), 2 * sp.mesh.positions.size());
  for (std::size_t v = 0; v < sp.mesh.positions.size(); ++v) {
    const std::uint32_t s = sp.source_vertex[v];
    EXPECT_EQ(sp.mesh.positions[v].y, before.mesh.positions[s].y);
    EXPECT_EQ(sp.texcoords[2 * v], before.texcoords[2 * s]);
    EXPECT_EQ(sp.colors[4 * v], before.colors[4 * s]);
  }
  EXPECT_TRUE(rtm::check_manifold(rtm::welded_mesh(sp)).ok());

  const auto dir = std::filesystem::temp_directory_path() / "rtmesh_bake_asset_test";
  std::filesystem::create_directories(dir);
  for (const char* ext : {".gltf", ".glb"}) {
    const auto out = dir / (std::string("bowtie_repaired") + ext);
    const std::vector<rtm::BakedMesh> baked{*b};
    ASSERT_TRUE(rtm::write_asset(*scene, baked, out).ok());
    auto asset = rtm::load_asset(out);
    ASSERT_TRUE(asset.ok()) << asset.error().message;
    const rtm::AssetPrimitive& ap = asset->primitives[0];
    EXPECT_EQ(ap.source.mesh.triangles, sp.mesh.triangles);
    EXPECT_EQ(ap.source.texcoords, sp.texcoords);
    EXPECT_EQ(ap.source.colors, sp.colors);
    const rtm::VerifyReport r = rtm::verify_charts(ap.baked.charts, ap.source.mesh.triangles, ap.source.weld);
    EXPECT_TRUE(r.exact()) << ext << " " << r.mismatched_triangles << " mismatched";
    // The skin and the morph target came along, with one entry per new vertex.
    auto src = rtm::load_source(out);
    ASSERT_TRUE(src.ok()) << src.error().message;
    EXPECT_EQ(src->primitives[0].mesh.positions.size(), sp.mesh.positions.size());
    std::filesystem::remove(out);
  }
}

}  // namespace

// Round trip through the baked asset: loading it gives the input's positions
// and full-detail triangles, and every chart rebuilds exactly from the file.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "rt_mesh/asset/gltf.h"
#include "rt_mesh/bake/bake.h"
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

}  // namespace

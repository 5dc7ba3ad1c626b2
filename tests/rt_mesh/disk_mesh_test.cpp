// Uniform Tutte embeddings of the real disk meshes: lifting and LP weights both
// reconstruct the triangulation exactly, in double and from float32 storage.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "rt_mesh/mesh.h"
#include "rt_mesh/parameterize.h"
#include "rt_mesh/regular.h"
#include "rt_mesh/weights.h"

namespace {

class DiskMesh : public ::testing::TestWithParam<std::string> {};

rtm::Triangulation2 tutte_triangulation(const std::string& name) {
  auto mesh = rtm::load_obj(std::string(RTMESH_DATA_DIR) + "/" + name);
  EXPECT_TRUE(mesh.ok()) << (mesh.ok() ? "" : mesh.error().message);
  if (!mesh) return {};
  auto map = rtm::tutte_disk(*mesh, rtm::EdgeWeighting::uniform);
  EXPECT_TRUE(map.ok()) << (map.ok() ? "" : map.error().message);
  if (!map) return {};
  return {map->uv, mesh->triangles};
}

void expect_reproduces(const rtm::Triangulation2& t, const std::vector<double>& w) {
  const auto rt = rtm::regular_triangulation(t.points, w);
  const auto c = rtm::compare_triangles(t.triangles, rt.triangles);
  EXPECT_EQ(rt.hidden, 0u);
  EXPECT_TRUE(c.exact()) << c.missing << " missing, " << c.extra << " extra of " << t.triangles.size();
}

TEST_P(DiskMesh, LiftingAndLpReconstructExactly) {
  const rtm::Triangulation2 t = tutte_triangulation(GetParam());
  ASSERT_FALSE(t.points.empty());
  ASSERT_TRUE(rtm::validate_triangulation(t).ok());

  rtm::WeightOptions lift;
  lift.method = rtm::WeightMethod::lift;
  auto a = rtm::regularize(t, lift);
  ASSERT_TRUE(a.ok()) << a.error().message;
  EXPECT_TRUE(a->regular);
  EXPECT_EQ(a->method, "lift");
  expect_reproduces(t, a->weights);

  for (auto objective : {rtm::LpObjective::paper, rtm::LpObjective::margin}) {
    rtm::WeightOptions lp;
    lp.method = rtm::WeightMethod::lp;
    lp.objective = objective;
    auto b = rtm::regularize(t, lp);
    ASSERT_TRUE(b.ok()) << b.error().message;
    EXPECT_TRUE(b->regular);
    expect_reproduces(t, b->weights);
    std::printf("%s: %s min edge margin %.3g (lift %.3g)\n", GetParam().c_str(), b->method.c_str(),
                b->min_margin, a->min_margin);
  }
}

TEST_P(DiskMesh, Float32StorageReconstructsExactly) {
  const rtm::Triangulation2 t = tutte_triangulation(GetParam());
  ASSERT_FALSE(t.points.empty());
  for (auto method : {rtm::WeightMethod::lift, rtm::WeightMethod::lp}) {
    rtm::WeightOptions opt;
    opt.method = method;
    auto f = rtm::float32_weights(t, opt);
    ASSERT_TRUE(f.ok()) << f.error().message;
    EXPECT_EQ(f->method, method == rtm::WeightMethod::lift ? "lift" : "lp-paper");
    EXPECT_TRUE(f->exact) << f->mismatched_triangles << " mismatched, " << f->hidden_vertices << " hidden";
    // Independent check from the stored float values alone.
    const auto rt = rtm::regular_triangulation(std::span<const float>(f->uv), std::span<const float>(f->weights));
    EXPECT_TRUE(rtm::compare_triangles(t.triangles, rt.triangles).exact());
    EXPECT_EQ(rt.hidden, 0u);
    std::printf("%s float32 %s: exact=%d, smallest margin / float32 resolution = %.3g\n", GetParam().c_str(),
                f->method.c_str(), int(f->exact), f->min_margin_over_float_resolution);
  }
}

INSTANTIATE_TEST_SUITE_P(SharedData, DiskMesh, ::testing::Values("hand_lowres.obj", "mountain.obj"),
                         [](const auto& info) { return info.param.substr(0, info.param.find('.')); });

}  // namespace

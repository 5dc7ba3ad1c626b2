// The bake over every mesh of the shared data set: disk charts, each verified
// exactly from its float32 values, boundary on the unit circle, corners.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "rt_mesh/asset/obj.h"
#include "rt_mesh/bake/bake.h"
#include "rt_mesh/bake/charts.h"
#include "rt_mesh/core/topology.h"
#include "rt_mesh/runtime/verify.h"

namespace {

rtm::Mesh load(const std::string& name) {
  auto m = rtm::load_obj(std::string(RTMESH_DATA_DIR) + "/" + name);
  EXPECT_TRUE(m.ok()) << (m.ok() ? "" : m.error().message);
  return m.ok() ? *m : rtm::Mesh{};
}

void expect_baked_exactly(const rtm::Mesh& mesh, const rtm::BakedMesh& b) {
  const rtm::VerifyReport r = rtm::verify_charts(b.charts, mesh.triangles);
  EXPECT_TRUE(r.exact()) << r.mismatched_triangles << " mismatched, " << r.hidden_vertices << " hidden";
  EXPECT_EQ(r.exact_charts, b.charts.size());
  ASSERT_EQ(b.face_chart.size(), mesh.triangles.size());
  rtm::Charting charting{b.face_chart, std::uint32_t(b.charts.size())};
  for (std::uint32_t c = 0; c < b.charts.size(); ++c) {
    const rtm::BakedChart& chart = b.charts[c];
    EXPECT_EQ(rtm::chart_disk_problem(rtm::extract_chart(mesh, charting, c)), "") << "chart " << c;
    ASSERT_EQ(chart.uv.size(), 2 * chart.vertices.size());
    ASSERT_EQ(chart.weights.size(), chart.vertices.size());
    ASSERT_GE(chart.boundary.size(), 3u);
    for (std::uint32_t i : chart.boundary) {
      const double r2 = double(chart.uv[2 * i]) * chart.uv[2 * i] + double(chart.uv[2 * i + 1]) * chart.uv[2 * i + 1];
      EXPECT_NEAR(r2, 1.0, 1e-6) << "chart " << c << " boundary vertex off the unit circle";
    }
    // At least three corners on every chart boundary, so no chart collapses.
    std::size_t corners = 0;
    for (std::uint32_t i : chart.boundary)
      corners += std::binary_search(b.corners.begin(), b.corners.end(), chart.vertices[i]);
    EXPECT_GE(corners, 3u) << "chart " << c;
  }
}

class BakeMesh : public ::testing::TestWithParam<std::string> {};

TEST_P(BakeMesh, EveryChartVerifiesFromFloat32) {
  const rtm::Mesh mesh = load(GetParam());
  ASSERT_FALSE(mesh.triangles.empty());
  ASSERT_TRUE(rtm::check_manifold(mesh).ok());
  rtm::BakeReport report;
  auto b = rtm::bake_mesh(mesh, {}, &report);
  ASSERT_TRUE(b.ok()) << b.error().message;
  expect_baked_exactly(mesh, *b);
  ASSERT_EQ(report.margin_over_float.size(), b->charts.size());
  double worst = 1e300;
  for (double m : report.margin_over_float) worst = std::min(worst, m);
  std::printf("%s: %zu charts, %zu splits, %zu corners, smallest margin/float32 %.3g\n", GetParam().c_str(),
              b->charts.size(), report.splits, b->corners.size(), worst);
}

INSTANTIATE_TEST_SUITE_P(SharedData, BakeMesh,
                         ::testing::Values("bunny.obj", "hand_lowres.obj", "blub_lowres.obj", "spot.obj",
                                           "skull_lowres.obj", "armadillo.obj", "mountain.obj", "plane_holes.obj",
                                           "hammer.obj"),
                         [](const auto& info) { return info.param.substr(0, info.param.find('.')); });

TEST(Bake, ChartCountAndSeedsAreHonoured) {
  const rtm::Mesh mesh = load("bunny.obj");
  rtm::BakeOptions opt;
  opt.charts.charts = 12;
  auto b = rtm::bake_mesh(mesh, opt);
  ASSERT_TRUE(b.ok()) << b.error().message;
  EXPECT_GE(b->charts.size(), 12u);
  expect_baked_exactly(mesh, *b);

  opt.charts.charts = 0;
  opt.charts.seeds = {mesh.positions[0], mesh.positions[900], mesh.positions[1500]};
  auto s = rtm::bake_mesh(mesh, opt);
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_GE(s->charts.size(), 3u);
  expect_baked_exactly(mesh, *s);
}

TEST(Bake, LpWeightsVerifyToo) {
  const rtm::Mesh mesh = load("hand_lowres.obj");
  rtm::BakeOptions opt;
  opt.weights = rtm::WeightMethod::lp;
  auto b = rtm::bake_mesh(mesh, opt);
  ASSERT_TRUE(b.ok()) << b.error().message;
  for (const auto& c : b->charts) EXPECT_EQ(c.method, "lp-paper");
  expect_baked_exactly(mesh, *b);
}

TEST(Bake, NonManifoldInputIsNamedOrRepaired) {
  const rtm::Mesh mesh = load("dragon_res2.obj");
  ASSERT_FALSE(mesh.triangles.empty());
  const rtm::Status s = rtm::check_manifold(mesh);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("faces["), std::string::npos) << s.error().message;
  EXPECT_FALSE(rtm::bake_mesh(mesh, {}).ok());

  auto r = rtm::repair_manifold(mesh);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_GT(r->split_vertices, 0u);
  EXPECT_GT(r->dropped_faces, 0u);
  auto b = rtm::bake_mesh(r->mesh, {});
  ASSERT_TRUE(b.ok()) << b.error().message;
  expect_baked_exactly(r->mesh, *b);
}

TEST(Charts, NonManifoldEdgeIsNamed) {
  // Three triangles on one edge (0,1).
  rtm::Mesh m{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}}, {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}}};
  const rtm::Status s = rtm::check_manifold(m);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("edge (0,1)"), std::string::npos) << s.error().message;
}

}  // namespace

namespace {

TEST(Bake, ClampedCotangentParameterizationVerifies) {
  for (const char* name : {"bunny.obj", "armadillo.obj"}) {
    const rtm::Mesh mesh = load(name);
    rtm::BakeOptions opt;
    opt.parameterization = rtm::EdgeWeighting::cotan_clamped;
    auto b = rtm::bake_mesh(mesh, opt);
    ASSERT_TRUE(b.ok()) << name << ": " << b.error().message;
    expect_baked_exactly(mesh, *b);
  }
}

}  // namespace

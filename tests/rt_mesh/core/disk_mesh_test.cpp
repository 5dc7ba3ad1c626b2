// Uniform Tutte embeddings of the real disk meshes: lifting and LP weights both
// reconstruct the triangulation exactly, in double and from float32 storage.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>

#include "rt_mesh/asset/obj.h"
#include "rt_mesh/bake/parameterize.h"
#include "rt_mesh/core/mesh.h"
#include "rt_mesh/core/regular.h"
#include "rt_mesh/core/weights.h"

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

TEST_P(DiskMesh, LiftingReconstructsExactly) {
  const rtm::Triangulation2 t = tutte_triangulation(GetParam());
  ASSERT_FALSE(t.points.empty());
  ASSERT_TRUE(rtm::validate_triangulation(t).ok());
  rtm::WeightOptions lift;
  lift.method = rtm::WeightMethod::lift;
  auto a = rtm::regularize(t, lift);
  ASSERT_TRUE(a.ok()) << a.error().message;
  EXPECT_TRUE(a->regular);
  EXPECT_EQ(a->method, "lift");
  EXPECT_NEAR(a->min_margin, 1.0, 1e-6);  // uniform stress 1 = the row value of every edge
  expect_reproduces(t, a->weights);
}

class DiskMeshF32 : public DiskMesh {};

TEST_P(DiskMeshF32, Float32LiftReconstructsExactly) {
  const rtm::Triangulation2 t = tutte_triangulation(GetParam());
  ASSERT_FALSE(t.points.empty());
  rtm::WeightOptions opt;
  opt.method = rtm::WeightMethod::lift;
  auto f = rtm::float32_weights(t, opt);
  ASSERT_TRUE(f.ok()) << f.error().message;
  EXPECT_EQ(f->method, "lift");
  EXPECT_TRUE(f->exact) << f->mismatched_triangles << " mismatched, " << f->hidden_vertices << " hidden";
  const auto rt = rtm::regular_triangulation(std::span<const float>(f->uv), std::span<const float>(f->weights));
  EXPECT_TRUE(rtm::compare_triangles(t.triangles, rt.triangles).exact());
  EXPECT_EQ(rt.hidden, 0u);
  std::printf("%s float32 lift: exact=%d, smallest margin / float32 resolution = %.3g\n", GetParam().c_str(),
              int(f->exact), f->min_margin_over_float_resolution);
}

INSTANTIATE_TEST_SUITE_P(SharedData, DiskMesh, ::testing::Values("hand_lowres.obj", "mountain.obj"),
                         [](const auto& info) { return info.param.substr(0, info.param.find('.')); });

// hand_lowres as a single chart crowds to a smallest triangle of 8.9e-13 of
// the disk (the fingers): the lifting weights (stresses rebalanced for the
// rounded uv, exact in double) rounded to float32 break 93 edges there
// (smallest margin -0.28 of float32 resolution). Subtracting the weights'
// plane over that region (the regular triangulation is invariant under
// affine changes of the weights) makes them tiny there, and the rounded lift
// verifies. The instance above checks the result; this one that plain
// rounding really fails, so the gauge is what makes it exact.
TEST(DiskMeshCrowded, HandSingleChartPlainRoundingOfTheLiftFails) {
  const rtm::Triangulation2 t = tutte_triangulation("hand_lowres.obj");
  rtm::Triangulation2 r = t;
  std::vector<float> uv(2 * t.points.size());
  for (std::size_t i = 0; i < t.points.size(); ++i) {
    uv[2 * i] = float(t.points[i].x), uv[2 * i + 1] = float(t.points[i].y);
    r.points[i] = {uv[2 * i], uv[2 * i + 1]};
  }
  auto info = rtm::analyze_triangulation(r);
  ASSERT_TRUE(info.ok());
  auto balanced = rtm::rebalance_stress(r, *info, std::vector<double>(info->interior_edges.size(), 1.0));
  ASSERT_TRUE(balanced.ok()) << balanced.error().message;
  auto w = rtm::lift_weights(r, *info, *balanced);
  ASSERT_TRUE(w.ok());
  expect_reproduces(r, *w);  // exact in double
  const std::vector<float> plain(w->begin(), w->end());
  const auto rt = rtm::regular_triangulation(std::span<const float>(uv), std::span<const float>(plain));
  EXPECT_FALSE(rt.hidden == 0 && rtm::compare_triangles(t.triangles, rt.triangles).exact())
      << "plain rounding verifies now: the gauge is no longer exercised by this mesh";
}

INSTANTIATE_TEST_SUITE_P(SharedData, DiskMeshF32, ::testing::Values("hand_lowres.obj", "mountain.obj"),
                         [](const auto& info) { return info.param.substr(0, info.param.find('.')); });

// The paper's LP on the whole single-chart Tutte disk (hand_lowres here;
// mountain, 25.6k vertices in one chart, has its own test below).
class DiskMeshLp : public DiskMesh {};

TEST_P(DiskMeshLp, LpReconstructsExactly) {
  const rtm::Triangulation2 t = tutte_triangulation(GetParam());
  ASSERT_FALSE(t.points.empty());
  for (auto objective : {rtm::LpObjective::paper, rtm::LpObjective::margin}) {
    rtm::WeightOptions lp;
    lp.method = rtm::WeightMethod::lp;
    lp.objective = objective;
    auto b = rtm::regularize(t, lp);
    ASSERT_TRUE(b.ok()) << b.error().message;
    EXPECT_TRUE(b->regular);
    expect_reproduces(t, b->weights);
    std::printf("%s: %s min edge margin %.3g\n", GetParam().c_str(), b->method.c_str(), b->min_margin);
  }
}

TEST_P(DiskMeshLp, Float32LpReconstructsExactly) {
  const rtm::Triangulation2 t = tutte_triangulation(GetParam());
  ASSERT_FALSE(t.points.empty());
  for (auto method : {rtm::WeightMethod::lp}) {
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

INSTANTIATE_TEST_SUITE_P(SharedData, DiskMeshLp, ::testing::Values("hand_lowres.obj"),
                         [](const auto& info) { return info.param.substr(0, info.param.find('.')); });

// mountain (25.6k vertices) as ONE chart. CLP's dual simplex (presolve, with
// the rows in w or in h = |p|^2 - w, unit-norm scaled or not) and its primal
// simplex (also from a feasible start built from the lifting, values pass)
// stalled past 60 s on this LP (row coefficients 3.8e3..4.5e6, 12.6 % of the
// rows violated at w = 0); lp_weights solves it through its dual by CLP's
// barrier with crossover (lp_clp.cpp). Measured on the 2-core dev machine
// (shared, loaded): 21-30 s wall per LP solve (about 22 s CPU), the test
// 52-67 s. Result: exact in double (min edge margin = eps = 1e-3) and
// exact from float32 storage, with the smallest margin at 0.0072 of float32
// resolution (below 1: exactness is decided by the exact predicates on the
// stored values, not guaranteed by the margin).
TEST(DiskMeshLpLarge, MountainSingleChartPaperLp) {
  const rtm::Triangulation2 t = tutte_triangulation("mountain.obj");
  ASSERT_EQ(t.points.size(), 25600u);
  rtm::WeightOptions opt;
  opt.method = rtm::WeightMethod::lp;
  opt.objective = rtm::LpObjective::paper;
  const auto t0 = std::chrono::steady_clock::now();
  auto b = rtm::regularize(t, opt);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(b.ok()) << b.error().message;
  ASSERT_TRUE(b->regular);
  EXPECT_EQ(b->method, "lp-paper");
  expect_reproduces(t, b->weights);  // every triangle, no hidden vertex
  EXPECT_GE(b->min_margin, 0.5 * opt.eps);
  EXPECT_GE(*std::min_element(b->weights.begin(), b->weights.end()), 0.0);

  // float32 storage: uv rounded, LP weights recomputed for the rounded points
  // (affine part removed), rounded, rebuilt from the stored floats alone.
  const auto t1 = std::chrono::steady_clock::now();
  auto f = rtm::float32_weights(t, opt);
  const double f_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  ASSERT_TRUE(f.ok()) << f.error().message;
  EXPECT_EQ(f->method, "lp-paper");
  const auto rt = rtm::regular_triangulation(std::span<const float>(f->uv), std::span<const float>(f->weights));
  const auto c = rtm::compare_triangles(t.triangles, rt.triangles);
  // float32_weights must tell the truth about the stored values.
  EXPECT_EQ(f->exact, c.exact() && rt.hidden == 0);
  EXPECT_EQ(f->hidden_vertices, rt.hidden);
  EXPECT_TRUE(f->exact) << f->mismatched_triangles << " mismatched, " << f->hidden_vertices << " hidden";
  ::testing::Test::RecordProperty("double_seconds", std::to_string(seconds));
  ::testing::Test::RecordProperty("double_min_margin", std::to_string(b->min_margin));
  ::testing::Test::RecordProperty("float32_exact", f->exact ? "1" : "0");
  ::testing::Test::RecordProperty("float32_min_margin_over_resolution",
                                  std::to_string(f->min_margin_over_float_resolution));
  std::printf("mountain single chart lp-paper: %.1f s, exact, min edge margin %.3g; float32 (LP on rounded uv): "
              "%.1f s, exact=%d (%zu mismatched, %zu hidden), smallest margin / float32 resolution = %.3g\n",
              seconds, b->min_margin, f_seconds, int(f->exact), f->mismatched_triangles, f->hidden_vertices,
              f->min_margin_over_float_resolution);
}

}  // namespace

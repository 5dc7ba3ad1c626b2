// Validation of planar triangulations and the exact predicates.
#include <gtest/gtest.h>

#include "rt_mesh/core/predicates.h"
#include "rt_mesh/core/regular.h"
#include "rt_mesh/core/triangulation.h"

namespace {

using rtm::Triangulation2;

// A square split by one diagonal, with a centre point: 4 triangles.
Triangulation2 square_fan() {
  return {{{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0.5, 0.5}}, {{0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}}};
}

TEST(Triangulation, AcceptsAValidFanAndFindsItsEdges) {
  auto info = rtm::analyze_triangulation(square_fan());
  ASSERT_TRUE(info.ok()) << info.error().message;
  EXPECT_EQ(info->interior_edges.size(), 4u);
  EXPECT_EQ(info->boundary.size(), 4u);
  EXPECT_TRUE(info->collinear_boundary.empty());
  for (const auto& e : info->interior_edges) {
    EXPECT_GT(rtm::orientation(square_fan().points[e.i], square_fan().points[e.j], square_fan().points[e.k]), 0);
    EXPECT_GT(rtm::orientation(square_fan().points[e.l], square_fan().points[e.k], square_fan().points[e.j]), 0);
  }
}

TEST(Triangulation, AcceptsClockwiseInput) {
  Triangulation2 t = square_fan();
  for (auto& tri : t.triangles) std::swap(tri[1], tri[2]);
  EXPECT_TRUE(rtm::validate_triangulation(t).ok());
}

TEST(Triangulation, NamesTheFirstBadElement) {
  Triangulation2 t = square_fan();
  t.points[2].x = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(rtm::validate_triangulation(t).error().message, "points[2]: not finite");

  t = square_fan();
  t.triangles[1] = {1, 2, 9};
  EXPECT_EQ(rtm::validate_triangulation(t).error().message,
            "triangles[1]: vertex index 9 out of range (5 points)");

  t = square_fan();
  t.points.push_back({0.25, 0.25});
  EXPECT_EQ(rtm::validate_triangulation(t).error().message, "points[5]: not used by any triangle");

  t = square_fan();
  t.points[4] = {0.5, 0.0};  // collinear with 0 and 1
  EXPECT_EQ(rtm::validate_triangulation(t).error().message, "triangles[0]: degenerate (zero area)");

  t = square_fan();
  t.triangles.push_back({0, 1, 4});
  EXPECT_NE(rtm::validate_triangulation(t).error().message.find("duplicate triangle"), std::string::npos);
}

TEST(Triangulation, RejectsNonConvexAndHoledDomains) {
  // An L-shaped domain: reflex boundary vertex.
  Triangulation2 l{{{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}},
                   {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 4, 5}}};
  auto s = rtm::validate_triangulation(l);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("reflex"), std::string::npos) << s.error().message;

  // Overlap: two triangles covering the same region from different vertices.
  Triangulation2 o{{{0, 0}, {1, 0}, {0, 1}, {1, 1}}, {{0, 1, 2}, {0, 1, 3}, {1, 3, 2}}};
  EXPECT_FALSE(rtm::validate_triangulation(o).ok());
}

TEST(Triangulation, CollinearHullPointsAreBoundaryVertices) {
  Triangulation2 t{{{0, 0}, {1, 0}, {2, 0}, {1, 1}}, {{0, 1, 3}, {1, 2, 3}}};
  auto info = rtm::analyze_triangulation(t);
  ASSERT_TRUE(info.ok()) << info.error().message;
  ASSERT_EQ(info->collinear_boundary.size(), 1u);
  EXPECT_EQ(info->collinear_boundary[0].v, 1u);
}

TEST(Predicates, PowerTestSeesWeights) {
  const rtm::Vec2 a{0, 0}, b{1, 0}, c{0, 1}, q{1, 1};
  // Unweighted: q is on the circumcircle of a, b, c.
  EXPECT_EQ(rtm::power_test(a, 0, b, 0, c, 0, q, 0), 0);
  // Raising q's weight pulls it into conflict; lowering it pushes it out.
  EXPECT_EQ(rtm::power_test(a, 0, b, 0, c, 0, q, 0.1), -1);
  EXPECT_EQ(rtm::power_test(a, 0, b, 0, c, 0, q, -0.1), 1);
  EXPECT_DOUBLE_EQ(rtm::power_distance({0, 0}, 0.5, {1, 1}), 1.5);
}

TEST(Regular, HiddenPointsAreCounted) {
  const std::vector<rtm::Vec2> p{{0, 0}, {1, 0}, {0, 1}, {0.2, 0.2}};
  const std::vector<double> w{1, 1, 1, -1};
  const auto rt = rtm::regular_triangulation(p, w);
  EXPECT_EQ(rt.hidden, 1u);
  EXPECT_EQ(rt.triangles.size(), 1u);
}

}  // namespace

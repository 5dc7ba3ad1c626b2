// The one translation unit that instantiates CGAL's 2D triangulations and
// exact kernel (rt_mesh/cgal/regular_cgal.h): the oracle and the baseline.
// GPL-3.0-or-later code; linked by tests, benchmarks and the CLI only.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Regular_triangulation_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <cassert>
#include <utility>
#include <vector>

#include "rt_mesh/cgal/regular_cgal.h"

namespace rtm::cgal {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Regular_triangulation_vertex_base_2<K>;
using Vbi = CGAL::Triangulation_vertex_base_with_info_2<std::uint32_t, K, Vb>;
using Fb = CGAL::Regular_triangulation_face_base_2<K>;
using Tds = CGAL::Triangulation_data_structure_2<Vbi, Fb>;
using RT = CGAL::Regular_triangulation_2<K, Tds>;
using WP = K::Weighted_point_2;

RegularTriangulation build(std::vector<std::pair<WP, std::uint32_t>>& input) {
  RT rt;
  rt.insert(input.begin(), input.end());  // spatially sorted range insertion
  RegularTriangulation out;
  out.hidden = rt.number_of_hidden_vertices();
  out.vertices = rt.number_of_vertices();
  if (rt.dimension() < 2) return out;
  out.triangles.reserve(rt.number_of_faces());
  for (auto f : rt.finite_face_handles())
    out.triangles.push_back({f->vertex(0)->info(), f->vertex(1)->info(), f->vertex(2)->info()});
  return out;
}

}  // namespace

RegularTriangulation regular_triangulation(std::span<const Vec2> points, std::span<const double> weights,
                                           std::span<const std::uint32_t> ids) {
  assert(points.size() == weights.size());
  std::vector<std::pair<WP, std::uint32_t>> input;
  input.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    input.emplace_back(WP(K::Point_2(points[i].x, points[i].y), weights[i]),
                       ids.empty() ? static_cast<std::uint32_t>(i) : ids[i]);
  return build(input);
}

RegularTriangulation regular_triangulation(std::span<const float> uv_xy, std::span<const float> weights,
                                           std::span<const std::uint32_t> ids) {
  assert(uv_xy.size() == 2 * weights.size());
  std::vector<std::pair<WP, std::uint32_t>> input;
  input.reserve(weights.size());
  for (std::size_t i = 0; i < weights.size(); ++i)
    input.emplace_back(WP(K::Point_2(double(uv_xy[2 * i]), double(uv_xy[2 * i + 1])), double(weights[i])),
                       ids.empty() ? static_cast<std::uint32_t>(i) : ids[i]);
  return build(input);
}

int orientation(Vec2 a, Vec2 b, Vec2 c) {
  return static_cast<int>(CGAL::orientation(K::Point_2(a.x, a.y), K::Point_2(b.x, b.y), K::Point_2(c.x, c.y)));
}

int power_test(Vec2 p0, double w0, Vec2 p1, double w1, Vec2 p2, double w2, Vec2 q, double wq) {
  const auto side = K().power_side_of_oriented_power_circle_2_object()(
      WP(K::Point_2(p0.x, p0.y), w0), WP(K::Point_2(p1.x, p1.y), w1), WP(K::Point_2(p2.x, p2.y), w2),
      WP(K::Point_2(q.x, q.y), wq));
  return -static_cast<int>(side);  // CGAL: ON_POSITIVE_SIDE = q in conflict
}

int power_test_collinear(Vec2 p0, double w0, Vec2 p1, double w1, Vec2 q, double wq) {
  const auto side = K().power_side_of_oriented_power_circle_2_object()(
      WP(K::Point_2(p0.x, p0.y), w0), WP(K::Point_2(p1.x, p1.y), w1), WP(K::Point_2(q.x, q.y), wq));
  return -static_cast<int>(side);
}

}  // namespace rtm::cgal

// rt_mesh/cgal/mesh_metrics.h: CGAL PMP distance, AABB tree queries, self-intersections.
#include "rt_mesh/cgal/mesh_metrics.h"

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/distance.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <memory>
#include <random>
#include <utility>
#include <vector>

namespace rtm::cgal {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;
using SurfaceMesh = CGAL::Surface_mesh<Point>;
using Primitive = CGAL::AABB_face_graph_triangle_primitive<SurfaceMesh>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;
namespace PMP = CGAL::Polygon_mesh_processing;

SurfaceMesh to_surface_mesh(const std::vector<Vec3>& positions, const std::vector<Tri>& tris,
                            std::size_t* refused = nullptr) {
  SurfaceMesh m;
  std::vector<SurfaceMesh::Vertex_index> id(positions.size(), SurfaceMesh::null_vertex());
  for (const Tri& t : tris) {
    SurfaceMesh::Vertex_index v[3];
    for (int k = 0; k < 3; ++k) {
      auto& x = id[t[std::size_t(k)]];
      if (x == SurfaceMesh::null_vertex()) {
        const Vec3& p = positions[t[std::size_t(k)]];
        x = m.add_vertex(Point(p.x, p.y, p.z));
      }
      v[k] = x;
    }
    // A face the halfedge structure refuses is left out (none for closed 2-manifolds).
    if (m.add_face(v[0], v[1], v[2]) == SurfaceMesh::null_face() && refused) ++*refused;
  }
  return m;
}

/// Sum of squared distances from `count` uniform samples of `from` to `to`.
double squared_sum(const SurfaceMesh& from, const Tree& to, std::size_t count) {
  std::vector<Point> points;
  PMP::sample_triangle_mesh(from, std::back_inserter(points),
                            CGAL::parameters::number_of_points_on_faces(count)
                                .do_sample_vertices(false)
                                .do_sample_edges(false)
                                .random_seed(7));
  double sum = 0;
  for (const Point& p : points) sum += CGAL::to_double(CGAL::squared_distance(p, to.closest_point(p)));
  return sum / double(std::max<std::size_t>(points.size(), 1)) * double(count);
}

}  // namespace

SurfaceDistance surface_distance(const std::vector<Vec3>& positions, const std::vector<Tri>& a,
                                 const std::vector<Tri>& b, double bound, std::size_t samples) {
  SurfaceDistance d;
  const SurfaceMesh ma = to_surface_mesh(positions, a), mb = to_surface_mesh(positions, b);
  if (ma.number_of_faces() == 0 || mb.number_of_faces() == 0) {
    d.hausdorff = d.rms = std::numeric_limits<double>::infinity();
    return d;
  }
  d.hausdorff = PMP::bounded_error_symmetric_Hausdorff_distance<CGAL::Sequential_tag>(ma, mb, bound);
  Tree ta(faces(ma).first, faces(ma).second, ma), tb(faces(mb).first, faces(mb).second, mb);
  ta.accelerate_distance_queries();
  tb.accelerate_distance_queries();
  const double sum = squared_sum(ma, tb, samples) + squared_sum(mb, ta, samples);
  d.rms = std::sqrt(sum / double(2 * samples));
  return d;
}

SurfaceDistance surface_distance(const std::vector<Vec3>& pa, const std::vector<Tri>& a, const std::vector<Vec3>& pb,
                                 const std::vector<Tri>& b, double bound, std::size_t samples) {
  std::vector<Vec3> p = pa;
  p.insert(p.end(), pb.begin(), pb.end());
  std::vector<Tri> tb = b;
  for (Tri& t : tb)
    for (auto& v : t) v += std::uint32_t(pa.size());
  return surface_distance(p, a, tb, bound, samples);
}

AttributeError attribute_error(const std::vector<Vec3>& positions, const std::vector<Tri>& original,
                               const std::vector<Tri>& simplified, const std::vector<float>& uv,
                               const std::vector<float>& normals, std::size_t samples) {
  AttributeError out;
  const std::size_t n = positions.size();
  const bool has_uv = uv.size() == 2 * n, has_normal = normals.size() == 3 * n;
  if (original.empty() || simplified.empty() || (!has_uv && !has_normal)) return out;
  using Triangle = K::Triangle_3;
  using Iterator = std::vector<Triangle>::const_iterator;
  using SoupTree = CGAL::AABB_tree<CGAL::AABB_traits<K, CGAL::AABB_triangle_primitive<K, Iterator>>>;
  auto point = [&](std::uint32_t v) { return Point(positions[v].x, positions[v].y, positions[v].z); };
  // Islands: the original's connected pieces (through shared attribute
  // vertices, so uv and hard-normal seams separate them).
  std::vector<std::uint32_t> parent(n);
  for (std::uint32_t v = 0; v < n; ++v) parent[v] = v;
  auto find = [&](std::uint32_t v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  for (const Tri& t : original)
    for (int k = 1; k < 3; ++k) parent[find(t[std::size_t(k)])] = find(t[0]);
  // Per island the simplified triangles whose first vertex is in it, and one
  // tree over all of them for an island the simplification lost.
  std::vector<std::vector<std::uint32_t>> by_island(n);
  for (std::uint32_t i = 0; i < simplified.size(); ++i) by_island[find(simplified[i][0])].push_back(i);
  std::vector<Triangle> soup;
  std::vector<std::uint32_t> soup_tri;
  std::vector<std::pair<std::size_t, std::size_t>> range(n, {0, 0});  // island -> soup range
  for (std::uint32_t r = 0; r < n; ++r) {
    range[r].first = soup.size();
    for (std::uint32_t i : by_island[r]) {
      const Tri& t = simplified[i];
      soup.emplace_back(point(t[0]), point(t[1]), point(t[2]));
      soup_tri.push_back(i);
    }
    range[r].second = soup.size();
  }
  std::vector<std::unique_ptr<SoupTree>> trees(n);
  auto tree_of = [&](std::uint32_t r) -> SoupTree& {
    if (!trees[r]) {
      trees[r] = std::make_unique<SoupTree>(soup.cbegin() + std::ptrdiff_t(range[r].first),
                                            soup.cbegin() + std::ptrdiff_t(range[r].second));
      trees[r]->accelerate_distance_queries();
    }
    return *trees[r];
  };
  SoupTree all(soup.cbegin(), soup.cend());
  all.accelerate_distance_queries();
  std::vector<double> cdf;
  double total = 0;
  for (const Tri& t : original) {
    total += norm(cross(positions[t[1]] - positions[t[0]], positions[t[2]] - positions[t[0]]));
    cdf.push_back(total);
  }
  // Attributes at barycentric (l0, l1, l2) of triangle t.
  auto at = [&](const Tri& t, const double l[3], double out_uv[2], double out_n[3]) {
    for (int j = 0; j < 2 && has_uv; ++j) {
      out_uv[j] = 0;
      for (int k = 0; k < 3; ++k) out_uv[j] += l[k] * double(uv[2 * t[std::size_t(k)] + std::size_t(j)]);
    }
    if (!has_normal) return true;
    double len = 0;
    for (int j = 0; j < 3; ++j) {
      out_n[j] = 0;
      for (int k = 0; k < 3; ++k) out_n[j] += l[k] * double(normals[3 * t[std::size_t(k)] + std::size_t(j)]);
      len += out_n[j] * out_n[j];
    }
    if (!(len > 0)) return false;
    for (int j = 0; j < 3; ++j) out_n[j] /= std::sqrt(len);
    return true;
  };
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<double> uv_err, n_err;
  for (std::size_t i = 0; i < samples && total > 0; ++i) {
    const std::size_t f = std::size_t(std::lower_bound(cdf.begin(), cdf.end(), unit(rng) * total) - cdf.begin());
    const Tri& t = original[std::min(f, original.size() - 1)];
    const double r1 = std::sqrt(unit(rng)), r2 = unit(rng);
    const double l[3] = {1 - r1, r1 * (1 - r2), r1 * r2};
    const Vec3 p = positions[t[0]] * l[0] + positions[t[1]] * l[1] + positions[t[2]] * l[2];
    double a_uv[2] = {0, 0}, a_n[3] = {0, 0, 0}, b_uv[2] = {0, 0}, b_n[3] = {0, 0, 0};
    if (!at(t, l, a_uv, a_n)) continue;
    const std::uint32_t island = find(t[0]);
    SoupTree& tree = range[island].second > range[island].first ? tree_of(island) : all;
    const auto [q, it] = tree.closest_point_and_primitive(Point(p.x, p.y, p.z));
    const Tri& s = simplified[soup_tri[std::size_t(it - soup.cbegin())]];
    // Barycentric coordinates of q in s (clamped: q is on the triangle).
    const Vec3 qa{q.x(), q.y(), q.z()};
    const Vec3 e0 = positions[s[1]] - positions[s[0]], e1 = positions[s[2]] - positions[s[0]], e2 = qa - positions[s[0]];
    const double d00 = dot(e0, e0), d01 = dot(e0, e1), d11 = dot(e1, e1), d20 = dot(e2, e0), d21 = dot(e2, e1);
    const double den = d00 * d11 - d01 * d01;
    double m[3] = {1.0 / 3, 1.0 / 3, 1.0 / 3};
    if (den > 0) {
      const double b1 = std::clamp((d11 * d20 - d01 * d21) / den, 0.0, 1.0);
      const double b2 = std::clamp((d00 * d21 - d01 * d20) / den, 0.0, 1.0 - b1);
      m[0] = 1 - b1 - b2, m[1] = b1, m[2] = b2;
    }
    if (!at(s, m, b_uv, b_n)) continue;
    if (has_uv) uv_err.push_back(std::hypot(a_uv[0] - b_uv[0], a_uv[1] - b_uv[1]));
    if (has_normal) {
      const double c = std::clamp(a_n[0] * b_n[0] + a_n[1] * b_n[1] + a_n[2] * b_n[2], -1.0, 1.0);
      n_err.push_back(std::acos(c) * 180.0 / 3.14159265358979323846);
    }
  }
  auto summarise = [](std::vector<double>& v, double& mean, double& p95) {
    if (v.empty()) return;
    double sum = 0;
    for (double x : v) sum += x;
    mean = sum / double(v.size());
    const std::size_t k = std::min(v.size() - 1, std::size_t(0.95 * double(v.size())));
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
    p95 = v[k];
  };
  out.samples = std::max(uv_err.size(), n_err.size());
  summarise(uv_err, out.uv_mean, out.uv_p95);
  summarise(n_err, out.normal_mean, out.normal_p95);
  return out;
}

std::size_t self_intersecting_faces(const std::vector<Vec3>& positions, const std::vector<Tri>& triangles) {
  std::size_t refused = 0;
  const SurfaceMesh m = to_surface_mesh(positions, triangles, &refused);
  std::vector<std::pair<SurfaceMesh::Face_index, SurfaceMesh::Face_index>> pairs;
  PMP::self_intersections(m, std::back_inserter(pairs));
  std::vector<SurfaceMesh::Face_index> faces;
  for (const auto& [f, g] : pairs) faces.push_back(f), faces.push_back(g);
  std::sort(faces.begin(), faces.end());
  return std::size_t(std::unique(faces.begin(), faces.end()) - faces.begin()) + refused;
}

void isotropic_remesh(const std::vector<Vec3>& positions, const std::vector<Tri>& triangles, double target_edge,
                      unsigned iterations, std::vector<Vec3>& out_positions, std::vector<Tri>& out_triangles) {
  SurfaceMesh m = to_surface_mesh(positions, triangles);
  PMP::isotropic_remeshing(faces(m), target_edge, m, CGAL::parameters::number_of_iterations(iterations));
  m.collect_garbage();
  out_positions.clear(), out_triangles.clear();
  for (auto v : m.vertices()) {
    const Point& p = m.point(v);
    out_positions.push_back({p.x(), p.y(), p.z()});
  }
  for (auto f : m.faces()) {
    Tri t{};
    std::size_t k = 0;
    for (auto v : vertices_around_face(m.halfedge(f), m)) t[k++] = std::uint32_t(v.idx());
    out_triangles.push_back(t);
  }
}

}  // namespace rtm::cgal

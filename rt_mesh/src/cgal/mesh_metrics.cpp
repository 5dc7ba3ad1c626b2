// rt_mesh/cgal/mesh_metrics.h: CGAL PMP distance, AABB tree queries, self-intersections.
#include "rt_mesh/cgal/mesh_metrics.h"

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/distance.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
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

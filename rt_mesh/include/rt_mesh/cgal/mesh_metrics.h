// rt_mesh/cgal/mesh_metrics.h — measurements of meshes by CGAL's Polygon Mesh
// Processing (GPL-3.0-or-later, like the rest of rtmesh::cgal): how far one
// surface lies from another (lod_bench, issue 13's metric; the morph's ends
// against their inputs) and which faces intersect others (a morph that
// crumples). For tools, benchmarks and tests; nothing a game links.
#pragma once

#include <cstddef>
#include <vector>

#include "rt_mesh/core/math.h"

namespace rtm::cgal {

struct SurfaceDistance {
  double hausdorff = 0;  ///< symmetric Hausdorff distance (model units)
  double rms = 0;        ///< sqrt of the mean squared distance over samples of both surfaces
};

/// Distance between two triangle lists over the same positions: the
/// symmetric Hausdorff distance by
/// CGAL::Polygon_mesh_processing::bounded_error_symmetric_Hausdorff_distance
/// (absolute error bound `bound`), and the RMS distance over `samples`
/// points drawn uniformly by area on each surface (fixed seed), each measured
/// to the other surface with an AABB tree. Unreferenced positions are ignored.
SurfaceDistance surface_distance(const std::vector<Vec3>& positions, const std::vector<Tri>& a,
                                 const std::vector<Tri>& b, double bound, std::size_t samples = 20000);

/// The same between two meshes with their own positions.
SurfaceDistance surface_distance(const std::vector<Vec3>& pa, const std::vector<Tri>& a, const std::vector<Vec3>& pb,
                                 const std::vector<Tri>& b, double bound, std::size_t samples = 20000);

struct AttributeError {
  double uv_mean = 0, uv_p95 = 0;          ///< |uv difference| (texture widths)
  double normal_mean = 0, normal_p95 = 0;  ///< angle between normals (degrees)
  std::size_t samples = 0;
};

/// How far a simplified mesh's interpolated attributes lie from the
/// original's (issue 26, beside meshopt_simplifyWithAttributes): `samples`
/// points drawn uniformly by area on the original (fixed seed), each with
/// its interpolated uv (2 floats per vertex) and normal (3, renormalised),
/// compared with the values interpolated at the closest point of the
/// simplified triangles of the sample's island (AABB trees; the same
/// positions and attribute vertices). Islands are the original's connected
/// pieces through shared attribute vertices, so uv seams and hard normal
/// edges bound them, and a sample is not compared across a seam (its
/// closest point on another island would count a uv jump, not a texture
/// that slid); an island the simplification lost is searched in all of
/// them. Empty uv or normals: that part is 0.
AttributeError attribute_error(const std::vector<Vec3>& positions, const std::vector<Tri>& original,
                               const std::vector<Tri>& simplified, const std::vector<float>& uv,
                               const std::vector<float>& normals, std::size_t samples = 50000);

/// Faces that intersect another face of the same mesh other than by a shared
/// vertex or edge (CGAL::Polygon_mesh_processing::self_intersections), as a
/// count of distinct faces. Faces the halfedge structure cannot hold
/// (non-manifold) count as intersecting. O(F log F).
std::size_t self_intersecting_faces(const std::vector<Vec3>& positions, const std::vector<Tri>& triangles);

/// The mesh remeshed to other connectivity by
/// CGAL::Polygon_mesh_processing::isotropic_remeshing (target edge length,
/// iterations; the vertices stay on the input surface). Positions and
/// triangles only; unreferenced input vertices are ignored.
void isotropic_remesh(const std::vector<Vec3>& positions, const std::vector<Tri>& triangles, double target_edge,
                      unsigned iterations, std::vector<Vec3>& out_positions, std::vector<Tri>& out_triangles);

}  // namespace rtm::cgal

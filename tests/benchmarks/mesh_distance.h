// mesh_distance: how far a simplified mesh lies from its input, for lod_bench
// (issue 13's metric). CGAL's Polygon Mesh Processing does the work; this is
// the only benchmark translation unit that includes CGAL.
#pragma once

#include <cstddef>
#include <vector>

#include "rt_mesh/core/math.h"

namespace bench {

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
SurfaceDistance surface_distance(const std::vector<rtm::Vec3>& positions, const std::vector<rtm::Tri>& a,
                                 const std::vector<rtm::Tri>& b, double bound, std::size_t samples = 20000);

}  // namespace bench
